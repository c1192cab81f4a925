"""``esg.verify`` (paper 000 Sec. IV, the optimal-control verifier) on one undamped elastic joint, whose
largest speed is known by hand: in the frame of a motor at full speed θ̇max the link is an undamped
oscillator holding at most the spring's energy U = ½ K φmax², so q̇max = θ̇max + sqrt(2U/I) and the TCP at
lever arm l moves at l q̇max. The link's inertia I = m r² + I_zz (mass m at r = 0.4 m) and the TCP lever
l = 0.8 m differ, so the check sees both. The small R and ε (1e-4, 1e-5) keep the regularization's effect
(≈ R θ̇max² t_f / 2) far below the 0.5 % tolerance. Each call solves in well under a second."""

from __future__ import annotations

import inspect

import numpy as np
import pytest

import esg
from test_stubs import stub_defaults

K, PHI, VMAX = 500.0, np.radians(8.0), 2.0
MASS, R_COM, IZZ, LEVER = 2.0, 0.4, 0.02, 0.8
Q = np.array([0.0])
#: The TCP tangent at Q (where the TCP can move), twice unit length and reversed: unit after the call.
TANGENT = np.array([0.0, 1.0])
DIRECTIONS = np.array([2.0 * TANGENT, -TANGENT])
FAST = dict(intervals=20, regularization=1e-4, time_weight=1e-5, max_time=2.0)


def hand_speed() -> float:
    inertia = MASS * R_COM**2 + IZZ
    energy = 0.5 * K * PHI**2
    return LEVER * (VMAX + np.sqrt(2.0 * energy / inertia))


@pytest.fixture(scope="module")
def one_joint(tmp_path_factory) -> esg.Robot:
    # URDF velocity limit 3 rad/s: the calls override it with motor_velocity = 2.
    urdf = tmp_path_factory.mktemp("verify") / "one_joint.urdf"
    urdf.write_text(
        f"""<?xml version="1.0"?>
<robot name="one_joint">
  <link name="base"/>
  <joint name="joint1" type="revolute">
    <parent link="base"/><child link="arm"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.1416" upper="3.1416" effort="100" velocity="3.0"/>
  </joint>
  <link name="arm">
    <inertial><origin xyz="{R_COM} 0 0" rpy="0 0 0"/><mass value="{MASS}"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="{IZZ}"/></inertial>
  </link>
  <joint name="tcp_joint" type="fixed"><parent link="arm"/><child link="tcp"/><origin xyz="{LEVER} 0 0"/></joint>
  <link name="tcp"/>
</robot>"""
    )
    return esg.Robot.from_urdf(urdf)


@pytest.fixture(scope="module")
def weak(one_joint) -> dict:
    return esg.verify(
        one_joint, Q, DIRECTIONS, stiffness=K, phi_max=PHI, motor_velocity=VMAX, sense="weak", axes="xy", **FAST
    )


def test_one_joint_reaches_the_hand_derived_speed(weak):
    exact = hand_speed()
    solves = weak["solves"]["weak"]
    assert len(solves) == 2
    for solve in solves:
        assert solve["status"] == "converged"
        assert solve["speed"] == pytest.approx(exact, rel=5e-3)
        assert solve["max_deflection_ratio"] <= 1.0 + 1e-6
        assert solve["max_deflection"] == pytest.approx(solve["max_deflection_ratio"] * PHI)


