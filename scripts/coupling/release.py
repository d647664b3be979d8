"""How creep groan depends on the pedal release, through BrakeSystem.ssp.

The two release scenarios run in fmpy's SSP loop; the release map in libcosim (it has no
first-step dropout, see docs/coupling.md); the convergence study in both.
Writes into --out (default results/): coupled-slow-release.csv, coupled-fast-release.csv,
coupled-release-map.csv, coupled-convergence.csv, coupling.json (every number docs/coupling.md
quotes) and figures/coupled-release.png, figures/coupled-release-map.png. --update-docs copies
the figures to docs/figures/ and rewrites the measured section of docs/coupling.md.
--quick runs the two scenarios only.

usage: release.py [--ssp target/fmu/BrakeSystem.ssp] [--out DIR] [--update-docs] [--quick]
"""
from __future__ import annotations

import argparse
import json
import pathlib
import shutil
import sys

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import coupling as c  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2]
STOP = c.RELEASE_START + 2.0  # s: 2 s after the release starts
STEP = 2.5e-4  # s: communication step of the scenarios and the map
CONVERGENCE_STEPS = (1e-3, 5e-4, 2.5e-4, 1e-4)
CONVERGENCE_STOP = 1.2  # s: the release and the first groan cycles (first slip near 1.01 s)
MAP_TIMES = (0.05, 0.2, 0.5, 1.0, 1.5)  # s
MAP_DEPTHS = (0.0, 0.5, 0.9, 0.97, 0.986, 1.02)  # end pad force / slip line


def after_release(run):
    """The run from the release start on: fmpy's first step drops every input to 0 (see
    docs/coupling.md), and the transient that causes has settled by then."""
    keep = run["time"] >= c.RELEASE_START
    return {k: v[keep] for k, v in run.items()}


def outcome(run) -> c.Outcome:
    r = after_release(run)
    counted = r["stickSlipTransitions"] - r["stickSlipTransitions"][0]
    return c.classify(r["time"], counted, r["sticking"], r["slipVelocity"])


def write_csv(path, run, names):
    table = np.column_stack([np.asarray(run[n], dtype=float) for n in names])
    np.savetxt(path, table, delimiter=",", header=",".join(names), comments="", fmt="%.10g")


def scenarios(ssp, brake):
    runs = {}
    for name, end, duration in (("slow", c.PARTIAL_FORCE, 1.0), ("fast", 0.0, 0.05)):
        pedal = c.release(brake, end, duration)
        runs[name] = (pedal, c.coupled(ssp, "AT", pedal, brake, STOP, STEP))
    return runs


def release_map(unpacked, brake, times, depths):
    rows = []
    for depth in depths:
        for duration in times:
            pedal = c.release(brake, depth * c.SLIP_LINE, duration)
            o = outcome(c.coupled_libcosim(unpacked, "AT", pedal, STOP, STEP))
            rows.append((duration, depth, o.transitions, o.late_transitions, o.category))
    return rows


def first_slip(run, after=c.RELEASE_START):
    """The first communication point after `after` at which BrakeGroan is slipping."""
    t, sticking = run["time"], np.asarray(run["sticking"], dtype=bool)
    return float(t[(t > after) & ~sticking][0])


def convergence(ssp, unpacked, brake, groan_fmu, hydraulic_fmu, steps, stop, masters=("fmpy", "libcosim")):
    """Coupled against monolithic (each FMU alone, the force computed at 1e-5 s) on the slow
    release, for fmpy's SSP loop and for libcosim: the largest pad-force difference from the
    release start to `stop`, the first breakaway time, and the largest slip-velocity difference
    over the first 20 ms of slip (on the coupled run's communication points)."""
    pedal = c.release(brake, c.PARTIAL_FORCE, 1.0)
    fine = 1e-5
    hydraulics, groan = c.monolithic(groan_fmu, hydraulic_fmu, "AT", pedal, stop, fine)
    reference_slip = first_slip(groan)
    rows = []
    for master in masters:
        for h in steps:
            run = (c.coupled(ssp, "AT", pedal, brake, stop, h) if master == "fmpy"
                   else c.coupled_libcosim(unpacked, "AT", pedal, stop, h))
            t = run["time"]
            window = (t >= c.RELEASE_START) & (t <= stop + h / 2)
            force_error = np.abs(run["brakeNormalForce"] - np.interp(t, hydraulics["time"], hydraulics["brakeNormalForce"]))
            onset = (t >= reference_slip) & (t <= reference_slip + 0.02)
            slip_error = np.abs(run["slipVelocity"] - np.interp(t, groan["time"], groan["slipVelocity"]))
            rows.append((master, h, float(force_error[window].max()), abs(first_slip(run) - reference_slip),
                         float(slip_error[onset].max())))
    return reference_slip, rows


