"""Runs ManiSkill 3.0.1's own motion-planning demo generator with mplib 0.2.1 (issue #10 reference side).

mani-skill 3.0.1 pins mplib 0.1.1, whose `Planner(...)` segfaults here (docs/manipulation.md Part C). mplib 0.2.1
works, but three calls ManiSkill makes changed signature. This file is only an adapter: it subclasses
mplib 0.2.1's Planner so that the 0.1.1-style calls ManiSkill makes are forwarded to 0.2.1, installs it as
`mplib.Planner`, then runs `mani_skill.examples.motionplanning.panda.run` unchanged with the same flags:

  * `set_base_pose(array[7])`            -> `set_base_pose(Pose)`
  * `plan_screw(array[7], q, ..., use_point_cloud=...)` -> `plan_screw(Pose, q, ...)` (no point-cloud flag)
  * `plan_qpos_to_pose(array[7], q, ...)` -> `plan_pose(Pose, q, ...)`
  * the collision meshes are loaded as convex hulls (`use_convex=True`, what 0.1.1 did) unless
    `MIMIC_MPLIB_CONVEX=0`; 0.2.1's default is non-convex.

After the run it prints one summary line (seeds tried, kept, success rate, lengths, wall time), read from the
JSON that ManiSkill's RecordEpisode wrote.

usage: /work/venvs/maniskill/bin/python bench/peers/maniskill_mp_runner.py -e PushCube-v1 -n 10 \
           --only-count-success -b cpu --traj-name trajectory --record-dir DIR   (run.py's flags)
"""

import json
import multiprocessing as mp
import os
import sys
import time

import mplib
import numpy as np

_PLANNER_0_2_1 = mplib.Planner
USE_CONVEX = os.environ.get("MIMIC_MPLIB_CONVEX", "1") != "0"


def _pose(pose):
    """An mplib.Pose from a 7-vector (p xyz, q wxyz), a Pose-like object, or a Pose."""
    if isinstance(pose, mplib.Pose):
        return pose
    if hasattr(pose, "p") and hasattr(pose, "q"):
        return mplib.Pose(pose)
    a = np.asarray(pose, dtype=np.float64).reshape(-1)
    return mplib.Pose(p=a[:3], q=a[3:7])


class Planner0_1_1Calls(_PLANNER_0_2_1):
    """mplib 0.2.1's Planner answering the mplib 0.1.1 calls of ManiSkill 3.0.1's motion planner."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("use_convex", USE_CONVEX)
        super().__init__(*args, **kwargs)

    def set_base_pose(self, pose):
        super().set_base_pose(_pose(pose))

    def plan_screw(self, target_pose, qpos, qpos_step=0.1, time_step=0.1, use_point_cloud=False,
                   use_attach=False, verbose=False, wrt_world=True):
        # 0.2.1 plans against whatever is in its planning world; ManiSkill adds no point cloud for
        # PushCube/PickCube, so use_point_cloud / use_attach have nothing to switch.
        return super().plan_screw(_pose(target_pose), qpos, qpos_step=qpos_step, time_step=time_step,
                                  wrt_world=wrt_world, verbose=verbose)

    def plan_qpos_to_pose(self, goal_pose, current_qpos, mask=None, time_step=0.1, rrt_range=0.1,
                          planning_time=1, fix_joint_limits=True, use_point_cloud=False,
                          use_attach=False, verbose=False, wrt_world=True, planner_name="RRTConnect",
                          **_ignored):
        return self.plan_pose(_pose(goal_pose), current_qpos, mask, time_step=time_step,
                              rrt_range=rrt_range, planning_time=planning_time,
                              fix_joint_limits=fix_joint_limits, wrt_world=wrt_world, verbose=verbose)


# Module level on purpose: run.py's --num-procs workers are spawned and re-import this file.
mplib.Planner = Planner0_1_1Calls


def summarize(args, seconds):
    """Prints seeds tried / kept and the episode lengths from the JSON ManiSkill wrote."""
    base = os.path.join(args.record_dir, args.env_id, "motionplanning", args.traj_name or "")
    path = base + ".json"
    if not args.traj_name or not os.path.exists(path):
        print(f"mp_runner: {seconds:.1f} s (no --traj-name, so no summary)")
        return
    episodes = json.load(open(path))["episodes"]
    seeds = [e["episode_seed"] for e in episodes]
    lengths = np.array([e["elapsed_steps"] for e in episodes])
    tried = max(seeds) + 1 if seeds else 0
    ok = sum(bool(e.get("success")) for e in episodes)
    dropped = sorted(set(range(tried)) - set(seeds))
    print(f"mp_runner: {args.env_id}: {len(episodes)} saved ({ok} successful) of {tried} seeds tried "
          f"= {ok / max(tried, 1):.1%}; dropped seeds {dropped}; lengths min {lengths.min()} mean "
          f"{lengths.mean():.1f} max {lengths.max()}; {seconds:.1f} s in the planning run "
          f"({seconds / max(tried, 1):.2f} s per seed); mplib {mplib.__version__}, use_convex={USE_CONVEX}")


def main():
    from mani_skill.examples.motionplanning.panda import run

    args = run.parse_args()
    start = time.time()
    run.main(args)
    summarize(args, time.time() - start)


if __name__ == "__main__":
    mp.set_start_method("spawn")
    sys.exit(main())
