#!/usr/bin/env bash
# Mutation testing: cargo-mutants changes the model's code one small edit at a time (an operator,
# a comparison, a whole function body) and reruns the tests; a mutant the tests still pass is
# "missed" and points at behaviour no test pins down. See docs/testing.md for the last counts.
#
#   scripts/mutants.sh [options] [FILE ...]
#
# FILE: source files or globs to mutate (relative to the repository). Default: the model
# crate's physics and solver.
#
# Options:
#   --layer        mutate the generic FMI layer (fmi/layer/: the version-independent instance,
#                  FMU states, both ABIs) and BrakeGroan's side of its model trait (src/model.rs)
#                  instead, tested with the unit tests and fmi/layer-tests' C-ABI tests
#   --re REGEX     only mutants whose description matches (e.g. 'Curvature|lift_off')
#   --shard K/N    the K-th of N slices of the mutants (K from 0), to spread a full run out
#   --list         list the mutants and exit, building nothing
#   --iterate      test again only what the last run in --out did not catch (after new tests)
#   --in-diff FILE only mutants on lines a diff adds (`git diff OLD -- src/physics src/solver
#                  > FILE`): the pass over what a change touched
#   --pytest       test each mutant with the FMU-level pytest suite too (packages the mutated
#                  FMU in release and runs tests/python: minutes per mutant)
#   --jobs N       mutants built and tested at once (default 1: the build is the bottleneck)
#   --timeout S    seconds a mutant's tests may take (default: cargo-mutants' own, 5 times the
#                  unmutated run and at least 20 s); a wrong equation can make the solver crawl
#                  through tests that fail only after a minute
#   --out DIR      where cargo-mutants writes mutants.out/ (default: the repository root)
#
# The physics and solver mutants run the unit tests only (`--lib`), which keeps each to
# seconds after its incremental build. Needs cargo-mutants: `cargo install cargo-mutants --locked`.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

invocation="$*"
regex="" diff="" shard="" layer=0 list=0 iterate=0 pytest=0 jobs=1 timeout="" out="." files=()
while (($#)); do
    case "$1" in
        --layer) layer=1; shift ;;
        --re) regex="$2"; shift 2 ;;
        --timeout) timeout="$2"; shift 2 ;;
        --in-diff) diff="$2"; shift 2 ;;
        --shard) shard="$2"; shift 2 ;;
        --list) list=1; shift ;;
        --iterate) iterate=1; shift ;;
        --pytest) pytest=1; shift ;;
        --jobs) jobs="$2"; shift 2 ;;
        --out) out="$2"; shift 2 ;;
        -h|--help) sed -n '2,30p' "$0"; exit 0 ;;
        -*) echo "mutants.sh: unknown option $1" >&2; exit 2 ;;
        *) files+=("$1"); shift ;;
    esac
done

if ! command -v cargo-mutants >/dev/null; then
    echo "mutants.sh: cargo-mutants is not installed: cargo install cargo-mutants --locked" >&2
    exit 2
fi

if ((layer)); then
    files+=("fmi/layer/src/**/*.rs" "src/model.rs")
elif ((${#files[@]} == 0)); then
    files=("src/physics/*.rs" "src/solver/*.rs")
fi

# Each mutant is built in a copy of the tree; copying target/ starts that copy warm. The tests
# run under cargo-nextest, which stops at a mutant's first failing test (cargo test would run
# the rest, which a wrong equation slows down).
args=(--copy-target=true --jobs "$jobs" --output "$out" --test-tool nextest)
for f in "${files[@]}"; do
    args+=(--file "$f")
done
# The tests themselves are not mutated.
args+=(--exclude "**/tests.rs" --exclude "**/tests_*.rs" --exclude "**/tests_*/**")
# cargo-mutants (27.1) tests a mutant with its own package's tests unless told otherwise: a
# mutant of fmi/layer/ runs the layer's unit tests and the C-ABI tests of fmi/layer-tests (a
# minimal model on the layer), one of src/model.rs BrakeGroan's unit tests too.
if ((layer)); then
    args+=(--package fmi-layer --package brakegroan)
    args+=(--test-package fmi-layer --test-package fmi-layer-tests --test-package brakegroan)
fi
[[ -n "$regex" ]] && args+=(--re "$regex")
[[ -n "$shard" ]] && args+=(--shard "$shard")
[[ -n "$diff" ]] && args+=(--in-diff "$diff")
[[ -n "$timeout" ]] && args+=(--minimum-test-timeout "$timeout")
((iterate)) && args+=(--iterate)

if ((list)); then
    exec cargo mutants --list "${args[@]}"
fi

# Build and run the unit tests only (-C reaches the build as well as the run), and for the
# layer the C-ABI tests of its minimal model.
args+=(--cargo-arg=--lib)
((layer)) && args+=(--cargo-arg=--test=capabilities)
test_args=()
if ((pytest)); then
    # tests/fmu_suite.rs packages the mutated tree's FMU and runs pytest against it; it is
    # ignored in ordinary runs.
    python="$(scripts/python-env.sh | tail -n 1)"
    export BRAKEGROAN_PYTHON="$python"
    args+=(--cargo-arg=--test --cargo-arg=fmu_suite)
    test_args+=(-- --include-ignored)
fi

mkdir -p "$out"
status=0
cargo mutants "${args[@]}" ${test_args[@]+-- "${test_args[@]}"} || status=$?
# cargo-mutants exits 2 when mutants were missed, 3 on timeouts: the counts say which.
summary="$out/mutants.out"
echo "== scripts/mutants.sh $invocation"
for kind in caught missed unviable timeout; do
    printf '%-9s %s\n' "$kind" "$( (grep -c . "$summary/$kind.txt" 2>/dev/null) || echo 0)"
done
echo "(lists in $summary/{caught,missed,unviable,timeout}.txt)"
exit "$status"
