"""``esg.brake`` (paper 001 Sec. IV braking): the returned trajectory, re-simulated here between control
steps with SciPy's RK45 on the robot's own dynamics (esg's M and C through the Python API, K and D of
the call), reproduces the states esg reports; the run ends at rest within the motor bound; a one-joint
robot brakes in the 1-DOF minimum time of ``esg.Joint`` (to within two 1 ms control steps)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import esg
from conftest import PLANAR3R

K, PHI, VMAX = 500.0, np.radians(8.0), 2.0


def test_planar3r_trajectory_is_the_robot_dynamics():
    robot = esg.Robot.from_urdf(PLANAR3R)
    q0 = np.radians([110.0, -70.0, -70.0])
    qd0 = np.array([1.0, -0.5, 0.35])
    out = esg.brake(robot, q0, qd0, K, PHI, motor_velocity=VMAX)
    assert out["status"] == "stopped"
    traj = out["trajectory"]
    t, q, qd, theta, theta_dot = traj["t"], traj["q"], traj["qd"], traj["theta"], traj["theta_dot"]
    assert np.abs(theta_dot).max() <= VMAX * (1 + 1e-12)
    assert np.abs(qd[-1]).max() <= 1e-3
    assert out["braking_time"] <= t[-1] + 1e-12

    def rhs(_t, x, w):
        qq, vv = x[:3], x[3:6]
        th = x[6:]
        m = robot.mass_matrix(qq)
        c = robot.coriolis(qq, vv)
        acc = np.linalg.solve(m, K * (th - qq) - c)
        return np.concatenate([vv, acc, w])

    # Every 10th control step, integrated independently from esg's reported state with esg's held input.
    for k in range(0, len(t) - 1, 10):
        x0 = np.concatenate([q[k], qd[k], theta[k]])
        sol = solve_ivp(rhs, (t[k], t[k + 1]), x0, args=(theta_dot[k],), rtol=1e-10, atol=1e-12)
        end = sol.y[:, -1]
        assert np.allclose(end[:3], q[k + 1], atol=1e-7)
        assert np.allclose(end[3:6], qd[k + 1], atol=1e-5)
        assert np.allclose(end[6:], theta[k + 1], atol=1e-9)


@pytest.mark.parametrize("qd", [1.0, 2.5, -3.0])
def test_one_joint_brakes_in_the_one_dof_minimum_time(tmp_path, qd):
    urdf = tmp_path / "one.urdf"
    urdf.write_text(
        '<robot name="one"><link name="base"/><link name="arm"><inertial><origin xyz="0 0 0"/><mass value="1"/>'
        '<inertia ixx="0.5" ixy="0" ixz="0" iyy="0.5" iyz="0" izz="0.5"/></inertial></link>'
        '<joint name="j" type="continuous"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>'
        '<limit effort="10" velocity="2"/></joint></robot>'
    )
    robot = esg.Robot.from_urdf(urdf)
    out = esg.brake(robot, [0.0], [qd], K, 0.14)
    t_min = esg.Joint(0.5, K, 0.14, 2.0).min_time_to_brake([qd, 0.0])
    assert t_min - 1e-3 <= out["braking_time"] <= t_min + 2e-3
    assert out["holding_time"] is None  # undamped, held still: never at rest


def test_damping_ratio_and_errors():
    robot = esg.Robot.from_urdf(PLANAR3R)
    q0 = np.radians([110.0, -70.0, -70.0])
    out = esg.brake(robot, q0, [1.0, 0.0, 0.0], K, PHI, motor_velocity=VMAX, damping_ratio=0.1, max_time=20.0)
    assert out["status"] == "stopped"
    if out["holding_time"] is not None:
        assert out["braking_time"] <= out["holding_time"]
    with pytest.raises(ValueError):
        esg.brake(robot, q0, [1.0, 0.0], K, PHI, motor_velocity=VMAX)
    with pytest.raises(esg.EsgError):
        esg.brake(robot, q0, [1.0, 0.0, 0.0], K, PHI, motor_velocity=VMAX, damping_ratio=1.5)
    with pytest.raises(ValueError):
        esg.brake(robot, q0, [1.0, 0.0, 0.0], K, PHI, motor_velocity=VMAX, damping_ratio=0.1, damping=1.0)
