"""Writes docs/validation.md: the paper's published numbers against the computed ones, from
the FMU runs in results/ (scripts/paper/run.py) and the modal analysis of the Rust core
(`cargo run --release --bin modes -- AT|MT --json`).

Usage: report.py [--results DIR] [--output FILE] [--modes-command CMD]
The output is deterministic: tests/python/test_paper.py regenerates it from fresh runs and
checks that the committed docs/validation.md states the same numbers.
"""
from __future__ import annotations

import argparse
import json
import math
import pathlib
import shlex
import subprocess
import sys

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import paper  # noqa: E402

MODES_COMMAND = "cargo run --release --quiet --bin modes --"

# The paper's modal table (damped natural frequencies, Hz; damping ratios), as printed.
PUBLISHED = {
    "AT": dict(slipping=(["4.3", "34.5", "95.4"], ["0.05", "0.05", "0.02"]),
               sticking=(["2.4", "4.6", "54.6"], ["0.095", "0.045", "0.033"])),
    "MT": dict(slipping=(["9.57", "33.1", "95.4"], None),
               sticking=(["2.4", "10.4", "53.7"], None)),
}
# MT's first sticking mode: the paper's 2.4 Hz is the undamped frequency (dt = 600 damps it).
UNDAMPED = {("MT", "sticking", 0)}


def modes(name: str, command: str = MODES_COMMAND) -> dict:
    out = subprocess.run(shlex.split(command) + [name, "--json"], cwd=paper.ROOT, check=True,
                         capture_output=True, text=True).stdout
    return json.loads(out)


def decimals(text: str) -> int:
    return len(text.split(".")[1]) if "." in text else 0


def agrees(published: str, value: float, rel: float = 0.01) -> bool:
    """Within 1 % of the published value, or equal to it at the paper's rounding."""
    p = float(published)
    return abs(value - p) <= rel * abs(p) or round(value, decimals(published)) == p


def pct(value: float, published: str) -> str:
    return f"{100.0 * (value - float(published)) / float(published):+.2f} %"


def modes_table(name: str, m: dict) -> list[str]:
    rows = ["| contact | mode | paper f (Hz) | computed f_d (Hz) | difference | computed f_n (Hz)"
            " | paper ζ | computed ζ | agrees |",
            "|---|---|---|---|---|---|---|---|---|"]
    for state in ("slipping", "sticking"):
        freqs, zetas = PUBLISHED[name][state]
        osc = [x for x in m[state] if x["kind"] == "oscillatory"]
        for i, (mode, f_pub) in enumerate(zip(osc, freqs)):
            undamped = (name, state, i) in UNDAMPED
            f = mode["undamped_hz"] if undamped else mode["damped_hz"]
            z = mode["damping_ratio"]
            ok = agrees(f_pub, f) and (zetas is None or agrees(zetas[i], z))
            f_pub_text = f_pub + (" (undamped)" if undamped else "")
            diff = pct(f, f_pub) + (" (vs f_n)" if undamped else "")
            rows.append(f"| {state} | {i + 1} | {f_pub_text} | {mode['damped_hz']:.3f} | {diff} |"
                        f" {mode['undamped_hz']:.3f} | {zetas[i] if zetas else '—'} | {z:.4f} |"
                        f" {'yes' if ok else '**no**'} |")
        for mode in m[state]:
            if mode["kind"] == "rigid-body":
                rows.append(f"| {state} | rigid body | (rigid body mode) | eigenvalue ≈ 0 | | | | |"
                            f" yes |")
            elif mode["kind"] == "real":
                rows.append(f"| {state} | real | — | eigenvalue {mode['eigenvalue'][0]:.3f} 1/s"
                            f" | | | | 1 (overdamped) | |")
    return rows


def ms(x: float) -> str:
    return f"{1e3 * x:.2f} ms"


def deg(x: float) -> str:
    return f"{math.degrees(x):.2f}°"


def transient_longest(v: dict) -> float:
    """The longest interval between stops before the steady orbit."""
    return v["transient_longest"]


