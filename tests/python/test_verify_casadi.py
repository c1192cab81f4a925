"""``esg.verify``'s optima on the planar 3R of paper 000 against a peer: the same optimal-control problem
transcribed by CasADi (Legendre collocation, a Newton-Euler model built from the URDF) and solved by
IPOPT (casadi_ocp.py) — another transcription, another model code and another NLP algorithm than esg's
RK4 multiple shooting with SQP over Clarabel QPs.

IPOPT is started from esg's optimal controls and final time (the states re-simulated by scipy, a small
initial barrier). If esg's result were not a local optimum of the problem (a wrong sensitivity, a
constraint imposed wrongly, a stopped iterate reported as converged), IPOPT would move away from it to
a better point; it must converge to the same speed within 0.1 % and the same t_f within 1 %, room for
the two transcriptions' difference (measured: 0.002 % and 0.2 %, in 13–15 IPOPT iterations). The
peer's model is first checked against esg's M(q), C(q, q̇) q̇ and inverse dynamics. One direction per
sense: a few seconds each.

IPOPT's path from such a start is sensitive to rounding: at strong 0°, scaling esg's t_f by 1 + 10⁻¹⁰
switched it between convergence in 15 iterations and its iteration limit (measured), and a change of
esg's arithmetic at the level of 10⁻¹⁴ did the same. So IPOPT starts from t_f (1 + δ) for δ = 0, −10⁻⁹,
10⁻⁹, −10⁻⁶, 10⁻⁶ in turn, at most 200 iterations each, until one converges; at least one must, and its
speed and t_f must agree with esg's. The two larger δ came with esg's solve at strong 0° on 9 sub-steps
instead of 12 (the refinement to the count RK4's rate predicts): from δ = 0 and ±10⁻⁹ IPOPT hovered at
esg's speed, to 10⁻⁵, without converging in 200 or 1000 iterations, and from δ = 10⁻⁶ it converged in
37, to a speed 0.024 % below esg's and a t_f 0.85 % above (measured)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import esg
from casadi_ocp import CasadiVerifier, ChainModel, OcpOptions
from conftest import PLANAR3R

Q_D = np.radians([110.0, -70.0, -70.0])
OPTIONS = OcpOptions()


@pytest.fixture(scope="module")
def planar() -> tuple[esg.Robot, ChainModel]:
    return esg.Robot.from_urdf(PLANAR3R), ChainModel(PLANAR3R, "tcp")


def test_peer_model_equals_esg_dynamics(planar) -> None:
    robot, model = planar
    assert model.difference_from(robot) < 1e-10


@pytest.mark.parametrize(("sense", "angle"), [("weak", 90.0), ("strong", 0.0)])
def test_esg_optimum_is_the_peer_optimum(planar, sense: str, angle: float) -> None:
    robot, model = planar
    u = np.array([np.cos(np.radians(angle)), np.sin(np.radians(angle))])
    report = esg.verify(
        robot, Q_D, u, stiffness=OPTIONS.stiffness, phi_max=OPTIONS.phi_max, sense=sense, axes="xy",
        intervals=OPTIONS.intervals, regularization=OPTIONS.regularization, time_weight=OPTIONS.time_weight,
        max_time=OPTIONS.max_time, hypothesis="tmp",
    )
    ours = report["solves"][sense][0]
    assert ours["status"] == "converged" and ours["speed"] is not None
    peer = CasadiVerifier(model, Q_D, [0, 1], dataclasses.replace(OPTIONS, ipopt_max_iter=200), sense)
    attempts = []
    for delta in (0.0, -1e-9, 1e-9, -1e-6, 1e-6):
        start = dict(ours, final_time=ours["final_time"] * (1.0 + delta))
        theirs = peer.solve(u, peer.guess_from_solve(start), warm=True)
        attempts.append((delta, theirs["status"], theirs["iterations"]))
        if theirs["success"]:
            break
    assert theirs["success"], attempts
    assert abs(theirs["speed"] - ours["speed"]) <= 1e-3 * ours["speed"], (theirs["speed"], ours["speed"])
    assert abs(theirs["final_time"] - ours["final_time"]) <= 1e-2 * ours["final_time"], (theirs["final_time"], ours["final_time"])
