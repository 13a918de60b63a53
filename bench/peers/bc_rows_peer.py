#!/usr/bin/env python3
"""The two 579 BC rows judged against the same loop in PyTorch (issue 13 item 2, docs/algorithms.md §9):

  --row reacher    mimic main --env reacher --train behavior_cloning --policy gaussian
                   (mlp(11,128,4,2) [mu | log std], log std clamped to [-5, 2], sigma = exp + 1e-8,
                   500 epochs x 7 batches of 32, Adam 1e-4; 100 stochastic episodes x 50 steps,
                   success = final fingertip-target distance < 0.1)
  --row pointmaze  mimic main --env pointmaze --train behavior_cloning --policy autoregressive
                   (one mlp(4 + j, 128, 10, 2) per action dim j, bounds = expert min/max -+ 0.1,
                   previous dims fed as bucket centres, 10 epochs of N // 128 batches, Adam 1e-4;
                   100 sampled episodes x 300 steps on pointmaze-course, success = reached the goal)

For each seed both sides train on exactly the same demonstrations:
  --data course    (reacher only, the default there) the course's expert file
                   tests/testdata/course/reacher_expert_data.npz (5 x 50); mimic gets it with --dataset
  --data mimic     mimic's own demonstrations, recorded per seed by `mimic collect --seed S` with the
                   alias's expert and budget (reacher: course-mlp expert, 5 episodes; pointmaze: the
                   course route controller, 200 episodes of <= 300 steps; the default for pointmaze);
                   mimic trains on the file with --dataset, PyTorch reads it with h5py

mimic's side is `mimic main <row> --dataset FILE --seed S` (its own final evaluation). PyTorch's side is
the handout loop (docs/algorithms.md §3 / §5: one permutation per epoch, the last partial batch dropped) in float32
on one thread, evaluated in **mimic's own env** through `mimic serve` (the same simulator, reset
distribution, step cap and success flag as mimic's evaluation; only the policy is PyTorch's), so an
evaluation difference cannot explain a gap. --cross-check also replays mimic's checkpoint through the same
serve loop (`mimic serve --checkpoint`), which must agree with mimic's own summary up to sampling noise.

Prints per-seed success for both, both means and standard deviations (ddof 1), the standard error of the
difference, Welch's t and the issue's bar: mimic's mean is not below PyTorch's by more than 2 SE.
CPU seconds are process CPU time (mimic: its child process; PyTorch: training in this process).

Usage: OMP_NUM_THREADS=1 python3 bench/peers/bc_rows_peer.py --row reacher|pointmaze --mimic build/mimic
         [--seeds 0-9] [--data course|mimic] [--episodes 100] [--cross-check] [--keep DIR]
"""
import argparse
import math
import os
import re
import resource
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np
import torch
from torch import nn

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "examples"))
from serve_client import MimicEnv  # noqa: E402

COURSE_DATA = os.path.join(ROOT, "tests", "testdata", "course", "reacher_expert_data.npz")

# What each row runs: the alias, the env behind it, and the handout loop's budget (docs/algorithms.md §3, §5).
ROWS = {
    "reacher": dict(alias=["--env", "reacher", "--train", "behavior_cloning", "--policy", "gaussian"],
                    env="reacher-v4", policy="gaussian", epochs=500, batch=32, steps=50,
                    collect=["--expert-mode", "course-mlp", "--episodes", "5"]),
    "pointmaze": dict(alias=["--env", "pointmaze", "--train", "behavior_cloning", "--policy", "autoregressive"],
                      env="pointmaze-course", policy="autoregressive", epochs=10, batch=128, steps=300,
                      collect=["--episodes", "200", "--max-steps", "300"]),
}


def mlp(i, h, o, depth=2):
    layers, d = [], i
    for _ in range(depth):
        layers += [nn.Linear(d, h), nn.ReLU()]
        d = h
    layers.append(nn.Linear(d, o))
    return nn.Sequential(*layers)


class Gaussian(nn.Module):
    """579 PolicyGaussian: state-dependent [mu | log std], log std clamped to [-5, 2], sigma = exp + 1e-8."""

    def __init__(self, obs, act, _actions):
        super().__init__()
        self.trunk = mlp(obs, 128, 2 * act)

    def _dist(self, s):
        mu, log_std = self.trunk(s).chunk(2, dim=-1)
        std = torch.exp(torch.clamp(log_std, -5, 2)) + 1e-8
        return torch.distributions.Independent(torch.distributions.Normal(mu, std), 1)

    def log_prob(self, s, a):
        return self._dist(s).log_prob(a)

    def sample(self, s):
        return self._dist(s).sample()


