#!/usr/bin/env bash
# MuJoCo peer for env_bench: installs Debian's libmujoco-dev (peer only, never a mimic
# dependency), builds bench/peers/mujoco_env_peer.c, runs it and mimic's env_bench in one
# invocation on the same machine and prints one ratio table (mimic env steps/s / MuJoCo's).
# Usage: bash bench/peers/run_mujoco_env_peer.sh [build dir (default: build)] [seconds per peer run]
# Both sides run single-threaded; pinned to one CPU with taskset when it is available.
set -euo pipefail
source "$(dirname "$0")/peer_common.sh"
run_mujoco_peer mujoco_env_peer '^env_step/(reacher|reacher-v4|inverted-pendulum|inverted-pendulum-v4)/(1|64)$' "$@"