def test_layout_shapes_and_settings(weak):
    assert set(weak) == {"directions", "settings", "solves", "speeds", "mape"}
    np.testing.assert_allclose(weak["directions"], [TANGENT, -TANGENT], atol=1e-15)
    assert weak["directions"].shape == (2, 2) and weak["directions"].dtype == np.float64
    assert weak["settings"] == {
        "intervals": 20,
        "substeps": 6,
        "regularization": 1e-4,
        "time_weight": 1e-5,
        "max_time": 2.0,
        "max_iterations": 1000,
        "cold_starts": False,
        "check_points": "intervals",
    }
    # esg.sweep.verify repeats the binding's defaults in Python; the core's limit must be its default too
    sweep = pytest.importorskip("esg.sweep")
    assert inspect.signature(sweep.verify).parameters["max_iterations"].default == weak["settings"]["max_iterations"]
    assert inspect.signature(sweep.verify).parameters["check_points"].default == weak["settings"]["check_points"]
    # and so does the stub, whose literal the binding cannot show (its signature names the constant)
    assert stub_defaults("verify")["max_iterations"] == weak["settings"]["max_iterations"]
    assert set(weak["solves"]) == {"weak"} and set(weak["speeds"]) == {"weak"} and set(weak["mape"]) == {"weak"}
    assert list(weak["speeds"]["weak"]) == [h for h in esg.HYPOTHESES if h != "h2c-simple"]
    for k, solve in enumerate(weak["solves"]["weak"]):
        assert solve["direction"] == k
        assert isinstance(solve["iterations"], int) and solve["iterations"] > 0
        # every SQP iteration solves at least one QP, every QP takes at least one KKT factorization
        # (a Clarabel iteration or a try on the predicted active set); some QPs are answered so
        assert solve["qp_iterations"] >= solve["qp_solves"] >= solve["iterations"]
        assert 0 <= solve["qp_active_set_solves"] <= solve["qp_solves"]
        assert 0 <= solve["feasibility_projections"] <= solve["iterations"]
        assert solve["seconds"] > 0.0 and solve["substeps"] >= 6
        assert 0.0 <= solve["discretization_error"] <= 2e-4
        traj = solve["trajectory"]
        assert traj["t"].shape == (21,)
        for name in ("theta", "q", "qd"):
            assert traj[name].shape == (21, 1)
        assert traj["w"].shape == (20, 1)
    for speeds in weak["speeds"]["weak"].values():
        assert speeds.shape == (2,)


def test_trajectory_starts_at_rest_in_equilibrium_and_ends_at_the_configuration(one_joint, weak):
    for u, solve in zip(weak["directions"], weak["solves"]["weak"]):
        traj = solve["trajectory"]
        t, theta, q, qd, w = traj["t"], traj["theta"], traj["q"], traj["qd"], traj["w"]
        assert t[0] == 0.0 and t[-1] == pytest.approx(solve["final_time"])
        assert np.all(np.diff(t) > 0)
        np.testing.assert_allclose(theta[0], Q, atol=1e-9)
        np.testing.assert_allclose(q[0], Q, atol=1e-9)
        np.testing.assert_allclose(qd[0], 0.0, atol=1e-9)
        np.testing.assert_allclose(q[-1], Q, atol=1e-6)
        assert np.abs(theta - q).max() <= PHI * (1 + 1e-6)
        assert np.abs(w).max() <= VMAX * (1 + 1e-9)
        # The speed is the TCP velocity J_v(q_d) q̇(t_f) along u (Jacobian from esg's kinematics).
        v = one_joint.jacobian(Q)[:2] @ qd[-1]
        assert float(u @ v) == pytest.approx(solve["speed"], rel=1e-9)
        np.testing.assert_allclose(v, solve["speed"] * u, atol=1e-6)


def test_mape_is_recomputed_from_the_solves_and_speeds(weak):
    for sense, per_hypothesis in weak["mape"].items():
        oc = np.array([s["speed"] for s in weak["solves"][sense]], dtype=float)
        for name, mape in per_hypothesis.items():
            h = weak["speeds"][sense][name]
            assert mape["percent"] == pytest.approx(100.0 * np.mean(np.abs(h - oc) / oc), rel=1e-12, abs=1e-12)
            assert mape["directions"] == len(oc)
            assert mape["overestimates"] == int(np.sum(h > oc))
            assert mape["zero_speed"] == 0
    # The rigid speed l θ̇max is well below the elastic one; at one joint H1b reaches the hand formula.
    assert weak["mape"]["weak"]["tmp"]["percent"] > 50.0
    np.testing.assert_allclose(weak["speeds"]["weak"]["tmp"], LEVER * VMAX, rtol=1e-12)
    np.testing.assert_allclose(weak["speeds"]["weak"]["h1b"], hand_speed(), rtol=1e-9)


