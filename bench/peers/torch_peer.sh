# shellcheck shell=bash
# Shared by run_nn_peer.sh and run_diffusion_peer.sh (source it; it runs nothing by itself): how a
# PyTorch peer is installed and started. Builds on peer_common.sh, which it sources.
torch_peer_dir=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
source "$torch_peer_dir/peer_common.sh"

# Installs the PyTorch peer (Debian's python3-torch on OpenBLAS; peer packages only, never needed
# to build or test mimic).
ensure_torch_peer() {
  ensure_debian_packages python3-torch python3-numpy libopenblas0-pthread
}

# The PyPI PyTorch 2.x peer (MKL + oneDNN, the faster one) lives in a venv of its own: MIMIC_TORCH_VENV,
# default ~/.cache/mimic/torch-venv. Installs torch + numpy there on first use; prints the venv's python.
ensure_torch_venv() {
  local venv=${MIMIC_TORCH_VENV:-${XDG_CACHE_HOME:-$HOME/.cache}/mimic/torch-venv}
  if ! "$venv/bin/python" -c "import torch, numpy" >/dev/null 2>&1; then
    python3 -m venv "$venv" >&2
    "$venv/bin/pip" install -q torch numpy >&2
  fi
  echo "$venv/bin/python"
}

# torch_peer_pythons: fills the array `torch_pythons` with --torch-python arguments for every PyTorch
# peer: Debian's 1.13 (/usr/bin/python3 with python3-torch) and the venv's 2.x. MIMIC_TORCH_PEERS
# = debian | pypi | both (default both) chooses.
torch_peer_pythons() {
  local which=${MIMIC_TORCH_PEERS:-both}
  torch_pythons=()
  if [ "$which" != pypi ]; then
    ensure_torch_peer
    torch_pythons+=(--torch-python /usr/bin/python3)
  fi
  if [ "$which" != debian ]; then
    torch_pythons+=(--torch-python "$(ensure_torch_venv)")
  fi
}

# exec_torch_peer [ENV ARGS...] -- SCRIPT [ARGS...]: replaces the shell with bench/peers/SCRIPT
# under Debian's /usr/bin/python3 (python3-torch installs for it, not for a pyenv python), one
# thread, pinned to CPU 0 when taskset is available; ENV ARGS (e.g. -u VAR) go to env(1) first.
exec_torch_peer() {
  local env_args=()
  while [ $# -gt 0 ] && [ "$1" != "--" ]; do
    env_args+=("$1")
    shift
  done
  shift
  local script=$1
  shift
  set_pin
  torch_peer_pythons
  # The driver needs PyTorch itself only for diffusion_peer.py's module-level model classes: run it
  # under the last peer's interpreter; each peer's workloads run under their own.
  local driver=${torch_pythons[-1]}
  exec env "${env_args[@]}" "${single_thread_env[@]}" "${pin[@]}" "$driver" "$torch_peer_dir/$script" \
    "${torch_pythons[@]}" "$@"
}
