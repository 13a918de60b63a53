#!/usr/bin/python3
"""PyTorch peer for the learner loops: the 579 Gaussian BC on Reacher-v4 and the 571 REINFORCE on
InvertedPendulum-v4, written the way the course code runs them (PyTorch, one thread; the envs in
NumPy/Python floats from the closed forms of docs/environments.md §2.2 and §3.2, RK4 with 2 substeps), timed in
this process, next to `mimic main` on the same core in the same invocation. Prints one ratio table.

  loop           what both sides do, end to end
  bc_gaussian    5 expert demonstrations x 50 steps (the course's tanh-MLP expert from
                 tests/testdata/course/reacher_expert_policy.npz), mlp(11,128,4,2), 500 epochs x 7
                 batches of 32, Adam 1e-4, then 100 stochastic evaluation episodes x 50 steps
  reinforce      --pg-iters iterations (default 100) x 100 trajectories of <= 200 steps, policy
                 mlp(4,64,2,2) + baseline mlp(4,64,1,2), Adam 1e-3, baseline 5 epochs of N//64
                 batches, one policy step; then 100 stochastic evaluation episodes x 200 steps

The PyTorch side acts one observation at a time, like the reference code's rollout loops; mimic
runs its episodes batched. Run with bench/peers/run_learners_peer.sh (Debian python3-torch,
taskset -c 0, one thread). Usage: learners_peer.py --mimic build/mimic [--pg-iters N] [--only bc|pg]

Statistics mode (no mimic, no timing): learners_peer.py --pg-seeds 0-9 [--pg-legacy] [--pg-no-limits]
[--pg-returns batch|skeleton|none] (mimic's return_normalization: docs/algorithms.md §7's standardisation, the
571 skeleton's hint as written, G - mean/(std + 1e-9), or raw returns)
runs the same REINFORCE with the 100 trajectories of an iteration stepped together, on a pendulum
that also has MuJoCo's soft joint limits (the slider at +-1 m matters once episodes get long; it
reproduces docs/environments.md §3.4: a = +3 from rest first passes 1 m at step 8, peaks at 1.07007 m, rests at
1.00201 m with the hinge at -1.57319), and prints each seed's trace, success and avg reward (all).
"""
import argparse
import math
import os
import re
import subprocess
import sys
import tempfile
import time

import numpy as np
import torch
from torch import nn

from peer_envs import InvertedPendulumV4, PendulumBatch, ReacherV4

HERE = os.path.dirname(os.path.abspath(__file__))
TESTDATA = os.path.join(HERE, "..", "..", "tests", "testdata")

# ---------------------------------------------------------------- networks


def mlp(i, h, o, depth):
    layers, d = [], i
    for _ in range(depth):
        layers += [nn.Linear(d, h), nn.ReLU()]
        d = h
    layers.append(nn.Linear(d, o))
    return nn.Sequential(*layers)


class Gaussian579(nn.Module):
    def __init__(self, obs, act):
        super().__init__()
        self.trunk = mlp(obs, 128, 2 * act, 2)

    def dist(self, s):
        mu, log_std = self.trunk(s).chunk(2, dim=-1)
        std = torch.exp(torch.clamp(log_std, -5, 2)) + 1e-8
        return torch.distributions.Independent(torch.distributions.Normal(mu, std), 1)


class RLPolicy(nn.Module):
    def __init__(self):
        super().__init__()
        self.trunk = mlp(4, 64, 2, 2)

    def forward(self, s):
        mu, log_std = self.trunk(s).chunk(2, dim=-1)
        return mu, torch.exp(log_std), log_std


# ---------------------------------------------------------------- the loops


def expert_from_npz():
    w = np.load(os.path.join(TESTDATA, "course", "reacher_expert_policy.npz"))
    layers = [(w["fc0_weight"], w["fc0_bias"]), (w["fc1_weight"], w["fc1_bias"]), (w["mean_weight"], w["mean_bias"])]

    def act(o):
        x = o.astype(np.float32)
        for k, (W, b) in enumerate(layers):
            x = W @ x + b
            x = np.maximum(x, 0) if k < 2 else np.tanh(x)
        return x

    return act


