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


def cpu_peak(mimic):
    """FP32 FMA peak of one core, measured by nn_bench's fma_peak/<bits> rows in this same run (the
    widest vector width the CPU runs); falls back to FMA units x lanes x 2 x clock when absent."""
    measured = {k: v for k, v in mimic.items() if k.startswith("fma_peak/")}
    info = open("/proc/cpuinfo").read()
    model = re.search(r"^model name\s*:\s*(.*)$", info, re.M).group(1).strip()
    if measured:
        name = max(measured, key=measured.get)
        return measured[name], f"{model}: {measured[name] / 1e9:.1f} GFLOP/s measured by nn_bench {name}, 1 core"
    flags = set(re.search(r"^flags\s*:\s*(.*)$", info, re.M).group(1).split())
    mhz = float(re.search(r"^cpu MHz\s*:\s*([\d.]+)", info, re.M).group(1))
    lanes = 16 if "avx512f" in flags else (8 if "avx2" in flags else 4)
    peak = 2 * lanes * 2 * mhz * 1e6
    return peak, f"{model}: 2 FMA units x {lanes} lanes x 2 flop x {mhz:.0f} MHz = {peak / 1e9:.0f} GFLOP/s (assumed)"


def blas_report(torch):
    """Which BLAS library (and OpenBLAS kernel) this PyTorch process has loaded."""
    torch.mm(torch.ones(64, 64), torch.ones(64, 64))  # make sure BLAS is loaded
    config = torch.__config__.show()
    if "BLAS_INFO=mkl" in config:  # PyPI wheels link MKL statically into libtorch_cpu: not in the maps
        mkl = re.search(r"Math Kernel Library Version ([^\s]+)", config)
        return f"MKL {mkl.group(1) if mkl else '?'} (linked into libtorch_cpu)"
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
        extra = {}
        if hasattr(torch.jit, "trace"):  # TorchScript is gone from recent PyTorch releases
            traced = torch.jit.trace(model, x1)
            extra["mlp_infer/1 TorchScript"] = timed(lambda: traced(x1), min_time, warmup=100)
    for n in MATMUL_N:
        a, c = torch.randn(n, n), torch.randn(n, n)
        res[f"matmul/{n}"] = n * timed(lambda: torch.mm(a, c), min_time)
    return res, extra, blas_report(torch), torch.__version__


def mimic_workloads(nn_bench, min_time):
    cmd = [nn_bench, "--benchmark_format=json", f"--benchmark_min_time={min_time}"]
    out = subprocess.run(cmd, capture_output=True, text=True, check=True).stdout
    data = json.loads(out)
    return {b["name"]: b["items_per_second"] for b in data["benchmarks"] if "items_per_second" in b}, data["context"]


def torch_side(python, min_time):
    """Runs this script's --torch-worker mode under `python` (one PyTorch install) and returns its
    (rates, extra rates, BLAS description, version)."""
    cmd = [python, os.path.abspath(__file__), "--torch-worker", "--min-time", str(min_time)]
    out = subprocess.run(cmd, capture_output=True, text=True, check=True).stdout
    r = json.loads(out)
    return r["res"], r["extra"], r["blas"], r["version"]


# Issue 12's targets: speed-up over PyTorch (x) per workload.
TARGETS = {"mlp_train_step/32": 8.0, "mlp_train_step/64": 6.0, "mlp_train_step/256": 3.0,
           "mlp_train_step/1024": 2.0}
# Targets as a fraction of PyTorch's GFLOP/s (matmul/256 >= 1.0x, matmul/1024 >= 0.9x MKL).
TARGETS.update({"matmul/256": 1.0, "matmul/1024": 0.9})


