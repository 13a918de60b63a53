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
  exec env "${env_args[@]}" "${single_thread_env[@]}" "${pin[@]}" /usr/bin/python3 "$torch_peer_dir/$script" "$@"
}
