#!/usr/bin/env bash
# MuJoCo peer for env_bench's PointMaze entries: installs Debian's libmujoco-dev (peer only,
# never a mimic dependency), builds bench/peers/mujoco_maze_peer.c, runs it and mimic's env_bench
# in one invocation on the same machine and prints one ratio table (mimic env steps/s / MuJoCo's).
# Usage: bash bench/peers/run_mujoco_maze_peer.sh [build dir (default: build)] [seconds per peer run]
# Both sides run single-threaded; pinned to one CPU with taskset when it is available.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$root/build}
seconds=${2:-2}

if ! dpkg-query -W -f='${Status}' libmujoco-dev 2>/dev/null | grep -q "install ok installed"; then
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends libmujoco-dev >/dev/null
fi

if [ ! -f "$build/CMakeCache.txt" ]; then
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=clang++-19 >/dev/null
fi
cmake --build "$build" --target env_bench >/dev/null

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cc -O2 -std=c11 -o "$work/mujoco_maze_peer" "$root/bench/peers/mujoco_maze_peer.c" -lmujoco -lm
pin=()
command -v taskset >/dev/null 2>&1 && pin=(taskset -c 0)

"${pin[@]}" "$work/mujoco_maze_peer" "$root/tests/testdata/golden/models" --seconds "$seconds" > "$work/peer.txt"
"${pin[@]}" "$build/bench/envs/env_bench" --benchmark_filter='^env_step/pointmaze-[a-z]+/(1|64)$' \
  --benchmark_min_time="$seconds" --benchmark_format=json > "$work/mimic.json" 2>/dev/null

python3 - "$work/peer.txt" "$work/mimic.json" <<'PY'
import json, sys
peer, header = {}, ""
for line in open(sys.argv[1]):
    if line.startswith("#"):
        header = line[1:].strip()
        continue
    name, rate = line.split()
    peer[name] = float(rate)
mimic = {b["name"]: b["items_per_second"] for b in json.load(open(sys.argv[2]))["benchmarks"]}
print(f"env steps/s, single thread ({header})")
print(f"{'benchmark':34s} {'mimic':>12s} {'MuJoCo':>12s} {'ratio':>7s}")
for name, rate in peer.items():
    if name in mimic:
        print(f"{name:34s} {mimic[name]:12.0f} {rate:12.0f} {mimic[name] / rate:7.2f}")
PY
