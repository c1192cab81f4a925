"""``esg.path_speed_limits`` on the Panda (example-robot-data): a straight TCP line computed here by a
damped pseudo-inverse walk with Pinocchio's kinematics (independent of esg), then: the tangent esg
finds is the line's direction to 1e-6, every speed equals ``esg.max_speed`` along that direction at
that waypoint, repeated rows are "stationary" with NaN speeds, and a bad row names its index."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import esg
from conftest import PANDA
from test_pinocchio import pinocchio_model


def straight_line(model: pin.Model, q0: np.ndarray, direction: np.ndarray, step: float, count: int) -> np.ndarray:
    data = model.createData()
    frame = model.getFrameId(PANDA.tcp)

    def position(q):
        pin.framesForwardKinematics(model, data, q)
        return data.oMf[frame].translation.copy()

    p0 = position(q0)
    q = q0.copy()
    path = []
    for k in range(count):
        target = p0 + direction * step * k
        for _ in range(50):
            error = target - position(q)
            if np.linalg.norm(error) < 1e-13:
                break
            pin.computeJointJacobians(model, data, q)
            j_v = pin.getFrameJacobian(model, data, frame, pin.LOCAL_WORLD_ALIGNED)[:3]
            q = q + np.linalg.pinv(j_v, rcond=1e-12) @ error
        assert np.linalg.norm(target - position(q)) < 1e-12
        path.append(q.copy())
    return np.array(path)


@pytest.fixture(scope="module")
def panda():
    return esg.Robot.from_urdf(PANDA.path, tcp=PANDA.tcp), pinocchio_model(PANDA)


def test_straight_line_tangent_and_speeds(panda):
    robot, model = panda
    direction = np.array([0.2, -0.6, 0.3])
    direction /= np.linalg.norm(direction)
    path = straight_line(model, np.array([0.1, -0.4, 0.2, -2.0, 0.1, 1.8, 0.6]), direction, 0.005, 10)
    result = esg.path_speed_limits(robot, path, hypothesis="tmp,h2c", sense="both", stiffness=500.0, phi_max=np.radians(8))
    assert result["status"] == ["ok"] * len(path)
    np.testing.assert_allclose(result["tangent"], np.tile(direction, (len(path), 1)), atol=1e-6)
    for k, q in enumerate(path):
        for sense in ("weak", "strong"):
            for h in ("tmp", "h2c"):
                expected = esg.max_speed(robot, q, direction[None, :], hypothesis=h, sense=sense, stiffness=500.0, phi_max=np.radians(8))
                assert result["speeds"][sense][h][k] == pytest.approx(expected[0], rel=1e-9)


def test_stationary_rows_and_bad_rows(panda):
    robot, _ = panda
    q = np.array([0.1, -0.4, 0.2, -2.0, 0.1, 1.8, 0.6])
    moved = q + np.array([0.0, 0.01, 0, 0, 0, 0, 0])
    result = esg.path_speed_limits(robot, np.array([q, q, q, moved]), hypothesis="tmp", sense="weak")
    assert result["status"][0].startswith("stationary")
    assert np.isnan(result["tangent"][0]).all() and np.isnan(result["speeds"]["weak"]["tmp"][0])
    assert result["status"][2:] == ["ok", "ok"]
    bad = np.array([q, q, moved])
    bad[1, 3] = np.nan
    with pytest.raises(esg.EsgError, match="path row 1"):
        esg.path_speed_limits(robot, bad, hypothesis="tmp", sense="weak")
    with pytest.raises(ValueError):
        esg.path_speed_limits(robot, q, hypothesis="tmp")
