"""brakegroan sweep of a coupled system ([scenario] input = "pedal"): the native runner steps the
hydraulic FMU and BrakeGroan and exchanges the pad force itself. Checked against independent
runs of the same system: OSP libcosim on the shipped BrakeSystem.ssp (switch count and class,
case for case), and, for LagBrake (a third-party FMU put into a system by `brakegroan system`),
BrakeGroan alone through fmpy fed the lag's closed-form pad force in each exchange order.
Then the refusals: unknown components and names, options that do not apply, a failed run."""
import math
import os
import pathlib
import subprocess
import sys
import zipfile

import pyarrow.parquet as pq
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

import lag_brake
from brakegroan.analysis import metrics
from brakegroan.spec import Spec, SpecError
from brakegroan.sweep import sweep

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scripts" / "coupling"))
from coupling import Libcosim  # noqa: E402

BRAKEGROAN = str(pathlib.Path(sys.executable).parent / "brakegroan")
HOLD = 29.171           # N of pedal: HydraulicBrake's pad force 1866.7 N, 1.75 x the slip line
STEP, STOP = 2.5e-4, 1.5
# Release time x depth (the pedal eased by beta over tau), and one parameter of each FMU that
# is not its default, so that the values are seen to reach both components.
GRID = {"scenario": {"input": "pedal", "profile": "cosine", "pedal_hold": HOLD,
                     "stop_time": STOP, "step_size": STEP, "vehicle": "AT"},
        "parameters": {"HydraulicBrake.lineDiameter": 0.0025, "BrakeGroan.mu_k": 0.42},
        "sweep": {"tau": [0.05, 1.0], "beta": [3.6, HOLD]}}


def cosine(hold, beta, tau):
    """The pedal force of profile = "cosine" (docs/sweeps.md), written out here."""
    return lambda t: hold - beta * 0.5 * (1.0 - math.cos(math.pi * min(max(t / tau, 0.0), 1.0)))


def classified(sticking: list, counter: int, slip: list) -> dict:
    """The class and metrics of a run observed at the communication points 0, h, 2h, ...
    (`sticking[k]` at k h), by the package's classifier, as a sweep classifies its runs."""
    changes = [k for k in range(len(sticking) - 1) if sticking[k + 1] != sticking[k]]
    outcome = {"initially_sticking": sticking[0], "switch_times": [k * STEP for k in changes],
               "switch_to_sticking": [sticking[k + 1] for k in changes],
               "max_abs_slip_velocity": max(abs(v) for v in slip), "transitions": counter,
               "error": None, "wall": 0.0}
    return metrics(outcome, STOP, 0.6 * STOP)


def libcosim_run(unpacked, pedal, starts: dict) -> dict:
    """DirectAT.ssd in libcosim: the pedal as HydraulicBrake's initial value and then set
    before every step, `starts` ({(component, name): value}) as initial values."""
    cosim = Libcosim(unpacked, "DirectAT.ssd", STEP)
    cosim.initial("HydraulicBrake", "pedalForce", pedal(0.0))
    for (component, name), value in starts.items():
        cosim.initial(component, name, value)
    groan = cosim.index["BrakeGroan"]
    sticking_ref = [cosim.refs["BrakeGroan"]["sticking"]]
    sticking, slip, before = [], [], 0
    for k in range(round(STOP / STEP)):
        cosim.set("HydraulicBrake", "pedalForce", pedal(k * STEP))
        cosim.execution.step(1)
        sticking.append(bool(cosim.observer.last_boolean_values(groan, sticking_ref)[0]))
        slip.append(cosim.real("BrakeGroan", "slipVelocity")[0])
        if k == 0:
            before = cosim.integer("BrakeGroan", "stickSlipTransitions")
    # The state at t = 0 (libcosim is observed from the first step's end on): each switch in
    # the first step toggled it.
    initial = sticking[0] != (before % 2 == 1)
    return classified([initial] + sticking, cosim.integer("BrakeGroan", "stickSlipTransitions"),
                      slip)


