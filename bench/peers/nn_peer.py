#!/usr/bin/env python3
"""PyTorch peer for nn_bench: the same workloads, one thread, one ratio table.

Runs nn_bench (Google Benchmark, JSON) and the same workloads in PyTorch in this invocation:
  mlp_train_step/<B>       MLP 11-256-256-2, ReLU, MSE + Adam(1e-3), fresh random minibatch from 10,000 samples
  gaussian_train_step/<B>  same trunk with 4 outputs [mu | log-std], clamp(-5, 2), Independent(Normal) NLL + Adam
  mlp_infer/1              one observation through the network under no_grad (eager; TorchScript reported too)
  matmul/<n>               n x n times n x n float32 (items = output rows)
Prints: workload, mimic samples/s, PyTorch samples/s, ratio mimic/PyTorch, mimic GFLOP/s and its
fraction of the FP32 FMA peak. Use bench/peers/run_nn_peer.sh, which installs the peer packages,
pins CPU 0 and sets one thread.
"""
import argparse
import ctypes
import json
import os
import re
import subprocess
import sys
import time

OBS, HID, ACT, N_DATA = 11, 256, 2, 10000
BATCHES = [32, 64, 256, 1024]
MATMUL_N = [64, 256, 1024]


def mlp_flops_per_sample(out, train):
    """Multiply-adds x 2 of the three Linear layers; training adds dW for all and dX for layers 2-3."""
    fwd = 2 * (OBS * HID + HID * HID + HID * out)
    if not train:
        return fwd
    return fwd + fwd + 2 * (HID * HID + HID * out)


def flops_per_item(name):
    kind, arg = name.split("/")
    if kind == "mlp_train_step":
        return mlp_flops_per_sample(ACT, True)
    if kind == "gaussian_train_step":
        return mlp_flops_per_sample(2 * ACT, True)
    if kind == "mlp_infer":
        return mlp_flops_per_sample(ACT, False)
    if kind == "matmul":
        n = int(arg)
        return 2 * n * n  # per output row
    raise ValueError(name)


def cpu_peak():
    """FP32 FMA peak of one core: FMA units x lanes x 2 flop x clock (the stated assumption)."""
    info = open("/proc/cpuinfo").read()
    flags = set(re.search(r"^flags\s*:\s*(.*)$", info, re.M).group(1).split())
    model = re.search(r"^model name\s*:\s*(.*)$", info, re.M).group(1).strip()
    mhz = None
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True).stdout
        m = re.search(r"CPU max MHz:\s*([\d.]+)", out)
        if m:
            mhz = float(m.group(1))
    except OSError:
        pass
    src = "lscpu max MHz"
    if mhz is None:
        mhz = float(re.search(r"^cpu MHz\s*:\s*([\d.]+)", info, re.M).group(1))
        src = "/proc/cpuinfo cpu MHz"
    lanes = 16 if "avx512f" in flags else (8 if "avx2" in flags else 4)
    units = 2
    peak = units * lanes * 2 * mhz * 1e6
    note = (f"{model}: {units} FMA units x {lanes} fp32 lanes x 2 flop x {mhz:.0f} MHz ({src}) "
            f"= {peak / 1e9:.0f} GFLOP/s, 1 core")
    if "AMD" in model or "EPYC" in model:
        note += " [assumption from the brief; Zen 4 executes a 512-bit FMA as two 256-bit halves, so its real peak is half]"
    return peak, note


def blas_report(torch):
    """Which BLAS library (and OpenBLAS kernel) this PyTorch process has loaded."""
    torch.mm(torch.ones(64, 64), torch.ones(64, 64))  # make sure BLAS is loaded
    libs = set()
    for line in open("/proc/self/maps"):
        parts = line.split()
        if len(parts) >= 6 and re.search(r"(openblas|libblas|mkl|blis)", parts[-1]):
            libs.add(parts[-1])
    desc = []
    for lib in sorted(libs):
        try:
            h = ctypes.CDLL(lib)
            core = h.openblas_get_corename
            core.restype = ctypes.c_char_p
            cfg = h.openblas_get_config
            cfg.restype = ctypes.c_char_p
            desc.append(f"{lib} (OpenBLAS kernel {core().decode()}, {cfg().decode().strip()})")
        except (OSError, AttributeError):
            desc.append(lib)
    return "; ".join(desc) if desc else "no BLAS library mapped"


def timed(step, min_time, warmup=10):
    """Calls per second of CPU time of this thread: Google Benchmark's items_per_second is per CPU
    second too, so time spent descheduled on a shared machine counts on neither side."""
    for _ in range(warmup):
        step()
    n, t0 = 0, time.thread_time()
    while True:
        for _ in range(10):
            step()
        n += 10
        dt = time.thread_time() - t0
        if dt >= min_time:
            return n / dt


