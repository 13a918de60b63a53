#!/usr/bin/env bash
# The benchmark suite: every bench binary,
# single-threaded, with the PyTorch / MuJoCo peers where their scripts exist.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=clang++-19
cmake --build build
ran=0
for b in build/bench/*/*_bench; do
  [ -x "$b" ] || continue
  echo "== $b"
  taskset -c 0 "$b"
  ran=1
done
[ $ran -eq 1 ] || echo "main: no benchmark binaries built yet"
