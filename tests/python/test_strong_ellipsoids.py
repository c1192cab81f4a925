"""The strong energy ellipsoids (H1a, H1b) of the Panda near its singular configurations, against a
closed form computed here with numpy from Pinocchio's Jacobian and mass matrix (issue 6, reproduction
2: esg's closed form was off by up to ~1e-4 there, because singular values below the rank tolerance
were cut).

Reference: with q̇ = N y, N an orthonormal basis of null(J_ω) (numpy SVD), the strong set is
{ J_v N y : yᵀ (NᵀMN) y ≤ 2V }; with NᵀMN = L Lᵀ and A = J_v N L⁻ᵀ it is √(2V)·A·ball, so
ρ(u) = √(2V) / ‖A⁺u‖. V is H1a's V_ch = ½ θ̇maxᵀ M θ̇max + U (paper 000 eq. (4a)); H1b is the same
ellipsoid with V_f (checked through the homothety ρ_H1b/ρ_H1a = √(V_f/V_ch) with V_f from eq. (4b)).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
import scipy.linalg

import esg
from conftest import PANDA
from test_pinocchio import pinocchio_model

ENERGY = 3.0  # J per joint


def pinocchio_jm(model: pin.Model, q: np.ndarray, tcp: str):
    data = model.createData()
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    j = pin.getFrameJacobian(model, data, model.getFrameId(tcp), pin.LOCAL_WORLD_ALIGNED)
    m = pin.crba(model, data, q)
    m = np.triu(m) + np.triu(m, 1).T
    return j, m


def strong_radial(j: np.ndarray, m: np.ndarray, energy: float, u: np.ndarray) -> float:
    j_v, j_w = j[:3], j[3:]
    _, s, vt = np.linalg.svd(j_w)
    rank = int(np.sum(s > 1e-12 * s[0]))
    n = vt[rank:].T
    l = np.linalg.cholesky(n.T @ m @ n)
    a = j_v @ n @ np.linalg.inv(l).T
    return float(np.sqrt(2.0 * energy) / np.linalg.norm(np.linalg.pinv(a, rcond=1e-14) @ u))


@pytest.fixture(scope="module")
def panda():
    return esg.Robot.from_urdf(PANDA.path, tcp=PANDA.tcp), pinocchio_model(PANDA)


@pytest.mark.parametrize("distance", [1e-3, 1e-5, 1e-7])
def test_strong_h1_near_singular_configurations_match_the_closed_form(panda, distance):
    robot, model = panda
    rng = np.random.default_rng(7)
    theta = robot.motor_velocity_limits
    u_dirs = esg.directions(3, 16)
    # Singular configurations of the Panda: the straight arm (q4 = 0 is outside its limits, so the
    # closest: elbow at its limit) and wrist alignments (q6 = 0, q5 = 0) with random other joints.
    base = np.array([0.0, 0.0, 0.0, -0.0698, 0.0, 0.0, 0.0])
    for _ in range(3):
        q = base + rng.uniform(-distance, distance, size=7)
        q[0] += rng.uniform(-1.0, 1.0)
        j, m = pinocchio_jm(model, q, PANDA.tcp)
        v_ch = 0.5 * theta @ m @ theta + 7 * ENERGY
        sqrt_2m = scipy.linalg.sqrtm(2.0 * m).real
        v_f = v_ch + theta @ sqrt_2m @ np.full(7, np.sqrt(ENERGY))
        h1a = esg.max_speed(robot, q, u_dirs, hypothesis="h1a", sense="strong", energy=ENERGY)
        h1b = esg.max_speed(robot, q, u_dirs, hypothesis="h1b", sense="strong", energy=ENERGY)
        reference = np.array([strong_radial(j, m, v_ch, u) for u in u_dirs])
        size = reference.max()
        np.testing.assert_allclose(h1a, reference, rtol=1e-6, atol=1e-9 * size)
        np.testing.assert_allclose(h1b, reference * np.sqrt(v_f / v_ch), rtol=1e-6, atol=1e-9 * size)
