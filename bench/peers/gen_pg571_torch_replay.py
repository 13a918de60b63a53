#!/usr/bin/python3
"""Generates tests/testdata/course/pg571_torch_replay.npz: mimic's 571 REINFORCE loop replayed in PyTorch.

The DISABLED_ gtest ReinforceDump.DISABLED_OneIteration (tests/learners/reinforce/test_pg_dump.cpp)
initialises mimic's RLPolicy mlp(4,64,2,2) and RLBaseline mlp(4,64,1,2) from fixed Rng seeds, runs
ITERS iterations of train_reinforce on inverted-pendulum-v4 (100 trajectories of <= 200 steps, the
docs/algorithms.md §7 defaults) and dumps the initial weights, every iteration's batch (lengths,
observations, actions) and the baseline's minibatch permutations. This script replays the same
iterations in PyTorch from the same initial weights on the same batches and permutations --
returns-to-go (0.99), normalisation with the population std + 1e-9, 5 epochs of N // 64 baseline
minibatches with Adam 1e-3, the baseline evaluated after its update, one Adam 1e-3 step on
-mean(log pi * (G - b)) -- and stores PyTorch's final weights. test_pg_torch_replay.cpp then checks
that mimic's own loop ends on those weights.

  /usr/bin/python3 bench/peers/gen_pg571_torch_replay.py build/tests/learners/reinforce/test_pg_dump

With --compare [--iters N] [--returns batch|skeleton|none] it writes nothing and prints the largest
|mimic - PyTorch| weight difference after N iterations instead (mimic's return_normalization), to
check the update where the returns are large, beyond the golden file's five standardised iterations.
"""
import argparse
import math
import os
import subprocess
import sys
import tempfile

import numpy as np
import torch

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import learners_peer as L  # noqa: E402

ITERS, EPOCHS, TRAJS = 5, 5, 100
OUT = os.path.join(HERE, "..", "..", "tests", "testdata", "course", "pg571_torch_replay.npz")


def load(mods, buf, off):
    for m in mods:
        for _, t in m.state_dict().items():
            k = t.numel()
            t.copy_(torch.from_numpy(buf[off:off + k].reshape(t.shape)))
            off += k
    return off


def scale_returns(G, mode):
    if mode == "batch":
        return (G - G.mean()) / (G.std() + 1e-9)
    if mode == "skeleton":
        return G - G.mean() / (G.std() + 1e-9)
    return G


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dump_binary", help="build/tests/learners/reinforce/test_pg_dump")
    ap.add_argument("--compare", action="store_true", help="print mimic vs PyTorch weight differences, write nothing")
    ap.add_argument("--iters", type=int, default=ITERS)
    ap.add_argument("--returns", choices=["batch", "skeleton", "none"], default="batch")
    a = ap.parse_args()
    if not a.compare and (a.iters != ITERS or a.returns != "batch"):
        sys.exit("gen_pg571_torch_replay: the golden file is 5 standardised iterations; other settings need --compare")
    torch.set_num_threads(1)
    with tempfile.TemporaryDirectory(prefix="pg-dump-") as d:
        env = dict(os.environ, MIMIC_PG_DUMP=d, MIMIC_PG_EPOCHS=str(EPOCHS), MIMIC_PG_ITERS=str(a.iters),
                   MIMIC_PG_RETURNS=a.returns)
        subprocess.run([a.dump_binary, "--gtest_also_run_disabled_tests", "--gtest_filter=ReinforceDump.*"], env=env,
                       check=True, stdout=subprocess.DEVNULL)
        after = np.fromfile(os.path.join(d, "after.bin"), np.float32)
        init = np.fromfile(os.path.join(d, "init.bin"), np.float32)
        raw = open(os.path.join(d, "batch.bin"), "rb").read()
        perms = np.fromfile(os.path.join(d, "perms.bin"), np.int64)
    pol, base = L.RLPolicy(), L.mlp(4, 64, 1, 2)
    assert load([pol, base], init, 0) == init.size
    popt = torch.optim.Adam(pol.parameters(), lr=1e-3)
    bopt = torch.optim.Adam(base.parameters(), lr=1e-3)
    pos = ppos = 0
    lengths = []
    for _ in range(a.iters):
        lens = np.frombuffer(raw[pos:pos + 4 * TRAJS], np.int32)
        pos += 4 * TRAJS
        n = int(lens.sum())
        obs = np.frombuffer(raw[pos:pos + 32 * n], np.float64).reshape(n, 4)
        pos += 32 * n
        act = np.frombuffer(raw[pos:pos + 8 * n], np.float64).reshape(n, 1)
        pos += 8 * n
        lengths.append(lens.copy())
        S, A = torch.tensor(obs, dtype=torch.float32), torch.tensor(act, dtype=torch.float32)
        G = []
        for T in lens:
            g, nxt = np.zeros(T), 0.0
            for t in range(T - 1, -1, -1):
                nxt = 1.0 + 0.99 * nxt
                g[t] = nxt
            G.append(g)
        G = np.concatenate(G)
        G = torch.tensor(scale_returns(G, a.returns), dtype=torch.float32)[:, None]
        for _ in range(EPOCHS):
            perm = torch.from_numpy(perms[ppos:ppos + n].copy())
            ppos += n
            for b in range(n // 64):
                idx = perm[b * 64:(b + 1) * 64]
                loss = ((base(S[idx]) - G[idx]) ** 2).mean()
                bopt.zero_grad()
                loss.backward()
                bopt.step()
        with torch.no_grad():
            b = base(S)
        mu, std, log_std = pol(S)
        logp = (-((A - mu) ** 2) / (2 * std ** 2) - 0.5 * math.log(2 * math.pi) - log_std).sum(-1, keepdim=True)
        loss = -(logp * (G - b)).mean()
        popt.zero_grad()
        loss.backward()
        popt.step()
    assert pos == len(raw) and ppos == perms.size
    if a.compare:
        torch_w = np.concatenate([t.numpy().ravel() for m in (pol, base) for t in m.state_dict().values()])
        n_pol = sum(t.numel() for t in pol.state_dict().values())
        diff = np.abs(after - torch_w)
        print(f"{a.iters} iterations, returns {a.returns}, steps per iteration {[int(x.sum()) for x in lengths]}")
        print(f"max |mimic - PyTorch|: policy {diff[:n_pol].max():.3g}, baseline {diff[n_pol:].max():.3g} "
              f"(weights moved by {np.abs(torch_w - init).max():.3g})")
        return
    arrays = {"lengths": np.stack(lengths)}
    for name, m in (("policy", pol), ("baseline", base)):
        for k, t in m.state_dict().items():
            arrays[f"{name}.{k if k.startswith('trunk') else 'trunk.' + k}"] = t.numpy().copy()
    np.savez(OUT, **arrays)
    print(f"wrote {os.path.normpath(OUT)}: {ITERS} iterations, lengths per iteration {[int(x.sum()) for x in lengths]}")


if __name__ == "__main__":
    main()
