"""The main command (scripts/main.sh) and its pieces: the paper's AT and MT scenarios on the FMU,
the CSV/WAV/figure outputs, the validation report (regenerated and compared with the committed
docs/validation.md) and the modes CLI against the paper's published table."""
import json
import math
import os
import pathlib
import subprocess
import sys
import wave

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scripts" / "paper"))
import figures  # noqa: E402
import paper  # noqa: E402

MODES = ["cargo", "run", "--release", "--quiet", "--bin", "modes", "--"]

# The paper's modal table as printed (damped Hz; damping ratios where printed).
PUBLISHED = {
    "AT": {"slipping": (["4.3", "34.5", "95.4"], ["0.05", "0.05", "0.02"]),
           "sticking": (["2.4", "4.6", "54.6"], ["0.095", "0.045", "0.033"])},
    "MT": {"slipping": (["9.57", "33.1", "95.4"], None),
           "sticking": (["2.4", "10.4", "53.7"], None)},
}


@pytest.fixture(scope="module")
def main_run(tmp_path_factory, fmu_path):
    """One run of the main command into a temporary directory, reused by every test here. It is
    started elsewhere with a relative --out, which names a directory below the caller's."""
    out = tmp_path_factory.mktemp("results")
    env = dict(os.environ, BRAKEGROAN_FMU=fmu_path)
    done = subprocess.run([str(ROOT / "scripts" / "main.sh"), "--out", out.name], cwd=out.parent,
                          env=env, capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    return out, done.stdout


@pytest.fixture(scope="module")
def runs(main_run):
    out, _ = main_run
    return {name: paper.load(out, name) for name in ("AT", "MT")}


def modes_json(*args):
    done = subprocess.run(MODES + list(args) + ["--json"], cwd=ROOT, check=True,
                          capture_output=True, text=True)
    return json.loads(done.stdout)


def agrees(published: str, value: float) -> bool:
    """Within 1 % of the printed value, or equal to it at the printed rounding."""
    p = float(published)
    places = len(published.split(".")[1]) if "." in published else 0
    return abs(value - p) <= 0.01 * abs(p) or round(value, places) == p


# ----------------------------------------------------------------------------- main command
def test_main_command_reports_progress(main_run):
    _, stdout = main_run
    for line in ("[1/3] AT", "[2/3] MT", "[3/3] AT brake acceleration",
                 "Modes of the AT parameter set", "Modes of the MT parameter set",
                 "validation report ->", "== done in"):
        assert line in stdout, line


@pytest.mark.parametrize("name", ["AT", "MT"])
def test_csv_has_time_every_output_and_the_force(main_run, runs, name):
    out, _ = main_run
    with open(out / f"{name}.csv") as f:
        header = [h.split(" [")[0] for h in f.readline().strip().split(",")]
    assert header == list(paper.COLUMNS)
    r = runs[name]
    t = r["time"]
    assert t.size == 20001 and t[-1] == pytest.approx(2.0)
    np.testing.assert_allclose(np.diff(t), 1e-4, rtol=1e-9)
    assert set(np.unique(r["sticking"])) <= {0.0, 1.0}
    # the force column is what the FMU held over the step ending at each row (zero-order hold
    # of the table), so the slipping rows carry exactly the kinetic torque of it
    p = r.parameters
    fn = paper.brake_force(t, paper.slip_line(p, *paper.SCENARIOS[name][3:]))
    np.testing.assert_allclose(r["brakeNormalForce"][1:], fn[:-1], rtol=1e-15)
    slip = r["sticking"] == 0
    np.testing.assert_allclose(np.abs(r["brakeTorque"][slip]),
                               p["rb"] * p["mu_k"] * r["brakeNormalForce"][slip], rtol=1e-12)
    # the logged switches agree with the transition counter and the sticking flag
    counted = [e for e in r.events if e[1] != "reversal"]
    assert r["stickSlipTransitions"][-1] == len(counted)
    stops = paper.switch_times(r, "slip->stick")
    for ts in stops[:5]:
        k = np.searchsorted(t, ts)
        assert r["sticking"][k] == 1


@pytest.mark.parametrize("name", ["AT", "MT"])
def test_first_slip_at_the_first_grid_point_after_the_slip_line(runs, name):
    t1, kind, torque, breakaway = runs[name].events[0]
    assert kind == "stick->slip"
    exact = paper.first_slip_exact()
    assert t1 == pytest.approx(math.ceil(exact / 1e-4) * 1e-4, abs=1e-12)
    assert torque > breakaway


def test_steady_orbits(runs):
    at, mt = paper.orbit(runs["AT"]), paper.orbit(runs["MT"])
    assert at["n"] == 1 and mt["n"] == 3
    # the AT impulse rate (two per stick-slip) is the measured ~75 Hz
    assert 2 / at["period"] == pytest.approx(75.0, abs=2.0)


def test_wav_is_48k_16bit_normalised(main_run):
    out, _ = main_run
    with wave.open(str(out / "AT-brake-acceleration.wav")) as w:
        assert (w.getframerate(), w.getsampwidth(), w.getnchannels()) == (48000, 2, 1)
        assert w.getnframes() == 2 * 48000 + 1
        pcm = np.frombuffer(w.readframes(w.getnframes()), dtype="<i2")
    peak = np.max(np.abs(pcm.astype(int)))
    assert 0.85 * 32767 < peak <= 32767
    assert np.count_nonzero(pcm[: int(0.2 * 48000)] - pcm[0]) == 0   # silent before the slip


def test_wav_scale_beside_it_decodes_the_brake_acceleration(main_run, fmu_path):
    out, _ = main_run
    scale = json.loads((out / "AT-brake-acceleration.json").read_text())
    assert (scale["signal"], scale["unit"], scale["sample_rate_hz"]) == \
        ("brakeAcceleration", "rad/s2", 48000)
    with wave.open(str(out / "AT-brake-acceleration.wav")) as w:
        pcm = np.frombuffer(w.readframes(w.getnframes()), dtype="<i2").astype(float)
    decoded = pcm / 32767 * scale["full_scale"] + scale["offset"]
    # An independent run of the same 48 kHz simulation: the WAV is it, to half a quantum.
    run = paper.simulate(fmu_path, "AT", h=1.0 / 48000, outputs=("brakeAcceleration",))
    quantum = scale["full_scale"] / 32767
    assert np.max(np.abs(decoded - run["brakeAcceleration"])) <= 0.5 * quantum * (1 + 1e-9)
    # normalised to -1 dBFS: the largest excursion from the mean is 0.89 of full scale
    largest = np.max(np.abs(run["brakeAcceleration"] - scale["offset"]))
    assert largest == pytest.approx(0.89 * scale["full_scale"], rel=1e-12)


def test_every_figure_is_written(main_run):
    out, _ = main_run
    for name in figures.FIGURE_NAMES:
        path = out / "figures" / name
        assert path.is_file(), name
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert path.stat().st_size < 300_000, name
        committed = ROOT / "docs" / "figures" / name
        assert committed.is_file(), f"{committed} missing: run scripts/main.sh --update-docs"
        assert committed.stat().st_size < 300_000


# ----------------------------------------------------------------------------- report
def test_committed_validation_report_states_the_computed_numbers(main_run):
    out, _ = main_run
    fresh = (out / "validation.md").read_text()
    committed = (ROOT / "docs" / "validation.md").read_text()
    rows = lambda text: [line for line in text.splitlines() if line.startswith("|")]  # noqa: E731
    stale = [f"committed: {a}\ncomputed:  {b}" for a, b in zip(rows(committed), rows(fresh))
             if a != b]
    assert not stale and len(rows(committed)) == len(rows(fresh)), \
        "docs/validation.md is stale (scripts/main.sh --update-docs):\n" + "\n".join(stale)
    assert committed == fresh, "docs/validation.md differs from scripts/paper/report.py output"


def test_report_numbers_come_from_the_runs(main_run, runs):
    """Cross-check a few report numbers against the CSV columns, computed another way."""
    out, _ = main_run
    text = (out / "validation.md").read_text()
    for name in ("AT", "MT"):
        r = runs[name]
        st = r["sticking"] > 0.5
        # stops from the sampled sticking flag (sample resolution) against the logged ones
        starts = r["time"][1:][st[1:] & ~st[:-1]]
        o = paper.orbit(r)
        sampled = np.diff(starts[starts > paper.T_STEADY])
        assert np.median(sampled) == pytest.approx(np.median(o["intervals"]), abs=2e-4)
        assert f"{1e3 * o['period']:.2f} ms" in text
        assert f"{np.max(np.abs(r['slipVelocity'])):.3f} rad/s" in text
        rot = np.interp(r.events[0][0] + 0.2, r["time"], r["tireAngle"]) - \
            np.interp(r.events[0][0], r["time"], r["tireAngle"])
        assert f"{math.degrees(rot):.2f}°" in text


# ----------------------------------------------------------------------------- modes CLI
@pytest.mark.parametrize("name", ["AT", "MT"])
def test_modes_cli_matches_the_published_table(name):
    m = modes_json(name)
    for state in ("slipping", "sticking"):
        freqs, zetas = PUBLISHED[name][state]
        osc = [x for x in m[state] if x["kind"] == "oscillatory"]
        assert len(osc) == 3
        for i, mode in enumerate(osc):
            # MT's first sticking mode: the paper's 2.4 Hz is the undamped frequency
            f = mode["undamped_hz"] if (name, state, i) == ("MT", "sticking", 0) \
                else mode["damped_hz"]
            assert agrees(freqs[i], f), (state, i, f, freqs[i])
            if zetas:
                assert agrees(zetas[i], mode["damping_ratio"]), (state, i, mode, zetas[i])
    kinds = [x["kind"] for x in m["slipping"]]
    assert kinds.count("rigid-body") == 1
    # Its eigenvalue is 0, so -Re/|lambda| is undefined: JSON null, not a number.
    rigid = next(x for x in m["slipping"] if x["kind"] == "rigid-body")
    assert rigid["damping_ratio"] is None and all(
        isinstance(x["damping_ratio"], float) for x in m["slipping"] + m["sticking"]
        if x["kind"] != "rigid-body")


@pytest.mark.parametrize("name", ["AT", "MT"])
def test_modes_cli_parameters_are_the_scenarios(name):
    assert modes_json(name)["parameters"] == paper.SCENARIOS[name][1]


def test_modes_cli_table_and_overrides():
    done = subprocess.run(MODES + ["MT"], cwd=ROOT, check=True, capture_output=True, text=True)
    lines = done.stdout.splitlines()
    assert sum(line.startswith("slipping") for line in lines) == 5
    assert sum(line.startswith("sticking") for line in lines) == 3
    m = modes_json("AT", "Jb=0.119")
    assert m["overrides"] == {"Jb": 0.119}
    brake = [x for x in m["slipping"] if x["kind"] == "oscillatory"][-1]
    assert brake["damped_hz"] > 110          # the caption's Jb contradicts the 95.4 Hz mode
    bad = subprocess.run(MODES + ["AT", "Jx=1"], cwd=ROOT, capture_output=True, text=True)
    assert bad.returncode == 2 and "unknown parameter" in bad.stderr
    bad = subprocess.run(MODES + ["kb=-1"], cwd=ROOT, capture_output=True, text=True)
    assert bad.returncode == 2 and "kb" in bad.stderr
