"""esg's kinematics and dynamics against Pinocchio on real robots of example-robot-data.

The URDF files are loaded unchanged (package:// meshes, transmissions, gazebo tags, mimic joints,
safety controllers, dynamics tags). Reference values come from Pinocchio only:
fk ↔ ``data.oMf[tcp]``, jacobian ↔ ``computeFrameJacobian(..., LOCAL_WORLD_ALIGNED)``,
mass_matrix ↔ ``crba``, coriolis ↔ ``rnea`` with zero gravity and zero acceleration.
Joints off the base–TCP chain (the Panda's fingers) are locked at zero in Pinocchio, as esg freezes them.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import esg
from conftest import PANDA, REAL_ROBOTS, RealRobot, random_configurations

CONFIGURATIONS = 50
TOL = 1e-9


def pinocchio_model(spec: RealRobot) -> pin.Model:
    model = pin.buildModelFromUrdf(str(spec.path))
    if spec.off_chain_joints:
        locked = [model.getJointId(name) for name in spec.off_chain_joints]
        model = pin.buildReducedModel(model, locked, pin.neutral(model))
    model.gravity.linear[:] = 0.0
    return model


@pytest.fixture(scope="module", params=REAL_ROBOTS, ids=lambda s: s.name)
def pair(request):
    spec: RealRobot = request.param
    robot = esg.Robot.from_urdf(spec.path, tcp=spec.tcp)
    model = pinocchio_model(spec)
    assert model.existFrame(spec.tcp)
    return spec, robot, model


def assert_close(actual, expected, what):
    expected = np.asarray(expected)
    scale = max(1.0, float(np.abs(expected).max()))
    err = float(np.abs(np.asarray(actual) - expected).max())
    assert err <= TOL * scale, f"{what}: max deviation {err:.3e} from Pinocchio (scale {scale:.3g})"


def test_urdf_is_loaded_unchanged(pair):
    spec, robot, model = pair
    text = spec.path.read_text()
    # The files carry what dynamics does not need; loading must ignore it.
    assert "package://" in text or "<transmission" in text or "<gazebo" in text or spec.name.startswith("double")
    assert robot.tcp_link == spec.tcp
    assert robot.dof == model.nv == model.nq  # no continuous joints: pin's q is the angle vector
    assert robot.joint_names == [model.names[i] for i in range(1, model.njoints)]


def test_fk_matches_pinocchio(pair, rng):
    spec, robot, model = pair
    data = model.createData()
    fid = model.getFrameId(spec.tcp)
    for q in random_configurations(robot, CONFIGURATIONS, rng):
        pin.framesForwardKinematics(model, data, q)
        assert_close(robot.fk(q), data.oMf[fid].homogeneous, f"fk at q={q}")


def test_jacobian_matches_pinocchio(pair, rng):
    spec, robot, model = pair
    data = model.createData()
    fid = model.getFrameId(spec.tcp)
    for q in random_configurations(robot, CONFIGURATIONS, rng):
        expected = pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL_WORLD_ALIGNED)
        assert_close(robot.jacobian(q), expected, f"jacobian at q={q}")


def test_mass_matrix_matches_crba(pair, rng):
    spec, robot, model = pair
    data = model.createData()
    for q in random_configurations(robot, CONFIGURATIONS, rng):
        expected = pin.crba(model, data, q)
        expected = np.triu(expected) + np.triu(expected, 1).T  # symmetric in any pin version
        assert_close(robot.mass_matrix(q), expected, f"mass matrix at q={q}")


def test_coriolis_matches_rnea(pair, rng):
    spec, robot, model = pair
    data = model.createData()
    zeros = np.zeros(model.nv)
    for q in random_configurations(robot, CONFIGURATIONS, rng):
        qd = rng.uniform(-2.0, 2.0, robot.dof)
        expected = pin.rnea(model, data, q, qd, zeros)
        assert_close(robot.coriolis(q, qd), expected, f"coriolis at q={q}, qd={qd}")


def test_batched_forms_equal_per_call_forms(pair, rng):
    spec, robot, model = pair
    qs = random_configurations(robot, CONFIGURATIONS, rng)
    qds = rng.uniform(-2.0, 2.0, qs.shape)
    n = robot.dof
    batched = {
        "fk": (robot.fk(qs), (4, 4)),
        "jacobian": (robot.jacobian(qs), (6, n)),
        "mass_matrix": (robot.mass_matrix(qs), (n, n)),
        "coriolis": (robot.coriolis(qs, qds), (n,)),
    }
    for name, (stack, shape) in batched.items():
        assert stack.shape == (CONFIGURATIONS, *shape), name
        assert stack.dtype == np.float64 and stack.flags.c_contiguous
        for k, q in enumerate(qs):
            single = robot.coriolis(q, qds[k]) if name == "coriolis" else getattr(robot, name)(q)
            np.testing.assert_array_equal(stack[k], single, err_msg=f"{name}, row {k}")


def test_batched_mass_matrix_matches_crba(pair, rng):
    spec, robot, model = pair
    data = model.createData()
    qs = random_configurations(robot, CONFIGURATIONS, rng)
    stack = robot.mass_matrix(qs)
    for q, m in zip(qs, stack):
        expected = pin.crba(model, data, q)
        assert_close(m, np.triu(expected) + np.triu(expected, 1).T, "batched mass matrix")


def test_tcp_offset_point_matches_pinocchio_frame_plus_offset(rng):
    """With a TCP offset p (TCP link frame), the TCP point is oMf·p and its Jacobian
    J_v − [R p]× J_ω (the velocity of a point rigidly attached to the frame)."""
    offset = np.array([0.01, -0.02, 0.1])
    robot = esg.Robot.from_urdf(PANDA.path, tcp=PANDA.tcp, tcp_offset=offset)
    np.testing.assert_array_equal(robot.tcp_offset, offset)
    model = pinocchio_model(PANDA)
    data = model.createData()
    fid = model.getFrameId(PANDA.tcp)
    for q in random_configurations(robot, 20, rng):
        pin.framesForwardKinematics(model, data, q)
        frame = data.oMf[fid]
        expected_pose = frame.homogeneous.copy()
        expected_pose[:3, 3] = frame.rotation @ offset + frame.translation
        assert_close(robot.fk(q), expected_pose, "fk with TCP offset")
        j = pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL_WORLD_ALIGNED)
        r = frame.rotation @ offset
        skew = np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])
        expected_j = j.copy()
        expected_j[:3] = j[:3] - skew @ j[3:]
        assert_close(robot.jacobian(q), expected_j, "jacobian with TCP offset")


def test_base_link_in_the_middle_of_the_chain(rng):
    """base='panda_link3': the chain is joints 4..7, poses and Jacobian in the panda_link3 frame."""
    robot = esg.Robot.from_urdf(PANDA.path, tcp=PANDA.tcp, base="panda_link3")
    assert robot.joint_names == [f"panda_joint{i}" for i in range(4, 8)]
    model = pinocchio_model(PANDA)
    data = model.createData()
    tcp, base = model.getFrameId(PANDA.tcp), model.getFrameId("panda_link3")
    full = esg.Robot.from_urdf(PANDA.path, tcp=PANDA.tcp)
    for q_full in random_configurations(full, 20, rng):
        q = q_full[3:]
        pin.framesForwardKinematics(model, data, q_full)
        base_pose = data.oMf[base]
        assert_close(robot.fk(q), (base_pose.inverse() * data.oMf[tcp]).homogeneous, "fk from panda_link3")
        j = pin.computeFrameJacobian(model, data, q_full, tcp, pin.LOCAL_WORLD_ALIGNED)[:, 3:]
        rt = base_pose.rotation.T
        expected = np.vstack([rt @ j[:3], rt @ j[3:]])
        assert_close(robot.jacobian(q), expected, "jacobian in the panda_link3 frame")
        m = pin.crba(model, data, q_full)
        m = np.triu(m) + np.triu(m, 1).T
        # Joints 4..7 see the same inertia below them whatever joints 1..3 do.
        assert_close(robot.mass_matrix(q), m[3:, 3:], "mass matrix of joints 4..7")
