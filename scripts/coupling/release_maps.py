"""The release map through the hydraulics beside the force-driven one: `brakegroan sweep` of
examples/coupled-release.toml (the pedal released, HydraulicBrake feeding BrakeGroan, both
vehicles) and of examples/release-AT.toml and release-MT.toml (the pad force released), and
where the classes lie in terms of the pad force the release ends at.

    .venv/bin/python scripts/coupling/release_maps.py [--out results/release-maps] [--workers 2]
        [--coupled SPEC] [--force SPEC ...] [--update-docs]

Writes into --out: one sweep folder per spec (runs.parquet, the heatmap) and release-maps.md,
the two tables docs/coupling.md shows. --update-docs copies the coupled heatmap to
docs/figures/groan-map-coupled-release.png and rewrites the tables in docs/coupling.md.

The end pad force of a run: for a force release, Fm - beta tanh(stop / tau); for a pedal
release, the hydraulic FMU's static pad force (initialized at that pedal force) at the end
pedal pedal_hold - beta tanh(stop / tau) (or pedal_hold - beta for the cosine profile).
"""
from __future__ import annotations

import argparse
import math
import pathlib
import shutil
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import coupling as c  # noqa: E402

from brakegroan.spec import Spec  # noqa: E402
from brakegroan.sweep import default_system, sweep  # noqa: E402

CLASSES = ("holds", "slides", "locks", "transient groan", "sustained groan", "irregular",
           "failed")
BEGIN = "<!-- release maps: begin (scripts/coupling/release_maps.py --update-docs) -->"
END = "<!-- release maps: end -->"


def shape(profile: str, t: float, tau: float) -> float:
    """How far a release of depth 1 has gone at t (the profiles of docs/sweeps.md)."""
    if profile == "cosine":
        return 0.5 * (1.0 - math.cos(math.pi * min(max(t / tau, 0.0), 1.0)))
    return math.tanh(t / tau)


def end_forces(spec: Spec, rows: list, static) -> list:
    """The pad force (N) each run's release ends at."""
    s = spec.scenario
    out = []
    for r in rows:
        beta, tau = r.get("beta", s["beta"]), r.get("tau", s["tau"])
        drop = beta * shape(s["profile"], s["stop_time"], tau)
        if spec.coupled:
            out.append(static(r.get("pedal_hold", s["pedal_hold"]) - drop))
        else:
            slip = s["slip_line"] or c.SLIP_LINE
            out.append(slip + beta / 2.0 + s["force_offset"] - drop)
    return out


def ranges_table(maps: dict) -> str:
    """Per vehicle and drive: the end pad force (/ slip line) over the runs of each class."""
    lines = ["| vehicle | released | " + " | ".join(CLASSES[:-1]) + " |",
             "|---" * (len(CLASSES) + 1) + "|"]
    for (vehicle, drive), runs in maps.items():
        cells = []
        for k in CLASSES[:-1]:
            ratios = [f / c.SLIP_LINE for r, f in runs if r["class"] == k]
            cells.append(f"{min(ratios):.2f} to {max(ratios):.2f} ({len(ratios)})" if ratios
                         else "-")
        lines.append(f"| {vehicle} | {drive} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def bands(runs: list) -> str:
    """The classes along beta as contiguous bands: `1-3 holds; 3.5-5 sustained groan; ...`."""
    runs = sorted(runs, key=lambda r: r["beta"])
    parts, start = [], 0
    for i in range(1, len(runs) + 1):
        if i == len(runs) or runs[i]["class"] != runs[start]["class"]:
            a, b = runs[start]["beta"], runs[i - 1]["beta"]
            parts.append((f"{a:g}" if a == b else f"{a:g}-{b:g}") + f" {runs[start]['class']}")
            start = i
    return "; ".join(parts)


def bands_table(rows: list) -> str:
    lines = ["| vehicle | tau (s) | classes along the pedal depth beta (N) |", "|---|---|---|"]
    for vehicle in sorted({r["vehicle"] for r in rows}):
        for tau in sorted({r["tau"] for r in rows}):
            sel = [r for r in rows if r["vehicle"] == vehicle and r["tau"] == tau]
            lines.append(f"| {vehicle} | {tau:.4g} | {bands(sel)} |")
    return "\n".join(lines)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "results" / "release-maps"))
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--coupled", default=str(ROOT / "examples" / "coupled-release.toml"))
    ap.add_argument("--force", nargs="+", default=[str(ROOT / "examples" / f"release-{v}.toml")
                                                   for v in ("AT", "MT")])
    ap.add_argument("--update-docs", action="store_true")
    args = ap.parse_args(argv)
    out = pathlib.Path(args.out)
    coupled = Spec.load(args.coupled)
    system = pathlib.Path(coupled.system or default_system())
    brake = c.StaticBrake(c.hydraulic_fmu_in(system))
    cache = {}

    def static(pedal):
        if pedal not in cache:
            cache[pedal] = brake.normal_force(pedal)
        return cache[pedal]

    maps, coupled_rows = {}, []
    for path, spec in [(p, Spec.load(p)) for p in args.force] + [(args.coupled, coupled)]:
        folder = out / pathlib.Path(path).stem
        rows = sweep(spec, folder, workers=args.workers, progress=False, overwrite=True,
                     echo=lambda *_: None)
        forces = end_forces(spec, rows, static)
        drive = "pedal (through the hydraulics)" if spec.coupled else "pad force"
        for r, f in zip(rows, forces):
            vehicle = r.get("vehicle", spec.scenario["vehicle"])
            maps.setdefault((vehicle, drive), []).append((r, f))
        if spec.coupled:
            coupled_rows = rows
            figure = next(folder.glob("heatmap-*.png"))
    maps = dict(sorted(maps.items()))
    text = ("End pad force of the release / slip line (1066.67 N), lowest to highest, over the "
            "runs of each class (their number):\n\n" + ranges_table(maps)
            + "\n\nThe coupled map along the pedal depth, for each release time:\n\n"
            + bands_table(coupled_rows) + "\n")
    (out / "release-maps.md").write_text(text)
    print(text)
    if args.update_docs:
        shutil.copy(figure, ROOT / "docs" / "figures" / "groan-map-coupled-release.png")
        doc = ROOT / "docs" / "coupling.md"
        head, rest = doc.read_text().split(BEGIN)
        tail = rest.split(END)[1]
        doc.write_text(head + BEGIN + "\n" + text + END + tail)


if __name__ == "__main__":
    main()