def reached(v: dict) -> str:
    """When the wheel has turned the paper's 6 deg after the first slip."""
    t = v["travel"]["paper_rotation_after"]
    return f"{t:.2f} s" if t is not None else f"not within the {v['travel']['groan']:.2f} s run"


def response_table(s: dict) -> list[str]:
    at, mt = s["AT"], s["MT"]
    o = {k: v["orbit"] for k, v in s.items()}
    rt = paper.TIRE_RADIUS

    def rate(x):      # stick-slips per second of the dominant orbit
        return x["n"] / x["period"]

    def pattern(x):
        return ", ".join(f"{1e3 * v:.1f}" for v in x["pattern"]) + " ms"

    def dur(v):
        d = v["durations"]
        label = {"long": "long ", "short": "short "} if len(d) > 1 else {"long": "", "short": ""}
        return "; ".join(f"{label[k]}{ms(g['interval'])} = stick {ms(g['stick'])} + slip "
                         f"{ms(g['slip'])} (×{g['count']})" for k, g in sorted(d.items()))

    exact = paper.first_slip_exact()
    rows = [
        "| quantity | paper | AT computed | MT computed | note |",
        "|---|---|---|---|---|",
        f"| first slip time | where F_n(t) crosses the slip line: τ atanh(1/2) = {exact:.4f} s"
        f" (with our F_m) | {at['first_slip']:.4f} s | {mt['first_slip']:.4f} s | zero-order hold"
        f" of the sampled force: the first grid point after {exact:.4f} s [2] |",
        f"| transient groan (first slip to steady orbit) | MT shorter than AT (text) |"
        f" {at['first_slip']:.3f}–{at['steady_start']:.3f} s ({at['transient']:.3f} s) |"
        f" {mt['first_slip']:.3f}–{mt['steady_start']:.3f} s ({mt['transient']:.3f} s) |"
        f" steady = every later stop interval within 5 % of a steady pattern interval [5] |",
        f"| stops per period of the steady orbit | AT 1 (Fig. 5), MT 3 (Fig. 9) | {o['AT']['n']} |"
        f" {o['MT']['n']} | dominant pattern of the stop intervals after {paper.T_STEADY:g} s;"
        f" it repeats after n stops for {100 * o['AT']['fraction']:.0f} % (AT),"
        f" {100 * o['MT']['fraction']:.0f} % (MT) of them |",
        f"| steady period | — | {ms(o['AT']['period'])} | {ms(o['MT']['period'])} | |",
        f"| stop intervals in one period (longest first) | MT: three stick-slips of similar"
        f" duration | {pattern(o['AT'])} | {pattern(o['MT'])} | MT: one long, two short [4] |",
        f"| stick and slip durations | — | {dur(at)} | {dur(mt)} | medians after"
        f" {paper.T_STEADY:g} s |",
        f"| stick-slip frequency (stops per second) | measured main band 76 Hz \"may be the"
        f" stick-slip frequency\" | {rate(o['AT']):.2f} Hz | {rate(o['MT']):.2f} Hz"
        f" (orbit {1 / o['MT']['period']:.2f} Hz) | n / period of the dominant orbit [6] |",
        f"| impulse rate (2 per stick-slip) | measured ≈ 75 Hz (AT vehicle) |"
        f" {2 * rate(o['AT']):.1f} Hz | {2 * rate(o['MT']):.1f} Hz | one impulse at each"
        f" stick→slip and slip→stick jump |",
        f"| strongest line of the steady brake-acceleration spectrum | measured main band"
        f" 76 Hz (Fig. 14) | {at['harmonic']['frequency']:.1f} Hz ="
        f" {at['harmonic']['harmonic']} × {at['harmonic']['orbit_frequency']:.2f} Hz |"
        f" {mt['harmonic']['frequency']:.1f} Hz = {mt['harmonic']['harmonic']} ×"
        f" {mt['harmonic']['orbit_frequency']:.2f} Hz | below 500 Hz, t > {paper.T_STEADY:g} s |",
        f"| maximum slip velocity | \"of similar order in each case\"; Fig. 8 (MT) axis"
        f" 0–0.4 rad/s | {at['max_slip']:.3f} rad/s | {mt['max_slip']:.3f} rad/s | |",
        f"| wheel rotation in the first 200 ms of groan | ≈ 6° | {deg(at['travel']['rotation'])} |"
        f" {deg(mt['travel']['rotation'])} | tire angle θ_t from the first slip [7] |",
        f"| vehicle travel in the first 200 ms of groan | ≈ 50 mm |"
        f" {1e3 * at['travel']['rotation'] * rt:.1f} mm | {1e3 * mt['travel']['rotation'] * rt:.1f}"
        f" mm | θ_t × r_t with r_t = {rt:.3f} m, the radius the paper's 50 mm / 6° implies [7] |",
        f"| bound on the rotor's advance in 200 ms: max slip velocity × 0.2 s | — |"
        f" {deg(at['travel']['bound'])} | {deg(mt['travel']['bound'])} | reached only by sliding"
        f" at the peak slip velocity throughout [7] |",
        f"| wheel rotation over the whole groan ({at['travel']['groan']:.2f} s) | — |"
        f" {deg(at['travel']['rotation_total'])} | {deg(mt['travel']['rotation_total'])} |"
        f" 6° reached after: AT {reached(at)}, MT {reached(mt)} |",
        f"| stick↔slip transitions in 2 s (reversals) | — | {at['transitions']}"
        f" ({at['reversals']}) | {mt['transitions']} ({mt['reversals']}) | |",
    ]
    return rows


