#!/usr/bin/env bash
# valgrind memcheck over BrakeGroan as importers use it (figures in docs/robustness.md):
#   simulate  fmpy's simulate_fmu over the AT paper scenario
#             (Fn(t) = 76.8/(0.12*0.6) + 15 - 30 tanh(t/0.4), Td = 76.8 N.m, Tv = 0),
#             $VALGRIND_STOP s (default 2) at 1e-4 s;
#   cycles    $VALGRIND_CYCLES (default 1000) load / instantiate / initialize / step / terminate /
#             free / unload cycles through fmpy's FMU2Slave (fmpy dlclose()s at freeInstance);
#   rust      the Rust integration tests tests/threads.rs and tests/abi_random.rs (debug build)
#             run natively under memcheck (skipped with VALGRIND_SKIP_RUST=1; the two fmpy runs
#             are skipped with VALGRIND_SKIP_PYTHON=1).
#
# Python itself leaks by design at exit ("possibly lost", interned objects...), so the verdict
# looks only at error and leak records with a frame in BrakeGroan.so (or, for the Rust test
# binaries, in brakegroan code): the script fails if any has one, or if a definitely-lost block
# was allocated from our library. PYTHONMALLOC=malloc lets memcheck see Python's allocations.
#
# Usage: scripts/valgrind.sh            (builds and packages the FMU first)
#        BRAKEGROAN_FMU=path/to/BrakeGroan.fmu scripts/valgrind.sh
# Logs: $VALGRIND_LOG_DIR (default /tmp/brakegroan-valgrind).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
logs="${VALGRIND_LOG_DIR:-/tmp/brakegroan-valgrind}"
stop="${VALGRIND_STOP:-2}"
cycles="${VALGRIND_CYCLES:-1000}"
python="${PYTHON:-$root/.venv/bin/python}"
mkdir -p "$logs"
command -v valgrind >/dev/null || { echo "valgrind is not installed" >&2; exit 2; }
[ -x "$python" ] || python="$(scripts/python-env.sh | tail -n 1)"

fmu="${BRAKEGROAN_FMU:-$(cargo run --quiet --release -p packaging | tail -n 1)}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
"$python" -c "import sys, zipfile; zipfile.ZipFile(sys.argv[1]).extractall(sys.argv[2])" \
    "$fmu" "$work/fmu"

cat >"$work/driver.py" <<'EOF'
import sys
import numpy as np
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave

mode, unzipdir = sys.argv[1], sys.argv[2]
md = read_model_description(unzipdir)
vr = {v.name: v.valueReference for v in md.modelVariables}
if mode == "simulate":
    stop = float(sys.argv[3])
    h = 1e-4
    t = np.arange(int(round(stop / h)) + 1) * h
    signals = np.zeros(t.size, dtype=[("time", np.double), ("brakeNormalForce", np.double),
                                      ("driveTorque", np.double), ("slopeTorque", np.double)])
    signals["time"] = t
    signals["brakeNormalForce"] = 76.8 / (0.12 * 0.6) + 15 - 30 * np.tanh(t / 0.4)
    signals["driveTorque"] = 76.8
    result = simulate_fmu(unzipdir, start_time=0.0, stop_time=stop, step_size=h,
                          output_interval=h, input=signals, validate=False,
                          output=["slipVelocity", "brakeTorque", "sticking",
                                  "stickSlipTransitions"])
    assert np.all(np.isfinite(result["slipVelocity"]))
    print(f"simulated {stop} s in {len(result) - 1} steps: "
          f"{int(result['stickSlipTransitions'][-1])} stick<->slip transitions, "
          f"max |slip| {np.abs(result['slipVelocity']).max():.4f} rad/s")
elif mode == "cycles":
    n = int(sys.argv[3])
    for i in range(n):
        fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                        modelIdentifier=md.coSimulation.modelIdentifier, instanceName=f"c{i}")
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.setReal([vr["brakeNormalForce"]], [1000.0])
        fmu.exitInitializationMode()
        fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-3)
        fmu.getReal([vr["slipVelocity"]])
        fmu.terminate()
        fmu.freeInstance()              # fmi2FreeInstance, then dlclose
    print(f"{n} load/instantiate/free/unload cycles")
EOF

