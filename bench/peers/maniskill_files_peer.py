"""Checks a ManiSkill-layout trajectory file (.h5 + .json) with ManiSkill 3.0.1 itself (issue #10, item 4).

Meant for files written by mimic (`mimic maniskill motionplanning` / `replay_trajectory`), tested on
ManiSkill's own files (tests/testdata/maniskill/). Three checks, each printing one line per problem and a
summary:

1. h5py: every JSON episode has its group `traj_<episode_id>`; `actions` (T, A) float32, `obs` (T+1, D) float32
   (or an empty group for obs_mode none), `terminated`/`truncated`/`success`[/`fail`] (T,) bool, every
   `env_states` leaf (T+1, k) float32, `rewards` (T,) float32 if present; T = JSON `elapsed_steps`;
   JSON `success` = the last `success` row.
2. ManiSkill's loaders: `mani_skill.utils.io_utils.load_json` and
   `mani_skill.trajectory.dataset.ManiSkillTrajectoryDataset` (3.0.1's generic dataset; it drops each episode's
   last obs) load it, with len = sum of T; the IL baselines' reading (docs/data_formats.md §2.4: episodes in JSON
   order, `obs[:-1]` + `actions`; groups sorted by their number for Diffusion Policy) gives the same rows.
3. Replay in ManiSkill: for each episode `gym.make(env_id, control_mode=<the file's>, obs_mode=state|none,
   sim_backend=physx_cpu)`, `reset(**reset_kwargs)` (the seed; or `--use-first-env-state`: `set_state_dict`
   from `env_states[0]`), then the recorded actions open-loop; prints per episode success at any step / at the
   end, the recorded success, and the max |replayed obs - recorded obs| (first row and whole episode).

Reverse direction (ManiSkill writes, mimic reads): ManiSkill's own files are in tests/testdata/maniskill/
(regenerate or enlarge with bench/peers/maniskill_gen_demos.sh N OUT); a user's set comes from
`python -m mani_skill.utils.download_demo PushCube-v1` plus the replay_trajectory command in
tests/testdata/maniskill/PROVENANCE.md. mimic's readers must accept exactly what these files contain, quirks
included (converted env_states[0] is the source's env_states[1]; PickCube obs[0][18] may be a stale 1).

usage: /work/venvs/maniskill/bin/python bench/peers/maniskill_files_peer.py FILE.h5 [--count N]
           [--use-first-env-state] [--no-replay]
exit 0 when every check passes, 1 when one fails, 2 on bad input.
"""

import argparse
import os
import re
import sys
import time
import warnings

warnings.filterwarnings("ignore")
import gymnasium as gym  # noqa: E402
import h5py  # noqa: E402
import numpy as np  # noqa: E402
import torch  # noqa: E402

import mani_skill.envs  # noqa: E402,F401
from mani_skill.trajectory.dataset import ManiSkillTrajectoryDataset  # noqa: E402
from mani_skill.utils.io_utils import load_json  # noqa: E402

PROBLEMS = []


def problem(msg):
    PROBLEMS.append(msg)
    print(f"  PROBLEM: {msg}")


def leaves(group, prefix=""):
    for k, v in group.items():
        if isinstance(v, h5py.Group):
            yield from leaves(v, f"{prefix}{k}/")
        else:
            yield f"{prefix}{k}", v


def check_layout(f, meta):
    """Check 1: groups, shapes and dtypes against the JSON."""
    for ep in meta["episodes"]:
        name = f"traj_{ep['episode_id']}"
        if name not in f:
            problem(f"{name} listed in the JSON is missing from the h5")
            continue
        g, t = f[name], ep["elapsed_steps"]
        a = g.get("actions")
        if a is None or a.dtype != np.float32 or a.ndim != 2 or a.shape[0] != t:
            problem(f"{name}/actions: {None if a is None else (a.shape, a.dtype)}, want ({t}, A) float32")
        for key in ("terminated", "truncated", "success", "fail"):
            if key in g and (g[key].dtype != np.bool_ or g[key].shape != (t,)):
                problem(f"{name}/{key}: {g[key].shape} {g[key].dtype}, want ({t},) bool")
        for key in ("terminated", "truncated"):
            if key not in g:
                problem(f"{name}/{key} missing")
        if "rewards" in g and (g["rewards"].dtype != np.float32 or g["rewards"].shape != (t,)):
            problem(f"{name}/rewards: {g['rewards'].shape} {g['rewards'].dtype}, want ({t},) float32")
        obs = g.get("obs")
        if isinstance(obs, h5py.Dataset) and (obs.dtype != np.float32 or obs.shape[0] != t + 1):
            problem(f"{name}/obs: {obs.shape} {obs.dtype}, want ({t + 1}, D) float32")
        for path, d in leaves(g["env_states"]) if "env_states" in g else []:
            if d.dtype != np.float32 or d.shape[0] != t + 1:
                problem(f"{name}/env_states/{path}: {d.shape} {d.dtype}, want ({t + 1}, k) float32")
        if "success" in g and "success" in ep and bool(g["success"][-1]) != bool(ep["success"]):
            problem(f"{name}: JSON success {ep['success']} but the last success row is {bool(g['success'][-1])}")
    extra = sorted(set(f.keys()) - {f"traj_{e['episode_id']}" for e in meta["episodes"]})
    if extra:
        problem(f"h5 groups not in the JSON: {extra[:5]}")


