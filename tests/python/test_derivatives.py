"""Exact derivatives (forward-mode dual numbers in esg-core): ``Robot.jacobian_derivatives``,
``Robot.mass_matrix_derivatives`` and ``Robot.forward_dynamics_derivatives`` on the Panda of
example-robot-data (fingers locked, as in test_pinocchio.py) and the planar 3R robot.

References, none of them computed by esg's derivative code:

- central finite differences of esg's own f64 functions (``jacobian``, ``mass_matrix``, and
  q̈ = M⁻¹ (τ − C q̇) solved by numpy from ``mass_matrix`` and ``coriolis``), entrywise against the
  sixth-order seven-point stencil (h = 2e-3) and normwise against the second-order one with h = 1e-6,
  both to 1e-6 relative, as the Rust tests (crates/esg-core/tests/dual_derivatives.rs, whose docs
  explain the tolerances): entrywise |dual − fd| ≤ 1e-6 · max(|dual|, |fd|, 1e-2 · s), s the largest
  |entry| of the derivative;
- finite differences of Pinocchio's ``crba`` for ∂M/∂q;
- Pinocchio's analytic derivatives: ``computeABADerivatives`` (∂q̈/∂q, ∂q̈/∂v, M⁻¹),
  ``computeRNEADerivatives`` at v = 0 (∂τ/∂q = Σ_j ∂M/∂q · a_j) and
  ``getFrameJacobianTimeVariation`` (dJ/dt = Σ_k ∂J/∂q_k q̇_k), all with zero gravity, to 1e-9
  relative to the largest entry (measured agreement about 1e-15…1e-12).

States have realistic accelerations: τ = M(q) a + C(q, q̇) q̇ (Pinocchio's ``rnea``) with
a ∈ [−5, 5]ⁿ rad/s².
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import esg
from conftest import PANDA, random_configurations

CONFIGURATIONS = 10
REL = 1e-6
FLOOR = 1e-2
H = 1e-6
H7 = 2e-3
PIN_TOL = 1e-9


@pytest.fixture(scope="module")
def panda():
    robot = esg.Robot.from_urdf(PANDA.path, tcp=PANDA.tcp)
    model = pin.buildModelFromUrdf(str(PANDA.path))
    locked = [model.getJointId(name) for name in PANDA.off_chain_joints]
    model = pin.buildReducedModel(model, locked, pin.neutral(model))
    model.gravity.linear[:] = 0.0
    assert robot.joint_names == [model.names[i] for i in range(1, model.njoints)]
    return robot, model


def states(robot, model, rng, count=CONFIGURATIONS):
    """(q, qd, tau) with tau = rnea(q, qd, a) for a random a in [-5, 5]^n (zero gravity)."""
    data = model.createData()
    for q in random_configurations(robot, count, rng):
        qd = rng.uniform(-2.0, 2.0, robot.dof)
        a = rng.uniform(-5.0, 5.0, robot.dof)
        yield q, qd, pin.rnea(model, data, q, qd, a)


# --- finite differences ----------------------------------------------------------------------------


def shifted(x, steps):
    """(n, len(steps), n) inputs: x + steps[j] e_k for each k and j (one batched call evaluates all)."""
    n = x.size
    return x[None, None, :] + np.asarray(steps)[None, :, None] * np.eye(n)[:, None, :]


def central(f, x, h=H):
    """[k] = (f(x + h e_k) − f(x − h e_k)) / 2h, f evaluated on a batch of inputs."""
    n = x.size
    values = f(shifted(x, [h, -h]).reshape(2 * n, n)).reshape(n, 2, *np.shape(f(x[None]))[1:])
    return (values[:, 0] - values[:, 1]) / (2 * h)


def seven_point(f, x, h=H7):
    """[k] = (45 (f₊₁ − f₋₁) − 9 (f₊₂ − f₋₂) + (f₊₃ − f₋₃)) / 60h, f_j = f(x + j h e_k)."""
    n = x.size
    steps = h * np.array([1, -1, 2, -2, 3, -3])
    v = f(shifted(x, steps).reshape(6 * n, n)).reshape(n, 6, *np.shape(f(x[None]))[1:])
    return (45 * (v[:, 0] - v[:, 1]) - 9 * (v[:, 2] - v[:, 3]) + (v[:, 4] - v[:, 5])) / (60 * h)


def worst_relative(dual, fd, floor):
    dual, fd = np.asarray(dual), np.asarray(fd)
    assert dual.shape == fd.shape
    scale = float(np.abs(dual).max())
    denominator = np.maximum(np.maximum(np.abs(dual), np.abs(fd)), floor * scale)
    return float((np.abs(dual - fd) / denominator).max())


def assert_matches_finite_differences(dual, f, x, what):
    """Entrywise vs the seven-point stencil, normwise vs h = 1e-6 central differences. `dual` has the
    derivative along x_k in its first axis."""
    entrywise = worst_relative(dual, seven_point(f, x), FLOOR)
    normwise = worst_relative(dual, central(f, x), 1.0)
    assert entrywise <= REL, f"{what}: {entrywise:.3e} entrywise from seven-point differences"
    assert normwise <= REL, f"{what}: {normwise:.3e} normwise from h = 1e-6 central differences"
    return entrywise, normwise


def accelerations(robot, q, qd, tau):
    """q̈ = M⁻¹ (τ − C q̇) for batches of q (rows), from esg's f64 mass_matrix and coriolis."""
    q = np.atleast_2d(q)
    qd = np.broadcast_to(qd, q.shape)
    tau = np.broadcast_to(tau, q.shape)
    rhs = tau - robot.coriolis(q, np.ascontiguousarray(qd))
    return np.linalg.solve(robot.mass_matrix(q), rhs[..., None])[..., 0]


