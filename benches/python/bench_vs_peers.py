"""esg against its Python peers on the Franka Panda (example-robot-data), in one run.

    python benches/python/bench_vs_peers.py [--quick]

Times (median of repeated timeit runs, microseconds per call):
  * M(q): esg ``Robot.mass_matrix`` vs Pinocchio ``crba``, per call from Python;
  * J(q): esg ``Robot.jacobian`` vs Pinocchio ``computeFrameJacobian(LOCAL_WORLD_ALIGNED)``, per call;
  * M(q) + J(q) per call (the issue's goal: esg no slower than 1.5x Pinocchio);
  * M(q) and J(q) over 1000 configurations: one batched esg call vs a Python loop over Pinocchio;
  * the weak rigid velocity polytope (vertices and halfspaces): ``esg.velocity_polytope`` vs
    ``pycapacity.robot.velocity_polytope`` (goal: esg at least 100x faster).
Pinocchio's model is reduced by locking the two finger joints at zero (esg freezes them as rigid bodies).
Prints a markdown table. Needs the test requirements (requirements-test.txt) and an installed esg.
"""

from __future__ import annotations

import argparse
import importlib.metadata
import platform
import statistics
import timeit
from pathlib import Path

import numpy as np
import pinocchio as pin
import pycapacity.robot as pycap

import esg

TCP = "panda_hand_tcp"


def panda_path() -> Path:
    dist = importlib.metadata.distribution("example-robot-data")
    return Path(str(dist.locate_file("cmeel.prefix/share/example-robot-data/robots"))) / "panda_description/urdf/panda.urdf"


def paired(ours, theirs, number: int, their_number: int, repeat: int):
    """Medians over `repeat` timeit runs of the time of one call of each, the two runs alternating so
    that both see the same machine load."""
    ours(), theirs()  # warm up
    a, b = [], []
    for _ in range(repeat):
        a.append(timeit.timeit(ours, number=number) / number)
        b.append(timeit.timeit(theirs, number=their_number) / their_number)
    return statistics.median(a), statistics.median(b)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repetitions (a smoke run)")
    args = parser.parse_args()
    repeat = 5 if args.quick else 15
    scale = 0.2 if args.quick else 1.0

    path = panda_path()
    robot = esg.Robot.from_urdf(path, tcp=TCP)
    model = pin.buildModelFromUrdf(str(path))
    locked = [model.getJointId("panda_finger_joint1"), model.getJointId("panda_finger_joint2")]
    model = pin.buildReducedModel(model, locked, pin.neutral(model))
    data = model.createData()
    fid = model.getFrameId(TCP)
    rng = np.random.default_rng(0)
    limits = robot.position_limits
    qs = rng.uniform(limits[:, 0], limits[:, 1], size=(1000, robot.dof))
    q = qs[0]
    vmax = robot.motor_velocity_limits

    # Same numbers before timing anything.
    assert np.allclose(robot.mass_matrix(q), pin.crba(model, data, q), atol=1e-9)
    assert np.allclose(robot.jacobian(q), pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL_WORLD_ALIGNED), atol=1e-9)

    def pin_m():
        return pin.crba(model, data, q)

    def pin_j():
        return pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL_WORLD_ALIGNED)

    def pin_mj():
        pin.crba(model, data, q)
        return pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL_WORLD_ALIGNED)

    def esg_mj():
        robot.mass_matrix(q)
        return robot.jacobian(q)

    def pin_m_loop():
        return [pin.crba(model, data, x).copy() for x in qs]

    def pin_j_loop():
        return [pin.computeFrameJacobian(model, data, x, fid, pin.LOCAL_WORLD_ALIGNED) for x in qs]

    jv = robot.jacobian(q)[:3]

    def pyc_poly():
        return pycap.velocity_polytope(jv, vmax, -vmax)

    def esg_poly():
        return esg.velocity_polytope(robot, q)

    n_call = int(20000 * scale)
    n_batch = max(1, int(10 * scale))
    n_poly_pyc = max(1, int(20 * scale))
    n_poly_esg = int(1000 * scale)
    workloads = [
        ("M(q) per call", lambda: robot.mass_matrix(q), pin_m, n_call, n_call, "Pinocchio crba"),
        ("J(q) per call", lambda: robot.jacobian(q), pin_j, n_call, n_call, "Pinocchio computeFrameJacobian"),
        ("M(q) + J(q) per call", esg_mj, pin_mj, n_call, n_call, "Pinocchio crba + computeFrameJacobian"),
        ("M(q), 1000 configurations", lambda: robot.mass_matrix(qs), pin_m_loop, n_batch, n_batch,
         "Python loop over crba"),
        ("J(q), 1000 configurations", lambda: robot.jacobian(qs), pin_j_loop, n_batch, n_batch,
         "Python loop over computeFrameJacobian"),
        ("weak velocity polytope (V + H)", esg_poly, pyc_poly, n_poly_esg, n_poly_pyc, "pycapacity velocity_polytope"),
    ]
    rows = []
    for name, ours, theirs, number, their_number, peer in workloads:
        t_ours, t_theirs = paired(ours, theirs, number, their_number, repeat)
        rows.append((name, t_ours, t_theirs, peer))

    print(f"Franka Panda (7 joints), {platform.python_implementation()} {platform.python_version()}, "
          f"esg {esg.__version__}, pin {pin.__version__}, pycapacity {importlib.metadata.version('pycapacity')}, "
          f"numpy {np.__version__}; medians of {repeat} alternating timeit runs\n")
    print("| workload | esg | peer | peer time | peer / esg |")
    print("|---|---:|---|---:|---:|")
    for name, ours, theirs, peer in rows:
        print(f"| {name} | {fmt(ours)} | {peer} | {fmt(theirs)} | {theirs / ours:.2f}x |")
    mj_ratio = rows[2][1] / rows[2][2]
    poly_speedup = rows[5][2] / rows[5][1]
    print()
    print(f"goal M(q)+J(q) per call: esg / Pinocchio = {mj_ratio:.2f} (goal <= 1.5) -> {'met' if mj_ratio <= 1.5 else 'NOT met'}")
    print(f"goal polytope: pycapacity / esg = {poly_speedup:.0f}x (goal >= 100x) -> {'met' if poly_speedup >= 100 else 'NOT met'}")


def fmt(seconds: float) -> str:
    if seconds >= 1e-3:
        return f"{seconds * 1e3:.2f} ms"
    return f"{seconds * 1e6:.2f} µs"


if __name__ == "__main__":
    main()
