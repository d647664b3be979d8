#!/usr/bin/env bash
# BrakeGroan's main command: builds the FMU, ensures the Python venv, runs the paper's AT and MT
# creep-groan scenarios through fmpy and writes into results/ (or --out DIR):
#   AT.csv, MT.csv (time, every output, brakeNormalForce), AT-events.csv, MT-events.csv,
#   AT-brake-acceleration.wav (48 kHz, 16-bit) with its scale in AT-brake-acceleration.json,
#   figures/*.png and validation.md; with BrakeSystem.ssp also coupled-{slow,fast}-release.csv
#   and figures/coupled-release.png.
# --update-docs also copies the figures to docs/figures/ and the report to docs/validation.md,
# and redraws the model schematic packaging/model.png.
# BRAKEGROAN_FMU=path uses that FMU instead of building one.
#
# usage: scripts/main.sh [--update-docs] [--out DIR]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

out="$root/results"
update=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --update-docs) update=(--update-docs); shift ;;
    --out) out="$2"; shift 2 ;;
    --out=*) out="${1#--out=}"; shift ;;
    -h|--help) sed -n '2,/^# usage:/p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "main.sh: unknown argument $1 (try --help)" >&2; exit 2 ;;
  esac
done
# --out is relative to the caller's directory; everything else runs from the repository root.
mkdir -p "$out"
out="$(cd "$out" && pwd)"
cd "$root"
SECONDS=0

echo "== Python venv (with cargo-zigbuild and zig for the portable build)"
python="$(scripts/python-env.sh | tail -n 1)"
echo "$python"

echo "== FMU"
if [[ -n "${BRAKEGROAN_FMU:-}" ]]; then
  fmu="$BRAKEGROAN_FMU"
else
  fmu="$(cargo run --quiet --release -p packaging | tail -n 1)"
fi
echo "$fmu"

echo "== modal analysis (cargo run --release --bin modes -- AT|MT)"
for vehicle in AT MT; do
  cargo run --quiet --release --bin modes -- "$vehicle"
  echo
done

echo "== paper scenarios (fmpy)"
"$python" scripts/paper/run.py --fmu "$fmu" --out "$out" "${update[@]}"

echo "== coupled slow pedal release (BrakeSystem.ssp through fmpy)"
ssp="$(dirname "$fmu")/BrakeSystem.ssp"
if [[ -f "$ssp" ]]; then
  "$python" scripts/coupling/release.py --quick --ssp "$ssp" --out "$out" "${update[@]}"
else
  echo "no $ssp: packaging writes it once HydraulicBrake.fmu is built"
fi

echo "== validation report"
"$python" scripts/paper/report.py --results "$out" --output "$out/validation.md"
if [[ ${#update[@]} -gt 0 ]]; then
  cp "$out/validation.md" "$root/docs/validation.md"
  echo "copied to $root/docs/validation.md"
  "$python" scripts/model_png.py
fi

echo "== done in ${SECONDS} s: results in $out"
