"""The initial states and action scripts of bench/peers/maniskill_gen_golden.py (one table, documented in
tests/testdata/maniskill/golden/README.md). Scripts get (k = 1-based step, unwrapped env, last obs, last info,
a per-run dict) and return the action of step k, or None to stop."""

import numpy as np

REST = np.array([0.0, np.pi / 8, 0.0, -5 * np.pi / 8, 0.0, 3 * np.pi / 4, np.pi / 4, 0.04, 0.04])


def initial_qpos(k):
    """k = 0: ManiSkill's noiseless rest keyframe; k >= 1: rest + N(0, 0.02^2) on the arm (seeded 100 + k)."""
    q = REST.copy()
    if k:
        q[:7] += np.random.RandomState(100 + k).normal(0, 0.02, 9)[:7]
    return q


def yaw_q(theta):
    return [float(np.cos(theta / 2)), 0.0, 0.0, float(np.sin(theta / 2))]


def _init(k, cube_xy, goal_p, yaw=0.0):
    return {"qpos": initial_qpos(k).tolist(), "cube_p": [cube_xy[0], cube_xy[1], 0.02],
            "cube_q": yaw_q(yaw), "goal_p": list(goal_p)}


# Cubes placed clear of the fingers' straight-down path from each initial TCP.
INITS = {
    "pushcube_rest": _init(0, (0.08, -0.06), (0.28, -0.06, 0.001)),
    "pushcube_perturbed1": _init(1, (-0.05, 0.06), (0.15, 0.06, 0.001)),
    "pushcube_perturbed2": _init(2, (0.07, 0.08), (0.27, 0.08, 0.001)),
    "pickcube_rest": _init(0, (0.08, -0.06), (0.08, -0.03, 0.15), yaw=0.35),
    "pickcube_perturbed1": _init(1, (-0.05, 0.06), (0.05, -0.05, 0.25), yaw=1.2),
    "pickcube_perturbed2": _init(2, (0.07, 0.08), (-0.02, 0.03, 0.08), yaw=-0.6),
}


def seq(*blocks):
    """Open-loop script from (count, action) blocks."""
    actions = [a for n, a in blocks for _ in range(n)]
    return (lambda k, u, obs, info, st: actions[k - 1] if k <= len(actions) else None), len(actions)


def _tcp(u):
    return u.agent.tcp.pose.p[0].cpu().numpy().astype(np.float64)


def _cube(u):
    c = u.cube if hasattr(u, "cube") else u.obj
    return c.pose.p[0].cpu().numpy().astype(np.float64)


def _goal(u):
    g = u.goal_site if hasattr(u, "goal_site") else u.goal_region
    return g.pose.p[0].cpu().numpy().astype(np.float64)


def toward(u, target, grip, vmax=0.03):
    """pd_ee_delta_pos action moving the TCP toward target at most vmax per step (|a| <= vmax / 0.1)."""
    d = np.asarray(target) - _tcp(u)
    n = np.linalg.norm(d)
    if n > vmax:
        d *= vmax / n
    return list(np.clip(d / 0.1, -1, 1)) + [grip]


def push_script(k, u, obs, info, st):
    """Close, go behind the cube (5 cm back, 5 cm up), descend to z 0.02, push to goal - 0.10 in x."""
    phase = st.setdefault("phase", "close")
    if phase == "close":
        if k <= 6:
            return [0, 0, 0, -1]
        phase = st["phase"] = "above"
    if phase == "above":
        t = _cube(u) + [-0.05, 0, 0.05]
        if np.linalg.norm(t - _tcp(u)) < 0.005:
            phase = st["phase"] = "down"
        else:
            return toward(u, t, -1)
    if phase == "down":
        t = _cube(u) + [-0.05, 0, 0]
        if np.linalg.norm(t - _tcp(u)) < 0.005:
            phase = st["phase"] = "push"
        else:
            return toward(u, t, -1)
    if phase == "push":
        t = _goal(u) + [-0.10, 0, 0]
        t[2] = 0.02
        if np.linalg.norm(t - _tcp(u)) < 0.005 or bool(info["success"]):
            phase = st["phase"] = "hold"
            st["hold_until"] = k + 3
        else:
            return toward(u, t, -1)
    return [0, 0, 0, -1] if k < st["hold_until"] else None


def grasp_lift_script(k, u, obs, info, st):
    """Above the cube (6 cm), down to its centre, close 6 steps, carry to the goal slowly, hold to success."""
    phase = st.setdefault("phase", "above")
    if phase == "above":
        t = _cube(u) + [0, 0, 0.06]
        if np.linalg.norm(t - _tcp(u)) < 0.004:
            phase = st["phase"] = "down"
        else:
            return toward(u, t, 1)
    if phase == "down":
        t = _cube(u)
        if np.linalg.norm(t - _tcp(u)) < 0.003:
            phase = st["phase"] = "close"
            st["close_until"] = k + 6
        else:
            return toward(u, t, 1, vmax=0.015)
    if phase == "close":
        if k < st["close_until"]:
            return [0, 0, 0, -1]
        phase = st["phase"] = "carry"
    if phase == "carry":
        t = _goal(u)
        if np.linalg.norm(t - _tcp(u)) < 0.004:
            phase = st["phase"] = "hold"
        else:
            return toward(u, t, -1, vmax=0.02)
    if bool(info["success"]):
        st.setdefault("done_at", k + 2)
    return [0, 0, 0, -1] if k <= st.get("done_at", 10**9) else None