def test_one_direction_int_directions_and_both_senses(one_joint):
    one = esg.verify(one_joint, Q, TANGENT, stiffness=K, phi_max=PHI, motor_velocity=VMAX, axes="xy", **FAST)
    assert one["directions"].shape == (1, 2)
    assert set(one["solves"]) == {"weak", "strong"}
    assert one["solves"]["weak"][0]["speed"] == pytest.approx(hand_speed(), rel=5e-3)
    # Strong sense: one revolute joint cannot move its TCP without rotating it.
    assert abs(one["solves"]["strong"][0]["speed"]) < 1e-9
    assert "h2c-simple" in one["speeds"]["strong"]
    # An int: esg's evenly spread directions (along the task axis y: +1 and -1).
    two = esg.verify(one_joint, [0.0], 2, stiffness=K, phi_max=PHI, motor_velocity=VMAX, axes="y", sense="weak", **FAST)
    np.testing.assert_allclose(two["directions"], [[1.0], [-1.0]])
    picked = esg.verify(
        one_joint, [0.0], [[1.0]], stiffness=K, phi_max=PHI, sense="weak", hypothesis="tmp,h2c", axes="y", **FAST
    )
    assert list(picked["speeds"]["weak"]) == ["tmp", "h2c"] and list(picked["mape"]["weak"]) == ["tmp", "h2c"]
    # Without motor_velocity the URDF limit (3 rad/s) holds.
    np.testing.assert_allclose(picked["speeds"]["weak"]["tmp"], [LEVER * 3.0], rtol=1e-12)


def test_one_task_axis_away_from_zero(one_joint):
    # Along y alone at q = 0.3 rad the TCP moves at l cos(q) q̇: the hand formula times cos(q).
    q = [0.3]
    out = esg.verify(one_joint, q, [[1.0], [-1.0]], stiffness=K, phi_max=PHI, motor_velocity=VMAX, axes="y", **FAST)
    for sense in ("weak", "strong"):
        assert [s["status"] for s in out["solves"][sense]] == ["converged", "converged"]
    for solve in out["solves"]["weak"]:
        assert solve["speed"] == pytest.approx(hand_speed() * np.cos(0.3), rel=5e-3)
    for solve in out["solves"]["strong"]:
        assert abs(solve["speed"]) < 1e-9
    # A zero OC speed has no percentage error: the strong MAPE leaves both directions out.
    for mape in out["mape"]["strong"].values():
        assert mape["percent"] is None and mape["directions"] == 0 and mape["zero_speed"] == 2


def test_tangent_direction_away_from_zero(one_joint):
    q = 0.3
    u = [-np.sin(q), np.cos(q)]
    out = esg.verify(one_joint, [q], [u], stiffness=K, phi_max=PHI, motor_velocity=VMAX, sense="weak", axes="xy", **FAST)
    assert out["solves"]["weak"][0]["speed"] == pytest.approx(hand_speed(), rel=5e-3)


