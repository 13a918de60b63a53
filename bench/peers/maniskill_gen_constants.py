"""Validation constants of ManiSkill 3.0.1's Panda (issue #10): TCP and link poses, joint-space mass matrix and
TCP Jacobian at fixed configurations, and the physical parameters SAPIEN actually loaded. Written as
`key: values` lines (%.17g) to tests/testdata/maniskill/golden/constants.txt; the meaning of every key is in
that folder's README.md.

Poses come from the simulator itself (articulation qpos set, link poses read back: world frame, quaternion
w, x, y, z) and from SAPIEN's Pinocchio model of the same URDF (robot root frame); the mass matrix from
`PinocchioModel.compute_generalized_mass_matrix`; the Jacobian by central differences of the Pinocchio forward
kinematics (h = 1e-6, double) and compared with `get_link_jacobian(tcp, local=False)`.

usage: /work/venvs/maniskill/bin/python bench/peers/maniskill_gen_constants.py OUT_FILE
"""

import sys
import warnings

warnings.filterwarnings("ignore")
import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402
import sapien  # noqa: E402
import torch  # noqa: E402
from scipy.spatial.transform import Rotation  # noqa: E402

import mani_skill  # noqa: E402
import mani_skill.envs  # noqa: E402,F401
from maniskill_golden_runs import REST, initial_qpos  # noqa: E402

CONFIGS = {"rest": REST, "zero": np.zeros(9), "perturbed1": initial_qpos(1), "perturbed2": initial_qpos(2)}
LINE = []


def put(key, values):
    flat = np.asarray(values, dtype=np.float64).reshape(-1)
    LINE.append(f"{key}: " + " ".join(f"{v:.17g}" for v in flat))


def pin_pose(pm, q, idx):
    pm.compute_forward_kinematics(q)
    p = pm.get_link_pose(idx)
    return np.asarray(p.p, dtype=np.float64), np.asarray(p.q, dtype=np.float64)


def rot(qwxyz):
    w, x, y, z = qwxyz
    return Rotation.from_quat([x, y, z, w])


def fd_jacobian(pm, q, idx, h=1e-3):
    """6x7: d(TCP position)/dq and the world-aligned angular part, central differences (the Pinocchio
    poses come back as float32 sapien.Pose, so h = 1e-3: truncation ~1e-7, rounding ~3e-5)."""
    jac = np.zeros((6, 7))
    _, q0 = pin_pose(pm, q, idx)
    r0 = rot(q0)
    for i in range(7):
        dq = np.zeros_like(q)
        dq[i] = h
        pp, qp = pin_pose(pm, q + dq, idx)
        pmn, qm = pin_pose(pm, q - dq, idx)
        jac[:3, i] = (pp - pmn) / (2 * h)
        jac[3:, i] = ((rot(qp) * r0.inv()).as_rotvec() - (rot(qm) * r0.inv()).as_rotvec()) / (2 * h)
    return jac


def physical_params(u):
    robot = u.agent.robot
    for link in robot.get_links():
        b = link._objs[0]
        put(f"link.{link.name}.mass", [b.mass])
        put(f"link.{link.name}.principal_inertia", b.inertia)
        cm = b.cmass_local_pose
        put(f"link.{link.name}.cmass_local_pose", list(cm.p) + list(cm.q))
        put(f"link.{link.name}.linear_angular_damping_gravity_disabled",
            [b.linear_damping, b.angular_damping, float(b.disable_gravity)])
    for j in robot.get_active_joints():
        o = j._objs[0]
        put(f"joint.{j.name}.limits", np.asarray(o.limits).reshape(-1))
        put(f"joint.{j.name}.stiffness_damping_force_limit_friction_armature",
            [o.stiffness, o.damping, o.force_limit, o.friction, np.asarray(o.armature).reshape(-1)[0]])
    cube = (u.cube if hasattr(u, "cube") else u.obj)._objs[0].find_component_by_type(
        sapien.physx.PhysxRigidDynamicComponent)
    put("cube.mass", [cube.mass])
    put("cube.principal_inertia", cube.inertia)
    put("cube.linear_angular_damping", [cube.linear_damping, cube.angular_damping])
    put("robot.root_pose_world", list(robot.pose.raw_pose[0].numpy()))


def main():
    out = sys.argv[1]
    env = gym.make("PushCube-v1", obs_mode="state", control_mode="pd_ee_delta_pos", sim_backend="physx_cpu")
    env.reset(seed=0)
    u = env.unwrapped
    robot = u.agent.robot
    pm = robot.create_pinocchio_model()
    links = [link.name for link in robot.get_links()]
    tcp = links.index("panda_hand_tcp")
    LINE.append(f"# ManiSkill {mani_skill.__version__}, SAPIEN {sapien.__version__}; generator "
                "bench/peers/maniskill_gen_constants.py; see README.md for every key")
    LINE.append("links: " + " ".join(links))
    physical_params(u)
    worst = 0.0
    for name, q in CONFIGS.items():
        put(f"{name}.qpos", q)
        robot.set_qpos(torch.tensor(q[None], dtype=torch.float32))
        for i, link in enumerate(robot.get_links()):
            put(f"{name}.sim_world_pose.{link.name}", link.pose.raw_pose[0].numpy())
        p, qq = pin_pose(pm, q, tcp)
        put(f"{name}.pinocchio_root_tcp_pose", list(p) + list(qq))
        put(f"{name}.mass_matrix_9x9", pm.compute_generalized_mass_matrix(q))
        pm.compute_full_jacobian(q)
        jp = np.asarray(pm.get_link_jacobian(tcp, local=False), dtype=np.float64)[:, :7]
        put(f"{name}.tcp_jacobian_6x7_pinocchio_world", jp)
        # Pinocchio's WORLD Jacobian gives the velocity of the point at the root origin; at the TCP it is
        # v_tcp = v_0 + w x p_tcp (columns in the root frame = world axes, the base is unrotated).
        jt = jp.copy()
        jt[:3] += np.cross(jp[3:].T, p).T
        put(f"{name}.tcp_jacobian_6x7", jt)
        worst = max(worst, float(np.abs(jt - fd_jacobian(pm, q, tcp)).max()))
    LINE.append(f"# max |tcp_jacobian_6x7 - central differences of the FK, h 1e-3| over the configs: {worst:.3g}")
    env.close()
    with open(out, "w") as f:
        f.write("\n".join(LINE) + "\n")
    print(f"constants: {len(LINE)} lines to {out}; TCP Jacobian vs finite differences max diff {worst:.3g}")


if __name__ == "__main__":
    main()
