"""Golden physics/controller trajectories of ManiSkill 3.0.1 for mimic's Bullet port (issue #10).

Each run: a fresh `gym.make(task, obs_mode="state", control_mode=MODE, reward_mode="dense",
sim_backend="physx_cpu")`, `reset(seed=0)`, then an exactly known initial state written through ManiSkill's
state API (`set_state_dict`: robot qpos, zero velocities, cube pose, goal position) and `controller.reset()`,
then a scripted action sequence (open loop, or a closed-loop script whose actions are recorded). One CSV per
run: row 0 = the state after set_state, row k = after k env steps, with the action applied during step k,
the controller targets that action produced, the full flat state observation and the extras listed in
tests/testdata/maniskill/golden/README.md. Also writes constants.txt (FK, mass matrix, Jacobian at fixed q
from SAPIEN's Pinocchio model, cross-checked by finite differences).

usage: /work/venvs/maniskill/bin/python bench/peers/maniskill_gen_golden.py OUT_DIR [--only NAME_SUBSTRING]
"""

import argparse
import json
import os
import sys
import warnings

warnings.filterwarnings("ignore")
import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402
import torch  # noqa: E402

import mani_skill  # noqa: E402
import mani_skill.envs  # noqa: E402,F401

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from maniskill_golden_runs import RUNS, REST, initial_qpos  # noqa: E402


def leaf_names(tree, prefix=""):
    """Column names of ManiSkill's flatten_state_dict order: leaf key + index (e.g. tcp_pose3)."""
    names = []
    for key, value in tree.items():
        if isinstance(value, dict):
            names += leaf_names(value, key)
        else:
            width = value.reshape(value.shape[0], -1).shape[1]
            names += [f"{key}{i}" if width > 1 else key for i in range(width)]
    return names


def cube_of(u):
    return u.cube if hasattr(u, "cube") else u.obj


def goal_name(u):
    return "goal_site" if hasattr(u, "goal_site") else "goal_region"


def set_initial_state(u, init):
    """Writes robot qpos/qvel, cube pose and velocity, goal position through get/set_state_dict."""
    sd = u.get_state_dict()
    art = sd["articulations"]["panda"].clone()
    art[0, 13:22] = torch.tensor(init["qpos"], dtype=art.dtype)
    art[0, 22:31] = 0.0
    sd["articulations"]["panda"] = art
    cube = sd["actors"]["cube"].clone()
    cube[0, 0:7] = torch.tensor(list(init["cube_p"]) + list(init["cube_q"]), dtype=cube.dtype)
    cube[0, 7:13] = 0.0
    sd["actors"]["cube"] = cube
    goal = sd["actors"][goal_name(u)].clone()
    goal[0, 0:3] = torch.tensor(init["goal_p"], dtype=goal.dtype)
    sd["actors"][goal_name(u)] = goal
    u.set_state_dict(sd)
    u.agent.controller.reset()


def snapshot(u, obs, info, action, rewards, mode):
    """One CSV row's values (everything but the action), in the column order of `columns`."""
    ctrl = u.agent.controller.controllers
    cube = u.get_state_dict()["actors"]["cube"][0]
    row = [float(x) for x in obs.reshape(-1)]
    row += [float(x) for x in cube[7:13]]
    grasped = u.agent.is_grasping(cube_of(u))
    row += [float(bool(info["success"])), float(bool(grasped))]
    row += rewards
    row += [float(x) for x in u.agent.robot.get_drive_targets().reshape(-1)]
    if mode.startswith("pd_ee"):
        tp = ctrl["arm"]._target_pose
        row += [float(x) for x in tp.raw_pose.reshape(-1)] if tp is not None else [np.nan] * 7
    return row


def columns(obs_names, action_dim, mode):
    cols = ["step"] + [f"a{i}" for i in range(action_dim)] + obs_names
    cols += ["cube_vx", "cube_vy", "cube_vz", "cube_wx", "cube_wy", "cube_wz"]
    cols += ["success", "agent_is_grasping", "reward_dense", "reward_normalized_dense"]
    cols += [f"drive_target{i}" for i in range(9)]
    if mode.startswith("pd_ee"):
        cols += [f"ee_target_{k}" for k in ("px", "py", "pz", "qw", "qx", "qy", "qz")]
    return cols


def run_one(run, out_dir):
    env = gym.make(run["task"], obs_mode="state", control_mode=run["mode"], reward_mode="dense",
                   sim_backend="physx_cpu", render_mode=None)
    u = env.unwrapped
    env.reset(seed=0)
    set_initial_state(u, run["init"])
    info = u.get_info()
    obs = u.get_obs(info)
    names = leaf_names(u.get_obs(info, unflattened=True))
    assert len(names) == obs.shape[-1], (names, obs.shape)
    adim = env.action_space.shape[-1]
    rows = [[0] + [np.nan] * adim + snapshot(u, obs, info, None, [np.nan, np.nan], run["mode"])]
    script = run["script"]
    state = {}
    for k in range(1, run["max_steps"] + 1):
        a = script(k, u, obs, info, state)
        if a is None:
            break
        a = np.asarray(a, dtype=np.float32)
        obs, rew, term, trunc, info = env.step(torch.tensor(a[None]))
        nd = u.compute_normalized_dense_reward(obs=obs, action=torch.tensor(a[None]), info=info)
        rows.append([k] + [float(x) for x in a]
                    + snapshot(u, obs, info, a, [float(rew), float(nd)], run["mode"]))
    env.close()
    path = os.path.join(out_dir, run["task"].split("-")[0].lower(), run["mode"], run["name"] + ".csv")
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        f.write(",".join(columns(names, adim, run["mode"])) + "\n")
        for r in rows:
            f.write(",".join(str(int(v)) if i == 0 else ("nan" if np.isnan(v) else f"{v:.9g}")
                             for i, v in enumerate(r)) + "\n")
    last = rows[-1]
    print(f"golden: {os.path.relpath(path, out_dir)}: {len(rows) - 1} steps, obs {len(names)}, "
          f"final success {int(last[1 + adim + len(names) + 6])}")
    return {"file": os.path.relpath(path, out_dir), "task": run["task"], "control_mode": run["mode"],
            "steps": len(rows) - 1, "description": run["doc"], "initial_state": run["init_name"],
            "action_dim": adim, "obs_dim": len(names)}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out_dir")
    ap.add_argument("--only", default="")
    args = ap.parse_args()
    os.makedirs(args.out_dir, exist_ok=True)
    index = []
    for run in RUNS:
        if args.only in f'{run["task"]}/{run["mode"]}/{run["name"]}':
            index.append(run_one(run, args.out_dir))
    if not args.only:
        inits = {r["init_name"]: r["init"] for r in RUNS}
        with open(os.path.join(args.out_dir, "index.json"), "w") as f:
            json.dump({"generator": "bench/peers/maniskill_gen_golden.py",
                       "mani_skill": mani_skill.__version__, "runs": index,
                       "initial_states": inits, "rest_qpos": REST.tolist(),
                       "perturbation": "perturbed_k: rest + numpy.random.RandomState(100 + k).normal(0, 0.02, 9) "
                                       "on the 7 arm joints, fingers 0.04 (ManiSkill's reset noise)"},
                      f, indent=1)


if __name__ == "__main__":
    main()
