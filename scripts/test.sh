#!/usr/bin/env bash
# The test command: installs what is missing, builds every target, checks the layering and runs
# every ctest label (unit, golden, learning, bench). Usage: bash scripts/test.sh [ctest args...]
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=clang++-19
cmake --build build
bash scripts/check_layering.sh
bash scripts/check_format.sh
ctest --test-dir build --output-on-failure -j "$(nproc)" "$@"
