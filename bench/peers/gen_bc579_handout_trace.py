#!/usr/bin/python3
"""Writes tests/testdata/course/bc579_handout_trace.npz for tests/learners/bc/test_bc_handout_trace.cpp.

The handout's 579 Gaussian BC run, replayed in PyTorch for 10 epochs: main.py's seeds
(torch.manual_seed(0), random.seed(0), np.random.seed(0)), PolicyGaussian = mlp(11,128,4,2) with logstd
clamped to [-5, 2], Adam 1e-4, and the batches of the 2024 bc.py skeleton (CSE-579-HW1 11642e3): each
epoch np.random.shuffle of the 5 trajectory indices, then 7 batches of 32 (trajectory, t) pairs drawn
with np.random.randint. This reproduces the handout's printed epochs 0-9 (docs/algorithms.md §9) to 2e-7.
Saved: the initial state_dict (trunk.{0,2,4}.{weight,bias}, float32), batch_rows (70 x 32 int64 flat
row indices into the (5 x 50) course data) and torch_step_losses (70 float64).
Usage: /usr/bin/python3 bench/peers/gen_bc579_handout_trace.py [out.npz]
"""
import os
import random
import sys

import numpy as np
import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import learners_peer as lp  # noqa: E402


def main():
    out_path = sys.argv[1] if len(sys.argv) > 1 else os.path.join(lp.TESTDATA, "course", "bc579_handout_trace.npz")
    torch.set_num_threads(1)
    d = np.load(os.path.join(lp.TESTDATA, "course", "reacher_expert_data.npz"))
    S = torch.tensor(d["observations"].reshape(-1, 11), dtype=torch.float32)
    A = torch.tensor(d["actions"].reshape(-1, 2), dtype=torch.float32)
    torch.manual_seed(0)
    random.seed(0)
    np.random.seed(0)
    policy = lp.Gaussian579(11, 2)
    init = {k: v.detach().clone().numpy() for k, v in policy.state_dict().items()}
    opt = torch.optim.Adam(policy.parameters(), lr=1e-4)
    rows, losses, idxs = [], [], np.arange(5)
    for _ in range(10):
        np.random.shuffle(idxs)
        for _ in range(7):
            idx = np.random.randint(0, 5, 32) * 50 + np.random.randint(0, 50, 32)
            rows.append(idx)
            loss = -policy.dist(S[idx]).log_prob(A[idx]).mean()
            opt.zero_grad()
            loss.backward()
            opt.step()
            losses.append(loss.item())
    losses = np.array(losses)
    print(" ".join("%.8f" % v for v in losses.reshape(10, 7).mean(1)))
    np.savez_compressed(out_path, **init, batch_rows=np.array(rows, dtype=np.int64),
                        torch_step_losses=losses.astype(np.float64))


if __name__ == "__main__":
    main()
