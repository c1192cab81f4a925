#!/usr/bin/env bash
# Every test of esg, from a fresh clone: the house style (rustfmt, clippy with warnings as errors), the
# Rust workspace (unit, integration, property, fuzz, CLI and doc tests of esg-core and esg-cli), esg-core's
# rustdoc without warnings, then the
# Python wheel (built and installed into a virtualenv) and its pytest suites, which cross-check against
# Pinocchio and pycapacity.
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== cargo fmt --check"
cargo fmt --all --check

echo "== cargo clippy (warnings are errors)"
cargo clippy --workspace --all-targets --locked -- -D warnings 2>&1

echo "== cargo test (esg-core, esg-cli)"
cargo test --locked 2>&1

echo "== cargo doc (esg-core's API documentation, warnings are errors: broken or private links)"
RUSTDOCFLAGS="-D warnings" cargo doc --locked -p esg-core --no-deps 2>&1

echo "== Python wheel and pytest"
bash scripts/test-python.sh