# --- against finite differences of esg's f64 functions ------------------------------------------------


def test_panda_derivatives_match_finite_differences(panda, rng):
    robot, model = panda
    worst = np.zeros((5, 2))
    for q, qd, tau in states(robot, model, rng):
        dj = robot.jacobian_derivatives(q)
        dm = robot.mass_matrix_derivatives(q)
        fd = robot.forward_dynamics_derivatives(q, qd, tau)
        np.testing.assert_allclose(fd["qdd"], accelerations(robot, q, qd, tau)[0], rtol=1e-10, atol=1e-10)
        checks = [
            (dj, robot.jacobian, q, "∂J/∂q"),
            (dm, robot.mass_matrix, q, "∂M/∂q"),
            # fd["d_q"][i, k] = ∂q̈_i/∂q_k: the derivative along x_k is column k.
            (fd["d_q"].T, lambda x: accelerations(robot, x, qd, tau), q, "∂q̈/∂q"),
            (fd["d_qd"].T, lambda x: accelerations(robot, np.broadcast_to(q, x.shape), x, tau), qd, "∂q̈/∂q̇"),
            (fd["d_tau"].T, lambda x: accelerations(robot, np.broadcast_to(q, x.shape), qd, x), tau, "∂q̈/∂τ"),
        ]
        for i, (dual, f, x, what) in enumerate(checks):
            worst[i] = np.maximum(worst[i], assert_matches_finite_differences(dual, f, x, f"{what} at q={q}"))
        np.testing.assert_allclose(fd["d_tau"], np.linalg.inv(robot.mass_matrix(q)), rtol=0, atol=1e-10 * np.abs(fd["d_tau"]).max())
    print("Panda, worst relative deviation (entrywise seven-point, normwise h = 1e-6):", worst.tolist())


def test_planar3r_derivatives_match_finite_differences(planar3r, rng):
    for _ in range(CONFIGURATIONS):
        q, qd, a = rng.uniform(-3, 3, 3), rng.uniform(-2, 2, 3), rng.uniform(-5, 5, 3)
        tau = planar3r.mass_matrix(q) @ a + planar3r.coriolis(q, qd)
        assert_matches_finite_differences(planar3r.jacobian_derivatives(q), planar3r.jacobian, q, "∂J/∂q")
        assert_matches_finite_differences(planar3r.mass_matrix_derivatives(q), planar3r.mass_matrix, q, "∂M/∂q")
        fd = planar3r.forward_dynamics_derivatives(q, qd, tau)
        assert_matches_finite_differences(fd["d_q"].T, lambda x: accelerations(planar3r, x, qd, tau), q, "∂q̈/∂q")
        qs = lambda x: np.broadcast_to(q, x.shape)  # noqa: E731
        assert_matches_finite_differences(fd["d_qd"].T, lambda x: accelerations(planar3r, qs(x), x, tau), qd, "∂q̈/∂q̇")


# --- against Pinocchio ------------------------------------------------------------------------------


def assert_close_to_pinocchio(actual, expected, what):
    scale = max(1.0, float(np.abs(expected).max()))
    err = float(np.abs(np.asarray(actual) - expected).max())
    assert err <= PIN_TOL * scale, f"{what}: max deviation {err:.3e} from Pinocchio (scale {scale:.3g})"


