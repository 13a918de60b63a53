#!/usr/bin/env bash
# Installs the PyTorch peers (Debian's python3-torch 1.13 on OpenBLAS, PyPI's 2.x with MKL in a venv;
# MIMIC_TORCH_PEERS=debian|pypi|both), then runs bench/peers/nn_peer.py, which runs nn_bench in the
# same invocation and prints one ratio table with a column per peer.
# Usage: bash bench/peers/run_nn_peer.sh [path/to/nn_bench] [extra nn_peer.py args...]
# Pins everything to CPU 0 (one thread) with taskset when it is available (torch_peer.sh).
set -euo pipefail
source "$(dirname "$0")/torch_peer.sh"
bench=${1:-build/bench/nn/nn_bench}
shift || true

# OpenBLAS: on Debian's reference BLAS PyTorch is 10-25x slower and the comparison would be meaningless.
# Make sure libblas.so.3 resolves to OpenBLAS (Debian's alternatives system), not the reference BLAS.
[ "${MIMIC_TORCH_PEERS:-both}" = pypi ] || ensure_torch_peer
blas_alt=$(update-alternatives --list libblas.so.3-x86_64-linux-gnu 2>/dev/null | grep -m1 openblas-pthread || true)
if [ -n "$blas_alt" ]; then
  current=$(readlink -f /etc/alternatives/libblas.so.3-x86_64-linux-gnu 2>/dev/null || true)
  if [ "$current" != "$(readlink -f "$blas_alt")" ]; then
    SUDO=""
    [ "$(id -u)" -eq 0 ] || SUDO="sudo"
    $SUDO update-alternatives --set libblas.so.3-x86_64-linux-gnu "$blas_alt" >/dev/null
  fi
fi

# One thread everywhere. OPENBLAS_CORETYPE / OPENBLAS_L2_SIZE may be set on this machine to force a
# kernel; they are unset for this command only so OpenBLAS picks its own kernel (the table reports it).
exec_torch_peer -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE -- nn_peer.py --nn-bench "$bench" "$@"
