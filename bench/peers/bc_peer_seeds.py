#!/usr/bin/python3
"""Statistics mode for the 579 Gaussian BC on Reacher-v4 (issue 4 §5 row 1): the PyTorch loop over
several seeds, optionally next to `mimic main --env reacher --train behavior_cloning --policy gaussian`
with the same seeds, printing the loss traces, each seed's success rate and the mean +- sd.

It answers "what success rate does the real PyTorch loop reach on the same data and evaluation
protocol?" (the handout prints one run: 0.44). The env, the expert and the network are
learners_peer.py's (NumPy Reacher-v4 from the docs/environments.md §2.2 closed forms, the course's tanh-MLP expert,
mlp(11,128,4,2) with logstd clamped to [-5, 2] and sigma = exp(logstd) + 1e-8).

  --data expert    5 x 50 demonstrations of the course expert on the NumPy Reacher-v4, drawn per seed
                   (what `mimic main` does by default, with its own reset stream)
  --data course    the course's own 5 x 50 file (tests/testdata/course/reacher_expert_data.npz; mimic
                   gets it with --dataset)
  --batching perm     docs/algorithms.md §3: one permutation per epoch, 7 full batches of 32 (the current skeleton)
  --batching handout  the 2024 skeleton's loop (CSE-579-HW1 11642e3 bc.py: np.random.shuffle of the 5
                   trajectory indices every epoch, then per batch 32 (trajectory, t) pairs from
                   np.random.randint, with replacement). With seed 0 and --data course this reproduces the
                   handout's printed epochs 0-9 (1.82484010, 1.75394077, ... 0.96061741) to 2e-7.
  --no-clamp       the pre-33f9f43 PolicyGaussian (no logstd clamp)

Evaluation: --episodes (default 100) stochastic episodes x 50 steps, success = final fingertip-target
distance < 0.1 from the stage-4 fingertip, one observation at a time like the course's rollout.

Usage: /usr/bin/python3 bench/peers/bc_peer_seeds.py --seeds 0-9 [--data expert|course]
         [--batching perm|handout] [--no-clamp] [--episodes N] [--mimic build/mimic] [--trace]
"""
import argparse
import os
import re
import subprocess
import sys
import tempfile

import numpy as np
import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import learners_peer as lp  # noqa: E402

COURSE_DATA = os.path.join(lp.TESTDATA, "course", "reacher_expert_data.npz")


class GaussianNoClamp(lp.Gaussian579):
    def dist(self, s):
        mu, log_std = self.trunk(s).chunk(2, dim=-1)
        return torch.distributions.Independent(torch.distributions.Normal(mu, torch.exp(log_std) + 1e-8), 1)


def demos(data, env):
    """(5, 50, 11) observations and (5, 50, 2) actions."""
    if data == "course":
        d = np.load(COURSE_DATA)
        return d["observations"], d["actions"]
    expert, S, A = lp.expert_from_npz(), [], []
    for _ in range(5):
        o, s_ep, a_ep = env.reset(), [], []
        for _ in range(50):
            a = expert(o)
            s_ep.append(o)
            a_ep.append(a)
            o, _ = env.step(a)
        S.append(s_ep)
        A.append(a_ep)
    return np.array(S), np.array(A)


def train(seed, obs, act, batching, clamp, epochs=500, bs=32):
    torch.manual_seed(seed)
    np.random.seed(seed)  # the course seeds np's global stream; the handout loop draws its batches from it
    policy = lp.Gaussian579(11, 2) if clamp else GaussianNoClamp(11, 2)
    opt = torch.optim.Adam(policy.parameters(), lr=1e-4)
    n_traj, T = obs.shape[0], obs.shape[1]
    S = torch.tensor(obs.reshape(-1, obs.shape[-1]), dtype=torch.float32)
    A = torch.tensor(act.reshape(-1, act.shape[-1]), dtype=torch.float32)
    n = S.shape[0]
    nb = n // bs
    trace, traj_idx = [], np.arange(n_traj)
    for _ in range(epochs):
        if batching == "perm":
            order = np.random.permutation(n)
        else:
            np.random.shuffle(traj_idx)  # the skeleton's (unused) trajectory shuffle still advances the stream
        running = 0.0
        for b in range(nb):
            if batching == "perm":
                idx = order[b * bs:(b + 1) * bs]
            else:
                idx = np.random.randint(0, n_traj, bs) * T + np.random.randint(0, T, bs)
            idx = torch.from_numpy(idx)
            loss = -policy.dist(S[idx]).log_prob(A[idx]).mean()
            opt.zero_grad()
            loss.backward()
            opt.step()
            running += loss.item()
        trace.append(running / nb)
    return policy, trace


