#!/usr/bin/env python3
"""Wall time of every handout alias (`mimic main ...`), end to end, on one core.

Each alias runs as `taskset -c CPU mimic main ... --seed S --out DIR` from an empty scratch folder,
so the time includes collecting the demonstrations, training, every evaluation and writing
runs/NAME/. Prints one table row per alias: wall seconds, the `Success rate:` line the run printed,
the bar from issue 4 and the speed target of the reference machine (2-core AVX-512 Xeon).

    python3 bench/learners/alias_times.py --mimic build/mimic            # all aliases
    python3 bench/learners/alias_times.py --mimic build/mimic --only reacher
    python3 bench/learners/alias_times.py --mimic build/mimic --handout-preset   # adds the ~1 h 571 DAgger

Not a test: nothing here asserts a time. Standard library only.
"""
import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

# (name, flags, success bar, speed target in seconds or None)
ALIASES = [
    ("579 BC gaussian reacher", ["--env", "reacher", "--train", "behavior_cloning", "--policy", "gaussian"], 0.44, 3),
    ("579 DAgger gaussian reacher", ["--env", "reacher", "--train", "dagger", "--policy", "gaussian"], 0.95, 30),
    ("579 BC gaussian pointmaze", ["--env", "pointmaze", "--train", "behavior_cloning", "--policy", "gaussian"], 0.3, None),
    ("579 BC autoregressive pointmaze", ["--env", "pointmaze", "--train", "behavior_cloning", "--policy", "autoregressive"], 0.84, None),
    ("579 DAgger gaussian pointmaze", ["--env", "pointmaze", "--train", "dagger", "--policy", "gaussian"], 0.9, None),
    ("579 DAgger autoregressive pointmaze", ["--env", "pointmaze", "--train", "dagger", "--policy", "autoregressive"], 0.9, None),
    ("571 BC (task behavior_cloning)", ["--task", "behavior_cloning"], 0.26, None),
    ("571 DAgger (task dagger)", ["--task", "dagger"], 0.95, None),
    ("571 REINFORCE (task policy_gradient)", ["--task", "policy_gradient"], 0.9, 60),
]
HANDOUT = ("571 DAgger --preset handout", ["--task", "dagger", "--preset", "handout"], 0.95, None)


def run_alias(mimic, cpu, flags, seed):
    scratch = tempfile.mkdtemp(prefix="mimic-alias-")
    try:
        cmd = ["taskset", "-c", str(cpu), mimic, "main", *flags, "--seed", str(seed)]
        t0 = time.perf_counter()
        p = subprocess.run(cmd, cwd=scratch, capture_output=True, text=True)
        wall = time.perf_counter() - t0
        m = re.search(r"^Success rate:  (\S+)$", p.stdout, re.M)
        rate = float(m.group(1)) if m else float("nan")
        err = p.stderr.strip().splitlines()[-1] if p.returncode != 0 and p.stderr.strip() else ""
        return wall, rate, p.returncode, err
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--mimic", default="build/mimic", help="the mimic binary")
    ap.add_argument("--cpu", type=int, default=0, help="the core every run is pinned to (taskset -c)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--only", default="", help="run only aliases whose name contains this text")
    ap.add_argument("--handout-preset", action="store_true", help="also time the exact 571 DAgger setting (about an hour)")
    a = ap.parse_args()
    mimic = os.path.abspath(a.mimic)
    if not os.access(mimic, os.X_OK):
        sys.exit(f"alias_times: {a.mimic} is not an executable (build it: cmake --build build --target mimic)")
    if shutil.which("taskset") is None:
        sys.exit("alias_times: taskset (util-linux) is needed to pin the runs to one core")
    aliases = ALIASES + ([HANDOUT] if a.handout_preset else [])
    aliases = [x for x in aliases if a.only in x[0]]
    try:
        load = os.getloadavg()[0]
    except OSError:
        load = float("nan")
    print(f"mimic main, end to end, one core (taskset -c {a.cpu}), seed {a.seed}; load average {load:.2f} at start")
    print(f"{'alias':<38} {'wall s':>8} {'success':>8} {'bar':>6} {'target s':>9}  command")
    for name, flags, bar, target in aliases:
        wall, rate, rc, err = run_alias(mimic, a.cpu, flags, a.seed)
        tgt = f"<= {target}" if target else "-"
        flag = "" if rc == 0 else f"  FAILED (exit {rc}): {err}"
        print(f"{name:<38} {wall:8.2f} {rate:8.3g} {bar:6.2f} {tgt:>9}  mimic main {' '.join(flags)}{flag}", flush=True)


if __name__ == "__main__":
    main()
