# Shared by the bench/peers/run_*_peer.sh scripts (source it; it runs nothing by itself). The peers'
# packages come from Debian and are never needed to build or test mimic.

# Installs the Debian packages given that are not installed yet (sudo unless root).
ensure_debian_packages() {
  local missing=() p
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -gt 0 ] || return 0
  local sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  DEBIAN_FRONTEND=noninteractive $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
}

# Sets the array `pin` to the command prefix that pins a run to CPU 0 (empty without taskset):
# every peer and its mimic side run single-threaded on the same core.
set_pin() {
  pin=()
  if command -v taskset >/dev/null 2>&1; then pin=(taskset -c 0); fi
}

# The one-thread environment of the PyTorch peers.
single_thread_env=(OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1)

# run_mujoco_peer NAME FILTER [build dir] [seconds]: installs libmujoco-dev, builds
# bench/peers/NAME.c and mimic's env_bench, runs both on one core and prints one ratio table
# (mimic env steps/s / MuJoCo's) for the env_bench entries matching the regex FILTER.
run_mujoco_peer() {
  local name=$1 filter=$2
  local root
  root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
  local build=${3:-$root/build} seconds=${4:-2}
  ensure_debian_packages libmujoco-dev
  if [ ! -f "$build/CMakeCache.txt" ]; then
    cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=clang++-19 >/dev/null
  fi
  cmake --build "$build" --target env_bench >/dev/null
  local work
  work=$(mktemp -d)
  # shellcheck disable=SC2064  # expand now: $work is local to this function
  trap "rm -rf '$work'" EXIT
  cc -O2 -std=c11 -o "$work/$name" "$root/bench/peers/$name.c" -lmujoco -lm
  set_pin
  "${pin[@]}" "$work/$name" "$root/tests/testdata/golden/models" --seconds "$seconds" > "$work/peer.txt"
  "${pin[@]}" "$build/bench/envs/env_bench" --benchmark_filter="$filter" \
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
}
