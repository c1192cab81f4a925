"""esg verify against a peer in the same run: the same optimal-control problem solved by CasADi +
IPOPT (exact Hessians, direct collocation; tests/python/casadi_ocp.py) — the issue's reference for the
verifier's speed, and an independent check of its optima.

    .venv/bin/pip install -r benches/python/requirements.txt
    .venv/bin/python benches/python/verify_vs_casadi.py [--directions 4] [--q 110,-70,-70]

The problem is DESIGN.md §3 with esg verify's defaults: the planar 3R of data/planar3r.urdf, K = 500
Nm/rad, φmax = 8°, θ̇max = 2 rad/s (the URDF), R = 0.1 I, ε = 10⁻³, t_f ≤ 3 s, task axes x, y, N = 40
control intervals (the peer: 2 collocation sub-intervals of degree 3 on each).

Per direction and sense: esg.verify on that one direction (a cold solve from esg's pumping guess; the
"seconds" esg reports for it, all its re-solves included); IPOPT from the same pumping guess (rebuilt
by the peer: CasadiVerifier.pumping_guess); and IPOPT from esg's optimal trajectory — does another
transcription and another algorithm stay at esg's optimum? Printed: speeds, their differences from
esg's, IPOPT's status and iterations, and the seconds of every solve (the wall clock of the solver
call, the symbolic set-up of the NLP excluded, once per sense); then median seconds per solve and
the ratios of this run.
"""

from __future__ import annotations

import argparse
import statistics
import sys
from pathlib import Path

import numpy as np

import esg

ROOT = Path(__file__).resolve().parents[2]


sys.path.insert(0, str(ROOT / "tests/python"))
from casadi_ocp import CasadiVerifier, ChainModel, OcpOptions  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--urdf", default=str(ROOT / "data/planar3r.urdf"))
    parser.add_argument("--tcp", default="tcp")
    parser.add_argument("--q", default="110,-70,-70", help="degrees")
    parser.add_argument("--directions", type=int, default=4)
    parser.add_argument("--ipopt-max-iter", type=int, default=1000)
    parser.add_argument("--mu-strategy", default="monotone", choices=["monotone", "adaptive"], help="IPOPT's barrier update")
    args = parser.parse_args()
    options = OcpOptions(ipopt_max_iter=args.ipopt_max_iter, mu_strategy=args.mu_strategy)
    q_d = np.radians([float(v) for v in args.q.split(",")])

    robot = esg.Robot.from_urdf(args.urdf, tcp=args.tcp)
    model = ChainModel(Path(args.urdf), args.tcp)
    print(f"peer model vs esg at 20 random states: max |ΔM|, |Δ(C q̇)|, |Δτ| = {model.difference_from(robot):.1e}")

    rows = []
    for sense in ("weak", "strong"):
        peer = CasadiVerifier(model, q_d, [0, 1], options, sense)
        print(f"\n{sense}: CasADi set-up {peer.setup_seconds:.2f} s (once per sense, not counted)")
        print("  angle | esg m/s     s   it | IPOPT, pumping guess: m/s    Δ      s   it status | IPOPT from esg's optimum: m/s    Δ      s   it")
        for u in esg.directions(2, args.directions):
            report = esg.verify(
                robot, q_d, u, stiffness=options.stiffness, phi_max=options.phi_max, sense=sense, axes="xy",
                intervals=options.intervals, regularization=options.regularization, time_weight=options.time_weight,
                max_time=options.max_time, hypothesis="tmp",
            )
            ours = report["solves"][sense][0]
            cold = peer.solve(u, peer.pumping_guess(u))
            warm = peer.solve(u, peer.guess_from_solve(ours), warm=True) if ours["speed"] is not None else None

            def cell(other: dict | None) -> str:
                if other is None:
                    return "—"
                delta = f"{100 * (other['speed'] - ours['speed']) / ours['speed']:+6.2f}%" if other["success"] and ours["speed"] else "    —  "
                return f"{other['speed']:7.4f} {delta} {other['seconds']:6.2f} {other['iterations']:4d} {other['status'][:18]}"

            speed = f"{ours['speed']:.4f}" if ours["speed"] is not None else ours["status"]
            angle = np.degrees(np.arctan2(u[1], u[0])) % 360
            print(f"  {angle:5.1f} | {speed:>7} {ours['seconds']:5.2f} {ours['iterations']:4d} | {cell(cold)} | {cell(warm)}", flush=True)
            rows.append((ours, cold, warm))

    def median(values: list[float]) -> float:
        return statistics.median(values) if values else float("nan")

    ours_s = [o["seconds"] for o, _, _ in rows if o["speed"] is not None]
    cold_s = [c["seconds"] for _, c, _ in rows if c["success"]]
    warm_s = [w["seconds"] for _, _, w in rows if w is not None and w["success"]]
    print(f"\nmedian seconds per solve: esg {median(ours_s):.3f} ({len(ours_s)}/{len(rows)} converged);"
          f" IPOPT from the pumping guess {median(cold_s):.3f} ({len(cold_s)}/{len(rows)} converged),"
          f" from esg's optimum {median(warm_s):.3f} ({len(warm_s)}/{len(rows)})")
    if cold_s and ours_s:
        print(f"ratio IPOPT (pumping guess) / esg, medians of this run: {median(cold_s) / median(ours_s):.2f}")
    if warm_s and ours_s:
        print(f"ratio IPOPT (from esg's optimum) / esg (cold), medians of this run: {median(warm_s) / median(ours_s):.2f}")
    diffs = [abs(w["speed"] - o["speed"]) / o["speed"] for o, _, w in rows if w is not None and w["success"] and o["speed"]]
    if diffs:
        print(f"IPOPT from esg's optimum: |Δ speed| median {100 * median(diffs):.3f} %, max {100 * max(diffs):.3f} %")


if __name__ == "__main__":
    main()
