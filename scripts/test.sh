#!/usr/bin/env bash
# Runs every test: formatting, lints, Rust unit and integration tests (the slow ones in release),
# then the fmpy/SciPy suite against the packaged FMU. Creates the pinned Python venv (.venv) on
# first use.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

echo "== cargo fmt --check"
cargo fmt --all -- --check
echo "== cargo clippy -D warnings"
cargo clippy --workspace --all-targets -- -D warnings
echo "== cargo test"
cargo test --workspace
# Tests too slow for a debug build run once optimized (they are ignored in debug).
echo "== cargo test --release: the slow tests"
cargo test --release --test abi_robustness -- thousand_second_steps
echo "== package the FMU"
fmu="$(cargo run --quiet --release -p packaging)"
echo "$fmu"
echo "== Python venv"
python="$(scripts/python-env.sh | tail -n 1)"
echo "== pytest"
BRAKEGROAN_FMU="$fmu" "$python" -m pytest -q tests/python "$@"
