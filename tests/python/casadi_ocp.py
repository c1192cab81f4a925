"""A peer of esg verify for the tests and the benchmark: the optimal-control problem of DESIGN.md §3
(paper 000 Sec. IV) transcribed by CasADi and solved by IPOPT (exact Hessians, MUMPS) — an algorithm
that shares nothing with esg's but the URDF.

The model is built here from the URDF: forward kinematics of the serial chain in CasADi's symbols,
M(q) = Σ m J_cᵀ J_c + J_ωᵀ R I Rᵀ J_ω from the kinetic energy, C(q, q̇) q̇ = ∂(M q̇)/∂q q̇ −
½ ∂(q̇ᵀ M q̇)/∂q by CasADi's algorithmic differentiation, and the inverse dynamics by a Newton-Euler
recursion in world coordinates. The transcription is Legendre collocation of degree 3 on `collocation`
sub-intervals per control interval, the controls piecewise constant on esg's N intervals, the
deflection bound at every collocation point — not esg's RK4 multiple shooting with SQP, so the two
optima agree only to the transcriptions' difference.

State x = (θ, q, q̇), control w = θ̇, free final time; M(q) q̈ + C(q, q̇) q̇ = K (θ − q); start at rest
in equilibrium at q_d, end at q_d with E q̇(t_f) = 0 (E: an orthonormal basis of the rows of J_v
orthogonal to u, and in the strong sense J_ω, as esg), uᵀ J_v q̇(t_f) ≥ 0; |θ − q| ≤ φmax,
|w| ≤ θ̇max; minimize −uᵀ J_v q̇(t_f) + ε t_f + Σ_k ½ R |w_k|² t_f / N.
"""

from __future__ import annotations

import time
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import casadi as ca
import numpy as np


@dataclass
class OcpOptions:
    """The problem's constants, with esg verify's defaults."""

    stiffness: float = 500.0
    phi_max: float = np.radians(8.0)
    regularization: float = 0.1
    time_weight: float = 1e-3
    max_time: float = 3.0
    intervals: int = 40
    collocation: int = 2
    ipopt_max_iter: int = 1000
    mu_strategy: str = "monotone"


# --- the peer's model: the URDF's serial chain in CasADi symbols ----------------------------------------


def _floats(text: str | None, count: int = 3) -> np.ndarray:
    return np.array([float(v) for v in text.split()]) if text else np.zeros(count)


def _rpy(rpy: np.ndarray) -> np.ndarray:
    """URDF's fixed-axis roll-pitch-yaw: R = R_z(yaw) R_y(pitch) R_x(roll)."""
    r, p, y = rpy
    rx = np.array([[1, 0, 0], [0, np.cos(r), -np.sin(r)], [0, np.sin(r), np.cos(r)]])
    ry = np.array([[np.cos(p), 0, np.sin(p)], [0, 1, 0], [-np.sin(p), 0, np.cos(p)]])
    rz = np.array([[np.cos(y), -np.sin(y), 0], [np.sin(y), np.cos(y), 0], [0, 0, 1]])
    return rz @ ry @ rx