def evaluate(policy, env, episodes):
    """(success rate, average reward of the successful episodes, average reward of all), as the course prints."""
    successes, reward_success, reward_all = 0, 0.0, 0.0
    with torch.no_grad():
        for _ in range(episodes):
            o, ret = env.reset(), 0.0
            for _ in range(50):
                o, r = env.step(policy.dist(torch.from_numpy(o).float()[None]).sample()[0].numpy())
                ret += r
            success = env.distance() < 0.1
            successes += success
            reward_success += ret if success else 0.0
            reward_all += ret
    return successes / episodes, reward_success / max(successes, 1), reward_all / episodes


def run_mimic(mimic, seed, data):
    flags = ["main", "--env", "reacher", "--train", "behavior_cloning", "--policy", "gaussian", "--seed", str(seed)]
    if data == "course":
        flags += ["--dataset", os.path.abspath(COURSE_DATA)]
    with tempfile.TemporaryDirectory(prefix="mimic-bc-seeds-") as d:
        p = subprocess.run([mimic, *flags, "--out", os.path.join(d, "run")], cwd=d, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"bc_peer_seeds: mimic {' '.join(flags)} failed ({p.returncode}): {p.stderr.strip()[-400:]}")
    trace = [float(v) for v in re.findall(r"^\[\d+\] loss: (\S+)$", p.stdout, re.M)]
    rate = float(re.search(r"^Success rate:  (\S+)$", p.stdout, re.M).group(1))
    return rate, trace


def show(trace):
    return " ".join(f"{v:.8f}" for v in trace[:10]) + " ... " + " ".join(f"{v:.8f}" for v in trace[-3:])


def summary(name, rates):
    r = np.array(rates)
    sd = r.std(ddof=1) if len(r) > 1 else 0.0
    return f"{name}: mean {r.mean():.3f} +- {sd:.3f} (sd over seeds, n={len(r)}; min {r.min():.2f}, max {r.max():.2f})"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seeds", default="0-9", help="A-B (inclusive)")
    ap.add_argument("--data", choices=["expert", "course"], default="expert")
    ap.add_argument("--batching", choices=["perm", "handout"], default="perm")
    ap.add_argument("--no-clamp", action="store_true")
    ap.add_argument("--episodes", type=int, default=100)
    ap.add_argument("--mimic", help="also run mimic main with each seed (path to the mimic binary)")
    ap.add_argument("--trace", action="store_true", help="print epochs 0-9 and the last 3 of every run")
    a = ap.parse_args()
    torch.set_num_threads(1)
    lo, _, hi = a.seeds.partition("-")
    seeds = list(range(int(lo), int(hi or lo) + 1))
    print(f"PyTorch {torch.__version__}: data {a.data}, batching {a.batching}, clamp {not a.no_clamp}, "
          f"{a.episodes} stochastic evaluation episodes x 50 steps")
    torch_rates, mimic_rates = [], []
    for s in seeds:
        env = lp.ReacherV4(np.random.default_rng(s))
        obs, act = demos(a.data, env)
        policy, trace = train(s, obs, act, a.batching, not a.no_clamp)
        rate, reward_success, reward_all = evaluate(policy, env, a.episodes)
        torch_rates.append(rate)
        line = f"seed {s}: PyTorch {rate:.3f} (avg reward success only {reward_success:.2f}, all {reward_all:.2f})"
        if a.mimic:
            rate, m_trace = run_mimic(os.path.abspath(a.mimic), s, a.data)
            mimic_rates.append(rate)
            line += f"   mimic {rate:.2f}"
        print(line, flush=True)
        if a.trace:
            print(f"  PyTorch loss  {show(trace)}")
            if a.mimic:
                print(f"  mimic loss    {show(m_trace)}")
    print(summary("PyTorch", torch_rates))
    if a.mimic:
        print(summary("mimic  ", mimic_rates))


if __name__ == "__main__":
    main()