# Splits a memcheck log into records and keeps those that involve our code.
cat >"$work/ours.py" <<'EOF'
import re, sys
log, pattern = sys.argv[1], re.compile(sys.argv[2])
text = open(log, errors="replace").read()
records, current = [], []
for line in text.splitlines():
    body = re.sub(r"^==\d+== ?", "", line)
    if not body.strip():
        if current:
            records.append(current)
        current = []
    else:
        current.append(body)
if current:
    records.append(current)
errors = [r for r in records if re.match(r"(Invalid|Conditional|Use of uninit|Syscall param|"
                                          r"Mismatched|Source and destination|Argument)", r[0])]
leaks = [r for r in records if re.search(r"are (definitely|indirectly|possibly) lost", r[0])]
ours_err = [r for r in errors if any(pattern.search(l) for l in r)]
ours_leak = [r for r in leaks if any(pattern.search(l) for l in r)]
definite_ours = [r for r in ours_leak if "definitely" in r[0] or "indirectly" in r[0]]
summary = re.findall(r"ERROR SUMMARY: .*", text)
lost = {k: re.findall(rf"{k} lost: ([\d,]+ bytes in [\d,]+ blocks)", text)
        for k in ("definitely", "indirectly", "possibly")}
print(f"  whole process: {summary[-1] if summary else 'no summary'}; "
      f"definitely lost {lost['definitely'][-1] if lost['definitely'] else '0 bytes'}, "
      f"indirectly {lost['indirectly'][-1] if lost['indirectly'] else '0 bytes'}, "
      f"possibly {lost['possibly'][-1] if lost['possibly'] else '0 bytes'}")
findings = ours_err + definite_ours
print(f"  with a frame in our code: {len(ours_err)} error records, {len(ours_leak)} leak records "
      f"({len(definite_ours)} definitely/indirectly lost)")
for r in findings[:5]:
    print("    FINDING: " + "\n    ".join(r[:14]))
others = len(ours_leak) - len(definite_ours)
if others:
    # Memory still referenced at exit (e.g. a thread-local buffer of the Rust standard library
    # or of matrixmultiply, reached through our frames): not a leak of ours, so not a finding.
    print(f"  {others} 'possibly lost' record(s) at exit with a frame in our code: not findings "
          f"(memory still referenced at exit; details in {log})")
print(f"  verdict: {'FAIL' if findings else 'pass'}")
sys.exit(1 if findings else 0)
EOF

memcheck=(valgrind --tool=memcheck --leak-check=full --show-leak-kinds=all --num-callers=40
    --track-origins=yes)
status=0
run_python() {
    local name="$1"; shift
    echo "== $name: valgrind memcheck (log: $logs/$name.log)"
    local t0=$SECONDS
    PYTHONMALLOC=malloc "${memcheck[@]}" --log-file="$logs/$name.log" \
        "$python" "$work/driver.py" "$name" "$work/fmu" "$@" | sed 's/^/  /'
    echo "  wall time $((SECONDS - t0)) s"
    "$python" "$work/ours.py" "$logs/$name.log" 'BrakeGroan\.so|brakegroan::' || status=1
}
if [ "${VALGRIND_SKIP_PYTHON:-0}" != 1 ]; then
    run_python simulate "$stop"
    run_python cycles "$cycles"
fi

if [ "${VALGRIND_SKIP_RUST:-0}" != 1 ]; then
    for test in threads abi_random; do
        bin="$(cargo test --test "$test" --no-run --message-format=json 2>/dev/null |
            "$python" -c 'import json, sys
for line in sys.stdin:
    m = json.loads(line)
    if m.get("reason") == "compiler-artifact" and m["target"]["name"] == sys.argv[1] \
            and "test" in m["target"]["kind"] and m.get("executable"):
        print(m["executable"])' "$test" | tail -n 1)"
        echo "== rust test $test: valgrind memcheck (log: $logs/rust-$test.log, binary $bin)"
        t0=$SECONDS
        "${memcheck[@]}" --log-file="$logs/rust-$test.log" "$bin" --test-threads=2 2>&1 |
            { grep -E '^test result' || true; } | sed 's/^/  /'
        echo "  wall time $((SECONDS - t0)) s"
        "$python" "$work/ours.py" "$logs/rust-$test.log" 'brakegroan::|abi_random::|threads::' ||
            status=1
    done
fi
if [ "$status" = 0 ]; then
    echo "valgrind.sh: PASS: no memcheck error and no definite or indirect leak in BrakeGroan's code"
else
    echo "valgrind.sh: FAIL: memcheck findings in BrakeGroan's code (see FINDING above and $logs)"
fi
exit $status
