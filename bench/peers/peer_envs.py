"""NumPy implementations of the course envs from the closed forms of docs/environments.md §2.2, §3.2, for the PyTorch peers
(learners_peer.py, bc_peer_seeds.py): Reacher-v4, InvertedPendulum-v4 one env at a time, and the
pendulum batched with MuJoCo's soft joint limits."""
import math

import numpy as np


class ReacherV4:
    """Reacher-v4 (exact capsule inertia): RK4, h = 0.01, 2 substeps; pre-step reward; 50 steps."""

    def __init__(self, rng):
        self.rng = rng

    def reset(self):
        r = self.rng
        q = r.uniform(-0.1, 0.1, 4)
        while True:
            goal = r.uniform(-0.2, 0.2, 2)
            if np.linalg.norm(goal) < 0.2:
                break
        qd = r.uniform(-0.005, 0.005, 4)
        self.q0, self.q1, self.tx, self.ty = float(q[0]), float(q[1]), float(goal[0]), float(goal[1])
        self.v0, self.v1 = float(qd[0]), float(qd[1])
        self.tip = self._fk(self.q0, self.q1)
        return self._obs()

    @staticmethod
    def _fk(q0, q1):
        return (0.1 * math.cos(q0) + 0.11 * math.cos(q0 + q1), 0.1 * math.sin(q0) + 0.11 * math.sin(q0 + q1))

    @staticmethod
    def _acc(q1, v0, v1, u0, u1):
        c, s = math.cos(q1), math.sin(q1)
        m00 = 1.0007051618870249 + 0.00044820055191214386 * c
        m01 = 0.00017903936532808232 + 0.00022410027595607193 * c
        m11 = 1.000179039365328
        h = 0.00022410027595607193 * s
        t0 = 200.0 * u0 - v0 + h * (2 * v0 * v1 + v1 * v1)
        t1 = 200.0 * u1 - v1 - h * v0 * v0
        det = m00 * m11 - m01 * m01
        return (m11 * t0 - m01 * t1) / det, (m00 * t1 - m01 * t0) / det

    def _obs(self):
        return np.array([math.cos(self.q0), math.cos(self.q1), math.sin(self.q0), math.sin(self.q1), self.tx, self.ty,
                         self.v0, self.v1, self.tip[0] - self.tx, self.tip[1] - self.ty, 0.0])

    def distance(self):
        return math.hypot(self.tip[0] - self.tx, self.tip[1] - self.ty)

    def step(self, a):
        a0, a1 = float(a[0]), float(a[1])
        reward = -self.distance() - (a0 * a0 + a1 * a1)
        u0, u1 = min(1.0, max(-1.0, a0)), min(1.0, max(-1.0, a1))
        q0, q1, v0, v1, h = self.q0, self.q1, self.v0, self.v1, 0.01
        for _ in range(2):
            k1a = self._acc(q1, v0, v1, u0, u1)
            p0, p1, w0, w1 = q0 + 0.5 * h * v0, q1 + 0.5 * h * v1, v0 + 0.5 * h * k1a[0], v1 + 0.5 * h * k1a[1]
            k2a = self._acc(p1, w0, w1, u0, u1)
            r0, r1, x0, x1 = q0 + 0.5 * h * w0, q1 + 0.5 * h * w1, v0 + 0.5 * h * k2a[0], v1 + 0.5 * h * k2a[1]
            k3a = self._acc(r1, x0, x1, u0, u1)
            s0, s1, y0, y1 = q0 + h * x0, q1 + h * x1, v0 + h * k3a[0], v1 + h * k3a[1]
            k4a = self._acc(s1, y0, y1, u0, u1)
            stage4 = (s0, s1)  # MuJoCo's kinematics after RK4 belong to the last stage (docs/environments.md §1.2)
            q0, q1 = q0 + h / 6 * (v0 + 2 * w0 + 2 * x0 + y0), q1 + h / 6 * (v1 + 2 * w1 + 2 * x1 + y1)
            v0 = v0 + h / 6 * (k1a[0] + 2 * k2a[0] + 2 * k3a[0] + k4a[0])
            v1 = v1 + h / 6 * (k1a[1] + 2 * k2a[1] + 2 * k3a[1] + k4a[1])
        self.q0, self.q1, self.v0, self.v1 = q0, q1, v0, v1
        self.tip = self._fk(*stage4)
        return self._obs(), reward


