#!/usr/bin/env bash
# Runs bench/peers/learners_peer.py (PyTorch BC + REINFORCE on NumPy envs vs `mimic main`) on one
# core with one thread. Debian's /usr/bin/python3 on purpose: python3-torch installs for it.
# Usage: bash bench/peers/run_learners_peer.sh [path/to/mimic] [extra learners_peer.py args...]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
mimic=${1:-build/mimic}
shift || true
pkgs=(python3-torch python3-numpy)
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
exec env OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1 "${pin[@]}" /usr/bin/python3 "$here/learners_peer.py" --mimic "$mimic" "$@"