def combine(runs, stat):
    """Per workload, the median (or best) of the runs' rates."""
    out = {}
    for k in runs[0]:
        vals = sorted(r[k] for r in runs if k in r)
        out[k] = vals[len(vals) // 2] if stat == "median" else vals[-1]
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--nn-bench", default="build/bench/nn/nn_bench", help="path of the nn_bench binary")
    ap.add_argument("--min-time", type=float, default=1.0, help="seconds per workload, each side")
    ap.add_argument("--repeat", type=int, default=3,
                    help="alternate mimic and PyTorch runs this many times (odd: the median is one run's rate)")
    ap.add_argument("--stat", choices=["median", "best"], default="median",
                    help="how the repeated runs are combined per workload and side")
    ap.add_argument("--torch-python", action="append", default=None,
                    help="a python interpreter with PyTorch (repeat for several installs, e.g. Debian's 1.13 "
                         "and a venv's 2.x: one ratio column each); default: this interpreter")
    ap.add_argument("--before", default=None,
                    help="a second nn_bench (e.g. the previous commit's), run in the same rounds: adds its rate "
                         "and after/before columns")
    ap.add_argument("--torch-worker", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.torch_worker:
        res, extra, blas, version = torch_workloads(args.min_time)
        print(json.dumps({"res": res, "extra": extra, "blas": blas, "version": version}))
        return
    if not os.access(args.nn_bench, os.X_OK):
        sys.exit(f"nn_peer: {args.nn_bench}: not an executable nn_bench (build it first: cmake --build build)")
    pythons = args.torch_python or [sys.executable]

    mimic_runs, torch_runs, extra_runs, meta = [], {p: [] for p in pythons}, {p: [] for p in pythons}, {}
    loads, before_runs = [], []
    for _ in range(max(1, args.repeat)):
        if args.before:
            before_runs.append(mimic_workloads(args.before, args.min_time)[0])
        m, ctx = mimic_workloads(args.nn_bench, args.min_time)
        mimic_runs.append(m)
        for py in pythons:
            t, e, blas, version = torch_side(py, args.min_time)
            torch_runs[py].append(t)
            extra_runs[py].append(e)
            meta[py] = (version, blas)
        loads.append(os.getloadavg()[0])
    mimic = combine(mimic_runs, args.stat)
    before = combine(before_runs, args.stat) if before_runs else {}
    peers = {py: combine(torch_runs[py], args.stat) for py in pythons}
    extras = {py: combine(extra_runs[py], args.stat) for py in pythons}
    peak, peak_note = cpu_peak(mimic)

    affinity = sorted(os.sched_getaffinity(0))
    print(f"# CPU affinity {affinity}; one thread per side (torch.set_num_threads(1), OMP/MKL/OpenBLAS = 1)")
    for i, py in enumerate(pythons):
        print(f"# peer {i + 1}: PyTorch {meta[py][0]} ({py}); BLAS: {meta[py][1]}")
    print(f"# peak: {peak_note}")
    print(f"# nn_bench: {ctx.get('library_build_type', '?')} benchmark library, {ctx.get('num_cpus', '?')} cpus visible; "
          f"{args.stat} of {max(1, args.repeat)} alternating runs per side, {args.min_time:g} s per workload; "
          f"load average {min(loads):.1f}-{max(loads):.1f}")
    cols = "".join(f"{'PT' + str(i + 1) + '/s':>14}{'ratio':>8}" for i in range(len(pythons)))
    bcols = f"{'before/s':>14}{'after/bef':>10}" if before else ""
    hdr = f"{'workload':<22}{'mimic/s':>14}{cols}{'target':>8}{'GFLOP/s':>9}{'of peak':>8}{bcols}"
    print(hdr)
    print("-" * len(hdr))
    for name in peers[pythons[0]]:
        if name not in mimic:
            print(f"{name:<22}{'missing':>14}")
            continue
        m = mimic[name]
        row = f"{name:<22}{m:>14,.0f}"
        for py in pythons:
            t = peers[py].get(name)
            row += f"{t:>14,.0f}{m / t:>7.2f}x" if t else f"{'-':>14}{'-':>8}"
        tgt = f">={TARGETS[name]:.1f}x" if name in TARGETS else ""
        gf = m * flops_per_item(name) / 1e9
        bcol = f"{before[name]:>14,.0f}{m / before[name]:>9.3f}x" if name in before else ""
        print(f"{row}{tgt:>8}{gf:>9.1f}{gf * 1e9 / peak:>7.1%}{bcol}")
    for name in sorted({k for py in pythons for k in extras[py]}):
        base = name.split()[0]
        if base in mimic:
            row = f"{name:<22}{mimic[base]:>14,.0f}"
            for py in pythons:
                t = extras[py].get(name)
                row += f"{t:>14,.0f}{mimic[base] / t:>7.2f}x" if t else f"{'-':>14}{'-':>8}"
            print(row)
    for name in sorted(k for k in mimic if k.startswith("fma_peak/") or k.startswith("l2_stream/")):
        unit = "GFLOP/s" if name.startswith("fma") else "GB/s"
        print(f"# {name}: {mimic[name] / 1e9:.1f} {unit}")
    stream = [k for k in mimic if k.startswith("l2_stream/")]
    lat = 1e6 / mimic["mlp_infer/1"]
    line = f"# mlp_infer/1 latency: mimic {lat:.2f} us"
    if stream:
        floor = 1e6 * int(stream[0].split("/")[1]) / mimic[stream[0]]
        line += f", L2 stream of its weights {floor:.2f} us: {lat / floor:.2f}x the floor (target <= 1.5x)"
    for i, py in enumerate(pythons):
        line += f"; PT{i + 1} eager {1e6 / peers[py]['mlp_infer/1']:.2f} us"
        if "mlp_infer/1 TorchScript" in extras[py]:
            line += f", TorchScript {1e6 / extras[py]['mlp_infer/1 TorchScript']:.2f} us"
    print(line)


if __name__ == "__main__":
    main()