def closed_loop(fn, max_steps):
    return fn, max_steps


D_JOINT = [0.2, -0.2, 0.2, 0.3, -0.3, 0.3, -0.3]


def _runs():
    runs = []

    def add(task, mode, name, init_name, script_and_len, doc):
        script, n = script_and_len
        runs.append({"task": task, "mode": mode, "name": name, "init_name": init_name,
                     "init": INITS[init_name], "script": script, "max_steps": n, "doc": doc})

    for task, t in (("PushCube-v1", "pushcube"), ("PickCube-v1", "pickcube")):
        m = "pd_ee_delta_pos"
        add(task, m, "plus_x", f"{t}_rest", seq((10, [1, 0, 0, 1])), "10 x full +x, gripper open")
        add(task, m, "plus_y", f"{t}_perturbed1", seq((10, [0, 1, 0, 1])), "10 x full +y, gripper open")
        add(task, m, "minus_z", f"{t}_rest", seq((8, [0, 0, -1, 1])),
            "8 x full -z: the finger tips reach the table (TCP z < 0.0095) and press into it")
        add(task, m, "gripper", f"{t}_perturbed2", seq((6, [0, 0, 0, -1]), (6, [0, 0, 0, 1])),
            "arm still, gripper closes 6 steps (target -0.01) then opens 6 steps (0.04)")
        add(task, m, "zero", f"{t}_perturbed1", seq((10, [0, 0, 0, 0])),
            "10 x zero action (gripper target 0.015): gravity is off, the arm must not sag")
        if task == "PushCube-v1":
            add(task, m, "push", f"{t}_perturbed1", closed_loop(push_script, 80),
                "closed-loop push (recorded actions): close 6, behind the cube 5 cm up, down to z 0.02, "
                "push to goal - 0.10 m in x at <= 0.3 action, hold 3 steps")
        else:
            add(task, m, "grasp_lift", f"{t}_rest", closed_loop(grasp_lift_script, 110),
                "closed-loop grasp (recorded actions), cube yawed 20 deg against the gripper: above the cube, "
                "down to its centre, close 6 steps, carry to the goal, hold until success + 2")
        m = "pd_joint_delta_pos"
        add(task, m, "all_plus_minus", f"{t}_rest", seq((5, [1] * 8), (5, [-1] * 8)),
            "5 x all +1 (arm +0.1 rad target per step, gripper open) then 5 x all -1")
        add(task, m, "sine", f"{t}_perturbed1",
            seq(*[(1, [0.8 * np.sin(0.6 * k + j) for j in range(7)] + [np.sin(0.4 * k)]) for k in range(15)]),
            "15 steps a_j = 0.8 sin(0.6 t + j), gripper sin(0.4 t), t = 0..14")
        m = "pd_joint_pos"
        add(task, m, "step_target", f"{t}_rest",
            seq((12, list(REST[:7] + D_JOINT) + [-1]), (8, list(REST[:7]) + [1])),
            "12 x absolute target rest + (0.2,-0.2,0.2,0.3,-0.3,0.3,-0.3), gripper -1, then 8 x rest, gripper +1")
        q2 = INITS[f"{t}_perturbed2"]["qpos"][:7]
        add(task, m, "beyond_limit", f"{t}_perturbed2",
            seq((10, [5.0] + q2[1:3] + [0.5] + q2[4:7] + [3.0])),
            "10 x targets outside the limits (joint1 5.0 > 2.8973, joint4 0.5 > -0.0698), gripper 3.0: "
            "no clipping of pd_joint_pos targets, the gripper's is clipped to 0.04")
        m = "pd_ee_delta_pose"
        add(task, m, "rot_axes", f"{t}_rest",
            seq((5, [0, 0, 0, 1, 0, 0, 1]), (5, [0, 0, 0, 0, 1, 0, 1]), (5, [0, 0, 0, 0, 0, 1, 1]),
                (5, [0, 0, 0, 0, 0, -1, 1])),
            "5 steps each of full rotation about root x, y, z, then -z (the rotation is -0.1 * a rad: "
            "ManiSkill scales by rot_lower = -0.1)")
        add(task, m, "mixed", f"{t}_perturbed1", seq((10, [0.5, -0.3, 0.2, 0.6, 0.6, 0.6, -1])),
            "10 x translation (0.5,-0.3,0.2) with rotation (0.6,0.6,0.6) (norm 1.04 > 1: scaled to norm 1)")
    return runs


RUNS = _runs()