def bc_gaussian(seed):
    rng = np.random.default_rng(seed)
    torch.manual_seed(seed)
    env, expert = ReacherV4(rng), expert_from_npz()
    S, A = [], []
    for _ in range(5):
        o = env.reset()
        for _ in range(50):
            a = expert(o)
            S.append(o)
            A.append(a)
            o, _ = env.step(a)
    S = torch.tensor(np.array(S), dtype=torch.float32)
    A = torch.tensor(np.array(A), dtype=torch.float32)
    policy = Gaussian579(11, 2)
    opt = torch.optim.Adam(policy.parameters(), lr=1e-4)
    n, bs = S.shape[0], 32
    for _ in range(500):
        perm = torch.randperm(n)
        for b in range(n // bs):
            idx = perm[b * bs:(b + 1) * bs]
            loss = -policy.dist(S[idx]).log_prob(A[idx]).mean()
            opt.zero_grad()
            loss.backward()
            opt.step()
    successes = 0
    with torch.no_grad():
        for _ in range(100):
            o = env.reset()
            for _ in range(50):
                a = policy.dist(torch.from_numpy(o).float()[None]).sample()[0].numpy()
                o, _ = env.step(a)
            successes += env.distance() < 0.1
    return successes / 100


def rollout_pg(env, policy, T):
    o = env.reset()
    obs, acts, rews = [], [], []
    for _ in range(T):
        with torch.no_grad():
            mu, std, _ = policy(torch.from_numpy(o).float()[None])
            a = torch.normal(mu, std)[0].numpy()
        obs.append(o)
        acts.append(a)
        o, r, done = env.step(a)
        rews.append(r)
        if done:
            break
    return np.array(obs), np.array(acts), np.array(rews)


class Reinforce:
    """The 571 REINFORCE learner: policy mlp(4,64,2,2) + baseline mlp(4,64,1,2), Adam 1e-3 each;
    update() is one iteration's training step on its trajectories (gamma 0.99, returns scaled as
    `returns` says: mimic's return_normalization)."""

    def __init__(self, seed, returns="batch"):
        torch.manual_seed(seed)
        self.returns = returns
        self.policy, self.baseline = RLPolicy(), mlp(4, 64, 1, 2)
        self.popt = torch.optim.Adam(self.policy.parameters(), lr=1e-3)
        self.bopt = torch.optim.Adam(self.baseline.parameters(), lr=1e-3)

    def update(self, paths):
        G = []
        for _, _, r in paths:
            g, nxt = np.zeros(len(r)), 0.0
            for t in range(len(r) - 1, -1, -1):
                nxt = r[t] + 0.99 * nxt
                g[t] = nxt
            G.append(g)
        S = torch.tensor(np.concatenate([p[0] for p in paths]), dtype=torch.float32)
        A = torch.tensor(np.concatenate([p[1] for p in paths]), dtype=torch.float32)
        G = np.concatenate(G)
        if self.returns == "batch":
            G = (G - G.mean()) / (G.std() + 1e-9)
        elif self.returns == "skeleton":
            G = G - G.mean() / (G.std() + 1e-9)
        G = torch.tensor(G, dtype=torch.float32)[:, None]
        n = S.shape[0]
        for _ in range(5):
            perm = torch.randperm(n)
            for b in range(n // 64):
                idx = perm[b * 64:(b + 1) * 64]
                loss = ((self.baseline(S[idx]) - G[idx]) ** 2).mean()
                self.bopt.zero_grad()
                loss.backward()
                self.bopt.step()
        with torch.no_grad():
            b = self.baseline(S)
        mu, std, log_std = self.policy(S)
        logp = (-((A - mu) ** 2) / (2 * std ** 2) - 0.5 * math.log(2 * math.pi) - log_std).sum(-1, keepdim=True)
        loss = -(logp * (G - b)).mean()
        self.popt.zero_grad()
        loss.backward()
        self.popt.step()


def reinforce(seed, iters):
    env = InvertedPendulumV4(np.random.default_rng(seed))
    pg = Reinforce(seed)
    for _ in range(iters):
        pg.update([rollout_pg(env, pg.policy, 200) for _ in range(100)])
    survived = sum(len(rollout_pg(env, pg.policy, 200)[2]) == 200 for _ in range(100))
    return survived / 100


def rollout_pg_batch(env, policy, n, T):
    """n trajectories of <= T steps, all envs stepped together; the same per-trajectory distribution as
    n calls of rollout_pg (a ~ N(mu, sigma) per step, reward 1 per step incl. the terminating one)."""
    o = env.reset(n)
    alive = np.ones(n, bool)
    obs, acts = [[] for _ in range(n)], [[] for _ in range(n)]
    for _ in range(T):
        idx = np.nonzero(alive)[0]
        if idx.size == 0:
            break
        with torch.no_grad():
            mu, std, _ = policy(torch.from_numpy(o[idx]).float())
            a = torch.normal(mu, std).numpy()
        for k, i in enumerate(idx):
            obs[i].append(o[i].copy())
            acts[i].append(a[k])
        o2, done = env.step(o[idx], a[:, 0])
        o[idx] = o2
        alive[idx[done]] = False
    return [(np.array(obs[i]), np.array(acts[i]), np.ones(len(obs[i]))) for i in range(n)]


def reinforce_batched(seed, iters, legacy=False, limits=True, log=None, returns="batch"):
    """reinforce() with batched rollouts; returns (trace, success, avg reward (all))."""
    env = PendulumBatch(np.random.default_rng(seed), legacy, limits)
    pg = Reinforce(seed, returns)
    trace = []
    for it in range(iters):
        paths = rollout_pg_batch(env, pg.policy, 100, 200)
        if it % 10 == 0:
            trace.append((it, np.mean([len(p[2]) for p in paths]), max(len(p[2]) for p in paths)))
            if log:
                log(f"  seed {seed} Episode: {it}, reward: {trace[-1][1]}, max path length: {trace[-1][2]}")
        pg.update(paths)
    lengths = [len(p[2]) for p in rollout_pg_batch(env, pg.policy, 100, 200)]
    return trace, sum(L == 200 for L in lengths) / 100, float(np.mean(lengths))


def pg_seeds(seeds, iters, legacy, limits, returns):
    """Success / avg reward (all) of the PyTorch REINFORCE over several seeds (statistical reference)."""
    rows = []
    for s in seeds:
        t0 = time.perf_counter()
        trace, succ, avg = reinforce_batched(s, iters, legacy, limits, log=lambda m: print(m, flush=True), returns=returns)
        rows.append((succ, avg))
        print(f"seed {s}: success {succ:.2f}, avg reward (all) {avg:.2f}  ({time.perf_counter() - t0:.1f} s)", flush=True)
    a = np.array(rows)
    sd = a.std(0, ddof=1) if len(a) > 1 else np.zeros(2)
    print(f"{'v2-legacy' if legacy else 'v4'}{'' if limits else ' without joint limits'}, returns {returns}: PyTorch over seeds {seeds[0]}..{seeds[-1]} (n={len(a)}): "
          f"success {a[:, 0].mean():.3f} +- {sd[0]:.3f}, avg reward {a[:, 1].mean():.2f} +- {sd[1]:.2f}")


def run_mimic(mimic, flags):
    with tempfile.TemporaryDirectory(prefix="mimic-peer-") as d:
        t0 = time.perf_counter()
        p = subprocess.run([mimic, "main", *flags, "--out", os.path.join(d, "run")], cwd=d, capture_output=True, text=True)
        wall = time.perf_counter() - t0
    if p.returncode != 0:
        sys.exit(f"learners_peer: mimic main {' '.join(flags)} failed ({p.returncode}): {p.stderr.strip()[-400:]}")
    m = re.search(r"^Success rate:  (\S+)$", p.stdout, re.M)
    return wall, float(m.group(1)) if m else float("nan")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--mimic", default="build/mimic")
    ap.add_argument("--pg-iters", type=int, default=100, help="REINFORCE iterations on both sides (default: the handout's 100)")
    ap.add_argument("--only", choices=["bc", "pg"], help="run one loop")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--pg-seeds", help="statistics mode: the PyTorch REINFORCE alone (batched rollouts) over "
                    "seeds A-B, printing the trace, success and avg reward per seed and their mean +- sd")
    ap.add_argument("--pg-legacy", action="store_true", help="with --pg-seeds: the gym -v2 (MuJoCo 2.1.0) constants")
    ap.add_argument("--pg-no-limits", action="store_true", help="with --pg-seeds: drop MuJoCo's soft joint limits "
                    "(slider +-1 m, hinge +-90 deg), i.e. the bare closed form of docs/environments.md §3.2")
    ap.add_argument("--pg-returns", choices=["batch", "skeleton", "none"], default="batch",
                    help="with --pg-seeds: how the returns are scaled (mimic's return_normalization)")
    a = ap.parse_args()
    torch.set_num_threads(1)
    if a.pg_seeds:
        lo, _, hi = a.pg_seeds.partition("-")
        pg_seeds(list(range(int(lo), int(hi or lo) + 1)), a.pg_iters, a.pg_legacy, not a.pg_no_limits, a.pg_returns)
        return
    mimic = os.path.abspath(a.mimic)
    try:
        affinity = sorted(os.sched_getaffinity(0))
    except AttributeError:
        affinity = []
    print(f"torch {torch.__version__}, {torch.get_num_threads()} thread; numpy {np.__version__}; CPUs allowed {affinity}; "
          f"load average {os.getloadavg()[0]:.2f}")
    rows = []
    if a.only in (None, "bc"):
        m_wall, m_rate = run_mimic(mimic, ["--env", "reacher", "--train", "behavior_cloning", "--policy", "gaussian",
                                           "--seed", str(a.seed)])
        t0 = time.perf_counter()
        p_rate = bc_gaussian(a.seed)
        rows.append(("bc_gaussian reacher-v4", m_wall, time.perf_counter() - t0, m_rate, p_rate))
    if a.only in (None, "pg"):
        flags = ["--task", "policy_gradient", "--seed", str(a.seed)]
        if a.pg_iters != 100:
            flags += ["--set", f"num_iters={a.pg_iters}"]
        m_wall, m_rate = run_mimic(mimic, flags)
        t0 = time.perf_counter()
        p_rate = reinforce(a.seed, a.pg_iters)
        rows.append((f"reinforce pendulum ({a.pg_iters} it)", m_wall, time.perf_counter() - t0, m_rate, p_rate))
    print(f"{'loop':<28} {'mimic s':>9} {'PyTorch s':>10} {'ratio':>7}  {'success mimic / PyTorch':>24}")
    for name, mw, pw, mr, pr in rows:
        print(f"{name:<28} {mw:9.2f} {pw:10.2f} {pw / mw:6.1f}x  {mr:11.2f} / {pr:.2f}")
    print("ratio = PyTorch wall time / mimic wall time, both end to end on the same core in this run")


if __name__ == "__main__":
    main()