class Autoregressive(nn.Module):
    """579 PolicyAutoRegressiveModel with the project's default conditioning (bucket centres, docs/algorithms.md §5)."""

    def __init__(self, obs, act, actions, bins=10, margin=0.1):
        super().__init__()
        a = torch.as_tensor(actions, dtype=torch.float32)
        self.low = a.min(0).values - margin
        self.high = a.max(0).values + margin
        self.width = (self.high - self.low) / bins
        self.bins = bins
        self.trunks = nn.ModuleList([mlp(obs + j, 128, bins) for j in range(act)])

    def discretize(self, a):
        return torch.clamp(torch.floor((a - self.low) / (self.width + 1e-8)), 0, self.bins - 1).long()

    def undiscretize(self, k):
        return k.float() * self.width + self.low + 0.5 * self.width

    def log_prob(self, s, a):
        idx = self.discretize(a)
        cond = self.undiscretize(idx)
        logp = 0.0
        for j, trunk in enumerate(self.trunks):
            logits = trunk(torch.cat([s, cond[:, :j]], dim=-1))
            logp = logp + torch.log_softmax(logits, -1).gather(1, idx[:, j:j + 1])[:, 0]
        return logp

    def sample(self, s):
        values = []
        for trunk in self.trunks:
            logits = trunk(torch.cat([s, *values], dim=-1))
            k = torch.distributions.Categorical(logits=logits).sample()
            values.append((k.float() * self.width[len(values)] + self.low[len(values)] +
                           0.5 * self.width[len(values)])[:, None])
        return torch.cat(values, dim=-1)


