"""ManiSkill 3.0.1 CPU env steps/s, the peer of mimic's env_bench `env_step/{pushcube,pickcube}/{1,64}` (issue #10).

Same protocol as env_bench: uniform random actions in the action box, observation + reward + info every step,
auto-reset at the 50-step TimeLimit; items = env steps; one thread (torch.set_num_threads(1), pinned to CPU 0
with taskset when available, like the other peers). ManiSkill's env: `gym.make(task, obs_mode="state",
control_mode=MODE, sim_backend="physx_cpu")`, default reward mode (normalized_dense).

n = 1 is one env stepped in-process. n = 64: ManiSkill refuses `num_envs > 1` on the CPU backend ("Cannot set
the sim backend to 'cpu' and have multiple environments ... use AsyncVectorEnv"); its own CPU vectorisation
is one process per env. Here the 64 envs are 64 `CPUGymWrapper` envs in one gymnasium `SyncVectorEnv` in this
one process: the per-core cost of 64 ManiSkill CPU envs without any inter-process overhead, i.e. the best
ManiSkill can do per core (--n64-mode skip leaves it out; it needs ~64 scenes' memory).

Output: one `env_step/<env>/<n> <steps/s>` line per run; with `--env-bench PATH` (mimic's
build/bench/envs/env_bench) that exists, also mimic's numbers for the same names in the same run and a ratio
table (mimic / ManiSkill). Without it (or if it has no such benchmark yet) only ManiSkill's numbers.

usage: /work/venvs/maniskill/bin/python bench/peers/maniskill_env_peer.py [--env-bench build/bench/envs/env_bench]
           [--seconds 10] [--tasks PushCube-v1 PickCube-v1] [--n 1 64] [--control-mode pd_ee_delta_pos]
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
import warnings

warnings.filterwarnings("ignore")
os.environ.setdefault("OMP_NUM_THREADS", "1")
import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402
import torch  # noqa: E402

import mani_skill  # noqa: E402
import mani_skill.envs  # noqa: E402,F401
from mani_skill.utils.wrappers.gymnasium import CPUGymWrapper  # noqa: E402

NAMES = {"PushCube-v1": "pushcube", "PickCube-v1": "pickcube"}


def make(task, mode):
    return gym.make(task, obs_mode="state", control_mode=mode, sim_backend="physx_cpu", render_mode=None)


def rate_single(task, mode, seconds):
    """Steps/s of one ManiSkill env on random actions with auto-reset at the time limit."""
    env = make(task, mode)
    env.reset(seed=0)
    rng = np.random.default_rng(2)
    low, high = env.action_space.low, env.action_space.high
    steps, t0, resets = 0, None, 0
    while True:
        a = torch.from_numpy(rng.uniform(low, high).astype(np.float32))
        _, _, term, trunc, _ = env.step(a)
        if bool(trunc) or bool(term):
            env.reset()
            resets += 1
        steps += 1
        if steps == 20:  # warm-up done
            t0, counted = time.perf_counter(), 0
        elif t0 is not None:
            counted += 1
            if time.perf_counter() - t0 >= seconds:
                break
    rate = counted / (time.perf_counter() - t0)
    env.close()
    return rate


def rate_vector(task, mode, n, seconds):
    """Env steps/s of n CPUGymWrapper ManiSkill envs in one SyncVectorEnv (auto-reset by gymnasium)."""
    envs = gym.vector.SyncVectorEnv([lambda: CPUGymWrapper(make(task, mode), ignore_terminations=False)
                                     for _ in range(n)])
    envs.reset(seed=0)
    rng = np.random.default_rng(2)
    low, high = envs.single_action_space.low, envs.single_action_space.high
    for _ in range(3):
        envs.step(rng.uniform(low, high, (n, low.shape[0])).astype(np.float32))
    t0, it = time.perf_counter(), 0
    while time.perf_counter() - t0 < seconds:
        envs.step(rng.uniform(low, high, (n, low.shape[0])).astype(np.float32))
        it += 1
    rate = it * n / (time.perf_counter() - t0)
    envs.close()
    return rate


def mimic_rates(binary, names, seconds):
    """mimic's env_bench items/s for the given names, or {} when the binary or the benchmarks are missing."""
    if not binary or not os.path.exists(binary):
        return {}
    pattern = "^(" + "|".join(names) + ")$"
    with tempfile.NamedTemporaryFile(suffix=".json") as out:
        cmd = pin() + [binary, f"--benchmark_filter={pattern}", f"--benchmark_min_time={seconds}",
                       "--benchmark_format=json", f"--benchmark_out={out.name}"]
        subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=False)
        try:
            data = json.load(open(out.name))
        except (json.JSONDecodeError, OSError):
            return {}
    return {b["name"]: b["items_per_second"] for b in data.get("benchmarks", []) if "items_per_second" in b}


def pin():
    return ["taskset", "-c", "0"] if subprocess.run(["which", "taskset"], capture_output=True).returncode == 0 else []


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--env-bench", default="build/bench/envs/env_bench", help="mimic's env_bench binary")
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--tasks", nargs="+", default=list(NAMES))
    ap.add_argument("--n", type=int, nargs="+", default=[1, 64])
    ap.add_argument("--control-mode", default="pd_ee_delta_pos")
    ap.add_argument("--n64-mode", choices=["sync", "skip"], default="sync")
    ap.add_argument("--no-pin", action="store_true", help="do not re-run pinned to CPU 0")
    args = ap.parse_args()
    for t in args.tasks:
        if t not in NAMES:
            sys.exit(f"maniskill_env_peer: unknown task {t!r}; valid: {', '.join(NAMES)}")
    if not args.no_pin and pin() and os.environ.get("MANISKILL_PEER_PINNED") != "1":
        os.environ["MANISKILL_PEER_PINNED"] = "1"
        os.execvp("taskset", ["taskset", "-c", "0", sys.executable] + sys.argv)
    torch.set_num_threads(1)
    peer = {}
    header = (f"ManiSkill {mani_skill.__version__} physx_cpu, {args.control_mode}, state obs, 1 thread, "
              f"{args.seconds:g} s per run, load {os.getloadavg()[0]:.1f}")
    print(f"# {header}")
    for task in args.tasks:
        for n in args.n:
            name = f"env_step/{NAMES[task]}/{n}"
            if n == 1:
                peer[name] = rate_single(task, args.control_mode, args.seconds)
            elif args.n64_mode == "sync":
                peer[name] = rate_vector(task, args.control_mode, n, args.seconds)
            else:
                continue
            print(f"{name} {peer[name]:.1f}", flush=True)
    mimic = mimic_rates(args.env_bench, list(peer), max(1.0, args.seconds / 5))
    if not mimic:
        why = "not found" if not os.path.exists(args.env_bench) else "has no env_step/pushcube|pickcube yet"
        print(f"# mimic env_bench {args.env_bench} {why}: ManiSkill's numbers only")
        return
    print_table(peer, mimic, header)


def print_table(peer, mimic, header):
    """The ratio table: mimic env steps/s over ManiSkill's, per benchmark name both have."""
    print(f"\nenv steps/s, single thread ({header})")
    print(f"{'benchmark':26s} {'mimic':>12s} {'ManiSkill':>12s} {'ratio':>9s}")
    for name, rate in peer.items():
        if name in mimic:
            print(f"{name:26s} {mimic[name]:12.0f} {rate:12.1f} {mimic[name] / rate:9.1f}")


if __name__ == "__main__":
    main()
