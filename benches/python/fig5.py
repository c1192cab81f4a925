"""Paper 000 Fig. 5 reproduced: the optimal-control speed of the planar 3R against every hypothesis.

    python benches/python/fig5.py [--directions 100] [--out DIR] [--esg target/release/esg] [--sequential]

Runs ``esg verify`` (the release binary; build it with ``cargo build --release -p esg-cli``) on
data/planar3r.urdf with the paper's setup — K = 500 Nm/rad, φmax = 8° (4.87 J per joint),
θ̇max = 2 rad/s, R = 0.1 I, ε = 1e-3, task axes x, y — at the configurations [140, -100, -100]°,
[110, -70, -70]° and [70, 30, 30]°, both senses, evenly spaced directions, writes each run's JSON
and SVG plot to DIR, and prints a markdown table: per sense and hypothesis the MAPE against the
converged OC speeds, cumulative over the three configurations (as the paper's bar graph), the MAPE
per configuration, and how often the hypothesis is above the OC speed (a hypothesis that is always
above is conservative for safety: the paper says H1b is the only one). Then the solver statistics:
converged solves, median seconds and SQP iterations of the kept solves, KKT factorizations per QP
subproblem (Clarabel's interior-point iterations and the tries on a predicted active set), the share
of QPs answered on the predicted active set, the wall clock and the CPU seconds of each configuration,
and the wall clock of the whole comparison.

The three configurations run at once by default, each ``esg verify`` with its own rayon pool: one
configuration's passes are four warm-start chains (two senses, two orders) of unequal length, so one
after the other the second core idles while the longest chain of each finishes. ``--sequential`` runs
them one after the other, for each configuration's own wall clock.

Each run journals its solves to DIR (``esg verify --journal``): if the script is stopped, running it
again with the same DIR resumes every configuration where it stopped, with the same result; the
wall clock of a resumed configuration then counts only the last run and is marked so.

``--from DIR`` only prints the table of the JSON files already in DIR. ``--cold K`` then also solves K
of the directions per configuration again, each alone from esg's pumping guess (``esg verify
--direction``, no sweep, no warm start), and prints how far those cold solves are from the sweep's —
a measure of how often a single solve lands on a worse local optimum.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import time
from pathlib import Path

CONFIGS = [(140, -100, -100), (110, -70, -70), (70, 30, 30)]
ROOT = Path(__file__).resolve().parents[2]


def run(esg: str, directions: int, out: Path, concurrent: bool) -> dict[tuple[int, ...], dict]:
    """Runs ``esg verify`` per configuration, one after the other or (``concurrent``) all three at
    once, each with its own rayon pool, so that the two cores stay busy while one configuration's
    longest warm-start chain finishes. Each report gets its wall clock (from the common start when
    concurrent) and the CPU seconds of its process."""
    jobs = []
    for q in CONFIGS:
        name = "_".join(str(v) for v in q)
        journal = out / f"fig5_{name}.jsonl"
        cmd = [
            esg, "verify", str(ROOT / "data/planar3r.urdf"), f"--q={','.join(str(v) for v in q)}", "--deg",
            "--stiffness", "500", "--phi-max", "8", "--axes", "xy", "--directions", str(directions),
            "--format", "json", "--plot", str(out / f"fig5_{name}.svg"), "--journal", str(journal),
        ]
        resumed = journal.exists() and len(journal.read_text().splitlines()) > 1
        jobs.append((q, name, cmd, resumed))

    def launch(name: str, cmd: list[str]) -> subprocess.Popen:
        with open(out / f"fig5_{name}.json", "w") as stdout, open(out / f"fig5_{name}.stderr", "w") as stderr:
            return subprocess.Popen(cmd, stdout=stdout, stderr=stderr)

    def reap(running: dict[int, tuple[tuple[int, ...], subprocess.Popen]], start: float) -> None:
        """Waits for whichever of `running` exits first (wait4 also gives its CPU time) and records it."""
        pid, status, usage = os.wait4(-1, 0)
        q, process = running.pop(pid)
        process.returncode = os.waitstatus_to_exitcode(status)  # reaped here, not by Popen.wait
        timings[q] = (time.perf_counter() - start, usage.ru_utime + usage.ru_stime)

    timings: dict[tuple[int, ...], tuple[float, float]] = {}
    if concurrent:
        start = time.perf_counter()
        running = {}
        for q, name, cmd, _ in jobs:
            process = launch(name, cmd)
            running[process.pid] = (q, process)
        while running:
            reap(running, start)
    else:
        for q, name, cmd, _ in jobs:
            start = time.perf_counter()
            process = launch(name, cmd)
            reap({process.pid: (q, process)}, start)
    reports = {}
    for q, name, _, resumed in jobs:
        text = (out / f"fig5_{name}.json").read_text()
        if not text:
            raise SystemExit(f"esg verify failed for {q}: {(out / f'fig5_{name}.stderr').read_text()}")
        report = json.loads(text)
        report["wall_seconds"], report["cpu_seconds"] = timings[q]
        report["resumed"] = resumed
        report["concurrent"] = concurrent
        reports[q] = report
    return reports


def load(out: Path) -> dict[tuple[int, ...], dict]:
    reports = {}
    for q in CONFIGS:
        path = out / f"fig5_{'_'.join(str(v) for v in q)}.json"
        if path.exists() and path.stat().st_size > 0:
            reports[q] = json.loads(path.read_text())
    return reports


def table(reports: dict[tuple[int, ...], dict]) -> str:
    lines = []
    header = "| sense | hypothesis | MAPE, all configurations | " + " | ".join(f"MAPE {list(q)}°" for q in reports) + " | above OC |"
    lines += [header, "|" + "---|" * (header.count("|") - 1)]
    senses = ["weak", "strong"]
    for sense in senses:
        names = next(iter(reports.values()))["speeds"][sense].keys()
        for h in names:
            errors, above, per_config = [], 0, []
            for report in reports.values():
                oc = [s["speed"] for s in report["solves"][sense]]
                est = report["speeds"][sense][h]
                mine = [abs(e - o) / o for e, o in zip(est, oc) if o is not None and o > 0]
                above += sum(1 for e, o in zip(est, oc) if o is not None and o > 0 and e > o)
                errors += mine
                per_config.append(f"{100 * statistics.fmean(mine):.1f} %" if mine else "—")
            total = f"{100 * statistics.fmean(errors):.1f} %" if errors else "—"
            lines.append(f"| {sense} | {h} | {total} | " + " | ".join(per_config) + f" | {above}/{len(errors)} |")
    lines.append("")
    # Concurrent configurations share the two cores, so each solve's own seconds are longer than alone.
    shared = " (cores shared by the three)" if any(r.get("concurrent") for r in reports.values()) else ""
    lines.append(
        f"| configuration | sense | converged | median s per kept solve{shared} | median SQP iterations "
        "| factorizations per QP | QPs on the predicted active set | wall clock (s) | CPU (s) |"
    )
    lines.append("|---|---|---|---|---|---|---|---|---|")
    for q, report in reports.items():
        for sense in senses:
            solves = report["solves"][sense]
            ok = [s for s in solves if s["speed"] is not None]
            sec = statistics.median(s["seconds"] for s in solves)
            its = statistics.median(s["iterations"] for s in solves)
            # KKT factorizations per QP over all kept solves (older JSON has no counts, or no
            # active-set answers: there qp_iterations are Clarabel's alone).
            qps = sum(s.get("qp_solves", 0) for s in solves)
            per_qp = f"{sum(s['qp_iterations'] for s in solves) / qps:.1f}" if qps else "—"
            answered = sum(s.get("qp_active_set_solves", 0) for s in solves)
            share = f"{100 * answered / qps:.0f} %" if qps else "—"
            wall, cpu = report.get("wall_seconds"), report.get("cpu_seconds")
            note = "both senses" + ("; the three at once, from their common start" if report.get("concurrent") else "")
            note += "; resumed, this run only" if report.get("resumed") else ""
            lines.append(
                f"| {list(q)}° | {sense} | {len(ok)}/{len(solves)} | {sec:.2f} | {its:.0f} | {per_qp} | {share} | "
                + (f"{wall:.0f} ({note})" if wall is not None else "—")
                + " | "
                + (f"{cpu:.0f}" if cpu is not None else "—")
                + " |"
            )
    walls = [r["wall_seconds"] for r in reports.values() if "wall_seconds" in r]
    if len(walls) == len(reports):
        concurrent = all(r.get("concurrent") for r in reports.values())
        total = max(walls) if concurrent else sum(walls)
        cpus = [r.get("cpu_seconds") for r in reports.values()]
        cpu = f", {sum(cpus):.0f} CPU seconds" if all(c is not None for c in cpus) else ""
        lines += ["", f"Wall clock of the whole comparison: {total:.0f} s ({'concurrent' if concurrent else 'one configuration after the other'}{cpu})."]
    return "\n".join(lines)


def cold_check(esg: str, reports: dict[tuple[int, ...], dict], count: int) -> str:
    lines = ["| configuration | sense | direction | sweep [m/s] | cold [m/s] | cold − sweep |", "|---|---|---|---|---|---|"]
    for q, report in reports.items():
        dirs = report["directions"]
        picks = [round(i * len(dirs) / count) for i in range(count)]
        for i in picks:
            u = dirs[i]
            cmd = [
                esg, "verify", str(ROOT / "data/planar3r.urdf"), f"--q={','.join(str(v) for v in q)}", "--deg",
                "--stiffness", "500", "--phi-max", "8", "--axes", "xy", f"--direction={u[0]},{u[1]}", "--format", "json",
            ]
            cold = json.loads(subprocess.run(cmd, capture_output=True, text=True).stdout)
            for sense in ("weak", "strong"):
                sweep = report["solves"][sense][i]["speed"]
                alone = cold["solves"][sense][0]["speed"]
                diff = f"{100 * (alone - sweep) / sweep:+.2f} %" if sweep is not None and alone is not None else "—"
                show = lambda v: "not converged" if v is None else f"{v:.4f}"  # noqa: E731
                lines.append(f"| {list(q)}° | {sense} | {i} | {show(sweep)} | {show(alone)} | {diff} |")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--directions", type=int, default=100)
    parser.add_argument("--out", type=Path, default=Path("fig5-out"))
    parser.add_argument("--esg", default=str(ROOT / "target/release/esg"))
    parser.add_argument("--from", dest="source", type=Path, help="only summarize the JSON files in this directory")
    parser.add_argument("--cold", type=int, default=0, help="solve this many directions per configuration again, cold")
    parser.add_argument(
        "--sequential", action="store_true", help="run the configurations one after the other (each wall clock its own) instead of all at once"
    )
    args = parser.parse_args()
    if args.source:
        reports = load(args.source)
    else:
        args.out.mkdir(parents=True, exist_ok=True)
        reports = run(args.esg, args.directions, args.out, concurrent=not args.sequential)
    print(table(reports))
    if args.cold:
        print()
        print(cold_check(args.esg, reports, args.cold))


if __name__ == "__main__":
    main()
