#!/usr/bin/env bash
# Installs the PyTorch peer (Debian's python3-torch on OpenBLAS), then runs bench/peers/nn_peer.py,
# which runs nn_bench in the same invocation and prints one ratio table.
# Usage: bash bench/peers/run_nn_peer.sh [path/to/nn_bench] [extra nn_peer.py args...]
# Debian's /usr/bin/python3 is used on purpose: python3-torch installs for it, not for a pyenv python.
# Pins everything to CPU 0 (one thread) with taskset when it is available.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
bench=${1:-build/bench/nn/nn_bench}
shift || true

# Peer packages only (never needed to build or test mimic). OpenBLAS: on Debian's reference BLAS
# PyTorch is 10-25x slower and the comparison would be meaningless.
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
# Make sure libblas.so.3 resolves to OpenBLAS (Debian's alternatives system), not the reference BLAS.
blas_alt=$(update-alternatives --list libblas.so.3-x86_64-linux-gnu 2>/dev/null | grep -m1 openblas-pthread || true)
if [ -n "$blas_alt" ]; then
  current=$(readlink -f /etc/alternatives/libblas.so.3-x86_64-linux-gnu 2>/dev/null || true)
  if [ "$current" != "$(readlink -f "$blas_alt")" ]; then
    SUDO=""
    [ "$(id -u)" -eq 0 ] || SUDO="sudo"
    $SUDO update-alternatives --set libblas.so.3-x86_64-linux-gnu "$blas_alt" >/dev/null
  fi
fi

pin=()
command -v taskset >/dev/null 2>&1 && pin=(taskset -c 0)
# One thread everywhere. OPENBLAS_CORETYPE / OPENBLAS_L2_SIZE may be set on this machine to force a
# kernel; they are unset for this command only so OpenBLAS picks its own kernel (the table reports it).
exec env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1 \
  "${pin[@]}" /usr/bin/python3 "$here/nn_peer.py" --nn-bench "$bench" "$@"
