#!/usr/bin/env bash
# Native Pinocchio (C++) timing of M(q) + J(q) on the UR5 and the Panda of example-robot-data: builds
# benches/pinocchio/pinocchio_peer.cpp against the headers and shared libraries that the `pin` wheel
# ships under its cmeel.prefix, then runs it. Opt-in, not part of CI or the test command.
#
#   bash benches/pinocchio/run.sh            # prints RESULT lines (ns per call), see pinocchio_peer.cpp
#
# Environment: PYTHON (default .venv/bin/python, with `pin` and `example-robot-data` installed; made by
# scripts/test-python.sh), ESG_ROBOTS_DIR (example-robot-data's robots directory; default: asked of
# PYTHON), CXX (default g++), PEER_CALLS (calls per repetition, default 200000), PEER_REPS (repetitions,
# default 9; the median is reported).
#
# Needs, besides the wheel: Eigen 3 headers and urdfdom headers (Debian: apt-get install libeigen3-dev
# liburdfdom-headers-dev). Boost headers come with the wheel. Compiled with -O3 and without
# -march=native: the wheel's libraries are built for baseline x86-64, and a different Eigen alignment
# between them and this program crashes.
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
python="${PYTHON:-$repo/.venv/bin/python}"
cxx="${CXX:-g++}"
calls="${PEER_CALLS:-200000}"
reps="${PEER_REPS:-9}"
out_dir="${CARGO_TARGET_DIR:-$repo/target}/pinocchio-peer"

die() {
    echo "benches/pinocchio/run.sh: $*" >&2
    exit 1
}

[[ -x "$python" ]] || die "no Python at $python (run 'bash scripts/test-python.sh' once to create .venv, or set PYTHON)"
prefix="$("$python" -c "import importlib.metadata as m; print(m.distribution('pin').locate_file('cmeel.prefix'))" 2>/dev/null)" \
    || die "$python has no 'pin' (Pinocchio) wheel installed"
[[ -f "$prefix/include/pinocchio/fwd.hpp" ]] || die "no Pinocchio C++ headers under $prefix/include (the 'pin' wheel ships them)"
for lib in pinocchio_default pinocchio_parsers; do
    [[ -e "$prefix/lib/lib$lib.so" ]] || die "no lib$lib.so under $prefix/lib"
done
if [[ -n "${ESG_ROBOTS_DIR:-}" ]]; then
    robots="$ESG_ROBOTS_DIR"
else
    robots="$("$python" -c "import importlib.metadata as m; print(m.distribution('example-robot-data').locate_file('cmeel.prefix/share/example-robot-data/robots'))" 2>/dev/null)" \
        || die "$python has no 'example-robot-data' installed (or set ESG_ROBOTS_DIR)"
fi
[[ -d "$robots" ]] || die "example-robot-data's robots directory $robots does not exist"

# Headers the wheel does not ship: look in the wheel's prefix first, then the system.
find_include() { # find_include HEADER DIR... -> the first DIR containing HEADER
    local header="$1" dir
    shift
    for dir in "$@"; do
        if [[ -f "$dir/$header" ]]; then
            echo "$dir"
            return 0
        fi
    done
    return 1
}
eigen_inc="$(find_include Eigen/Core ${EIGEN_INCLUDE:-} "$prefix/include/eigen3" "$prefix/include" /usr/include/eigen3 /usr/local/include/eigen3)" \
    || die "Eigen 3 headers not found (Eigen/Core). Install them: apt-get install -y libeigen3-dev (or set EIGEN_INCLUDE)"
urdf_inc="$(find_include urdf_model/model.h "$prefix/include" /usr/include /usr/local/include)" \
    || die "urdfdom headers not found (urdf_model/model.h). Install them: apt-get install -y liburdfdom-headers-dev"
boost_inc="$(find_include boost/variant.hpp "$prefix/include" /usr/include /usr/local/include)" \
    || die "Boost headers not found (boost/variant.hpp). Install them: apt-get install -y libboost-dev"

# The compile definitions of the wheel's CMake targets pinocchio::pinocchio_headers and
# pinocchio::pinocchio_parsers (lib/cmake/pinocchio/pinocchioTargets.cmake): the MPL limits size the
# joint variant and must match the libraries.
defs=(-DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30 -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS
    -DBOOST_FUSION_INVOKE_MAX_ARITY=12 -DPINOCCHIO_WITH_URDFDOM)
flags=(-std=c++17 -O3 -DNDEBUG "${defs[@]}" -I"$prefix/include" -I"$eigen_inc" -I"$urdf_inc" -I"$boost_inc")
libs=(-L"$prefix/lib" -Wl,-rpath,"$prefix/lib" -lpinocchio_parsers -lpinocchio_default)
src="$repo/benches/pinocchio/pinocchio_peer.cpp"
bin="$out_dir/pinocchio_peer"
stamp="$out_dir/pinocchio_peer.cmd"
cmd="$cxx ${flags[*]} $src -o $bin ${libs[*]}"
mkdir -p "$out_dir"
# Rebuild (about a minute) only when the source or the command changed.
if [[ ! -x "$bin" || "$src" -nt "$bin" || "$(cat "$stamp" 2>/dev/null)" != "$cmd" ]]; then
    echo "building $bin (Pinocchio $("$python" -c "import pinocchio; print(pinocchio.__version__)"), -O3, about a minute)" >&2
    "$cxx" "${flags[@]}" "$src" -o "$bin" "${libs[@]}"
    echo "$cmd" >"$stamp"
fi

"$bin" ur5 "$robots/ur_description/urdf/ur5_robot.urdf" tool0 --calls "$calls" --reps "$reps"
# esg freezes the finger joints (off the base-TCP chain) at 0: lock them at 0 in Pinocchio's model.
"$bin" panda "$robots/panda_description/urdf/panda.urdf" panda_hand_tcp \
    --lock panda_finger_joint1 --lock panda_finger_joint2 --calls "$calls" --reps "$reps"