def _axis_rotation(axis: np.ndarray, angle: ca.SX) -> ca.SX:
    """Rodrigues' formula, R = I + sin a [k]× + (1 − cos a) [k]×², for a unit axis k."""
    k = axis / np.linalg.norm(axis)
    kx = ca.DM([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return ca.DM.eye(3) + ca.sin(angle) * kx + (1 - ca.cos(angle)) * (kx @ kx)


class ChainModel:
    """M(q), C(q, q̇) q̇, the inverse dynamics and the TCP Jacobians of a URDF serial chain of revolute
    joints, in CasADi. M(q) and C(q, q̇) q̇ come from the kinetic energy (Lagrange); the inverse dynamics
    τ = M(q) q̈ + C(q, q̇) q̇ from a Newton-Euler recursion in world coordinates (the transcription's,
    far fewer operations); both are checked against esg."""

    def __init__(self, urdf: Path, tcp: str):
        root = ET.parse(urdf).getroot()
        links = {link.get("name"): link for link in root.findall("link")}
        joints = {j.find("child").get("link"): j for j in root.findall("joint")}
        path = [tcp]
        while path[-1] in joints:
            path.append(joints[path[-1]].find("parent").get("link"))
        path.reverse()  # base ... tcp
        movable = [joints[c] for c in path[1:] if joints[c].get("type") != "fixed"]
        if any(j.get("type") not in ("revolute", "continuous") for j in movable):
            raise ValueError("this peer model handles revolute joints only")
        self.n = len(movable)
        self.velocity_limits = np.array([float(j.find("limit").get("velocity")) for j in movable])
        q, qd = ca.SX.sym("q", self.n), ca.SX.sym("qd", self.n)
        rotation, position, i = ca.DM.eye(3), ca.DM.zeros(3), 0
        axes_world: list[ca.SX] = []
        origins: list[ca.SX] = []  # the world position of every joint's axis
        bodies: list[tuple[int, ca.SX, ca.SX, float, np.ndarray]] = []  # (joint, com, R_com, m, I)
        mass_matrix = ca.SX.zeros(self.n, self.n)
        for child in path[1:]:
            joint = joints[child]
            origin = joint.find("origin")
            xyz = _floats(origin.get("xyz") if origin is not None else None)
            rpy = _floats(origin.get("rpy") if origin is not None else None)
            position = position + rotation @ ca.DM(xyz)
            rotation = rotation @ ca.DM(_rpy(rpy))
            if joint.get("type") != "fixed":
                axis = _floats(joint.find("axis").get("xyz"))
                axes_world.append(rotation @ ca.DM(axis / np.linalg.norm(axis)))
                origins.append(position)
                rotation = rotation @ _axis_rotation(axis, q[i])
                i += 1
            inertial = links[child].find("inertial")
            if inertial is None or float(inertial.find("mass").get("value")) == 0.0:
                continue
            o = inertial.find("origin")
            com = position + rotation @ ca.DM(_floats(o.get("xyz") if o is not None else None))
            r_com = rotation @ ca.DM(_rpy(_floats(o.get("rpy") if o is not None else None)))
            e = inertial.find("inertia")
            inertia = np.array(
                [[float(e.get(a)) for a in row] for row in (("ixx", "ixy", "ixz"), ("ixy", "iyy", "iyz"), ("ixz", "iyz", "izz"))]
            )
            m = float(inertial.find("mass").get("value"))
            j_c = ca.jacobian(com, q)
            j_w = ca.horzcat(*axes_world, ca.SX.zeros(3, self.n - len(axes_world)))
            mass_matrix += m * j_c.T @ j_c + j_w.T @ r_com @ ca.DM(inertia) @ r_com.T @ j_w
            if i > 0:
                bodies.append((i - 1, com, r_com, m, inertia))
        j_v = ca.jacobian(position, q)
        j_w = ca.horzcat(*axes_world)
        coriolis = ca.jacobian(mass_matrix @ qd, q) @ qd - 0.5 * ca.gradient(qd.T @ mass_matrix @ qd, q)
        self.mass_matrix = ca.Function("M", [q], [mass_matrix])
        self.coriolis = ca.Function("Cqd", [q, qd], [coriolis])
        self.jacobian = ca.Function("J", [q], [ca.vertcat(j_v, j_w)])
        self.inverse_dynamics = ca.Function("rnea", [q, qd, qdd := ca.SX.sym("qdd", self.n)], [self._newton_euler(origins, axes_world, bodies, qd, qdd)])

    def difference_from(self, robot, samples: int = 20, seed: int = 3) -> float:
        """max |ΔM|, |Δ(C q̇)|, |Δτ| against an esg.Robot at random states (uniform q in [−π, π])."""
        rng = np.random.default_rng(seed)
        worst = 0.0
        for _ in range(samples):
            q, qd, qdd = rng.uniform(-np.pi, np.pi, self.n), rng.uniform(-2, 2, self.n), rng.uniform(-5, 5, self.n)
            tau = robot.mass_matrix(q) @ qdd + robot.coriolis(q, qd)
            worst = max(
                worst,
                np.abs(np.array(self.mass_matrix(q)) - robot.mass_matrix(q)).max(),
                np.abs(np.array(self.coriolis(q, qd)).ravel() - robot.coriolis(q, qd)).max(),
                np.abs(np.array(self.inverse_dynamics(q, qd, qdd)).ravel() - tau).max(),
            )
        return worst

    def _newton_euler(self, origins, axes, bodies, qd, qdd) -> ca.SX:
        """τ_i = z_iᵀ Σ_{bodies b beyond joint i} ((c_b − p_i) × m_b a_b + I_b ω̇_b + ω_b × I_b ω_b), with
        ω_i = ω_{i−1} + z_i q̇_i, ω̇_i = ω̇_{i−1} + z_i q̈_i + ω_{i−1} × z_i q̇_i, and the accelerations of
        the joint origins p_i and the centres of mass c_b carried along the rigid links (no gravity:
        the verifier's dynamics)."""
        omega, omega_dot, accel = ca.SX.zeros(3), ca.SX.zeros(3), ca.SX.zeros(3)
        frames = []
        previous = ca.DM.zeros(3)
        for i in range(self.n):
            r = origins[i] - previous
            accel = accel + ca.cross(omega_dot, r) + ca.cross(omega, ca.cross(omega, r))
            omega_dot = omega_dot + axes[i] * qdd[i] + ca.cross(omega, axes[i] * qd[i])
            omega = omega + axes[i] * qd[i]
            frames.append((omega, omega_dot, accel))
            previous = origins[i]
        wrenches = []  # (joint, com, force, moment about the com)
        for joint, com, r_com, m, inertia in bodies:
            omega, omega_dot, accel = frames[joint]
            r = com - origins[joint]
            a_com = accel + ca.cross(omega_dot, r) + ca.cross(omega, ca.cross(omega, r))
            inertia_world = r_com @ ca.DM(inertia) @ r_com.T
            wrenches.append((joint, com, m * a_com, inertia_world @ omega_dot + ca.cross(omega, inertia_world @ omega)))
        tau = []
        for i in range(self.n):
            total = ca.SX.zeros(3)
            for joint, com, force, moment in wrenches:
                if joint >= i:
                    total = total + ca.cross(com - origins[i], force) + moment
            tau.append(ca.dot(axes[i], total))
        return ca.vertcat(*tau)


# --- the optimal-control problem, transcribed by Legendre collocation ---------------------------------


def collocation(degree: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Legendre points τ_1..τ_d on (0, 1) with τ_0 = 0, the derivative matrix C (C[r, j] = ℓ_r'(τ_j))
    and the continuity weights D (D[r] = ℓ_r(1)) of the Lagrange basis ℓ_r on τ_0..τ_d."""
    tau = np.append(0.0, ca.collocation_points(degree, "legendre"))
    c = np.zeros((degree + 1, degree + 1))
    d = np.zeros(degree + 1)
    for r in range(degree + 1):
        basis = np.poly1d([1.0])
        for s in range(degree + 1):
            if s != r:
                basis *= np.poly1d([1.0, -tau[s]]) / (tau[r] - tau[s])
        d[r] = basis(1.0)
        derivative = np.polyder(basis)
        for j in range(degree + 1):
            c[r, j] = derivative(tau[j])
    return tau, c, d


class CasadiVerifier:
    """One IPOPT solver per sense, the direction's speed row c and terminal rows E as parameters."""

    def __init__(self, model: ChainModel, q_d: np.ndarray, axes: list[int], args: OcpOptions, sense: str):
        start = time.perf_counter()
        self.model = model
        n, big_n, sub = model.n, args.intervals, args.collocation
        self.n, self.big_n, self.sub, self.sense = n, big_n, sub, sense
        self.q_d = q_d
        k_spring = args.stiffness
        phi, r_weight, eps = args.phi_max, args.regularization, args.time_weight
        w_max = model.velocity_limits
        jac = np.array(model.jacobian(q_d))
        self.j_task = jac[axes, :]
        self.j_omega = jac[3:, :]
        self.rows = len(axes) - 1 + (len(self.row_space(self.j_omega)) if sense == "strong" else 0)
        self.tau, c_mat, d_vec = collocation(3)
        theta, q, qd, w = ca.SX.sym("th", n), ca.SX.sym("q", n), ca.SX.sym("qd", n), ca.SX.sym("w", n)
        # The collocation residual in the implicit form h ẋ = Σ_r C[r, j] x_r, the link rows through
        # the inverse dynamics: h (τ(q, q̇, Σ_r C[r, j] q̇_r / h) − K (θ − q)) = 0 — no symbolic M⁻¹ (whose
        # second derivatives made IPOPT's Hessian 36 ms per evaluation).
        slope, step = ca.SX.sym("slope", 3 * n), ca.SX.sym("h")
        residual = ca.vertcat(
            step * w - slope[:n],
            step * qd - slope[n : 2 * n],
            step * (model.inverse_dynamics(q, qd, slope[2 * n :] / step) - k_spring * (theta - q)),
        )
        f = ca.Function("residual", [ca.vertcat(theta, q, qd), w, slope, step], [residual])

        speed_row = ca.SX.sym("c", n)
        terminal = ca.SX.sym("E", self.rows, n)
        tf = ca.SX.sym("tf")
        h = tf / (big_n * sub)
        x0 = np.concatenate([q_d, q_d, np.zeros(n)])
        z, lbz, ubz, g, lbg, ubg = [tf], [1e-3], [args.max_time], [], [], []
        self.layout: list[tuple[str, int, int]] = []  # (kind, interval, offset) of every state block
        x_prev = ca.DM(x0)
        offset = 1

        def state(kind: str, k: int) -> ca.SX:
            nonlocal offset
            x = ca.SX.sym(f"{kind}{k}", 3 * n)
            z.append(x)
            lbz.extend([-np.inf] * 3 * n)
            ubz.extend([np.inf] * 3 * n)
            self.layout.append((kind, k, offset))
            offset += 3 * n
            g.append(x[:n] - x[n : 2 * n])
            lbg.extend([-phi] * n)
            ubg.extend([phi] * n)
            return x

        self.w_offsets = []
        controls = []
        for k in range(big_n):
            wk = ca.SX.sym(f"w{k}", n)
            z.append(wk)
            controls.append(wk)
            lbz.extend(-w_max)
            ubz.extend(w_max)
            self.w_offsets.append(offset)
            offset += n
            for s in range(sub):
                xc = [state("c", k * sub + s) for _ in range(3)]
                points = [x_prev] + xc
                for j in range(1, 4):
                    g.append(f(xc[j - 1], wk, sum(c_mat[r, j] * points[r] for r in range(4)), h))
                    lbg.extend([0.0] * 3 * n)
                    ubg.extend([0.0] * 3 * n)
                end = sum(d_vec[r] * points[r] for r in range(4))
                x_next = state("x", k * sub + s + 1)
                g.append(x_next - end)
                lbg.extend([0.0] * 3 * n)
                ubg.extend([0.0] * 3 * n)
                x_prev = x_next
        q_end, qd_end = x_prev[n : 2 * n], x_prev[2 * n :]
        g += [q_end - q_d, terminal @ qd_end, ca.dot(speed_row, qd_end)]
        lbg += [0.0] * n + [0.0] * self.rows + [0.0]
        ubg += [0.0] * n + [0.0] * self.rows + [np.inf]
        objective = -ca.dot(speed_row, qd_end) + eps * tf + 0.5 * r_weight * ca.sumsqr(ca.vertcat(*controls)) * tf / big_n
        nlp = {"x": ca.vertcat(*z), "p": ca.vertcat(speed_row, ca.vec(terminal)), "f": objective, "g": ca.vertcat(*g)}
        options = {"ipopt.print_level": 0, "print_time": False, "ipopt.max_iter": args.ipopt_max_iter, "ipopt.tol": 1e-8,
                   "ipopt.mu_strategy": args.mu_strategy, "ipopt.sb": "yes"}
        self.solver = ca.nlpsol("oc", "ipopt", nlp, options)
        # From a near-optimal start (a warm start without multipliers): a small initial barrier and
        # bound push, so that IPOPT's first iterations do not move the active deflection bounds into
        # the interior (with the defaults, μ₀ = 0.1, the speed of esg's optimum fell from 6.2 to 3.6
        # m/s in the first iterations and IPOPT needed hundreds to come back).
        warm = dict(options, **{"ipopt.mu_init": 1e-6, "ipopt.bound_push": 1e-9, "ipopt.bound_frac": 1e-9,
                                "ipopt.slack_bound_push": 1e-9, "ipopt.slack_bound_frac": 1e-9})
        self.warm_solver = ca.nlpsol("oc_warm", "ipopt", nlp, warm)
        self.lbz, self.ubz, self.lbg, self.ubg = np.array(lbz), np.array(ubz), np.array(lbg), np.array(ubg)
        self.size = offset
        self.w_max = w_max
        self.k_spring, self.max_time = k_spring, args.max_time
        self.setup_seconds = time.perf_counter() - start

    @staticmethod
    def row_space(a: np.ndarray) -> np.ndarray:
        """An orthonormal basis of the rows of a: its right singular vectors with σ > 10⁻⁹ σ_max (as esg)."""
        _, singular, vt = np.linalg.svd(a)
        return vt[: int(np.sum(singular > 1e-9 * max(singular.max(), 1e-300)))]

    def parameters(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """c = uᵀ J_v(q_d) and E: an orthonormal basis of the row space of the terminal rows (as esg)."""
        speed_row = u @ self.j_task
        complement = np.linalg.svd(u.reshape(1, -1))[2][1:]
        rows = complement @ self.j_task
        if self.sense == "strong":
            rows = np.vstack([rows, self.j_omega])
        return speed_row, self.row_space(rows)

    def solve(self, u: np.ndarray, guess: np.ndarray, warm: bool = False) -> dict:
        """IPOPT from `guess` for direction u: speed, IPOPT's status, iterations, seconds, t_f.
        warm: the start is near an optimum (a small initial barrier; see __init__)."""
        speed_row, basis = self.parameters(u)
        if basis.shape[0] != self.rows:
            raise ValueError(f"the terminal rows have rank {basis.shape[0]}, the solver was built for {self.rows}")
        p = np.concatenate([speed_row, basis.flatten(order="F")])
        start = time.perf_counter()
        solver = self.warm_solver if warm else self.solver
        out = solver(x0=guess, p=p, lbx=self.lbz, ubx=self.ubz, lbg=self.lbg, ubg=self.ubg)
        wall = time.perf_counter() - start
        stats = solver.stats()
        z = np.array(out["x"]).ravel()
        qd_end = z[self.layout[-1][2] + 2 * self.n : self.layout[-1][2] + 3 * self.n]
        return {
            "speed": float(speed_row @ qd_end),
            "status": stats["return_status"],
            "success": bool(stats["success"]),
            "iterations": int(stats["iter_count"]),
            "seconds": wall,
            "final_time": float(z[0]),
        }

    def guess_from_controls(self, final_time: float, controls: np.ndarray) -> np.ndarray:
        """A start for IPOPT from piecewise-constant controls (N × n, clipped to the motor limits) and
        t_f: the states simulated from rest at q_d interval by interval (scipy's RK45, tight
        tolerances, the explicit ODE q̈ = M⁻¹(K (θ − q) − C q̇)) and read at every collocation and
        sub-interval point, so that the start satisfies the collocation equations up to their
        discretization error."""
        from scipy.integrate import solve_ivp

        n, model = self.n, self.model
        controls = np.clip(np.asarray(controls, dtype=float), -self.w_max, self.w_max)
        tau = self.tau
        h = final_time / (self.big_n * self.sub)
        dt = final_time / self.big_n

        def rhs(_t: float, x: np.ndarray, w: np.ndarray) -> np.ndarray:
            theta, q, qd = x[:n], x[n : 2 * n], x[2 * n :]
            qdd = np.linalg.solve(np.array(model.mass_matrix(q)), self.k_spring * (theta - q) - np.array(model.coriolis(q, qd)).ravel())
            return np.concatenate([w, qd, qdd])

        x = np.concatenate([self.q_d, self.q_d, np.zeros(n)])
        pieces = []
        for k in range(self.big_n):  # the control jumps at the nodes
            piece = solve_ivp(rhs, (k * dt, (k + 1) * dt), x, args=(controls[k],), rtol=1e-10, atol=1e-12, dense_output=True)
            pieces.append(piece.sol)
            x = piece.y[:, -1]

        def at(t: float) -> np.ndarray:
            return pieces[min(int(t / dt + 1e-9), self.big_n - 1)](t)

        z = np.zeros(self.size)
        z[0] = final_time
        collocated = 0
        for kind, index, offset in self.layout:
            if kind == "x":
                t = index * h
            else:
                t = (index + tau[1 + collocated % 3]) * h
                collocated += 1
            z[offset : offset + 3 * n] = at(min(t, final_time))
        for k, offset in enumerate(self.w_offsets):
            z[offset : offset + n] = controls[k]
        return z

    def guess_from_solve(self, solve: dict) -> np.ndarray:
        """A start from one solve of esg.verify: its controls and final time (same control grid)."""
        return self.guess_from_controls(solve["final_time"], np.asarray(solve["trajectory"]["w"]))

    def pumping_guess(self, u: np.ndarray) -> np.ndarray:
        """esg's cold start (DESIGN.md §4, ocp/initial_guess.rs), rebuilt here so that both solvers
        start from the same guess: v = M(q_d)⁻¹ J_vᵀ u scaled to the motor limits, one period of
        w(t) = ½ v cos(2π t / t_f) at the springs' natural frequency along v,
        t_f = 2π √(vᵀMv / vᵀKv)."""
        mass = np.array(self.model.mass_matrix(self.q_d))
        speed_row, _ = self.parameters(u)
        v = np.linalg.solve(mass, speed_row)
        v /= np.max(np.abs(v) / self.w_max)
        tf = float(np.clip(2 * np.pi * np.sqrt(v @ mass @ v / (self.k_spring * v @ v)), 1e-3, self.max_time))
        controls = np.array([0.5 * np.cos(2 * np.pi * (k + 0.5) / self.big_n) * v for k in range(self.big_n)])
        return self.guess_from_controls(tf, controls)
