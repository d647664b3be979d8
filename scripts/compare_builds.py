"""Runs the paper's AT and MT scenarios (scripts/paper/paper.py) through two builds of the FMU and
reports how many output values differ, bit for bit, and by how much.

Used to check that the portable library (glibc 2.17 baseline, cargo-zigbuild) computes what the
library built against the host's glibc computes:

    cargo run --release -p packaging                       # portable: target/fmu/BrakeGroan.fmu
    cargo run --release -p packaging -- --host-glibc --out-dir target/fmu-host
    .venv/bin/python scripts/compare_builds.py target/fmu/BrakeGroan.fmu target/fmu-host/BrakeGroan.fmu
"""
from __future__ import annotations

import pathlib
import sys

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent / "paper"))
import paper  # noqa: E402


def compare(fmu_a: str, fmu_b: str, name: str, h: float = paper.H) -> dict:
    a, b = paper.simulate(fmu_a, name, h=h), paper.simulate(fmu_b, name, h=h)
    values = differing = 0
    largest = 0.0
    columns = [c for c in paper.OUTPUTS + ("brakeNormalForce",)]
    for column in columns:
        x, y = a[column], b[column]
        values += x.size
        same_bits = x.view(np.uint64) == y.view(np.uint64)
        differing += int(np.count_nonzero(~same_bits))
        if not same_bits.all():
            largest = max(largest, float(np.max(np.abs(x - y))))
    events_equal = [e[:2] for e in a.events] == [e[:2] for e in b.events]
    return dict(name=name, h=h, values=values, differing=differing, largest=largest,
                switches=(len(a.events), len(b.events)),
                transitions=(int(a["stickSlipTransitions"][-1]),
                             int(b["stickSlipTransitions"][-1])),
                events_equal=events_equal)


def main(argv) -> int:
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    status = 0
    for name, h in (("AT", paper.H), ("MT", paper.H), ("AT", 1.0 / paper.WAV_RATE)):
        r = compare(argv[0], argv[1], name, h)
        print(f"{r['name']} h = {r['h']:.6g} s: {r['differing']} of {r['values']} output values "
              f"differ (largest difference {r['largest']:.3g}); stickSlipTransitions "
              f"{r['transitions'][0]} / {r['transitions'][1]}; logged switches "
              f"{r['switches'][0]} / {r['switches'][1]}, "
              f"{'the same times to 12 decimals' if r['events_equal'] else 'DIFFERENT times'}")
        status |= r["differing"] > 0 or not r["events_equal"]
    return int(status)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
