#!/usr/bin/env bash
# Instructions per call of the same workloads as compare.sh, counted by valgrind's callgrind: a figure
# that machine load does not disturb (unlike time; instructions are not time either). Both programs keep
# their calls under test out of line (noinline), so inclusive cost / number of calls is one call's count.
# Opt-in, not part of CI. Needs valgrind (apt-get install -y valgrind); takes a few minutes.
#
#   bash benches/pinocchio/callgrind.sh
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
python="${PYTHON:-$repo/.venv/bin/python}"
target="${CARGO_TARGET_DIR:-$repo/target}"
out_dir="$target/pinocchio-peer"
command -v valgrind >/dev/null || { echo "callgrind.sh: valgrind not found (apt-get install -y valgrind)" >&2; exit 1; }
[[ -x "$python" ]] || { echo "callgrind.sh: no Python at $python (run 'bash scripts/test-python.sh' once)" >&2; exit 1; }
if [[ -z "${ESG_ROBOTS_DIR:-}" ]]; then
    ESG_ROBOTS_DIR="$("$python" -c "import importlib.metadata as m; print(m.distribution('example-robot-data').locate_file('cmeel.prefix/share/example-robot-data/robots'))")"
fi
export ESG_ROBOTS_DIR PYTHON="$python"
mkdir -p "$out_dir"
cd "$repo"

PEER_CALLS=1 PEER_REPS=1 bash benches/pinocchio/run.sh >/dev/null # builds the C++ program
bench="$(cargo bench -p esg-core --bench pinocchio_peer --no-run --message-format=json 2>/dev/null |
    "$python" -c "import json,sys
for line in sys.stdin:
    m = json.loads(line)
    if m.get('reason') == 'compiler-artifact' and m['target']['name'] == 'pinocchio_peer' and m.get('executable'):
        print(m['executable'])")"
[[ -x "$bench" ]] || { echo "callgrind.sh: could not build the esg bench" >&2; exit 1; }

peer="$out_dir/pinocchio_peer"
valgrind -q --tool=callgrind --callgrind-out-file="$out_dir/cg.pinocchio.ur5.out" \
    "$peer" ur5 "$ESG_ROBOTS_DIR/ur_description/urdf/ur5_robot.urdf" tool0 --calls 4000 --reps 3 >/dev/null
valgrind -q --tool=callgrind --callgrind-out-file="$out_dir/cg.pinocchio.panda.out" \
    "$peer" panda "$ESG_ROBOTS_DIR/panda_description/urdf/panda.urdf" panda_hand_tcp \
    --lock panda_finger_joint1 --lock panda_finger_joint2 --calls 4000 --reps 3 >/dev/null
for robot in ur5 panda; do
    valgrind -q --tool=callgrind --callgrind-out-file="$out_dir/cg.esg.$robot.out" \
        "$bench" --bench --warm-up-time 0.2 --measurement-time 0.5 --sample-size 10 "${robot}_" >/dev/null 2>&1
done

"$python" - "$out_dir" <<'EOF'
import re, subprocess, sys
from pathlib import Path

out = Path(sys.argv[1])

def per_call(path):
    """{function: instructions per call}: inclusive cost over the calls from all callers."""
    text = subprocess.run(["callgrind_annotate", "--tree=caller", "--inclusive=yes", str(path)],
                          capture_output=True, text=True, check=True).stdout
    result, calls = {}, 0
    for line in text.splitlines():
        if m := re.match(r"^\s*[\d,]+ \(.*?\)\s+<\s.*\(([\d,]+)x\)", line):
            calls += int(m[1].replace(",", ""))
        elif m := re.match(r"^\s*([\d,]+) \(.*?\)\s+\*\s+\S*?:(.*?) \[", line):
            if calls:
                result[m[2]] = int(m[1].replace(",", "")) / calls
            calls = 0
        elif not line.strip():
            calls = 0
    return result

def find(table, pattern):
    hits = [v for k, v in table.items() if re.search(pattern, k)]
    return hits[0] if len(hits) == 1 else None

fmt = lambda x: "n/a" if x is None else f"{x:.0f}"
print("| robot | workload | esg Robot:: instr | esg Workspace instr | Pinocchio instr | Workspace / Pinocchio |")
print("|---|---|---:|---:|---:|---:|")
for robot in ["ur5", "panda"]:
    pin, esg = per_call(out / f"cg.pinocchio.{robot}.out"), per_call(out / f"cg.esg.{robot}.out")
    for label, p_fn, e_fn in [("M+J", "call_mj", "m_and_j"), ("M", "call_m", "m"), ("J", "call_j", "j")]:
        p = find(pin, rf"::{p_fn}\(")
        r, w = find(esg, rf"::robot_{e_fn}$"), find(esg, rf"::ws_{e_fn}$")
        ratio = f"{w / p:.2f}" if p and w else "n/a"
        print(f"| {robot} | {label} | {fmt(r)} | {fmt(w)} | {fmt(p)} | {ratio} |")
print("\n(instructions per call, valgrind --tool=callgrind)")
EOF
