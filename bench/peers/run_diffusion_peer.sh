#!/usr/bin/env bash
# Installs the PyTorch peer (Debian's python3-torch on OpenBLAS), then runs bench/peers/diffusion_peer.py,
# which runs diffusion_bench in the same invocation and prints one ratio table.
# Usage: bash bench/peers/run_diffusion_peer.sh [path/to/diffusion_bench] [extra diffusion_peer.py args...]
# Pins everything to CPU 0 (one thread) with taskset when it is available (torch_peer.sh).
set -euo pipefail
source "$(dirname "$0")/torch_peer.sh"
bench=${1:-build/bench/diffusion/diffusion_bench}
shift || true
exec_torch_peer -- diffusion_peer.py --bench "$bench" "$@"