def train_torch(row, seed, obs, act):
    """The handout loop: per epoch one permutation, N // batch full batches, -mean log pi, Adam 1e-4."""
    torch.manual_seed(seed)
    np.random.seed(seed)
    S = torch.tensor(obs, dtype=torch.float32)
    A = torch.tensor(act, dtype=torch.float32)
    policy = (Gaussian if row["policy"] == "gaussian" else Autoregressive)(S.shape[1], A.shape[1], A)
    opt = torch.optim.Adam(policy.parameters(), lr=1e-4)
    n, bs = S.shape[0], row["batch"]
    losses = []
    for _ in range(row["epochs"]):
        order = torch.from_numpy(np.random.permutation(n))
        running = 0.0
        for b in range(n // bs):
            idx = order[b * bs:(b + 1) * bs]
            loss = -policy.log_prob(S[idx], A[idx]).mean()
            opt.zero_grad()
            loss.backward()
            opt.step()
            running += loss.item()
        losses.append(running / (n // bs))
    return policy, losses


def serve_eval(mimic, env_args, act_fn, episodes, seed, steps):
    """(success rate, avg reward (all)) of `episodes` episodes of <= steps in `mimic serve`, episode 0 from
    reset(seed) and the rest from its reset stream, like mimic's evaluation; act_fn(env, obs) -> action."""
    successes, total = 0, 0.0
    with MimicEnv(env_args[0], mimic=mimic, extra_args=["--max-steps", str(steps), *env_args[1:]]) as env:
        for k in range(episodes):
            obs = env.reset(seed=seed) if k == 0 else env.reset()
            info = {}
            for _ in range(steps):
                obs, reward, terminated, truncated, info = env.step(act_fn(env, obs))
                total += reward
                if terminated or truncated:
                    break
            successes += bool(info.get("success"))
    return successes / episodes, total / episodes


def torch_actor(policy):
    def act(_env, obs):
        with torch.no_grad():
            return policy.sample(torch.tensor(obs, dtype=torch.float32)[None])[0].tolist()
    return act


def read_h5(path):
    """(observations, actions) stacked over the episodes of a mimic/Minari HDF5 file, o_t without the last."""
    import h5py  # only --data mimic needs it
    with h5py.File(path, "r") as f:
        names = sorted((k for k in f if k.startswith("episode_")), key=lambda k: int(k.split("_")[1]))
        obs = np.concatenate([f[k]["observations"][:-1] for k in names])
        act = np.concatenate([f[k]["actions"][:] for k in names])
    return obs, act


def cpu_children():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def run(cmd, what):
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"bc_rows_peer: {what} failed ({p.returncode}): {' '.join(cmd)}\n{p.stderr.strip()[-600:]}")
    return p.stdout


def mimic_side(mimic, row, seed, dataset, out):
    """mimic main <row> --dataset F --seed S: (success, avg reward (all), CPU s, checkpoint)."""
    c0 = cpu_children()
    stdout = run([mimic, "main", *row["alias"], "--dataset", dataset, "--seed", str(seed), "--out", out,
                  "--progress", "off"], "mimic main")
    cpu = cpu_children() - c0
    rate = float(re.search(r"^Success rate:  (\S+)$", stdout, re.M).group(1))
    reward = float(re.search(r"^Average reward \(all\):  (\S+)$", stdout, re.M).group(1))
    return rate, reward, cpu, os.path.join(out, "final.ckpt")


def stats(x):
    x = np.asarray(x, float)
    return x.mean(), (x.std(ddof=1) if len(x) > 1 else 0.0)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--row", choices=sorted(ROWS), required=True)
    ap.add_argument("--mimic", default="build/mimic")
    ap.add_argument("--seeds", default="0-9", help="A-B (inclusive)")
    ap.add_argument("--data", choices=["course", "mimic"], help="default: course for reacher, mimic for pointmaze")
    ap.add_argument("--episodes", type=int, default=100)
    ap.add_argument("--cross-check", action="store_true",
                    help="also evaluate mimic's checkpoint through the same serve loop")
    ap.add_argument("--keep", help="keep the run folders and datasets here")
    a = ap.parse_args()
    row = ROWS[a.row]
    data = a.data or ("course" if a.row == "reacher" else "mimic")
    if data == "course" and a.row != "reacher":
        sys.exit("bc_rows_peer: --data course exists only for --row reacher (the course's PointMaze file is not public)")
    torch.set_num_threads(1)
    mimic = os.path.abspath(a.mimic)
    lo, _, hi = a.seeds.partition("-")
    seeds = list(range(int(lo), int(hi or lo) + 1))
    work = a.keep or tempfile.mkdtemp(prefix="bc-rows-peer-")
    os.makedirs(work, exist_ok=True)
    print(f"row {a.row}: mimic main {' '.join(row['alias'])}; data {data}; PyTorch {torch.__version__} "
          f"({torch.get_num_threads()} thread), numpy {np.__version__}; evaluation: {a.episodes} sampled episodes "
          f"x {row['steps']} steps in mimic's {row['env']} (mimic: its own final evaluation; PyTorch: mimic serve, "
          f"episode 0 from reset(1000 + seed))", flush=True)
    m_rates, t_rates, lines = [], [], []
    for s in seeds:
        if data == "course":
            dataset = COURSE_DATA
            d = np.load(COURSE_DATA)
            obs, act = d["observations"].reshape(-1, d["observations"].shape[-1]), d["actions"].reshape(-1, 2)
        else:
            dataset = os.path.join(work, f"demos-{s}.h5")
            if not os.path.exists(dataset):
                run([mimic, "collect", "--env", row["env"], "--expert", *row["collect"], "--seed", str(s),
                     "--out", dataset], "mimic collect")
            obs, act = read_h5(dataset)
        out = os.path.join(work, f"mimic-{s}")
        shutil.rmtree(out, ignore_errors=True)
        m_rate, m_reward, m_cpu, ckpt = mimic_side(mimic, row, s, dataset, out)
        t0 = time.process_time()
        policy, losses = train_torch(row, s, obs, act)
        t_cpu = time.process_time() - t0
        t_rate, t_reward = serve_eval(mimic, [row["env"]], torch_actor(policy), a.episodes, 1000 + s, row["steps"])
        m_rates.append(m_rate)
        t_rates.append(t_rate)
        line = (f"seed {s}: {len(obs)} pairs | mimic {m_rate:.2f} (reward {m_reward:.2f}, {m_cpu:.1f} CPU s) | "
                f"PyTorch {t_rate:.2f} (reward {t_reward:.2f}, train {t_cpu:.1f} CPU s, loss {losses[0]:.4f} -> "
                f"{losses[-1]:.4f})")
        if a.cross_check:
            c_rate, _ = serve_eval(mimic, [row["env"], "--checkpoint", ckpt],
                                   lambda env, _obs: env.request({"cmd": "policy"})["action"], a.episodes, 1000 + s,
                                   row["steps"])
            line += f" | mimic ckpt via serve {c_rate:.2f}"
        print(line, flush=True)
        lines.append((s, m_rate, t_rate))
    mm, ms = stats(m_rates)
    tm, ts = stats(t_rates)
    n = len(seeds)
    se = math.sqrt(ms * ms / n + ts * ts / n)
    t = (mm - tm) / se if se > 0 else float("nan")
    print()
    print(f"| seed | {' | '.join(str(s) for s, _, _ in lines)} | mean | sd |")
    print(f"|---|{'---|' * n}---|---|")
    print(f"| mimic | {' | '.join(f'{m:.2f}' for _, m, _ in lines)} | {mm:.3f} | {ms:.3f} |")
    print(f"| PyTorch {torch.__version__} | {' | '.join(f'{p:.2f}' for _, _, p in lines)} | {tm:.3f} | {ts:.3f} |")
    verdict = "met" if mm >= tm - 2 * se else "NOT met"
    print(f"difference mimic - PyTorch {mm - tm:+.3f}, SE {se:.3f}, Welch t = {t:+.2f} (n = {n} + {n}); "
          f"bar (mimic mean >= PyTorch mean - 2 SE = {tm - 2 * se:.3f}): {verdict}")
    if not a.keep:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