@pytest.fixture(scope="module")
def system_path(fmu_path):
    path = pathlib.Path(fmu_path).with_name("BrakeSystem.ssp")
    assert path.is_file(), path
    return path


def rows_of(spec: dict, out, system=None) -> list:
    spec = dict(spec, system=str(system)) if system else spec
    sweep(Spec.from_dict(spec), out, serial=True, progress=False, plots=False, echo=lambda *_: 0)
    return pq.read_table(pathlib.Path(out) / "runs.parquet").to_pylist()


def test_the_coupled_sweep_matches_libcosim_case_for_case(system_path, tmp_path):
    rows = rows_of(GRID, tmp_path / "native", system_path)
    unpacked = tmp_path / "unpacked"
    zipfile.ZipFile(system_path).extractall(unpacked)
    starts = {("HydraulicBrake", "lineDiameter"): 0.0025, ("BrakeGroan", "mu_k"): 0.42}
    assert [(r["tau"], r["beta"]) for r in rows] == [(0.05, 3.6), (0.05, HOLD), (1.0, 3.6),
                                                     (1.0, HOLD)]
    for r in rows:
        assert r["error"] is None
        reference = libcosim_run(unpacked, cosine(HOLD, r["beta"], r["tau"]), starts)
        assert (r["stick_slip_transitions"], r["class"]) == \
            (reference["stick_slip_transitions"], reference["class"]), (r["tau"], r["beta"])
        assert r["first_slip_time"] == pytest.approx(reference["first_slip_time"], abs=1e-12,
                                                     nan_ok=True)
    # The grid is not trivial: the release decides between groan and a slide.
    assert {r["class"] for r in rows} >= {"sustained groan", "slides"}


def test_a_friction_curve_goes_to_brakegroan_and_matches_libcosim(system_path, tmp_path):
    """A measured falling friction curve (`friction_curve`) in a coupled sweep: its table is
    set on the BrakeGroan component, as libcosim given the same table as initial values."""
    spec = {"scenario": {**GRID["scenario"], "beta": 4.5, "tau": 0.2},
            "friction_curve": [[0.0, 0.5], [0.1, 0.42], [1.0, 0.38]],
            "sweep": {"tau": [0.2]}}
    table = Spec.from_dict(spec).parameters
    assert set(table) >= {"frictionSpeed[1]", "frictionCoefficient[3]"}
    with_curve = rows_of(spec, tmp_path / "curve", system_path)[0]
    without = rows_of({k: v for k, v in spec.items() if k != "friction_curve"},
                      tmp_path / "coulomb", system_path)[0]
    unpacked = tmp_path / "unpacked"
    zipfile.ZipFile(system_path).extractall(unpacked)
    reference = libcosim_run(unpacked, cosine(HOLD, 4.5, 0.2),
                             {("BrakeGroan", n): x for n, x in table.items()})
    assert (with_curve["stick_slip_transitions"], with_curve["class"]) == \
        (reference["stick_slip_transitions"], reference["class"])
    assert with_curve["stick_slip_transitions"] != without["stick_slip_transitions"]


def test_gauss_seidel_feeds_the_force_one_step_sooner(system_path, tmp_path):
    """Gauss-Seidel (hydraulics first, its force at t + h set for the same step) gives BrakeGroan
    each pad force one step before libcosim's order does: every first slip comes one step
    earlier (the release's force crosses the slip line one sample sooner)."""
    jacobi = rows_of(GRID, tmp_path / "jacobi", system_path)
    seidel = rows_of({**GRID, "scenario": {**GRID["scenario"], "exchange": "gauss-seidel"}},
                     tmp_path / "seidel", system_path)
    for j, s in zip(jacobi, seidel):
        assert s["first_slip_time"] == pytest.approx(j["first_slip_time"] - STEP, abs=1e-12)
        # on this grid the switch count and class do not change (docs/coupling.md says so)
        assert (s["stick_slip_transitions"], s["class"]) == \
            (j["stick_slip_transitions"], j["class"])


