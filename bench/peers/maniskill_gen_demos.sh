#!/usr/bin/env bash
# Regenerates tests/testdata/maniskill/<task>/ demo files with ManiSkill 3.0.1's own tools (issue #10):
# motion planning (ManiSkill's solutions through bench/peers/maniskill_mp_runner.py, mplib 0.2.1), then
# ManiSkill's replay_trajectory to pd_ee_delta_pos exactly as the IL baselines run it, once as users run it
# and once more for the first 3 episodes with --record-rewards (dense), renamed *.dense_rewards.{h5,json}. Prints each tool's
# summary line and the wall time of each step (the numbers in tests/testdata/maniskill/PROVENANCE.md).
#
# usage: bash bench/peers/maniskill_gen_demos.sh [N (default 10)] [OUT (default tests/testdata/maniskill)]
#        TASKS="PushCube-v1 PickCube-v1" (default) picks the tasks. Needs bench/peers/maniskill_setup.sh.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
n=${1:-10}
out=${2:-$root/tests/testdata/maniskill}
py=${MANISKILL_VENV:-/work/venvs/maniskill}/bin/python
tasks=${TASKS:-PushCube-v1 PickCube-v1}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export PYTHONWARNINGS=ignore

timed() { # timed LABEL CMD...: runs CMD, keeps ManiSkill's summary lines, prints the wall time
  local label=$1 t0 t1
  shift
  t0=$(date +%s.%N)
  nice -n 10 "$@" > "$work/log.txt" 2>&1 || { cat "$work/log.txt"; exit 1; }
  t1=$(date +%s.%N)
  grep -E "mp_runner:|Replayed|not replayed|Saving" "$work/log.txt" | sed 's/\r/\n/g' | grep -v "^$" | tail -4 || true
  printf 'gen_demos: %s: %.1f s\n' "$label" "$(echo "$t1 - $t0" | bc)"
}

for task in $tasks; do
  dir=$work/$task/motionplanning
  timed "$task motion planning -n $n" "$py" "$root/bench/peers/maniskill_mp_runner.py" -e "$task" -n "$n" \
    --only-count-success -b cpu --traj-name trajectory --record-dir "$work"
  replay=("$py" -m mani_skill.trajectory.replay_trajectory --traj-path "$dir/trajectory.h5"
    --use-first-env-state -c pd_ee_delta_pos -o state --save-traj -b physx_cpu)
  timed "$task replay_trajectory -> pd_ee_delta_pos" "${replay[@]}"
  base=$dir/trajectory.state.pd_ee_delta_pos.physx_cpu
  mv "$base.h5" "$work/plain.h5"
  mv "$base.json" "$work/plain.json"
  timed "$task replay_trajectory -> pd_ee_delta_pos --count 3 --record-rewards --reward-mode dense" \
    "${replay[@]}" --count 3 --record-rewards --reward-mode dense
  mv "$base.h5" "$base.dense_rewards.h5"
  mv "$base.json" "$base.dense_rewards.json"
  mv "$work/plain.h5" "$base.h5"
  mv "$work/plain.json" "$base.json"
  mkdir -p "$out/$task"
  cp "$dir"/trajectory.* "$out/$task/"
  ls -l "$out/$task"
done
