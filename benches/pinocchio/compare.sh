#!/usr/bin/env bash
# esg against native Pinocchio on the same machine, in one session: runs the C++ peer
# (benches/pinocchio/run.sh) and esg's criterion bench (crates/esg-core/benches/pinocchio_peer.rs), then
# prints a markdown table of ns per call: robot, workload, esg through the allocating
# Robot::mass_matrix / Robot::jacobian and through a reused Workspace, Pinocchio, and the ratios
# esg/Pinocchio.
# Opt-in, not part of CI or the test command.
#
#   bash benches/pinocchio/compare.sh [ROUNDS]
#
# ROUNDS (default 1): rounds of both measurements, alternating which goes first; with more than one,
# the table gives the median over rounds and the range of the ratio. On a shared machine, run it when
# nothing else is compiling. Environment: as run.sh (PYTHON, ESG_ROBOTS_DIR, PEER_CALLS, PEER_REPS), and
# ESG_CRITERION_ARGS (extra criterion arguments, e.g. "--measurement-time 10").
# Raw outputs: target/pinocchio-peer/round<i>.{pinocchio,esg}.txt.
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
python="${PYTHON:-$repo/.venv/bin/python}"
rounds="${1:-1}"
target="${CARGO_TARGET_DIR:-$repo/target}"
out_dir="$target/pinocchio-peer"
criterion_dir="$target/criterion/pinocchio_peer"
[[ "$rounds" =~ ^[1-9][0-9]*$ ]] || { echo "usage: compare.sh [ROUNDS]" >&2; exit 2; }
[[ -x "$python" ]] || { echo "compare.sh: no Python at $python (run 'bash scripts/test-python.sh' once)" >&2; exit 1; }
if [[ -z "${ESG_ROBOTS_DIR:-}" ]]; then
    ESG_ROBOTS_DIR="$("$python" -c "import importlib.metadata as m; print(m.distribution('example-robot-data').locate_file('cmeel.prefix/share/example-robot-data/robots'))")"
fi
export ESG_ROBOTS_DIR PYTHON="$python"
mkdir -p "$out_dir"
cd "$repo"

# Build both before timing anything.
PEER_CALLS=1 PEER_REPS=1 bash benches/pinocchio/run.sh >/dev/null
cargo bench -p esg-core --bench pinocchio_peer --no-run -q 2>/dev/null || cargo bench -p esg-core --bench pinocchio_peer --no-run

run_esg() { # run_esg ROUND
    local marker="$out_dir/round$1.esg.start"
    touch "$marker"
    # shellcheck disable=SC2086 # ESG_CRITERION_ARGS is a list of words
    cargo bench -q -p esg-core --bench pinocchio_peer -- ${ESG_CRITERION_ARGS:-} >"$out_dir/round$1.esg.txt" 2>&1
    # criterion's median of this run (ns), from the estimates it wrote after the marker
    local id file
    for robot in ur5 panda; do
        for flavour in robot ws; do
            for workload in MJ M J; do
                file="$criterion_dir/${robot}_${flavour}_$workload/new/estimates.json"
                if [[ -f "$file" && "$file" -nt "$marker" ]]; then
                    echo "RESULT $robot $flavour:$workload median_ns=$("$python" -c "import json,sys; print(json.load(open(sys.argv[1]))['median']['point_estimate'])" "$file")" \
                        >>"$out_dir/round$1.esg.txt"
                fi
            done
        done
    done
}
run_pinocchio() { # run_pinocchio ROUND
    bash benches/pinocchio/run.sh >"$out_dir/round$1.pinocchio.txt"
}

for ((r = 1; r <= rounds; r++)); do
    echo "round $r of $rounds (load: $(cut -d' ' -f1-3 /proc/loadavg))" >&2
    if ((r % 2)); then
        run_pinocchio "$r"
        run_esg "$r"
    else
        run_esg "$r"
        run_pinocchio "$r"
    fi
done

"$python" - "$out_dir" "$rounds" <<'EOF'
import re, statistics, sys
from pathlib import Path

out, rounds = Path(sys.argv[1]), int(sys.argv[2])
LINE = re.compile(r"^RESULT (\S+) (\S+) median_ns=([0-9.eE+-]+)")
INFO = re.compile(r"^INFO (\S+) (?:esg nq=\d+ )?(q0\[0\]=.*)$")

def parse(path):
    results, info = {}, {}
    for line in path.read_text().splitlines():
        if m := LINE.match(line):
            key = (m[1], m[2])
            results[key] = float(m[3])
        elif m := INFO.match(line):
            info[m[1]] = dict(kv.split("=") for kv in m[2].split())
    return results, info

esg_rounds, pin_rounds = [], []
for r in range(1, rounds + 1):
    e, e_info = parse(out / f"round{r}.esg.txt")
    p, p_info = parse(out / f"round{r}.pinocchio.txt")
    esg_rounds.append(e)
    pin_rounds.append(p)
    # Both must time the same robot at the same configurations: compare the first configuration's numbers.
    if not p_info:
        print(f"WARNING: round {r}: Pinocchio printed no check values", file=sys.stderr)
    for robot, values in p_info.items():
        theirs = e_info.get(robot)
        if theirs is None:
            print(f"WARNING: esg printed no check values for {robot}", file=sys.stderr)
            continue
        for k, v in values.items():
            a, b = float(v), float(theirs[k])
            if abs(a - b) > 1e-9 * max(1.0, abs(a)):
                print(f"WARNING: {robot} {k}: Pinocchio {a!r}, esg {b!r} — not the same computation", file=sys.stderr)

robots = ["ur5", "panda"]
flavours = [("robot", "Robot::"), ("ws", "Workspace")]

def med(rounds_, key):
    xs = [r[key] for r in rounds_ if key in r]
    return statistics.median(xs) if xs else None

def ratio(ek, pk):
    """Median esg/Pinocchio ratio and, over rounds, its range (each round's own pair)."""
    e, p = med(esg_rounds, ek), med(pin_rounds, pk)
    if e is None or p is None:
        return "n/a", "n/a"
    per_round = [a[ek] / b[pk] for a, b in zip(esg_rounds, pin_rounds) if ek in a and pk in b]
    return f"{e / p:.2f}", f"{min(per_round):.2f}–{max(per_round):.2f}"

fmt = lambda x: "n/a" if x is None else f"{x:.0f}"
many = rounds > 1
head = "| robot | workload | esg Robot:: ns | esg Workspace ns | Pinocchio ns | Robot:: / Pinocchio | Workspace / Pinocchio |"
print(head + (" Workspace / Pinocchio range |" if many else ""))
print("|---|---|---:|---:|---:|---:|---:|" + ("---:|" if many else ""))
for robot in robots:
    rows = [("M+J", "MJ", "M+J"), ("M", "M", "M"), ("J", "J", "J"), ("M+J vs Pinocchio M symmetrized", "MJ", "Msym+J")]
    for label, w, pk in rows:
        cells = [fmt(med(esg_rounds, (robot, f"{f}:{w}"))) for f, _ in flavours]
        r_robot, _ = ratio((robot, f"robot:{w}"), (robot, pk))
        r_ws, range_ws = ratio((robot, f"ws:{w}"), (robot, pk))
        line = f"| {robot} | {label} | {cells[0]} | {cells[1]} | {fmt(med(pin_rounds, (robot, pk)))} | {r_robot} | {r_ws} |"
        print(line + (f" {range_ws} |" if many else ""))
print(f"\n(median ns per call{' over %d rounds' % rounds if rounds > 1 else ''}; goal of issue 7: esg / Pinocchio ≤ 0.8 for M+J)")
EOF
