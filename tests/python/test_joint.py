"""``esg.Joint`` (paper 001's visco-elastic joint) against computations of its own: the undamped closed
forms, the deflection-bounded maximum (22) and the limit-cycle peak (19) by integrating the joint's ODE
with SciPy's adaptive RK45 (independent of esg's exact flow), the single-arc reach time π/(2ω), the set
boundaries against the membership tests, and the error paths."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import esg


def rhs(joint: esg.Joint, u: float):
    """ẋ = [2Dω(u − q̇) + ω²φ, u − q̇] (paper 001 eq. (8))."""
    d, w = joint.damping_ratio, joint.omega

    def f(_t, x):
        return [2 * d * w * (u - x[0]) + w * w * x[1], u - x[0]]

    return f


def test_undamped_joint_closed_forms():
    joint = esg.Joint(1.0, 500.0, 0.14, 2.0)
    omega = math.sqrt(500.0)
    assert joint.max_speed == pytest.approx(2.0 + omega * 0.14, rel=1e-13)
    assert joint.max_speed_limit_cycle is None
    assert joint.max_speed_bound == "deflection"
    assert joint.deflection_at_max_speed == pytest.approx(0.0, abs=1e-15)
    # From rest with u = u_max: x(t) = [u(1 − cos ωt), (u/ω) sin ωt], so [u, u/ω] after π/(2ω).
    target = [2.0, 2.0 / omega]
    assert joint.is_reachable(target)
    assert joint.min_time_to_reach(target) == pytest.approx(math.pi / (2 * omega), rel=1e-6)


@pytest.mark.parametrize("damping_ratio", [0.05, 0.2, 0.5])
def test_deflection_bounded_maximum_equals_an_ode_integration(damping_ratio):
    """(22): from the charged state x_ch = [u_max, φmax] with u = u_max, the peak link speed."""
    joint = esg.Joint(0.8, 300.0, 0.1, 1.5, damping_ratio=damping_ratio)
    period = 2 * math.pi / joint.omega_d
    sol = solve_ivp(rhs(joint, 1.5), (0.0, period), [1.5, 0.1], rtol=1e-11, atol=1e-13, dense_output=True)
    t = np.linspace(0.0, period, 200001)
    peak = sol.sol(t)[0].max()
    assert joint.max_speed_deflection == pytest.approx(peak, rel=1e-7)


def test_limit_cycle_peak_equals_an_ode_integration():
    """(19): bang-bang switching every π/ω_d (DESIGN.md §4), run until periodic, peak link speed."""
    joint = esg.Joint(1.0, 100.0, 10.0, 1.0, damping_ratio=0.3)
    half = math.pi / joint.omega_d
    x = [0.0, 0.0]
    peaks = []
    u = 1.0
    for _ in range(60):
        sol = solve_ivp(rhs(joint, u), (0.0, half), x, rtol=1e-12, atol=1e-14, dense_output=True)
        speeds = sol.sol(np.linspace(0.0, half, 4001))[0]
        peaks.append(np.abs(speeds).max())
        x = sol.y[:, -1]
        u = -u
    assert joint.max_speed_limit_cycle == pytest.approx(peaks[-1], rel=1e-6)


def test_boundaries_agree_with_membership():
    """The sets are convex and contain the origin: boundary points pulled in by 1 % are members, pushed
    out by 1 % are not."""
    joint = esg.Joint(1.0, 500.0, 0.14, 2.0, damping_ratio=0.1)
    for boundary, member in [(joint.reachable_boundary(200), joint.is_reachable), (joint.brakable_boundary(200), joint.is_brakable)]:
        assert boundary.shape[1] == 2 and boundary.shape[0] > 10
        for p in boundary[::7]:
            assert member(0.99 * p)
            assert not member(1.01 * p)


def test_outside_states_have_no_minimum_time_and_the_law_respects_the_motor_limit():
    joint = esg.Joint(1.0, 500.0, 0.14, 2.0, damping_ratio=0.1)
    far = [3 * joint.max_speed, 0.0]
    assert joint.min_time_to_reach(far) is None
    assert joint.min_time_to_brake(far) is None
    for x in [[1.0, 0.05], [-2.0, -0.1], [3.0, 0.0]]:
        assert abs(joint.braking_control(x)) <= joint.motor_velocity * (1 + 1e-12)


def test_cases_and_region_are_the_papers_names():
    joint = esg.Joint(1.0, 500.0, 0.14, 2.0, damping_ratio=0.1)
    assert joint.reaching_case in {"r1", "r2", "r3"}
    assert joint.braking_case in {"b1", "b2"}
    assert joint.region in {"I", "II", "III", "IV", "V", "VI", "VII", "VIII"}
    assert joint.damping == pytest.approx(0.1 * 2 * math.sqrt(500.0), rel=1e-15)


@pytest.mark.parametrize(
    "kwargs, error",
    [
        (dict(inertia=1.0, stiffness=-5.0, phi_max=0.1, motor_velocity=2.0), esg.EsgError),
        (dict(inertia=1.0, stiffness=5.0, phi_max=0.1, motor_velocity=2.0, damping_ratio=1.5), esg.EsgError),
        (dict(inertia=float("nan"), stiffness=5.0, phi_max=0.1, motor_velocity=2.0), esg.EsgError),
        (dict(inertia=1.0, stiffness=5.0, phi_max=0.1, motor_velocity=2.0, damping_ratio=0.1, damping=1.0), ValueError),
    ],
)
def test_bad_parameters_raise(kwargs, error):
    with pytest.raises(error):
        esg.Joint(**kwargs)


def test_non_finite_state_raises():
    joint = esg.Joint(1.0, 500.0, 0.14, 2.0)
    with pytest.raises(esg.EsgError):
        joint.is_reachable([float("nan"), 0.0])