def render(summaries: dict, mode_data: dict) -> str:
    at, mt = summaries["AT"], summaries["MT"]
    o_mt = mt["orbit"]
    long_ = mt["durations"].get("long", {})
    short = mt["durations"].get("short", {})
    jb119 = mode_data.get("AT_Jb119")
    exact = paper.first_slip_exact()
    mt_stick1 = [x for x in mode_data["MT"]["sticking"] if x["kind"] == "oscillatory"][0]
    lines = [
        "# Validation against the paper",
        "",
        "<!-- Generated by scripts/paper/report.py from the runs of scripts/main.sh; do not edit."
        " tests/python/test_paper.py regenerates this file and fails when it differs. -->",
        "",
        "Published numbers of the reference paper (the SAE study of brake creep groan in AT and"
        " MT vehicles described in [model.md](model.md#the-reference-paper)) against"
        " the ones computed by BrakeGroan: the modes from the Rust core"
        " (`cargo run --release --bin modes -- AT|MT --json`), the time responses from the FMU run"
        " through fmpy (`scripts/main.sh`: the AT and MT scenarios of model.md, 2 s at a"
        f" communication step of {paper.H:g} s, brake force"
        f" F_n(t) = F_m − β tanh(t/τ), β = {paper.BETA:g} N, τ = {paper.TAU:g} s,"
        " F_m = F̂_n + β/2, sampled every step). The numbers in brackets refer to the list of"
        " differences below.",
        "",
        "## Modes and damping",
        "",
        "Damped natural frequency f_d = Im λ / 2π, undamped f_n = |λ| / 2π, damping ratio"
        " ζ = −Re λ / |λ| of the slipping (8 states) and sticking (6 states) linear systems."
        " \"agrees\": within 1 % of the printed value or equal to it at the paper's rounding"
        " (frequency and, where printed, damping).",
        "",
        "### AT (automatic transmission, paper Fig. 3 parameters with J_b = 0.189 [1])",
        "",
        *modes_table("AT", mode_data["AT"]),
        "",
        "### MT (manual transmission, paper Fig. 7 parameters; the paper prints no MT damping)",
        "",
        *modes_table("MT", mode_data["MT"]),
        "",
        "## Time response",
        "",
        "Figures: [brake force](figures/brake-force.png),"
        " slip velocity [AT](figures/AT-slip-velocity.png) / [MT](figures/MT-slip-velocity.png),"
        " phase planes [AT](figures/AT-phase-plane.png) / [MT](figures/MT-phase-plane.png),"
        " steady cycles [AT](figures/AT-steady-cycles.png) / [MT](figures/MT-steady-cycles.png),"
        " spectrograms [AT](figures/AT-spectrogram.png) / [MT](figures/MT-spectrogram.png).",
        "",
        *response_table(summaries),
        "",
        "## Where we differ from the paper, and why",
        "",
        "1. **J_b.** The Figure 3 caption prints J_b = 0.119 kg.m² for AT; its published"
        " 95.4 Hz slipping brake mode (ζ = 0.02) needs J_b = 0.189, the MT value, which we use."
        + (f" With 0.119 the brake mode would be {jb119['slip3']:.1f} Hz and the sticking"
           f" modes {jb119['stick']}." if jb119 else ""),
        f"2. **Brake release.** The paper names F_m, β, τ and the slip line F̂_n but not F_m's"
        f" value; F_m = F̂_n + β/2 is our reading (model.md), which puts the crossing of the"
        f" slip line at τ atanh(1/2) = {exact:.4f} s. The FMU gets the force as samples every"
        f" {paper.H:g} s and holds each over its step (zero-order hold: fmpy's simulate_fmu sets"
        f" no input derivatives by default), so the stick breaks at the first grid point after the crossing,"
        f" {at['first_slip']:.4f} s, for both vehicles. Everything after the first slip depends"
        " on this choice of F_m (the depth and rate of the release), so the transient and the"
        " vehicle travel can only be compared in kind.",
        f"3. **Solver.** The paper integrates with ode23 and a zero-velocity tolerance band; the"
        " FMU propagates exactly (matrix exponential) and locates every switch to machine"
        " precision ([model.md](model.md)), so no tolerance band is needed and the results do not"
        " depend on a tolerance.",
        f"4. **MT stop durations.** The paper says the three stick-slips of the MT period have"
        f" similar durations. Ours do not: one long interval between stops"
        f" ({ms(long_.get('interval', float('nan')))}: stick"
        f" {ms(long_.get('stick', float('nan')))}) and two short ones"
        f" ({ms(short.get('interval', float('nan')))}: stick"
        f" {ms(short.get('stick', float('nan')))}); the slip phases are similar"
        f" ({ms(long_.get('slip', float('nan')))} and {ms(short.get('slip', float('nan')))})."
        f" The MT orbit is not strictly periodic either: the three-stop pattern holds for"
        f" {100 * o_mt['fraction']:.0f} % of the stop intervals after {paper.T_STEADY:g} s, with"
        " an occasional different sequence (two long intervals in a row) even with the force"
        " settled.",
        f"5. **Transient length.** The paper finds the MT transient shorter than the AT one. By"
        f" our criterion (the orbit is steady once every later interval between stops is within"
        f" 5 % of an interval of the steady pattern) AT settles at {at['steady_start']:.3f} s and"
        f" MT at {mt['steady_start']:.3f} s, i.e. MT's transient is "
        + ("shorter" if mt["transient"] < at["transient"] else "longer")
        + f". The AT stop interval shrinks smoothly onto its steady value, while MT's early"
        f" stop intervals include long ones (up to {ms(transient_longest(mt))}) that the steady"
        " pattern does not have; with another F_m (item 2) or the paper's ode23 tolerance band"
        " (item 3) the transients differ, and the paper does not say how it delimits them.",
        f"6. **Stick-slip frequency and the measured 76 Hz.** The paper suggests the measured main"
        f" band (76 Hz) may be the stick-slip frequency. In the model the AT stick-slip frequency"
        f" is {at['orbit']['n'] / at['orbit']['period']:.2f} Hz; its second harmonic,"
        f" {2 * at['orbit']['n'] / at['orbit']['period']:.1f} Hz, is the impulse rate (two"
        f" impulses per stick-slip, at the stick→slip and slip→stick jumps of the accelerations)"
        f" and the strongest line of the brake-acceleration spectrum"
        f" ({at['harmonic']['frequency']:.1f} Hz). The model therefore agrees with the measured"
        " ≈ 75 Hz impulses and 76 Hz band if each measured impulse is one switch, i.e. the"
        " measured band is twice the stick-slip frequency.",
        f"7. **Vehicle travel.** The paper reports ≈ 50 mm (≈ 6° of wheel rotation) after 200 ms"
        f" of groan. It gives no tire radius: its slope torque T_v = 0.25 r_t W sin φ with"
        f" W = 1500 kg × g, φ = 16.86° and T_v = 76.8 N.m would give r_t ="
        f" {76.8 / (0.25 * 1500 * 9.80665 * math.sin(math.radians(16.86))):.3f} m, not a tire"
        f" radius, while 50 mm / 6° implies {paper.TIRE_RADIUS:.3f} m, which we assume. We"
        f" compute {deg(at['travel']['rotation'])} (AT) and {deg(mt['travel']['rotation'])} (MT)"
        f" in the first 200 ms after the first slip. The brake angle (at most"
        f" {1e3 * max(at['travel']['max_brake_angle'], mt['travel']['max_brake_angle']):.1f} mrad)"
        f" and the rotor-tire twist (at most"
        f" {1e3 * max(at['travel']['max_twist'], mt['travel']['max_twist']):.1f} mrad) stay"
        f" small, so the wheel can only advance by about what the rotor slips against the pad, at"
        f" most max slip velocity × 0.2 s = {deg(at['travel']['bound'])} (AT): 6° in 200 ms"
        f" would need sliding at the peak slip velocity throughout, not stick-slip. Our AT wheel"
        f" turns 6° only after {reached(at)} of groan and {deg(at['travel']['rotation_total'])}"
        f" in the whole run; the paper's number may refer to a longer stretch of groan or a"
        f" deeper release.",
        "8. **Typos and reading of the paper.** The paper labels the sticking damping ratios"
        " ξ^SL (as the slipping ones); MT's first sticking mode, 2.4 Hz, is its undamped"
        f" frequency (damped {mt_stick1['damped_hz']:.2f} Hz, ζ = {mt_stick1['damping_ratio']:.2f}:"
        " heavily damped by d_t = 600). The MT phase plane (Fig. 9a)"
        " plots the slip velocity against δ − θ_t (δ = θ_r − θ_b), which removes the vehicle's"
        " creep; our phase-plane figures show both δ and δ − θ_t.",
        "",
    ]
    return "\n".join(lines)


