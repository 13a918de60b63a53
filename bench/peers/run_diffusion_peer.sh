#!/usr/bin/env bash
# Installs the PyTorch peer (Debian's python3-torch on OpenBLAS), then runs bench/peers/diffusion_peer.py,
# which runs diffusion_bench in the same invocation and prints one ratio table.
# Usage: bash bench/peers/run_diffusion_peer.sh [path/to/diffusion_bench] [extra diffusion_peer.py args...]
# Debian's /usr/bin/python3 is used on purpose: python3-torch installs for it, not for a pyenv python.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
source "$here/peer_common.sh"
bench=${1:-build/bench/diffusion/diffusion_bench}
shift || true
ensure_debian_packages python3-torch python3-numpy libopenblas0-pthread
set_pin
exec env "${single_thread_env[@]}" "${pin[@]}" /usr/bin/python3 "$here/diffusion_peer.py" --bench "$bench" "$@"