def torch_workloads(min_time):
    import torch
    import torch.nn as nn
    import torch.nn.functional as F
    from torch.distributions import Independent, Normal

    torch.set_num_threads(1)
    torch.manual_seed(0)
    res = {}

    def mlp(out):
        return nn.Sequential(nn.Linear(OBS, HID), nn.ReLU(), nn.Linear(HID, HID), nn.ReLU(), nn.Linear(HID, out))

    X = torch.randn(N_DATA, OBS)
    Y = torch.randn(N_DATA, ACT)
    for b in BATCHES:
        model = mlp(ACT)
        opt = torch.optim.Adam(model.parameters(), lr=1e-3)

        def step():
            idx = torch.randint(0, N_DATA, (b,))
            loss = F.mse_loss(model(X[idx]), Y[idx])
            opt.zero_grad()
            loss.backward()
            opt.step()

        res[f"mlp_train_step/{b}"] = b * timed(step, min_time)
    for b in BATCHES:
        model = mlp(2 * ACT)
        opt = torch.optim.Adam(model.parameters(), lr=1e-4)

        def step():
            idx = torch.randint(0, N_DATA, (b,))
            mu, ls = torch.chunk(model(X[idx]), 2, dim=-1)
            std = torch.exp(torch.clamp(ls, -5, 2)) + 1e-8
            loss = -Independent(Normal(mu, std), 1).log_prob(Y[idx]).mean()
            opt.zero_grad()
            loss.backward()
            opt.step()

        res[f"gaussian_train_step/{b}"] = b * timed(step, min_time)
    model = mlp(ACT).eval()
    x1 = X[:1].clone()
    with torch.no_grad():
        res["mlp_infer/1"] = timed(lambda: model(x1), min_time, warmup=100)
        traced = torch.jit.trace(model, x1)
        extra = {"mlp_infer/1 TorchScript": timed(lambda: traced(x1), min_time, warmup=100)}
    for n in MATMUL_N:
        a, c = torch.randn(n, n), torch.randn(n, n)
        res[f"matmul/{n}"] = n * timed(lambda: torch.mm(a, c), min_time)
    return res, extra, blas_report(torch), torch.__version__


def mimic_workloads(nn_bench, min_time):
    cmd = [nn_bench, "--benchmark_format=json", f"--benchmark_min_time={min_time}"]
    out = subprocess.run(cmd, capture_output=True, text=True, check=True).stdout
    data = json.loads(out)
    return {b["name"]: b["items_per_second"] for b in data["benchmarks"] if "items_per_second" in b}, data["context"]


TARGETS = {"mlp_train_step/32": 4.0, "mlp_train_step/64": 3.0, "mlp_train_step/256": 1.6, "mlp_train_step/1024": 1.3}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--nn-bench", default="build/bench/nn/nn_bench", help="path of the nn_bench binary")
    ap.add_argument("--min-time", type=float, default=1.0, help="seconds per workload, each side")
    ap.add_argument("--repeat", type=int, default=2,
                    help="alternate mimic and PyTorch runs this many times and keep each side's best rate "
                         "(a shared machine only ever makes a run slower)")
    args = ap.parse_args()
    if not os.access(args.nn_bench, os.X_OK):
        sys.exit(f"nn_peer: {args.nn_bench}: not an executable nn_bench (build it first: cmake --build build)")

    peak, peak_note = cpu_peak()
    mimic, torch_res, extra = {}, {}, {}
    for _ in range(max(1, args.repeat)):
        m, ctx = mimic_workloads(args.nn_bench, args.min_time)
        t, e, blas, version = torch_workloads(args.min_time)
        for dst, src in ((mimic, m), (torch_res, t), (extra, e)):
            for k, v in src.items():
                dst[k] = max(v, dst.get(k, 0.0))

    affinity = sorted(os.sched_getaffinity(0))
    print(f"# CPU affinity {affinity}; PyTorch {version}, torch.set_num_threads(1); BLAS: {blas}")
    print(f"# OPENBLAS_CORETYPE={os.environ.get('OPENBLAS_CORETYPE', '(unset)')} "
          f"OPENBLAS_L2_SIZE={os.environ.get('OPENBLAS_L2_SIZE', '(unset)')}")
    print(f"# peak: {peak_note}")
    print(f"# nn_bench: {ctx.get('library_build_type', '?')} benchmark library, {ctx.get('num_cpus', '?')} cpus visible; "
          f"best of {max(1, args.repeat)} alternating runs per side, {args.min_time:g} s per workload; "
          f"load average {os.getloadavg()[0]:.1f}")
    hdr = f"{'workload':<26}{'mimic/s':>14}{'PyTorch/s':>14}{'ratio':>9}{'target':>8}{'mimic GFLOP/s':>15}{'of peak':>9}"
    print(hdr)
    print("-" * len(hdr))
    for name in torch_res:
        if name not in mimic:
            print(f"{name:<26}{'missing':>14}")
            continue
        m, t = mimic[name], torch_res[name]
        gf = m * flops_per_item(name) / 1e9
        tgt = f">={TARGETS[name]:.1f}x" if name in TARGETS else ""
        print(f"{name:<26}{m:>14,.0f}{t:>14,.0f}{m / t:>8.2f}x{tgt:>8}{gf:>15.1f}{gf * 1e9 / peak:>8.1%}")
    for name, t in extra.items():
        base = name.split()[0]
        if base in mimic:
            m = mimic[base]
            print(f"{name:<26}{m:>14,.0f}{t:>14,.0f}{m / t:>8.2f}x")
    print(f"# mlp_infer/1 latency: mimic {1e6 / mimic['mlp_infer/1']:.2f} us (target <= 2 us), "
          f"PyTorch eager {1e6 / torch_res['mlp_infer/1']:.2f} us, TorchScript "
          f"{1e6 / extra['mlp_infer/1 TorchScript']:.2f} us")


if __name__ == "__main__":
    main()