def lag_system(tmp_path, fmu_path) -> pathlib.Path:
    fmu = lag_brake.build(tmp_path / "lag")
    ssp = tmp_path / "LagSystem.ssp"
    subprocess.run([BRAKEGROAN, "system", "--hydraulics", str(fmu), "--force-output", "padForce",
                    "--pedal-input", "pedal_N", "--out", str(ssp)], check=True, timeout=120,
                   capture_output=True, env={**os.environ, "BRAKEGROAN_FMU": fmu_path})
    return ssp


def alone(fmu_path, forces: list, initial: float) -> dict:
    """BrakeGroan alone through fmpy: initialized at `initial` N, forces[k] held over step k."""
    md = read_model_description(fmu_path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    slave = FMU2Slave(guid=md.guid, unzipDirectory=extract(fmu_path),
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName="alone")
    slave.instantiate()
    slave.setupExperiment(startTime=0.0)
    slave.setReal([vr["brakeNormalForce"], vr["driveTorque"]], [initial, 76.8])
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    sticking, slip = [bool(slave.getBoolean([vr["sticking"]])[0])], [0.0]
    for k, force in enumerate(forces):
        slave.setReal([vr["brakeNormalForce"]], [force])
        slave.doStep(currentCommunicationPoint=k * STEP, communicationStepSize=STEP)
        sticking.append(bool(slave.getBoolean([vr["sticking"]])[0]))
        slip.append(slave.getReal([vr["slipVelocity"]])[0])
    counter = slave.getInteger([vr["stickSlipTransitions"]])[0]
    slave.terminate()
    slave.freeInstance()
    return classified(sticking, counter, slip)


@pytest.mark.parametrize("exchange", ["jacobi", "gauss-seidel"])
def test_a_lagbrake_system_swept_over_its_own_time_constant(exchange, tmp_path, fmu_path):
    """The pad force of a first-order lag in closed form (lag_brake.lag), fed to BrakeGroan
    alone: from the step's start in the Jacobi exchange, from its end in Gauss-Seidel."""
    ssp = lag_system(tmp_path, fmu_path)
    hold, beta, tau = 40.0, 15.5, 0.3       # 1680 N eased to 1029 N, below the slip line
    spec = {"scenario": {"input": "pedal", "profile": "cosine", "pedal_hold": hold, "beta": beta,
                         "tau": tau, "stop_time": STOP, "step_size": STEP, "exchange": exchange},
            "sweep": {"LagBrake.tau": [0.005, 0.1]}}
    rows = rows_of(spec, tmp_path / "out", ssp)
    pedal = cosine(hold, beta, tau)
    steps = round(STOP / STEP)
    for r in rows:
        lag_brake.TAU = r["LagBrake.tau"]
        try:
            force = lag_brake.lag(lambda k: pedal(k * STEP), STEP, steps, pedal(0.0))
        finally:
            lag_brake.TAU = 0.02
        fed = force[:-1] if exchange == "jacobi" else force[1:]
        reference = alone(fmu_path, fed, force[0])
        assert r["error"] is None
        assert (r["stick_slip_transitions"], r["class"]) == \
            (reference["stick_slip_transitions"], reference["class"]), r["LagBrake.tau"]
        assert r["first_slip_time"] == pytest.approx(reference["first_slip_time"], abs=1e-12)
    # The lag's time constant moves the groan: the two runs differ.
    assert rows[0]["stick_slip_transitions"] != rows[1]["stick_slip_transitions"]


def test_a_hydraulic_fmu_given_alone_runs_as_the_system_built_around_it(tmp_path, fmu_path,
                                                                         monkeypatch):
    """`hydraulics = { fmu = .. }` builds the system `brakegroan system` would: the same runs,
    row for row; an output it does not have is refused with the outputs it has."""
    ssp = lag_system(tmp_path, fmu_path)
    fmu = tmp_path / "lag" / "LagBrake.fmu"
    spec = {"scenario": {"input": "pedal", "pedal_hold": 40.0, "beta": 15.5, "tau": 0.3,
                         "stop_time": 0.5, "step_size": STEP},
            "sweep": {"LagBrake.gain": [30.0, 42.0]}}
    lag = {"fmu": str(fmu), "force_output": "padForce", "pedal_input": "pedal_N"}
    monkeypatch.setenv("BRAKEGROAN_FMU", fmu_path)     # the BrakeGroan it is coupled to
    given = rows_of({**spec, "hydraulics": lag}, tmp_path / "given")
    built = rows_of(spec, tmp_path / "built", ssp)

    def kept(rows):     # NaN as None, so that equal rows compare equal; wall time left out
        return [{k: None if isinstance(v, float) and math.isnan(v) else v
                 for k, v in r.items() if k != "wall_time"} for r in rows]

    assert kept(given) == kept(built)
    assert given[0]["class"] != given[1]["class"]
    e = refusal({**spec, "hydraulics": {**lag, "force_output": "force"}}, None)
    assert "force" in e and "padForce" in e, e


def test_one_coupled_run_records_the_pad_force_the_hydraulics_gave(tmp_path, fmu_path):
    """`brakegroan run` of a LagBrake system: the pad force column is the lag's closed form
    (row k + 1: the force held over step k, the lag's output at k h), the pedal column the
    cosine, and the run's class and switches are the sweep's for the same values."""
    from brakegroan.single import simulate

    ssp = lag_system(tmp_path, fmu_path)
    hold, beta, tau = 40.0, 15.5, 0.3
    spec = {"system": str(ssp),
            "scenario": {"input": "pedal", "profile": "cosine", "pedal_hold": hold, "beta": beta,
                         "tau": tau, "stop_time": STOP, "step_size": STEP}}
    sim = simulate(Spec.from_dict(spec))
    pedal = cosine(hold, beta, tau)
    steps = round(STOP / STEP)
    force = lag_brake.lag(lambda k: pedal(k * STEP), STEP, steps, pedal(0.0))
    assert sim["brakeNormalForce"].tolist() == pytest.approx([force[0]] + force[:-1], rel=1e-12)
    assert sim["LagBrake.pedal_N"][1:].tolist() == pytest.approx(
        [pedal(k * STEP) for k in range(steps)], rel=1e-12)
    swept = rows_of({**spec, "sweep": {"tau": [tau]}}, tmp_path / "one")[0]
    assert (sim.metrics["class"], sim.metrics["stick_slip_transitions"]) == \
        (swept["class"], swept["stick_slip_transitions"])
    assert sim.metrics["class"] == "sustained groan"
    with pytest.raises(SpecError, match="the system's hydraulics give the pad force"):
        simulate(Spec.from_dict(spec), force=([0.0, STOP], [1000.0, 1000.0]))


def refusal(spec: dict, system) -> str:
    with pytest.raises(SpecError) as e:
        rows_of(spec, pathlib.Path("/nonexistent/never-written"), system)
    return str(e.value)


def test_names_are_refused_naming_the_component_and_what_it_has(system_path):
    base = {"scenario": {"input": "pedal", "pedal_hold": HOLD, "stop_time": 0.01,
                         "step_size": STEP}}
    e = refusal({**base, "sweep": {"Hydraulics.lineDiameter": [0.003]}}, system_path)
    assert "no component 'Hydraulics'" in e and "BrakeGroan, HydraulicBrake" in e, e
    e = refusal({**base, "sweep": {"HydraulicBrake.lineDiam": [0.003]}}, system_path)
    assert "component HydraulicBrake has no Real parameter or input 'lineDiam'" in e, e
    assert "lineDiameter" in e and "pedalRatio" in e, e
    e = refusal({**base, "parameters": {"kd": 9000.0}}, system_path)
    assert "(give Component.name: BrakeGroan.kd)" in e, e
    e = refusal({**base, "parameters": {"BrakeGroan.slipVelocity": 1.0}}, system_path)
    assert "(it is a output Real)" in e, e
    e = refusal({**base, "parameters": {"BrakeGroan.brakeNormalForce": 1.0}}, system_path)
    assert "has no Real parameter or input 'brakeNormalForce'" in e, e
    e = refusal({**base, "parameters": {"HydraulicBrake.lineDiameter": -1.0}}, system_path)
    assert e.startswith("the FMU refuses 1 of 1") and "HydraulicBrake:" in e, e


def test_options_that_do_not_apply_are_refused(system_path, tmp_path):
    pedal = {"input": "pedal", "pedal_hold": HOLD}
    for spec, words in [
        ({"scenario": {"input": "pedal"}}, "needs pedal_hold"),
        ({"scenario": {**pedal, "slip_line": 1000.0}}, "slip_line: applies to a force release"),
        ({"scenario": {**pedal}, "fmu": "BrakeGroan.fmu"}, "the FMUs are the system's"),
        ({"scenario": {"pedal_hold": 20.0}}, "pedal_hold: applies to input = \"pedal\""),
        ({"scenario": {"exchange": "jacobi"}}, "exchange: applies to a coupled system"),
        ({"system": "X.ssp"}, "system: a coupled system runs with"),
        ({"hydraulics": "X.fmu"}, "hydraulics: a coupled system runs with"),
        ({"scenario": pedal, "system": "X.ssp", "hydraulics": "X.fmu"}, "not both"),
        ({"scenario": pedal, "hydraulics": {"fmu": "X.fmu", "force": "f"}},
         "hydraulics: give the hydraulic FMU's path"),
        ({"scenario": {**pedal, "profile": "linear"}}, "profile: 'linear'; known: 'tanh'"),
    ]:
        with pytest.raises(SpecError) as e:
            Spec.from_dict(spec)
        assert words in str(e.value), (spec, str(e.value))
    spec = Spec.from_dict({"scenario": pedal, "system": str(system_path)})
    with pytest.raises(SpecError, match="runs on the native engine only"):
        sweep(spec, tmp_path / "x", serial=True, engine_name="fmpy", progress=False)
    (tmp_path / "not.ssp").write_bytes(b"PK\x05\x06" + bytes(18))
    e = refusal({"scenario": pedal}, tmp_path / "not.ssp")
    assert "not an SSP archive (no SystemStructure.ssd)" in e, e
    assert not (tmp_path / "x").exists()


def test_a_failed_run_is_recorded_and_the_sweep_goes_on(tmp_path, fmu_path):
    """A lag gain of 1e300 N/N: the pedal pressed on drives the pad force to infinity, which
    BrakeGroan refuses mid-run; the run with LagBrake's own gain is unaffected."""
    ssp = lag_system(tmp_path, fmu_path)
    spec = tmp_path / "spec.toml"
    spec.write_text(f'system = "{ssp.name}"\n[scenario]\ninput = "pedal"\npedal_hold = 30.0\n'
                    'beta = -1e10\ntau = 0.05\nstop_time = 0.1\nstep_size = 2.5e-4\n'
                    '[sweep]\n"LagBrake.gain" = [1e300, 42.0]\n')
    done = subprocess.run([BRAKEGROAN, "sweep", str(spec), "--out", str(tmp_path / "out"),
                           "--serial", "--no-progress", "--no-plots"], capture_output=True,
                          text=True, timeout=300)
    assert done.returncode == 1, done.stderr
    assert "1 of 2 runs failed" in done.stderr
    failed, fine = pq.read_table(tmp_path / "out" / "runs.parquet").to_pylist()
    assert failed["class"] == "failed"
    assert failed["error"].startswith("BrakeGroan: at t = "), failed["error"]
    assert "is not finite" in failed["error"], failed["error"]
    assert fine["class"] == "holds" and fine["error"] is None
