#!/usr/bin/env bash
# Installs the PyTorch peer (Debian's python3-torch on OpenBLAS), then runs bench/peers/diffusion_peer.py,
# which runs diffusion_bench in the same invocation and prints one ratio table.
# Usage: bash bench/peers/run_diffusion_peer.sh [path/to/diffusion_bench] [extra diffusion_peer.py args...]
# Debian's /usr/bin/python3 is used on purpose: python3-torch installs for it, not for a pyenv python.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
bench=${1:-build/bench/diffusion/diffusion_bench}
shift || true
pkgs=(python3-torch python3-numpy libopenblas0-pthread)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
pin=()
command -v taskset >/dev/null 2>&1 && pin=(taskset -c 0)
exec env OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1 \
  "${pin[@]}" /usr/bin/python3 "$here/diffusion_peer.py" --bench "$bench" "$@"