def test_mass_matrix_derivatives_match_finite_differences_of_crba(panda, rng):
    robot, model = panda
    data = model.createData()

    def crba(qs):
        out = []
        for q in np.atleast_2d(qs):
            m = pin.crba(model, data, q)
            out.append(np.triu(m) + np.triu(m, 1).T)  # symmetric in any pin version
        return np.array(out)

    for q in random_configurations(robot, CONFIGURATIONS, rng):
        assert_matches_finite_differences(robot.mass_matrix_derivatives(q), crba, q, f"∂M/∂q vs crba at q={q}")


def test_mass_matrix_derivatives_match_pinocchio_rnea_derivatives(panda, rng):
    """At v = 0 (zero gravity), τ = M(q) a, so ∂τ/∂q_k = ∂M/∂q_k a: Pinocchio's analytic
    computeRNEADerivatives against Σ_j ∂M_ij/∂q_k a_j."""
    robot, model = panda
    data = model.createData()
    for q in random_configurations(robot, CONFIGURATIONS, rng):
        a = rng.uniform(-5.0, 5.0, robot.dof)
        dtau_dq = pin.computeRNEADerivatives(model, data, q, np.zeros(model.nv), a)[0]
        expected = np.einsum("kij,j->ik", robot.mass_matrix_derivatives(q), a)
        assert_close_to_pinocchio(expected, dtau_dq, f"(∂M/∂q) a vs dtau_dq at q={q}")


