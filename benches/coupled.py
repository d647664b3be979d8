"""What a coupled run costs: the native runner's coupled system (HydraulicBrake feeding
BrakeGroan, `[scenario] input = "pedal"`) against its parts run alone by the same runner, and
against OSP libcosim on the same system (BrakeSystem.ssp's DirectAT.ssd), interleaved.

    cargo run --release -p packaging
    .venv/bin/python benches/coupled.py [--rounds 7] [--runs 20] [--libcosim-runs 3]

Each round runs, one after the other in this process: --runs coupled runs; --runs BrakeGroan
runs alone, fed the pad force the coupled run gave it (the same switches: checked); --runs
HydraulicBrake runs alone with the same pedal (the pad force read every step, as the coupled
run does); and --libcosim-runs libcosim runs of the system (a new execution per run, the pedal
set before every step from Python, as a pedal release needs; the same execution's stepping
alone, timed from the first step; and libcosim stepping on its own, the pedal held and
`simulate_until` the end, no Python per step). A run's time is the runner's own wall time (reset,
initialization, stepping). Reported: the median per-run time of each over all rounds, and the
coupled run against the sum of its parts.
"""
from __future__ import annotations

import argparse
import json
import math
import pathlib
import statistics
import sys
import tempfile
import time
import zipfile

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "python"))
sys.path.insert(0, str(ROOT / "scripts" / "coupling"))

from brakegroan.coupled import CoupledNativeEngine, System  # noqa: E402
from brakegroan.engines import NativeEngine  # noqa: E402
from brakegroan.fmu import unzipped  # noqa: E402
from brakegroan.spec import Spec  # noqa: E402

HOLD = 29.171       # N of pedal: 1.75 x the slip line through HydraulicBrake (docs/coupling.md)
# The scenario of the map in docs/coupling.md: a 1 s release by 3.6 N of pedal (groans on).
SCENARIO = {"input": "pedal", "profile": "cosine", "pedal_hold": HOLD, "beta": 3.6, "tau": 1.0,
            "stop_time": 2.0, "step_size": 2.5e-4, "vehicle": "AT"}


def median_ms(values) -> float:
    return 1e3 * statistics.median(values)


def libcosim_run(unpacked, pedal, steps: int, h: float) -> tuple:
    """(whole run, stepping only) in seconds: a new execution of DirectAT.ssd, the pedal set
    before every step."""
    from coupling import Libcosim

    begin = time.perf_counter()
    cosim = Libcosim(unpacked, "DirectAT.ssd", h)
    cosim.initial("HydraulicBrake", "pedalForce", pedal(0.0))
    stepping = time.perf_counter()
    for k in range(steps):
        cosim.set("HydraulicBrake", "pedalForce", pedal(k * h))
        cosim.execution.step(1)
    end = time.perf_counter()
    return end - begin, end - stepping, cosim.integer("BrakeGroan", "stickSlipTransitions")