class InvertedPendulumV4:
    """InvertedPendulum-v4: RK4, h = 0.02, 2 substeps; reward 1 per step; |theta| > 0.2 terminates."""

    def __init__(self, rng):
        self.rng = rng

    def reset(self):
        s = self.rng.uniform(-0.01, 0.01, 4)
        self.s = [float(v) for v in s]
        return np.array(self.s)

    @staticmethod
    def _acc(th, xd, thd, u):
        c, s = math.cos(th), math.sin(th)
        m00, m11 = 15.490567153329286, 0.64042426924369633
        m01 = 1.5055774924089917 * c - 0.0025092958206816532 * s
        tx = 100.0 * u - xd + (1.5055774924089917 * s + 0.0025092958206816532 * c) * thd * thd
        tt = -thd + 14.769715200532211 * s + 0.024616192000887018 * c
        det = m00 * m11 - m01 * m01
        return (m11 * tx - m01 * tt) / det, (m00 * tt - m01 * tx) / det

    def step(self, a):
        u = min(3.0, max(-3.0, float(a[0])))
        x, th, xd, thd = self.s
        h = 0.02

        def f(th_, xd_, thd_):  # d/dt of (x, theta, x', theta')
            ax, at = self._acc(th_, xd_, thd_, u)
            return xd_, thd_, ax, at

        for _ in range(2):
            k1 = f(th, xd, thd)
            k2 = f(th + 0.5 * h * k1[1], xd + 0.5 * h * k1[2], thd + 0.5 * h * k1[3])
            k3 = f(th + 0.5 * h * k2[1], xd + 0.5 * h * k2[2], thd + 0.5 * h * k2[3])
            k4 = f(th + h * k3[1], xd + h * k3[2], thd + h * k3[3])
            x += h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
            th += h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
            xd += h / 6 * (k1[2] + 2 * k2[2] + 2 * k3[2] + k4[2])
            thd += h / 6 * (k1[3] + 2 * k2[3] + 2 * k3[3] + k4[3])
        self.s = [x, th, xd, thd]
        obs = np.array(self.s)
        done = not np.isfinite(obs).all() or abs(th) > 0.2
        return obs, 1.0, done


