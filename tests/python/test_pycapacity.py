"""esg's weak-sense rigid velocity polytope (the TMP) against pycapacity's ``velocity_polytope`` on the
same Jacobian and the same joint velocity limits: the same set (each one's vertices satisfy the other's
halfspaces), and the same radial speeds (from pycapacity's H-representation)."""

from __future__ import annotations

import numpy as np
import pycapacity.robot as pycap
import pytest

import esg
from conftest import PANDA, UR5, random_configurations, random_unit_vectors

TOL = 1e-9


@pytest.fixture(scope="module", params=[PANDA, UR5], ids=lambda s: s.name)
def robot(request):
    return esg.Robot.from_urdf(request.param.path, tcp=request.param.tcp)


def pycapacity_polytope(robot: esg.Robot, q: np.ndarray):
    jv = robot.jacobian(q)[:3]
    limits = robot.motor_velocity_limits
    poly = pycap.velocity_polytope(jv, limits, -limits)
    return poly.vertices.T, np.asarray(poly.H), np.asarray(poly.d).ravel()


def radial_from_halfspaces(h: np.ndarray, d: np.ndarray, u: np.ndarray) -> float:
    """max{ s : s u ∈ {x : H x ≤ d} } = min over rows with H_i·u > 0 of d_i / (H_i·u)."""
    hu = h @ u
    positive = hu > 1e-12 * np.abs(h).max()
    return float(np.min(d[positive] / hu[positive]))


def test_same_polytope_as_pycapacity(robot, rng):
    for q in random_configurations(robot, 6, rng):
        ours = esg.velocity_polytope(robot, q, sense="weak", axes="xyz")
        their_vertices, h, d = pycapacity_polytope(robot, q)
        scale = np.abs(d).max()
        assert ours.E.shape == (0, 3), "a 6/7-joint arm's TMP is full-dimensional here"
        # Every esg vertex satisfies pycapacity's halfspaces ...
        assert (h @ ours.vertices.T - d[:, None]).max() <= TOL * scale
        # ... and every pycapacity vertex satisfies esg's.
        assert (ours.A @ their_vertices.T - ours.b[:, None]).max() <= TOL * scale
        # Facets of both are tight at some vertex of the other (no slack facets).
        assert np.allclose((h @ ours.vertices.T).max(axis=1), d, rtol=0, atol=TOL * scale)
        assert np.allclose((ours.A @ their_vertices.T).max(axis=1), ours.b, rtol=0, atol=TOL * scale)


def test_radial_speed_matches_pycapacity(robot, rng):
    for q in random_configurations(robot, 4, rng):
        _, h, d = pycapacity_polytope(robot, q)
        directions = random_unit_vectors(40, 3, rng)
        expected = np.array([radial_from_halfspaces(h, d, u) for u in directions])
        for method in ("geometric", "exact"):
            speeds = esg.max_speed(robot, q, directions, hypothesis="tmp", sense="weak", axes="xyz", method=method)
            tol = TOL if method == "geometric" else 1e-6
            np.testing.assert_allclose(speeds, expected, rtol=tol, err_msg=method)


def test_motor_velocity_override_matches_pycapacity(rng):
    robot = esg.Robot.from_urdf(PANDA.path, tcp=PANDA.tcp)
    limits = np.array([1.0, 0.5, 1.5, 2.0, 0.7, 3.0, 1.1])
    q = random_configurations(robot, 1, rng)[0]
    ours = esg.velocity_polytope(robot, q, motor_velocity=limits)
    poly = pycap.velocity_polytope(robot.jacobian(q)[:3], limits, -limits)
    h, d = np.asarray(poly.H), np.asarray(poly.d).ravel()
    scale = np.abs(d).max()
    assert (h @ ours.vertices.T - d[:, None]).max() <= TOL * scale
    assert (ours.A @ poly.vertices - ours.b[:, None]).max() <= TOL * scale