def jb119_modes(command: str) -> dict:
    """AT modes with the caption's J_b = 0.119, for difference 1."""
    out = subprocess.run(shlex.split(command) + ["AT", "Jb=0.119", "--json"], cwd=paper.ROOT,
                         check=True, capture_output=True, text=True).stdout
    m = json.loads(out)
    slip = [x for x in m["slipping"] if x["kind"] == "oscillatory"]
    stick = [x for x in m["sticking"] if x["kind"] == "oscillatory"]
    return dict(slip3=slip[-1]["damped_hz"],
                stick=", ".join(f"{x['damped_hz']:.1f}" for x in stick) + " Hz")


def generate(results: pathlib.Path, command: str = MODES_COMMAND) -> str:
    summaries = {n: paper.summary(paper.load(results, n)) for n in ("AT", "MT")}
    mode_data = {n: modes(n, command) for n in ("AT", "MT")}
    mode_data["AT_Jb119"] = jb119_modes(command)
    return render(summaries, mode_data)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--results", default=str(paper.ROOT / "results"))
    ap.add_argument("--output", default=str(paper.ROOT / "results" / "validation.md"))
    ap.add_argument("--modes-command", default=MODES_COMMAND,
                    help="command printing the modes JSON (default: %(default)s)")
    args = ap.parse_args(argv)
    text = generate(pathlib.Path(args.results), args.modes_command)
    out = pathlib.Path(args.output)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(text)
    print(f"validation report -> {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
