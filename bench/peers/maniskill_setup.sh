#!/usr/bin/env bash
# Installs the ManiSkill 3.0.1 reference peer (issue #10): a venv with mani-skill==3.0.1 and the motion
# planner mplib 0.2.1 (3.0.1 pins 0.1.1, whose planner segfaults: docs/manipulation.md Part C), plus the Vulkan
# pieces SAPIEN needs even for state-only simulation (Debian 12's stock lavapipe is too old; the
# bookworm-backports one works). Idempotent: each step checks first and says what it did or found.
# mani-skill is never a dependency of mimic; only bench/peers/maniskill_*.py and the generators of
# tests/testdata/maniskill/ use this venv.
#
# usage: bash bench/peers/maniskill_setup.sh [VENV_DIR]   (default /work/venvs/maniskill, or $MANISKILL_VENV)
set -euo pipefail
venv=${1:-${MANISKILL_VENV:-/work/venvs/maniskill}}
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
source "$here/peer_common.sh"
sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"

say() { echo "maniskill_setup: $*"; }

# 1. Vulkan: loader + tools from bookworm, lavapipe (mesa-vulkan-drivers) from bookworm-backports.
ensure_debian_packages libvulkan1 vulkan-tools
if ! grep -rqs "bookworm-backports" /etc/apt/sources.list /etc/apt/sources.list.d/; then
  echo "maniskill_setup: bookworm-backports is not in the apt sources; run scripts/setup.sh first" >&2
  exit 2
fi
mesa=$(dpkg-query -W -f='${Version}' mesa-vulkan-drivers 2>/dev/null || true)
case "$mesa" in
  *bpo12*) say "mesa-vulkan-drivers $mesa (bookworm-backports) already installed" ;;
  *)
    say "installing mesa-vulkan-drivers from bookworm-backports (was: ${mesa:-not installed})"
    DEBIAN_FRONTEND=noninteractive $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends \
      -t bookworm-backports mesa-vulkan-drivers >/dev/null
    say "mesa-vulkan-drivers $(dpkg-query -W -f='${Version}' mesa-vulkan-drivers)"
    ;;
esac
if command -v vulkaninfo >/dev/null; then
  say "vulkan device: $(vulkaninfo --summary 2>/dev/null | grep -m1 deviceName | sed 's/.*= //')"
fi

# 2. The venv and its pinned packages.
python=${MANISKILL_PYTHON:-python3.11}
command -v "$python" >/dev/null || python=python3
if [ ! -x "$venv/bin/python" ]; then
  say "creating venv $venv with $($python --version)"
  "$python" -m venv "$venv"
else
  say "venv $venv exists ($("$venv/bin/python" --version))"
fi
pip=("$venv/bin/python" -m pip -q --disable-pip-version-check)
have() { # have NAME VERSION-PREFIX: the venv has NAME at a version starting with the prefix
  local v
  v=$("$venv/bin/python" -m pip show "$1" 2>/dev/null | sed -n 's/^Version: //p')
  [[ -n "$v" && "$v" == "$2"* ]]
}
if have mani-skill 3.0.1 && have mplib 0.2.1 && have numpy 1.26 && have h5py ""; then
  say "mani-skill 3.0.1, mplib 0.2.1, numpy 1.26, h5py already installed"
else
  say "installing mani-skill==3.0.1 numpy 1.26.x h5py (torch comes with it; this takes a while)"
  "${pip[@]}" install "mani-skill==3.0.1" "numpy>=1.26,<1.27" h5py
  # mani-skill pins mplib 0.1.1, which segfaults creating its planner; 0.2.1 works through
  # maniskill_mp_runner.py (pip then warns that mani-skill wants 0.1.1: expected).
  "${pip[@]}" install "mplib==0.2.1" "numpy>=1.26,<1.27"
fi
# MANISKILL_BASELINES=1: also what ManiSkill's examples/baselines/{bc,diffusion_policy} import (run from a
# checkout outside the repo; their timings are in the issue #10 report, their code is never committed).
if [ "${MANISKILL_BASELINES:-0}" = 1 ]; then
  if have tyro "" && have diffusers "" && have tensorboard "" && have wandb ""; then
    say "baseline extras (tyro, diffusers, tensorboard, wandb) already installed"
  else
    say "installing the baseline extras tyro diffusers tensorboard wandb"
    "${pip[@]}" install tyro diffusers tensorboard wandb "numpy>=1.26,<1.27"
  fi
fi
for p in mani-skill sapien mplib numpy torch gymnasium h5py toppra pytorch-kinematics; do
  printf 'maniskill_setup:   %-20s %s\n' "$p" "$("$venv/bin/python" -m pip show "$p" 2>/dev/null | sed -n 's/^Version: //p')"
done

# 3. The check the peers rely on: a state-only PushCube with the EE controller steps.
"$venv/bin/python" - <<'PY'
import warnings
warnings.filterwarnings("ignore")
import gymnasium as gym
import mani_skill.envs  # noqa: F401  (registers the tasks)
env = gym.make("PushCube-v1", obs_mode="state", control_mode="pd_ee_delta_pos")
obs, _ = env.reset(seed=0)
env.action_space.seed(0)
obs, rew, term, trunc, info = env.step(env.action_space.sample())
print(f"maniskill_setup: check ok: PushCube-v1 state/pd_ee_delta_pos obs {tuple(obs.shape)}, "
      f"action {env.action_space.shape}, reward {float(rew):.4f}")
env.close()
PY
say "done; use $venv/bin/python for bench/peers/maniskill_*.py"
