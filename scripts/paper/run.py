"""Runs the paper's AT and MT creep-groan scenarios on the BrakeGroan FMU through fmpy and
writes, into --out (default results/):

  AT.csv, MT.csv                 time, every output and brakeNormalForce, every 1e-4 s
  AT-events.csv, MT-events.csv   every stick/slip switch the FMU logged (exact times)
  AT-brake-acceleration.wav      the AT brake (caliper) acceleration, 48 kHz, 16-bit, normalised
  AT-brake-acceleration.json     its scale: rad/s2 at full scale, and the mean taken off
  figures/*.png                  the figures mirroring the paper's

With --update-docs the figures are also copied to docs/figures/ (for the README).
Usage: run.py [--fmu PATH] [--out DIR] [--update-docs] [--no-wav] [--no-figures]
"""
from __future__ import annotations

import argparse
import pathlib
import shutil
import sys
import time

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import paper  # noqa: E402

DOCS_FIGURES = paper.ROOT / "docs" / "figures"
MAX_FIGURE_BYTES = 300_000


def default_fmu() -> pathlib.Path:
    return paper.ROOT / "target" / "fmu" / "BrakeGroan.fmu"


def run_scenarios(fmu: str, out: pathlib.Path, names=("AT", "MT"), total=None) -> dict:
    """Simulates and writes <name>.csv and <name>-events.csv; returns the runs."""
    runs = {}
    total = total or len(names)
    for i, name in enumerate(names, 1):
        description = paper.SCENARIOS[name][0]
        print(f"[{i}/{total}] {name} ({description}): {paper.T_END:g} s at h = {paper.H:g} s ...",
              end="", flush=True)
        run = paper.simulate(fmu, name)
        paper.write_csv(run, out / f"{name}.csv")
        paper.write_events(run, out / f"{name}-events.csv")
        runs[name] = run
        print(f" {run['time'].size} samples, {len(run.events)} switches, "
              f"{run.wall:.1f} s -> {out / (name + '.csv')}", flush=True)
    return runs


def run_wav(fmu: str, out: pathlib.Path, step: int, total: int) -> pathlib.Path:
    """The AT brake acceleration at 48 kHz (communication step 1/48000 s) as a WAV file."""
    h = 1.0 / paper.WAV_RATE
    print(f"[{step}/{total}] AT brake acceleration for the WAV: {paper.T_END:g} s at "
          f"h = 1/{paper.WAV_RATE} s ...", end="", flush=True)
    run = paper.simulate(fmu, "AT", h=h, outputs=("brakeAcceleration",))
    path = out / "AT-brake-acceleration.wav"
    paper.write_wav(run["brakeAcceleration"], paper.WAV_RATE, path)
    print(f" {run['time'].size} samples, {run.wall:.1f} s -> {path}", flush=True)
    return path


def make_figures(runs: dict, out: pathlib.Path) -> list:
    import figures

    summaries = {name: paper.summary(run) for name, run in runs.items()}
    paths = figures.all_figures(runs, summaries, out / "figures")
    for p in paths:
        size = p.stat().st_size
        if size > MAX_FIGURE_BYTES:
            raise RuntimeError(f"{p} is {size} bytes (> {MAX_FIGURE_BYTES})")
    return paths


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--fmu", default=str(default_fmu()), help="the FMU (default: %(default)s)")
    ap.add_argument("--out", default=str(paper.ROOT / "results"), help="output directory")
    ap.add_argument("--update-docs", action="store_true", help="copy figures to docs/figures/")
    ap.add_argument("--no-wav", action="store_true", help="skip the 48 kHz WAV run")
    ap.add_argument("--no-figures", action="store_true", help="skip the figures")
    args = ap.parse_args(argv)
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    total = 2 + (not args.no_wav)
    runs = run_scenarios(args.fmu, out, total=total)
    if not args.no_wav:
        run_wav(args.fmu, out, 3, total)
    if not args.no_figures:
        paths = make_figures(runs, out)
        print(f"figures: {len(paths)} in {out / 'figures'}")
        if args.update_docs:
            DOCS_FIGURES.mkdir(parents=True, exist_ok=True)
            for p in paths:
                shutil.copy2(p, DOCS_FIGURES / p.name)
            print(f"figures copied to {DOCS_FIGURES}")
    print(f"scenarios done in {time.perf_counter() - start:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