def test_jacobian_derivatives_match_pinocchio_time_variation(panda, rng):
    """dJ/dt = Σ_k ∂J/∂q_k q̇_k against Pinocchio's getFrameJacobianTimeVariation of the TCP frame
    (LOCAL_WORLD_ALIGNED, the frame of esg's J)."""
    robot, model = panda
    data = model.createData()
    fid = model.getFrameId(PANDA.tcp)
    for q in random_configurations(robot, CONFIGURATIONS, rng):
        qd = rng.uniform(-2.0, 2.0, robot.dof)
        pin.computeJointJacobiansTimeVariation(model, data, q, qd)
        pin.updateFramePlacements(model, data)
        expected = pin.getFrameJacobianTimeVariation(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
        actual = np.einsum("krc,k->rc", robot.jacobian_derivatives(q), qd)
        assert_close_to_pinocchio(actual, expected, f"dJ/dt at q={q}, qd={qd}")


def test_forward_dynamics_derivatives_match_pinocchio_aba_derivatives(panda, rng):
    robot, model = panda
    data = model.createData()
    for q, qd, tau in states(robot, model, rng):
        result = pin.computeABADerivatives(model, data, q, qd, tau)
        ddq_dq, ddq_dv, minv = result if isinstance(result, tuple) else (data.ddq_dq, data.ddq_dv, data.Minv)
        minv = np.triu(minv) + np.triu(minv, 1).T  # pin fills the upper triangle only
        fd = robot.forward_dynamics_derivatives(q, qd, tau)
        assert_close_to_pinocchio(fd["qdd"], pin.aba(model, data, q, qd, tau), f"q̈ at q={q}")
        assert_close_to_pinocchio(fd["d_q"], ddq_dq, f"∂q̈/∂q at q={q}, qd={qd}")
        assert_close_to_pinocchio(fd["d_qd"], ddq_dv, f"∂q̈/∂q̇ at q={q}, qd={qd}")
        assert_close_to_pinocchio(fd["d_tau"], minv, f"∂q̈/∂τ at q={q}")


# --- shapes, batches, errors -------------------------------------------------------------------------


def test_shapes_and_batches_equal_single_calls(panda, rng):
    robot, model = panda
    n = robot.dof
    qs = random_configurations(robot, 4, rng)
    qds = rng.uniform(-2.0, 2.0, qs.shape)
    taus = rng.uniform(-5.0, 5.0, qs.shape)
    dj, dm = robot.jacobian_derivatives(qs), robot.mass_matrix_derivatives(qs)
    fd = robot.forward_dynamics_derivatives(qs, qds, taus)
    assert dj.shape == (4, n, 6, n) and dm.shape == (4, n, n, n)
    assert sorted(fd) == ["d_q", "d_qd", "d_tau", "qdd"]
    assert fd["qdd"].shape == (4, n) and all(fd[k].shape == (4, n, n) for k in ("d_q", "d_qd", "d_tau"))
    for array in [dj, dm, *fd.values()]:
        assert array.dtype == np.float64 and array.flags.c_contiguous
    for k, q in enumerate(qs):
        np.testing.assert_array_equal(dj[k], robot.jacobian_derivatives(q))
        np.testing.assert_array_equal(dm[k], robot.mass_matrix_derivatives(q))
        single = robot.forward_dynamics_derivatives(q, qds[k], taus[k])
        for name, value in single.items():
            np.testing.assert_array_equal(fd[name][k], value, err_msg=name)
    # ∂M/∂q_k is symmetric; lists are accepted like arrays.
    np.testing.assert_allclose(dm, np.swapaxes(dm, -1, -2), rtol=0, atol=1e-13 * np.abs(dm).max())
    np.testing.assert_array_equal(robot.jacobian_derivatives(list(qs[0])), dj[0])


def test_one_joint_robot_keeps_matrix_shapes():
    urdf = """<robot name="one"><link name="base"/>
      <joint name="j" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
        <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
      <link name="arm"><inertial><origin xyz="0.5 0 0"/><mass value="2"/>
        <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link></robot>"""
    robot = esg.Robot.from_urdf_string(urdf)
    fd = robot.forward_dynamics_derivatives([0.3], [1.0], [0.5])
    assert fd["qdd"].shape == (1,) and fd["d_q"].shape == (1, 1) and fd["d_tau"].shape == (1, 1)
    # M = 0.01 + 2·0.5², constant: ∂q̈/∂q = 0 (no Coriolis with one joint), ∂q̈/∂τ = 1/M.
    np.testing.assert_allclose(fd["d_tau"], [[1.0 / 0.51]], rtol=1e-14)
    np.testing.assert_array_equal(fd["d_q"], [[0.0]])
    assert robot.jacobian_derivatives([0.3]).shape == (1, 6, 1)
    assert robot.mass_matrix_derivatives([0.3]).shape == (1, 1, 1)


def test_bad_inputs(panda):
    robot, _ = panda
    n = robot.dof
    ok = np.full(n, 0.1)
    with pytest.raises(ValueError, match="expected 7 values, got 6"):
        robot.jacobian_derivatives(np.zeros(6))
    with pytest.raises(ValueError, match="expected 7 values, got 6"):
        robot.mass_matrix_derivatives(np.zeros((2, 6)))
    with pytest.raises(ValueError, match="joint torques tau: expected 7 values, got 6"):
        robot.forward_dynamics_derivatives(ok, ok, np.zeros(6))
    with pytest.raises(ValueError, match="q and qd must have the same shape"):
        robot.forward_dynamics_derivatives(ok, np.zeros((2, n)), ok)
    with pytest.raises(ValueError, match="q and tau must have the same shape"):
        robot.forward_dynamics_derivatives(np.zeros((3, n)), np.zeros((3, n)), np.zeros((2, n)))
    with pytest.raises(TypeError):
        robot.jacobian_derivatives("not numbers")
    with pytest.raises(esg.EsgError, match="must be finite"):
        robot.jacobian_derivatives(np.full(n, np.nan))
    with pytest.raises(esg.EsgError, match="joint velocity must be finite"):
        robot.forward_dynamics_derivatives(ok, np.full(n, np.inf), ok)
    bad = np.zeros((3, n))
    bad[2, 4] = np.nan
    with pytest.raises(esg.EsgError, match=r"joint torque must be finite, got NaN \(row 2\)"):
        robot.forward_dynamics_derivatives(np.zeros((3, n)), np.zeros((3, n)), bad)
    with pytest.raises(esg.EsgError, match=r"forward_dynamics_derivatives: the result is not finite"):
        robot.forward_dynamics_derivatives(ok, np.full(n, 1e200), ok)


def test_singular_mass_matrix_is_an_esg_error():
    urdf = """<robot name="massless"><link name="base"/>
      <joint name="j1" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/>
        <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
      <link name="a"><inertial><origin xyz="0.5 0 0"/><mass value="2"/>
        <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
      <joint name="j2" type="revolute"><parent link="a"/><child link="b"/><origin xyz="1 0 0"/><axis xyz="0 0 1"/>
        <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
      <link name="b"/></robot>"""
    robot = esg.Robot.from_urdf_string(urdf)
    with pytest.raises(esg.EsgError, match="not positive definite"):
        robot.forward_dynamics_derivatives([0.1, 0.2], [0.0, 0.0], [1.0, 1.0])
    # ∂J/∂q and ∂M/∂q need no factorization.
    assert robot.mass_matrix_derivatives([0.1, 0.2]).shape == (2, 2, 2)