class PendulumBatch:
    """N independent InvertedPendulum envs stepped together (NumPy vectorised RK4 of docs/environments.md §3.2).
    legacy=True uses the -v2 (MuJoCo 2.1.0 cylinder-approximation) constants of docs/environments.md §3.2."""

    V4 = (15.490567153329286, 0.64042426924369633, 1.5055774924089917, 0.0025092958206816532,
          14.769715200532211, 0.024616192000887018)
    V2 = (14.320167857431958, 0.61535380691957497, 1.4686169689987729, 0.0024476949483312883,
          14.407132465877963, 0.024011887443129942)

    def __init__(self, rng, legacy=False, limits=True):
        self.rng, self.c, self.limits = rng, self.V2 if legacy else self.V4, limits
        m00, m11, ez = self.c[0], self.c[1], self.c[2]
        det0 = m00 * m11 - ez * ez
        self.invweight0 = (m11 / det0, m00 / det0)  # diag(M^-1) at qpos0, MuJoCo's dof_invweight0

    def reset(self, n):
        # per env: qpos then qvel, each U(-0.01, 0.01, 2), like reset() of the single env
        return self.rng.uniform(-0.01, 0.01, (n, 4))

    def _acc(self, x, th, xd, thd, u):
        m00, m11, ez, ex, gz, gx = self.c
        c, s = np.cos(th), np.sin(th)
        m01 = ez * c - ex * s
        tx = 100.0 * u - xd + (ez * s + ex * c) * thd * thd
        tt = -thd + gz * s + gx * c
        det = m00 * m11 - m01 * m01
        ax, at = (m11 * tx - m01 * tt) / det, (m00 * tt - m01 * tx) / det
        if self.limits:
            hit = np.nonzero((np.abs(x) > 1.0) | (np.abs(th) > 0.5 * math.pi))[0]
            for i in hit:
                ax[i], at[i] = self._limit(x[i], th[i], xd[i], thd[i], m01[i], det[i], ax[i], at[i])
        return ax, at

    def _limit(self, x, th, xd, thd, m01, det, ax, at):
        """MuJoCo's soft joint limits (solref 0.02 -> timeconst 2*timestep = 0.04, dampratio 1; solimp
        0.9, 0.95, 0.001, 0.5, 2; margin 0), the slider at +-1 m and the hinge at +-90 deg: the
        constraint force solves the one-sided QP min 1/2 f(A+R)f - f(aref - J qdd), f >= 0."""
        m00, m11 = self.c[0], self.c[1]
        minv = ((m11 / det, -m01 / det), (-m01 / det, m00 / det))
        q, qd, qdd = (x, th), (xd, thd), [ax, at]
        rng_ = (1.0, 0.5 * math.pi)
        act = []
        for k in range(2):
            if q[k] < -rng_[k]:
                act.append((k, 1.0, q[k] + rng_[k]))
            elif q[k] > rng_[k]:
                act.append((k, -1.0, rng_[k] - q[k]))
        tc, dmin, dmax, width = 0.04, 0.9, 0.95, 0.001
        b, kk = 2.0 / (dmax * tc), 1.0 / (dmax * dmax * tc * tc)
        A = [[si * sj * minv[ki][kj] for (kj, sj, _) in act] for (ki, si, _) in act]
        rhs = []
        for i, (k, sg, dist) in enumerate(act):
            xx = min(1.0, abs(dist) / width)
            y = 1.0 if xx >= 1.0 else (xx * xx / 0.5 if xx <= 0.5 else 1.0 - (1.0 - xx) ** 2 / 0.5)
            imp = min(0.9999, max(1e-4, dmin + y * (dmax - dmin)))
            A[i][i] += max(1e-15, (1.0 - imp) / imp * self.invweight0[k])
            rhs.append(-b * sg * qd[k] - kk * imp * dist - sg * qdd[k])
        f = [0.0] * len(act)
        for _ in range(1 if len(act) == 1 else 100):
            for i in range(len(act)):
                r = rhs[i] - sum(A[i][j] * f[j] for j in range(len(act)) if j != i)
                f[i] = max(0.0, r / A[i][i])
        for i, (k, sg, _) in enumerate(act):
            qdd[0] += minv[0][k] * sg * f[i]
            qdd[1] += minv[1][k] * sg * f[i]
        return qdd[0], qdd[1]

    def step(self, s, a):
        u = np.clip(a.astype(np.float64), -3.0, 3.0)
        x, th, xd, thd = s[:, 0].copy(), s[:, 1].copy(), s[:, 2].copy(), s[:, 3].copy()
        h = 0.02

        def f(x_, th_, xd_, thd_):
            ax, at = self._acc(x_, th_, xd_, thd_, u)
            return xd_, thd_, ax, at

        for _ in range(2):
            k1 = f(x, th, xd, thd)
            k2 = f(x + 0.5 * h * k1[0], th + 0.5 * h * k1[1], xd + 0.5 * h * k1[2], thd + 0.5 * h * k1[3])
            k3 = f(x + 0.5 * h * k2[0], th + 0.5 * h * k2[1], xd + 0.5 * h * k2[2], thd + 0.5 * h * k2[3])
            k4 = f(x + h * k3[0], th + h * k3[1], xd + h * k3[2], thd + h * k3[3])
            x = x + h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
            th = th + h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
            xd = xd + h / 6 * (k1[2] + 2 * k2[2] + 2 * k3[2] + k4[2])
            thd = thd + h / 6 * (k1[3] + 2 * k2[3] + 2 * k3[3] + k4[3])
        obs = np.stack([x, th, xd, thd], 1)
        done = ~np.isfinite(obs).all(1) | (np.abs(th) > 0.2)
        return obs, done
