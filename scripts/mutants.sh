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
#                  FMU states, both ABIs) and each model's side of its model trait (src/model.rs,
#                  models/hydraulic-brake/src/model.rs) instead, in three runs written to
#                  OUT/layer, OUT/brakegroan-model and OUT/hydraulic-model
#   --part NAME    with --layer, only that run (layer, brakegroan-model or hydraulic-model)
#   --re REGEX     only mutants whose description matches (e.g. 'Curvature|lift_off')
#   --shard K/N    the K-th of N slices of the mutants (K from 0), to spread a full run out
#   --shuffle      test the mutants in random order (a run stopped early is a random sample)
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
part="" regex="" diff="" shard="" shuffle=0 layer=0 list=0 iterate=0 pytest=0 jobs=1 timeout="" out="." files=()
while (($#)); do
    case "$1" in
        --layer) layer=1; shift ;;
        --part) part="$2"; shift 2 ;;
        --re) regex="$2"; shift 2 ;;
        --timeout) timeout="$2"; shift 2 ;;
        --in-diff) diff="$2"; shift 2 ;;
        --shard) shard="$2"; shift 2 ;;
        --list) list=1; shift ;;
        --shuffle) shuffle=1; shift ;;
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

# Each mutant is built in a copy of the tree; copying target/ starts that copy warm. The tests
# run under cargo-nextest, which stops at a mutant's first failing test (cargo test would run
# the rest, which a wrong equation slows down).
common=(--copy-target=true --jobs "$jobs" --test-tool nextest)
# The tests themselves are not mutated.
common+=(--exclude "**/tests.rs" --exclude "**/tests_*.rs" --exclude "**/tests_*/**")
[[ -n "$regex" ]] && common+=(--re "$regex")
[[ -n "$shard" ]] && common+=(--shard "$shard")
[[ -n "$diff" ]] && common+=(--in-diff "$diff")
[[ -n "$timeout" ]] && common+=(--minimum-test-timeout "$timeout")
((iterate)) && common+=(--iterate)
((shuffle)) && common+=(--shuffle)

test_args=()
if ((pytest)); then
    # tests/fmu_suite.rs packages the mutated tree's FMU and runs pytest against it; it is
    # ignored in ordinary runs.
    python="$(scripts/python-env.sh | tail -n 1)"
    export BRAKEGROAN_PYTHON="$python"
    test_args+=(-- --include-ignored)
fi

# One cargo-mutants run: its output directory, then its own arguments.
status=0
run() {
    local dir="$1"
    shift
    [[ -n "$part" && "$(basename "$dir")" != "$part" ]] && return
    local args=("${common[@]}" --output "$dir" "$@")
    if ((list)); then
        cargo mutants --list "${args[@]}"
        return
    fi
    mkdir -p "$dir"
    local s=0
    cargo mutants "${args[@]}" ${test_args[@]+-- "${test_args[@]}"} || s=$?
    # cargo-mutants exits 2 when mutants were missed, 3 on timeouts: the counts say which.
    ((s > status)) && status=$s
    echo "== scripts/mutants.sh $invocation: $dir/mutants.out"
    for kind in caught missed unviable timeout; do
        printf '%-9s %s\n' "$kind" "$(cat "$dir/mutants.out/$kind.txt" 2>/dev/null | grep -c .)"
    done
}

# With --pytest, each mutant of the model crate also runs tests/fmu_suite.rs.
model_tests=(--cargo-arg=--lib)
((pytest)) && model_tests+=(--cargo-arg=--test --cargo-arg=fmu_suite)

if ((layer)); then
    # cargo-mutants (27.1) tests a mutant with its own package's tests unless told otherwise.
    # The layer's mutants run the layer's unit tests and every test of fmi/layer-tests (its
    # C-ABI suite over a minimal model); each model's side of the trait runs that model's tests
    # (BrakeGroan's unit tests; all of HydraulicBrake's, most of them through the C ABI).
    run "$out/layer" --file "fmi/layer/src/**/*.rs" --package fmi-layer \
        --test-package fmi-layer --test-package fmi-layer-tests
    run "$out/brakegroan-model" --file src/model.rs --package brakegroan "${model_tests[@]}"
    run "$out/hydraulic-model" --file models/hydraulic-brake/src/model.rs \
        --package hydraulic-brake
else
    ((${#files[@]} == 0)) && files=("src/physics/*.rs" "src/solver/*.rs")
    file_args=()
    for f in "${files[@]}"; do
        file_args+=(--file "$f")
    done
    # The physics and solver run the unit tests only (-C reaches the build as well as the run).
    run "$out" "${file_args[@]}" "${model_tests[@]}"
fi
((list)) || echo "(lists in each directory's mutants.out/{caught,missed,unviable,timeout}.txt)"
exit "$status"
