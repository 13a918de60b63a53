#!/usr/bin/env python3
"""PyTorch peer of diffusion_bench: the same ConditionalUnet1D (docs/algorithms.md §6.3, ManiSkill size
[64, 128, 256] / E 64 / kernel 5, pred_horizon 16, obs 2 x 11, action 2), the same 100-step DDPM
(diffusers' clipped squaredcos_cap_v2 step, written out here because diffusers is not a Debian
package) and 10-step DDIM loops, and the same training step (gather, noise and timestep draw,
forward, MSE, backward, AdamW, LR schedule, EMA). One thread. It runs diffusion_bench in the same
invocation and prints the ratios mimic/PyTorch of items per CPU second (higher is faster)."""
import argparse
import json
import math
import os
import re
import subprocess
import sys
import time

import torch
import torch.nn as nn
import torch.nn.functional as F

OBS, ACT, TO, TP = 11, 2, 2, 16


class Emb(nn.Module):
    def __init__(self, dim):
        super().__init__()
        self.dim = dim

    def forward(self, t):
        half = self.dim // 2
        f = torch.exp(torch.arange(half) * -(math.log(10000) / (half - 1)))
        a = t.float()[:, None] * f[None, :]
        return torch.cat([a.sin(), a.cos()], dim=-1)


def block(i, o, k, g=8):
    return nn.Sequential(nn.Conv1d(i, o, k, padding=k // 2), nn.GroupNorm(g, o), nn.Mish())


class Res(nn.Module):
    def __init__(self, i, o, cond, k=5):
        super().__init__()
        self.blocks = nn.ModuleList([block(i, o, k), block(o, o, k)])
        self.o = o
        self.cond_encoder = nn.Sequential(nn.Mish(), nn.Linear(cond, 2 * o))
        self.residual_conv = nn.Conv1d(i, o, 1) if i != o else nn.Identity()

    def forward(self, x, c):
        h = self.blocks[0](x)
        e = self.cond_encoder(c).reshape(c.shape[0], 2, self.o, 1)
        h = e[:, 0] * h + e[:, 1]
        return self.blocks[1](h) + self.residual_conv(x)


class Unet(nn.Module):
    def __init__(self, a, g, e=64, dims=(64, 128, 256), k=5):
        super().__init__()
        cond = e + g
        self.enc = nn.Sequential(Emb(e), nn.Linear(e, 4 * e), nn.Mish(), nn.Linear(4 * e, e))
        all_dims = [a] + list(dims)
        io = list(zip(all_dims[:-1], all_dims[1:]))
        self.down = nn.ModuleList()
        for n, (i, o) in enumerate(io):
            last = n == len(io) - 1
            self.down.append(nn.ModuleList([Res(i, o, cond, k), Res(o, o, cond, k),
                                            nn.Conv1d(o, o, 3, 2, 1) if not last else nn.Identity()]))
        self.mid = nn.ModuleList([Res(dims[-1], dims[-1], cond, k), Res(dims[-1], dims[-1], cond, k)])
        self.up = nn.ModuleList()
        for i, o in reversed(io[1:]):
            self.up.append(nn.ModuleList([Res(2 * o, i, cond, k), Res(i, i, cond, k), nn.ConvTranspose1d(i, i, 4, 2, 1)]))
        self.final = nn.Sequential(block(dims[0], dims[0], k), nn.Conv1d(dims[0], a, 1))

    def forward(self, x, t, gc):
        x = x.transpose(1, 2)
        c = torch.cat([self.enc(t.expand(x.shape[0])), gc], dim=-1)
        skips = []
        for r1, r2, ds in self.down:
            x = r2(r1(x, c), c)
            skips.append(x)
            x = ds(x)
        for r in self.mid:
            x = r(x, c)
        for r1, r2, us in self.up:
            x = torch.cat([x, skips.pop()], dim=1)
            x = us(r2(r1(x, c), c))
        return self.final(x).transpose(1, 2)


def schedule():
    ab = lambda s: math.cos((s + 0.008) / 1.008 * math.pi / 2) ** 2
    betas = torch.tensor([min(1 - ab((i + 1) / 100) / ab(i / 100), 0.999) for i in range(100)], dtype=torch.float32)
    return betas, torch.cumprod(1 - betas, 0)


def ddpm_sample(net, cond, betas, abar):
    x = torch.randn(cond.shape[0], TP, ACT)
    for t in range(99, -1, -1):
        eps = net(x, torch.tensor([t]), cond)
        ab, abp = abar[t], abar[t - 1] if t > 0 else torch.tensor(1.0)
        bt = 1 - ab / abp
        x0 = ((x - (1 - ab).sqrt() * eps) / ab.sqrt()).clamp(-1, 1)
        x = abp.sqrt() * bt / (1 - ab) * x0 + (1 - bt).sqrt() * (1 - abp) / (1 - ab) * x
        if t > 0:
            x = x + ((1 - abp) / (1 - ab) * bt).clamp(min=1e-20).sqrt() * torch.randn_like(x)
    return x


def ddim_sample(net, cond, abar, steps=10):
    x = torch.randn(cond.shape[0], TP, ACT)
    ts = [k * (100 // steps) for k in range(steps - 1, -1, -1)]
    for n, t in enumerate(ts):
        eps = net(x, torch.tensor([t]), cond)
        ab = abar[t]
        abp = abar[ts[n + 1]] if n + 1 < len(ts) else torch.tensor(1.0)
        x0 = ((x - (1 - ab).sqrt() * eps) / ab.sqrt()).clamp(-1, 1)
        e = (x - ab.sqrt() * x0) / (1 - ab).sqrt()
        x = abp.sqrt() * x0 + (1 - abp).sqrt() * e
    return x


def timed(step, min_time, warmup=2):
    """Calls per CPU second of this thread (Google Benchmark's items_per_second is per CPU second too)."""
    for _ in range(warmup):
        step()
    n, t0 = 0, time.thread_time()
    while True:
        step()
        n += 1
        dt = time.thread_time() - t0
        if dt >= min_time:
            return n / dt


def torch_workloads(min_time, only=None):
    """`only`: a compiled regex; workloads whose name it does not match are skipped."""
    want = (lambda name: True) if only is None else (lambda name: only.search(name) is not None)
    torch.set_num_threads(1)
    torch.manual_seed(0)
    net = Unet(ACT, TO * OBS)
    betas, abar = schedule()
    res = {}
    with torch.no_grad():
        for b in (1, 64):
            x, c = torch.randn(b, TP, ACT), torch.randn(b, TO * OBS)
            if want(f"unet_forward/{b}"):
                res[f"unet_forward/{b}"] = b * timed(lambda: net(x, torch.tensor([50]), c), min_time)
            if want(f"ddpm_chunk/{b}"):
                res[f"ddpm_chunk/{b}"] = b * timed(lambda: ddpm_sample(net, c, betas, abar), min_time, warmup=1)
            if want(f"ddim_chunk/10/{b}"):
                res[f"ddim_chunk/10/{b}"] = b * timed(lambda: ddim_sample(net, c, abar), min_time, warmup=1)
    n, bs = 2000, 256
    obs, act = torch.randn(n, TO * OBS), torch.randn(n, TP, ACT)
    opt = torch.optim.AdamW(net.parameters(), lr=1e-4, betas=(0.95, 0.999), weight_decay=1e-6)
    sched = torch.optim.lr_scheduler.LambdaLR(opt, lambda s: min(1.0, s / 500))
    ema = [p.detach().clone() for p in net.parameters()]
    state = {"s": 0}

    def train_step():
        idx = torch.randint(0, n, (bs,))
        o, a = obs[idx], act[idx]
        eps = torch.randn_like(a)
        t = torch.randint(0, 100, (bs,))
        ab = abar[t][:, None, None]
        loss = F.mse_loss(net(ab.sqrt() * a + (1 - ab).sqrt() * eps, t, o), eps)
        opt.zero_grad()
        loss.backward()
        opt.step()
        sched.step()
        state["s"] += 1
        s = state["s"] - 1
        d = 0.0 if s == 0 else min((1 + s) / (10 + s), 0.9999)
        with torch.no_grad():
            for e, p in zip(ema, net.parameters()):
                e.sub_((1 - d) * (e - p))

    if want("diffusion_train_step/256"):
        res["diffusion_train_step/256"] = bs * timed(train_step, min_time)
    return res, torch.__version__, sum(p.numel() for p in net.parameters())


def flops_per_item():
    """FLOPs per item of each workload, counted by PyTorch's FlopCounterMode on this network (GEMM and
    conv FLOPs, the bulk; elementwise work is not counted). Empty where PyTorch has no flop counter."""
    try:
        from torch.utils.flop_counter import FlopCounterMode
    except ImportError:
        return {}
    net = Unet(ACT, TO * OBS)
    out = {}
    for b in (1, 64):
        x, c = torch.randn(b, TP, ACT), torch.randn(b, TO * OBS)
        with FlopCounterMode(display=False) as fc, torch.no_grad():
            net(x, torch.tensor([50] * b), c)
        fwd = fc.get_total_flops() / b
        out[f"unet_forward/{b}"] = fwd
        out[f"ddpm_chunk/{b}"] = 100 * fwd
        out[f"ddim_chunk/10/{b}"] = 10 * fwd
    bs = 256
    x, c = torch.randn(bs, TP, ACT), torch.randn(bs, TO * OBS)
    with FlopCounterMode(display=False) as fc:
        F.mse_loss(net(x, torch.randint(0, 100, (bs,)), c), x).backward()
    out["diffusion_train_step/256"] = fc.get_total_flops() / bs
    return out


def mimic_workloads(bench, min_time, only=None):
    cmd = [bench, "--benchmark_format=json", f"--benchmark_min_time={min_time}"]
    if only is not None:
        cmd.append(f"--benchmark_filter={only.pattern}")
    data = json.loads(subprocess.run(cmd, capture_output=True, text=True, check=True).stdout)
    return {b["name"]: b["items_per_second"] for b in data["benchmarks"] if "items_per_second" in b}


# Issue 12's targets as speed-up factors over PyTorch (ddpm_chunk/1 is an absolute <= 80 ms).
TARGETS = {"unet_forward/1": 8.0, "unet_forward/64": 4.0, "ddpm_chunk/64": 4.0, "diffusion_train_step/256": 3.0}


def torch_side(python, min_time, only):
    """Runs this script's --torch-worker mode under `python` (one PyTorch install)."""
    cmd = [python, os.path.abspath(__file__), "--torch-worker", "--min-time", str(min_time)]
    if only is not None:
        cmd += ["--filter", only.pattern]
    r = json.loads(subprocess.run(cmd, capture_output=True, text=True, check=True).stdout)
    FLOPS.update(r.get("flops", {}))
    return r["res"], r["version"], r["nparams"]


FLOPS = {}  # per item, from the first peer that can count them


def combine(runs, stat):
    """Per workload, the median (or best) of the runs' rates."""
    out = {}
    for k in runs[0]:
        vals = sorted(r[k] for r in runs if k in r)
        out[k] = vals[len(vals) // 2] if stat == "median" else vals[-1]
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bench", default="build/bench/diffusion/diffusion_bench", help="diffusion_bench binary")
    ap.add_argument("--min-time", type=float, default=2.0, help="CPU seconds per workload, each side")
    ap.add_argument("--repeat", type=int, default=1, help="alternating runs per side")
    ap.add_argument("--stat", choices=["median", "best"], default="median",
                    help="how the repeated runs are combined per workload and side")
    ap.add_argument("--filter", default=None,
                    help="regex: only the workloads it matches, on both sides (e.g. diffusion_train_step)")
    ap.add_argument("--torch-python", action="append", default=None,
                    help="a python interpreter with PyTorch (repeat for several installs: one ratio column "
                         "each); default: this interpreter")
    ap.add_argument("--before", default=None,
                    help="a second diffusion_bench (e.g. the previous commit's), run in the same rounds: adds its "
                         "time and an after/before column")
    ap.add_argument("--peak", type=float, default=None,
                    help="FP32 FMA peak of one core in GFLOP/s (nn_bench's fma_peak row) for the of-peak column")
    ap.add_argument("--torch-worker", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    only = re.compile(args.filter) if args.filter else None
    if args.torch_worker:
        res, version, nparams = torch_workloads(args.min_time, only)
        print(json.dumps({"res": res, "version": version, "nparams": nparams, "flops": flops_per_item()}))
        return
    if not os.access(args.bench, os.X_OK):
        sys.exit(f"diffusion_peer: {args.bench}: not an executable diffusion_bench (build it first)")
    pythons = args.torch_python or [sys.executable]
    mimic_runs, peer_runs, meta, loads, before_runs = [], {p: [] for p in pythons}, {}, [], []
    for _ in range(max(1, args.repeat)):
        if args.before:
            before_runs.append(mimic_workloads(args.before, args.min_time, only))
        mimic_runs.append(mimic_workloads(args.bench, args.min_time, only))
        for py in pythons:
            t, version, nparams = torch_side(py, args.min_time, only)
            peer_runs[py].append(t)
            meta[py] = (version, nparams)
        loads.append(os.getloadavg()[0])
    mimic = combine(mimic_runs, args.stat)
    before = combine(before_runs, args.stat) if before_runs else {}
    peers = {py: combine(peer_runs[py], args.stat) for py in pythons}
    for i, py in enumerate(pythons):
        print(f"# peer {i + 1}: PyTorch {meta[py][0]} ({py}), {meta[py][1]:,} parameters")
    print(f"# one thread per side; items per CPU second; {args.stat} of {max(1, args.repeat)} alternating runs, "
          f"{args.min_time:g} s per workload; load average {min(loads):.1f}-{max(loads):.1f}")
    cols = "".join(f"{'PT' + str(i + 1) + ' ms':>11}{'speed-up':>9}" for i in range(len(pythons)))
    bcols = f"{'before ms':>11}{'after/bef':>10}" if before else ""
    hdr = f"{'workload':<26}{'mimic ms':>10}{cols}{'target':>9}{'GFLOP/s':>9}{'of peak':>8}{bcols}"
    print(hdr)
    print("-" * len(hdr))
    for name in peers[pythons[0]]:
        if name not in mimic:
            print(f"{name:<26}{'missing':>10}")
            continue
        items = int(name.split("/")[-1])
        row = f"{name:<26}{1e3 * items / mimic[name]:>10.2f}"
        for py in pythons:
            t = peers[py].get(name)
            row += f"{1e3 * items / t:>11.2f}{mimic[name] / t:>8.2f}x" if t else f"{'-':>11}{'-':>9}"
        tgt = f">={TARGETS[name]:.1f}x" if name in TARGETS else ("<=80 ms" if name == "ddpm_chunk/1" else "")
        bcol = f"{1e3 * items / before[name]:>11.2f}{mimic[name] / before[name]:>9.3f}x" if name in before else ""
        gf = mimic[name] * FLOPS[name] / 1e9 if name in FLOPS else None
        gcol = f"{gf:>9.1f}" if gf is not None else f"{'-':>9}"
        gcol += f"{gf / args.peak:>7.1%}" if gf is not None and args.peak else f"{'-':>8}"
        print(f"{row}{tgt:>9}{gcol}{bcol}")


if __name__ == "__main__":
    main()
