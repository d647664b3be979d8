#!/usr/bin/env bash
# Fuzzes the FMI 2.0 C ABI under AddressSanitizer (see docs/robustness.md).
#
#   scripts/fuzz.sh [MODE] [SECONDS]
#
# MODE:
#   libfuzzer      (default) the cargo-fuzz targets of fuzz/ (abi_sequence, fmu_state_bytes and
#                  the model-generic abi_sequence_fmi3, hydraulic_sequence_fmi2/3), each
#                  SECONDS long (default 600), under ASan + LeakSanitizer. Stable Rust:
#                  RUSTC_BOOTSTRAP=1 unlocks -Zsanitizer=address; libFuzzer itself is built
#                  from source by the libfuzzer-sys crate with the system C++ compiler.
#   seeded-asan    the seeded driver of tests/abi_random.rs for SECONDS, compiled with
#                  -Zsanitizer=address (no libFuzzer needed).
#   seeded-valgrind the seeded driver for SECONDS under valgrind memcheck (plain build).
#   seeded         the seeded driver for SECONDS, release build, no sanitizer.
#
# cargo-fuzz, if missing, is installed into target/tools/ (not ~/.cargo/bin): after asking when
# run from a terminal, or when FUZZ_INSTALL=1; otherwise the libfuzzer mode stops and says so.
#
# Sanitizer builds use their own target directory ($FUZZ_TARGET_DIR, default
# /tmp/brakegroan-fuzz-target) so they never disturb target/. Logs go to $FUZZ_LOG_DIR
# (default /tmp/brakegroan-fuzz-logs); crashes to fuzz/artifacts/<target>/.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
mode="${1:-libfuzzer}"
seconds="${2:-600}"
target_dir="${FUZZ_TARGET_DIR:-/tmp/brakegroan-fuzz-target}"
logs="${FUZZ_LOG_DIR:-/tmp/brakegroan-fuzz-logs}"
host="$(rustc -vV | sed -n 's/^host: //p')"
mkdir -p "$logs"

# cargo-fuzz, if missing, goes into the project (target/tools), never into ~/.cargo/bin, and
# only when asked: interactively, or with FUZZ_INSTALL=1.
tools="$root/target/tools"
export PATH="$tools/bin:$PATH"

case "$mode" in
libfuzzer)
    if ! command -v cargo-fuzz >/dev/null; then
        if [[ -t 0 ]]; then
            read -r -p "cargo-fuzz is not installed. Install it into $tools (project-local)? [y/N] " answer
            [[ "$answer" == [yY]* ]] || { echo "fuzz.sh: cargo-fuzz is needed for $mode" >&2; exit 2; }
        elif [[ "${FUZZ_INSTALL:-0}" != 1 ]]; then
            echo "fuzz.sh: cargo-fuzz is not installed; rerun with FUZZ_INSTALL=1 to install it into" \
                "$tools, or install it yourself (cargo install cargo-fuzz)" >&2
            exit 2
        fi
        cargo install --locked --root "$tools" cargo-fuzz
    fi
    cd "$root/fuzz"
    export RUSTC_BOOTSTRAP=1 CARGO_TARGET_DIR="$target_dir"
    for t in abi_sequence fmu_state_bytes abi_sequence_fmi3 hydraulic_sequence_fmi2 hydraulic_sequence_fmi3; do
        mkdir -p "corpus/$t"
        cargo fuzz build -s address "$t"
        echo "== $t: ${seconds} s under AddressSanitizer (log: $logs/$t.log)"
        # -timeout: any input taking 10 s is a hang; LeakSanitizer is on (ASan's default).
        cargo fuzz run -s address "$t" -- \
            -max_total_time="$seconds" -timeout=10 -rss_limit_mb=4096 -print_final_stats=1 \
            >"$logs/$t.log" 2>&1 || {
            echo "!! $t found a problem: see $logs/$t.log and fuzz/artifacts/$t/"
            tail -n 60 "$logs/$t.log"
            exit 1
        }
        grep -E '^(Done|stat::)' "$logs/$t.log"
        echo "   corpus: $(ls "corpus/$t" | wc -l) inputs"
    done
    ;;
seeded-asan)
    cd "$root"
    echo "== seeded driver under AddressSanitizer for ${seconds} s (log: $logs/seeded-asan.log)"
    RUSTC_BOOTSTRAP=1 RUSTFLAGS="-Zsanitizer=address" CARGO_TARGET_DIR="$target_dir" \
        BRAKEGROAN_ABI_RANDOM_SECONDS="$seconds" \
        cargo test --release --target "$host" --test abi_random seeded_random_call_sequences \
        -- --nocapture 2>&1 | tee "$logs/seeded-asan.log" | grep -E 'abi_random:|test result|ERROR'
    ;;
seeded-valgrind)
    cd "$root"
    cargo test --release --test abi_random --no-run 2>&1 | tail -n 1
    bin="$(cargo test --release --test abi_random --no-run --message-format=json 2>/dev/null |
        sed -n 's/.*"executable":"\([^"]*\/abi_random-[^"]*\)".*/\1/p' | tail -n 1)"
    echo "== seeded driver under valgrind memcheck for ${seconds} s (log: $logs/seeded-valgrind.log)"
    BRAKEGROAN_ABI_RANDOM_SECONDS="$seconds" valgrind --error-exitcode=99 --leak-check=full \
        --show-leak-kinds=definite,indirect --errors-for-leak-kinds=definite,indirect \
        "$bin" seeded_random_call_sequences --nocapture --test-threads=1 \
        >"$logs/seeded-valgrind.log" 2>&1 || {
        echo "!! valgrind reported errors (or the test failed): $logs/seeded-valgrind.log"
        tail -n 60 "$logs/seeded-valgrind.log"
        exit 1
    }
    grep -E 'abi_random:|ERROR SUMMARY|definitely lost|indirectly lost|test result' \
        "$logs/seeded-valgrind.log"
    ;;
seeded)
    cd "$root"
    BRAKEGROAN_ABI_RANDOM_SECONDS="$seconds" cargo test --release --test abi_random \
        seeded_random_call_sequences -- --nocapture 2>&1 | grep -E 'abi_random:|test result'
    ;;
*)
    echo "unknown mode $mode (libfuzzer | seeded-asan | seeded-valgrind | seeded)" >&2
    exit 2
    ;;
esac