def orders(rows, column):
    """Observed order between successive steps: log(e1 / e2) / log(h1 / h2)."""
    return [float(np.log(a[column] / b[column]) / np.log(a[1] / b[1]))
            for a, b in zip(rows, rows[1:]) if a[0] == b[0]]


def figure_release(runs, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(4, 1, figsize=(9, 10), sharex=True)
    for name, (pedal, run), color in ((k, v, col) for (k, v), col in zip(runs.items(), ("C0", "C3"))):
        label = {"slow": "slow partial release (1 s)", "fast": "fast full release (50 ms)"}[name]
        axes[0].plot(run["time"], pedal(run["time"]), color=color, label=label)
        axes[1].plot(run["time"], run["caliperPressure"] / 1e5, color=color)
        axes[2].plot(run["time"], run["BrakeGroan.brakeNormalForce"], color=color)
        axes[3].plot(run["time"], run["slipVelocity"], color=color, lw=0.7)
    axes[2].axhline(c.SLIP_LINE, color="k", ls="--", lw=0.8, label="slip line 1066.67 N")
    axes[0].set_ylabel("pedal force (N)")
    axes[1].set_ylabel("caliper pressure (bar)")
    axes[2].set_ylabel("pad normal force (N)")
    axes[3].set_ylabel("slip velocity (rad/s)")
    axes[3].set_xlabel("time (s)")
    axes[0].legend(loc="upper right")
    axes[2].legend(loc="upper right")
    axes[2].set_ylim(0, 1.25 * c.HOLD_FORCE)
    fig.suptitle("AT vehicle through BrakeSystem.ssp (fmpy SSP loop, step 0.25 ms)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


CLASSES = ("hold", "slide", "transient groan", "sustained groan")


def figure_map(rows, times, depths, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(8, 5))
    grid = np.array([[CLASSES.index(r[4]) for r in rows[i * len(times):(i + 1) * len(times)]]
                     for i in range(len(depths))])
    cmap = matplotlib.colors.ListedColormap(["#9ecae1", "#fdae6b", "#fee391", "#e34a33"])
    ax.imshow(grid, cmap=cmap, vmin=-0.5, vmax=3.5, aspect="auto", origin="lower")
    for i, depth in enumerate(depths):
        for j, duration in enumerate(times):
            ax.text(j, i, str(rows[i * len(times) + j][2]), ha="center", va="center", fontsize=9)
    ax.set_xticks(range(len(times)), [f"{x:g}" for x in times])
    ax.set_yticks(range(len(depths)), [f"{d:g}" for d in depths])
    ax.set_xlabel("release time (s)")
    ax.set_ylabel("end pad force / slip line")
    handles = [matplotlib.patches.Patch(color=cmap(k), label=name) for k, name in enumerate(CLASSES)]
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.set_title("Stick-slip transitions in 2 s after the release starts (AT, libcosim)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ssp", default=str(ROOT / "target" / "fmu" / "BrakeSystem.ssp"))
    parser.add_argument("--out", default=str(ROOT / "results"))
    parser.add_argument("--update-docs", action="store_true")
    parser.add_argument("--quick", action="store_true", help="the two scenarios only (main.sh)")
    args = parser.parse_args(argv)
    out = pathlib.Path(args.out)
    (out / "figures").mkdir(parents=True, exist_ok=True)
    ssp = pathlib.Path(args.ssp)
    hydraulic = c.hydraulic_fmu_in(ssp)
    brake = c.StaticBrake(hydraulic)
    names = ("time", "pedalForce", "caliperPressure", "brakeNormalForce", "BrakeGroan.brakeNormalForce",
             "slipVelocity", "sticking", "stickSlipTransitions")
    runs = scenarios(ssp, brake)
    numbers = {"slip_line": c.SLIP_LINE, "hold_force": c.HOLD_FORCE, "partial_force": c.PARTIAL_FORCE,
               "step": STEP, "pedal_hold": runs["slow"][0].hold, "pedal_partial": runs["slow"][0].end}
    for name, (pedal, run) in runs.items():
        run["pedalForce"] = pedal(run["time"])
        write_csv(out / f"coupled-{name}-release.csv", run, names)
        numbers[name] = outcome(run).__dict__
    figure_release(runs, out / "figures" / "coupled-release.png")
    figures = ["coupled-release.png"]
    if not args.quick:
        unpacked = pathlib.Path(c.extract(str(ssp)))
        rows = release_map(unpacked, brake, MAP_TIMES, MAP_DEPTHS)
        with open(out / "coupled-release-map.csv", "w") as f:
            f.write("release_time_s,end_force_over_slip_line,transitions,last_0.5s_transitions,class\n")
            f.writelines(f"{a:g},{b:g},{n},{m},{k}\n" for a, b, n, m, k in rows)
        figure_map(rows, MAP_TIMES, MAP_DEPTHS, out / "figures" / "coupled-release-map.png")
        figures.append("coupled-release-map.png")
        numbers["map"] = rows
        fmpy_fast = c.release(brake, MAP_DEPTHS[-1] * c.SLIP_LINE, MAP_TIMES[0])
        numbers["fmpy_fast_shallow"] = outcome(c.coupled(ssp, "AT", fmpy_fast, brake, STOP, STEP)).__dict__
        reference_slip, conv = convergence(ssp, unpacked, brake, unpacked / "resources" / "BrakeGroan.fmu",
                                           hydraulic, CONVERGENCE_STEPS, CONVERGENCE_STOP)
        with open(out / "coupled-convergence.csv", "w") as f:
            f.write("master,step_s,max_force_error_N,first_slip_error_s,max_onset_slip_velocity_error_rad_s\n")
            f.writelines(f"{m},{h:g},{e:.6g},{d:.6g},{v:.6g}\n" for m, h, e, d, v in conv)
        numbers["convergence"] = {"reference_first_slip": reference_slip, "rows": conv,
                                  "force_order": orders(conv, 2), "first_slip_order": orders(conv, 3),
                                  "onset_slip_order": orders(conv, 4)}
    (out / "coupling.json").write_text(json.dumps(numbers, indent=1))
    print(json.dumps(numbers, indent=1))
    if args.update_docs:
        for name in figures:
            shutil.copy(out / "figures" / name, ROOT / "docs" / "figures" / name)
        if not args.quick:
            update_docs(numbers, ROOT / "docs" / "coupling.md")


BEGIN, END = "<!-- measured: begin (scripts/coupling/release.py --update-docs) -->", "<!-- measured: end -->"


def measured_section(n) -> str:
    """The numbers docs/coupling.md quotes, as markdown."""
    slow, fast, conv = n["slow"], n["fast"], n["convergence"]
    lines = [
        f"Held pad force {n['hold_force']:.1f} N (pedal {n['pedal_hold']:.3f} N), slow release to "
        f"{n['partial_force']:.2f} N (pedal {n['pedal_partial']:.3f} N), slip line {n['slip_line']:.2f} N; "
        f"fmpy SSP loop, step {n['step'] * 1e3:g} ms, transitions counted over the 2 s from the release start.",
        "",
        "| scenario | transitions | in the last 0.5 s | at the end | class |",
        "|---|---|---|---|---|",
    ]
    for name, o in (("slow partial release (1 s)", slow), ("fast full release (50 ms)", fast)):
        end = "sticking" if o["sticking_at_end"] else f"slipping at {o['final_slip']:.3f} rad/s"
        lines.append(f"| {name} | {o['transitions']} | {o['late_transitions']} | {end} | {o['category']} |")
    shallow = n["fmpy_fast_shallow"]
    lines += ["", "Release map (libcosim, step 0.25 ms): transitions and class",
              "", "| end force / slip line | " + " | ".join(f"{t:g} s" for t in MAP_TIMES) + " |",
              "|---|" + "---|" * len(MAP_TIMES)]
    for i, depth in enumerate(MAP_DEPTHS):
        cells = n["map"][i * len(MAP_TIMES):(i + 1) * len(MAP_TIMES)]
        lines.append(f"| {depth:g} | " + " | ".join(f"{r[2]} {r[4]}" for r in cells) + " |")
    lines += ["", f"The same {MAP_TIMES[0]:g} s release to {MAP_DEPTHS[-1]:g} x the slip line in fmpy's loop: "
              f"{shallow['transitions']} transitions, {shallow['category']}.",
              "", f"Coupled against monolithic (slow release, reference breakaway at {conv['reference_first_slip']:.5f} s):",
              "", "| master | step (s) | max pad-force error (N) | breakaway time error (s) | max slip-velocity error, first 20 ms of slip (rad/s) |",
              "|---|---|---|---|---|"]
    lines += [f"| {m} | {h:g} | {e:.4g} | {d:.3g} | {v:.3g} |" for m, h, e, d, v in conv["rows"]]
    fmt = lambda xs: ", ".join(f"{x:.2f}" for x in xs)  # noqa: E731
    lines += ["", f"Observed orders between successive steps (fmpy, then libcosim): pad force {fmt(conv['force_order'])}; "
              f"breakaway time {fmt(conv['first_slip_order'])}; onset slip velocity {fmt(conv['onset_slip_order'])}."]
    return "\n".join(lines)


def update_docs(numbers, path):
    text = path.read_text()
    head, rest = text.split(BEGIN)
    _, tail = rest.split(END)
    path.write_text(head + BEGIN + "\n" + measured_section(numbers) + "\n" + END + tail)


if __name__ == "__main__":
    main()
