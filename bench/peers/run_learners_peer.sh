#!/usr/bin/env bash
# Runs bench/peers/learners_peer.py (PyTorch BC + REINFORCE on NumPy envs vs `mimic main`) on one
# core with one thread. Debian's /usr/bin/python3 on purpose: python3-torch installs for it.
# Usage: bash bench/peers/run_learners_peer.sh [path/to/mimic] [extra learners_peer.py args...]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
source "$here/peer_common.sh"
mimic=${1:-build/mimic}
shift || true
ensure_debian_packages python3-torch python3-numpy
set_pin
exec env "${single_thread_env[@]}" "${pin[@]}" /usr/bin/python3 "$here/learners_peer.py" --mimic "$mimic" "$@"
