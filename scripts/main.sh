#!/usr/bin/env bash
# mimic's main job, the headline pipeline: expert demonstrations on Reacher -> behaviour cloning ->
# DAgger -> evaluation with a 95 % interval -> plots. Everything is written under runs/headline/.
# Usage: bash scripts/main.sh [seed]
set -euo pipefail
cd "$(dirname "$0")/.."
seed=${1:-0}
bash scripts/setup.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=clang++-19
cmake --build build
mimic=build/mimic
out=runs/headline
rm -rf "$out"
mkdir -p "$out"
echo "== collect: 5 expert episodes on reacher-v4 (the course's expert network)"
"$mimic" collect --env reacher-v4 --expert --expert-mode course-mlp --episodes 5 --seed "$seed" --out "$out/reacher_demos.h5"
"$mimic" dataset info "$out/reacher_demos.h5"
echo "== behaviour cloning, Gaussian policy, on those demonstrations"
"$mimic" train --env reacher-v4 --algo bc --policy gaussian --dataset "$out/reacher_demos.h5" --seed "$seed" --out "$out/bc"
echo "== DAgger, Gaussian policy (the first assignment's alias)"
"$mimic" main --env reacher --train dagger --policy gaussian --seed "$seed" --out "$out/dagger"
echo "== evaluation of the DAgger policy (100 episodes)"
"$mimic" eval --checkpoint "$out/dagger/final.ckpt" --episodes 100 --seed "$seed"
"$mimic" plot "$out/bc" "$out/dagger" --out "$out/bc_vs_dagger.png"
echo "main: results in $out/ (eval.json, metrics.csv, *.png, checkpoints)"