def libcosim_held(unpacked, steps: int, h: float) -> float:
    """Seconds of libcosim's own stepping with nothing set from Python: the pedal held at
    HOLD, `simulate_until` the end."""
    from coupling import Libcosim

    cosim = Libcosim(unpacked, "DirectAT.ssd", h)
    cosim.initial("HydraulicBrake", "pedalForce", HOLD)
    begin = time.perf_counter()
    assert cosim.execution.simulate_until(round(steps * h * 1e9))
    return time.perf_counter() - begin


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--system", default=str(ROOT / "target" / "fmu" / "BrakeSystem.ssp"))
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--runs", type=int, default=20)
    ap.add_argument("--libcosim-runs", type=int, default=3)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()

    system = System.read(args.system)
    d = system.description
    spec = Spec.from_dict({"scenario": SCENARIO})
    coupled_case = spec.resolve(d, {}).case
    probe = spec.probe(d)
    folder = unzipped(system)
    coupled = CoupledNativeEngine(d, folder)
    brake = NativeEngine(d.parts[d.brake], folder / d.brake)
    hydraulics = NativeEngine(d.parts[d.hydraulics], folder / d.hydraulics)
    groan_vars = d.parts[d.brake].variables
    force_vr = groan_vars[d.force_input].vr

    # The pad force BrakeGroan was given over each step of the coupled run, for the run alone.
    first = coupled.run([coupled_case], probe, [(force_vr, "Real")])[0]
    fed = list(memoryview(first["trace"]).cast("d"))[1:]
    brake_case, hyd_case = coupled_case[0], coupled_case[1]
    alone_case = (brake_case[0], brake_case[1] + [(force_vr, "samples", fed)], *brake_case[2:])
    alone = brake.run([alone_case], probe)[0]
    assert alone["switch_times"] == first["switch_times"] and alone["transitions"] == \
        first["transitions"], "BrakeGroan alone does not see the coupled run's switches"
    out_vr = d.parts[d.hydraulics].variables[d.force_output].vr
    hyd_probe = ((out_vr, "Real"), (out_vr, "Real"), None)

    h, steps = SCENARIO["step_size"], round(SCENARIO["stop_time"] / SCENARIO["step_size"])
    tau, beta = SCENARIO["tau"], SCENARIO["beta"]

    def pedal(t):
        return HOLD - beta * 0.5 * (1.0 - math.cos(math.pi * min(max(t / tau, 0.0), 1.0)))

    scratch = tempfile.TemporaryDirectory(prefix="coupled-bench-")
    unpacked = pathlib.Path(scratch.name)
    zipfile.ZipFile(args.system).extractall(unpacked)
    times = {k: [] for k in ("coupled", "brake", "hydraulics", "libcosim", "libcosim_stepping",
                             "libcosim_held")}
    for _ in range(args.rounds):
        times["coupled"] += [o["wall"] for o in coupled.run([coupled_case] * args.runs, probe)]
        times["brake"] += [o["wall"] for o in brake.run([alone_case] * args.runs, probe)]
        times["hydraulics"] += [o["wall"] for o in hydraulics.run([hyd_case] * args.runs,
                                                                    hyd_probe)]
        for _ in range(args.libcosim_runs):
            whole, stepping, switches = libcosim_run(unpacked, pedal, steps, h)
            assert switches == first["transitions"], (switches, first["transitions"])
            times["libcosim"].append(whole)
            times["libcosim_stepping"].append(stepping)
            times["libcosim_held"].append(libcosim_held(unpacked, steps, h))
    scratch.cleanup()
    ms = {k: median_ms(v) for k, v in times.items()}
    parts = ms["brake"] + ms["hydraulics"]
    result = {"steps": steps, "switches": first["transitions"], "rounds": args.rounds,
              "median_ms": ms, "coupled_over_parts": ms["coupled"] / parts,
              "libcosim_over_coupled": ms["libcosim"] / ms["coupled"]}
    if args.json:
        print(json.dumps(result))
        return
    print(f"{steps} steps of {h:g} s, {first['transitions']} switches; {args.rounds} rounds, "
          f"median per run:")
    print("| run | ms per run |\n|---|---|")
    for k, label in (("coupled", "coupled, native runner"),
                     ("brake", "BrakeGroan alone, native runner, the same pad force"),
                     ("hydraulics", "HydraulicBrake alone, native runner, the same pedal"),
                     ("libcosim", "libcosim, whole run (execution made, pedal set each step)"),
                     ("libcosim_stepping", "libcosim, stepping only"),
                     ("libcosim_held", "libcosim, pedal held: `simulate_until`, nothing set "
                      "from Python")):
        print(f"| {label} | {ms[k]:.2f} |")
    print(f"coupled / (BrakeGroan alone + HydraulicBrake alone) = "
          f"{result['coupled_over_parts']:.2f}; libcosim whole run / coupled = "
          f"{result['libcosim_over_coupled']:.0f}")


if __name__ == "__main__":
    main()