def check_loaders(path, f, meta, count):
    """Check 2: ManiSkill's dataset class and the baselines' way of reading give the expected rows."""
    eps = meta["episodes"][:count]
    total = sum(e["elapsed_steps"] for e in eps)
    ds = ManiSkillTrajectoryDataset(path, load_count=len(eps))
    if len(ds) != total:
        problem(f"ManiSkillTrajectoryDataset has {len(ds)} rows, want {total}")
    item = ds[len(ds) - 1]
    bc_obs = [f[f"traj_{e['episode_id']}"]["obs"][:-1] for e in eps
              if isinstance(f[f"traj_{e['episode_id']}"].get("obs"), h5py.Dataset)]
    if bc_obs:
        bc = np.vstack(bc_obs)
        if not np.array_equal(np.asarray(ds.obs), bc):
            problem("ManiSkillTrajectoryDataset obs differ from the BC-style obs[:-1] stack")
    keys = sorted(f.keys(), key=lambda k: int(re.search(r"_(\d+)$", k).group(1)))
    if keys[: len(eps)] != [f"traj_{e['episode_id']}" for e in eps]:
        print("  note: JSON episode order differs from the numeric group order (DP reads the latter)")
    print(f"loaders: load_json ok ({len(meta['episodes'])} episodes), ManiSkillTrajectoryDataset "
          f"{len(ds)} rows (= sum of T over {len(eps)} episodes), item keys {sorted(item.keys())}")


def state_dict_at(g, row):
    def walk(group):
        return {k: (walk(v) if isinstance(v, h5py.Group) else torch.from_numpy(v[row][None]))
                for k, v in group.items()}
    return walk(g["env_states"])


def replay(f, meta, count, first_state):
    """Check 3: open-loop replay of the recorded actions in ManiSkill."""
    info = meta["env_info"]
    kw = info["env_kwargs"]
    mode = kw.get("control_mode") or meta["episodes"][0]["control_mode"]
    g0 = f[f"traj_{meta['episodes'][0]['episode_id']}"]
    has_obs = isinstance(g0.get("obs"), h5py.Dataset)
    env = gym.make(info["env_id"], obs_mode="state" if has_obs else "none", control_mode=mode,
                   sim_backend="physx_cpu", render_mode=None, reward_mode=kw.get("reward_mode"))
    ok_any = ok_end = agree = 0
    t0 = time.time()
    eps = meta["episodes"][:count]
    for ep in eps:
        g = f[f"traj_{ep['episode_id']}"]
        rk = ep.get("reset_kwargs") or {}
        obs, _ = env.reset(seed=rk.get("seed", ep.get("episode_seed")), options=rk.get("options"))
        if first_state:
            env.unwrapped.set_state_dict(state_dict_at(g, 0))
            obs = env.unwrapped.get_obs()
        rec = g["obs"][:] if has_obs else None
        diffs = [float(np.abs(obs.cpu().numpy().reshape(-1) - rec[0]).max())] if has_obs else []
        succ = []
        for k, a in enumerate(g["actions"][:]):
            obs, _, _, _, step_info = env.step(torch.from_numpy(a[None]))
            succ.append(bool(step_info["success"]))
            if has_obs:
                diffs.append(float(np.abs(obs.cpu().numpy().reshape(-1) - rec[k + 1]).max()))
        ok_any += any(succ)
        ok_end += succ[-1]
        recorded = bool(ep.get("success", g["success"][-1] if "success" in g else False))
        agree += succ[-1] == recorded
        obs_txt = f", obs diff first {diffs[0]:.2e} max {max(diffs):.2e}" if has_obs else ""
        print(f"  traj_{ep['episode_id']} seed {rk.get('seed')}: {len(succ)} steps, success once "
              f"{int(any(succ))} at end {int(succ[-1])} (recorded {int(recorded)}){obs_txt}")
    env.close()
    n = len(eps)
    print(f"replay: {info['env_id']} {mode} from {'env_states[0]' if first_state else 'reset(seed)'}: "
          f"success once {ok_any}/{n} = {ok_any / n:.1%}, at end {ok_end}/{n}, final success agrees with the "
          f"file on {agree}/{n}; {time.time() - t0:.1f} s")
    return ok_any, n


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("h5")
    ap.add_argument("--count", type=int, default=None, help="first N episodes (default all)")
    ap.add_argument("--use-first-env-state", action="store_true")
    ap.add_argument("--no-replay", action="store_true")
    args = ap.parse_args()
    json_path = args.h5[: -len(".h5")] + ".json" if args.h5.endswith(".h5") else None
    if not json_path or not os.path.exists(args.h5) or not os.path.exists(json_path):
        print(f"maniskill_files_peer: need FILE.h5 with FILE.json beside it; got {args.h5!r}", file=sys.stderr)
        return 2
    meta = load_json(json_path)
    count = args.count or len(meta["episodes"])
    with h5py.File(args.h5, "r") as f:
        print(f"file: {args.h5}: {len(meta['episodes'])} episodes, env {meta['env_info']['env_id']}, "
              f"control {meta['env_info']['env_kwargs'].get('control_mode')}")
        check_layout(f, meta)
        print(f"layout: {len(PROBLEMS)} problems")
        for name, check in (("loaders", lambda: check_loaders(args.h5, f, meta, count)),
                            ("replay", lambda: None if args.no_replay else
                             replay(f, meta, count, args.use_first_env_state))):
            try:
                check()
            except Exception as e:  # ManiSkill's own code rejecting the file is a finding, not a crash
                problem(f"{name} failed: {type(e).__name__}: {e}")
    print(f"maniskill_files_peer: {len(PROBLEMS)} problems")
    return 1 if PROBLEMS else 0


if __name__ == "__main__":
    sys.exit(main())