@pytest.mark.parametrize(
    "directions, overrides, error, message",
    [
        ([[0.0, 0.0]], {}, esg.EsgError, r"^direction \[0\.0, 0\.0\] has zero length$"),
        ([[1.0, 0.0], [0.0, 0.0]], {}, esg.EsgError, r"zero length"),
        ([[np.nan, 1.0]], {}, esg.EsgError, r"^direction component must be finite, got NaN$"),
        ([[0.0, 1.0, 0.0]], {}, ValueError, r"^direction: expected 2 values, got 3 \(directions has shape \(1, 3\)"),
        ([0.0, 1.0, 0.0], {}, ValueError, r"^direction: expected 2 values, got 3 \(directions has shape \(3,\)"),
        (np.zeros((1, 1, 2)), {}, ValueError, r"^directions must be a 2-D array of shape \(D, 2\)"),
        (np.zeros((0, 2)), {}, esg.EsgError, r"^number of directions to verify must be at least one"),
        ("up", {}, TypeError, r"^directions must be an array of real numbers"),
        ([[0.0, 1.0]], {"stiffness": -500.0}, esg.EsgError, r"^stiffness must be non-negative, got -500"),
        ([[0.0, 1.0]], {"phi_max": np.nan}, esg.EsgError, r"maximum deflection"),
        ([[0.0, 1.0]], {"intervals": 0}, esg.EsgError, r"^optimal-control setting intervals must be in 2\.\.=10000, got 0$"),
        ([[0.0, 1.0]], {"intervals": -3}, ValueError, r"^intervals must be non-negative, got -3$"),
        ([[0.0, 1.0]], {"regularization": np.nan}, esg.EsgError, r"^optimal-control setting regularization must be"),
        ([[0.0, 1.0]], {"max_time": 0.0}, esg.EsgError, r"^optimal-control setting max_time must be"),
        ([[0.0, 1.0]], {"max_iterations": 0}, esg.EsgError, r"^optimal-control setting max_iterations must be at least 1, got 0$"),
        ([[0.0, 1.0]], {"max_iterations": -1}, ValueError, r"^max_iterations must be non-negative, got -1$"),
        ([[0.0, 1.0]], {"motor_velocity": 0.0}, esg.EsgError, r"^motor velocity limit must be positive, got 0$"),
        ([[0.0, 1.0]], {"sense": "sideways"}, esg.EsgError, r"^unknown sense 'sideways'"),
        ([[0.0, 1.0]], {"hypothesis": "h9"}, esg.EsgError, r"^unknown hypothesis 'h9'"),
        ([[0.0, 1.0]], {"check_points": "nodes"}, esg.EsgError, r"^unknown check-point generation 'nodes' \(expected one of intervals, points\)"),
    ],
)
def test_bad_input_raises_naming_the_problem(one_joint, directions, overrides, error, message):
    kwargs = dict(stiffness=K, phi_max=PHI, axes="xy", intervals=4, sense="weak")
    kwargs.update(overrides)
    with pytest.raises(error, match=message):
        esg.verify(one_joint, Q, directions, **kwargs)


def test_check_points_by_point_reach_the_hand_derived_speed(one_joint):
    """check_points="points" (the deflection bound imposed again only at the violated points): the
    settings say so and the speed is the hand-derived one, as with the default."""
    out = esg.verify(
        one_joint, Q, TANGENT, stiffness=K, phi_max=PHI, motor_velocity=VMAX, sense="weak", axes="xy", check_points="points", **FAST
    )
    assert out["settings"]["check_points"] == "points"
    solve = out["solves"]["weak"][0]
    assert solve["status"] == "converged"
    assert solve["speed"] == pytest.approx(hand_speed(), rel=5e-3)


def test_springs_are_required(one_joint):
    with pytest.raises(TypeError, match="stiffness"):
        esg.verify(one_joint, Q, [[0.0, 1.0]], phi_max=PHI)  # type: ignore[call-arg]


def _without_seconds(report: dict) -> dict:
    """The report with the solves' wall-clock seconds dropped and the arrays as lists (comparable)."""

    def plain(x):
        if isinstance(x, dict):
            return {k: plain(v) for k, v in x.items() if k != "seconds"}
        if isinstance(x, (list, tuple)):
            return [plain(v) for v in x]
        if isinstance(x, np.ndarray):
            return x.tolist()
        return x

    return plain(report)


def test_a_journal_resumes_a_stopped_sweep_with_the_same_result(one_joint, weak, tmp_path):
    """``journal=``: the reference is the same verification without a journal (the ``weak`` fixture):
    a fresh journal gets a header and one line per solve of the two chains (2 directions × 2), a run
    from the journal cut after one solve gives the same report (but for ``seconds``), and a journal of
    other settings raises naming it."""
    path = tmp_path / "sweep.jsonl"
    kwargs = dict(stiffness=K, phi_max=PHI, motor_velocity=VMAX, sense="weak", axes="xy", **FAST)
    fresh = esg.verify(one_joint, Q, DIRECTIONS, journal=path, **kwargs)
    assert _without_seconds(fresh) == _without_seconds(weak)
    lines = path.read_text().splitlines()
    assert len(lines) == 1 + 4
    path.write_text("\n".join(lines[:2]) + "\n" + lines[2][:10])
    resumed = esg.verify(one_joint, Q, DIRECTIONS, journal=str(path), **kwargs)
    assert _without_seconds(resumed) == _without_seconds(weak)
    assert len(path.read_text().splitlines()) == 1 + 4
    with pytest.raises(esg.EsgError, match=r"line 1: written for another verification"):
        esg.verify(one_joint, Q, DIRECTIONS, journal=path, **{**kwargs, "intervals": 21})
