"""HydraulicBrake.fmu through fmpy: a valid FMU, the library's release study, agreement between
communication steps, the start at the closed-form static equilibrium, FMU state round trip and
a refused pedal force."""
import math
import pathlib
import re
import shutil
import subprocess

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu

ROOT = pathlib.Path(__file__).resolve().parents[2]
SLIP_LINE = 76.8 / (0.12 * 0.6)  # BrakeGroan's AT slip line (N of pad normal force)
OUTPUTS = ["masterCylinderPressure", "caliperPressure", "brakeNormalForce", "pistonTravel", "lineFlow"]


@pytest.fixture(scope="module")
def start(hydraulic_fmu_path):
    """The parameters' start values by name, from the FMU's modelDescription.xml."""
    md = read_model_description(hydraulic_fmu_path)
    return {v.name: float(v.start) for v in md.modelVariables if v.start is not None}


def equilibrium_normal_force(p, pedal):
    """Closed form of docs/hydraulic-brake.md: F_n = 2 max(p_mc A_p - k_s delta, 0)."""
    rod = p["pedalRatio"] * max(pedal - p["pedalResponseForce"], 0.0)
    out = rod + min((p["boosterGain"] - 1.0) * rod, p["boosterMaxAssist"])
    p_mc = out / (math.pi / 4 * p["masterCylinderDiameter"] ** 2)
    piston = math.pi / 4 * p["pistonDiameter"] ** 2
    return 2.0 * max(p_mc * piston - p["sealStiffness"] * p["sealRollback"], 0.0)


def pedal_for_normal_force(p, normal_force):
    """The same closed form inverted, below booster run-out."""
    piston = math.pi / 4 * p["pistonDiameter"] ** 2
    p_mc = (normal_force / 2.0 + p["sealStiffness"] * p["sealRollback"]) / piston
    out = p_mc * math.pi / 4 * p["masterCylinderDiameter"] ** 2
    assert (p["boosterGain"] - 1.0) * out / p["boosterGain"] < p["boosterMaxAssist"]
    return p["pedalResponseForce"] + out / p["boosterGain"] / p["pedalRatio"]


def slow_release(p):
    """The library's slow partial release: held at 2 slip lines for 0.2 s, eased over 1 s to the
    pedal force of 0.98 slip lines, then held (hydraulic_brake::study). Each kink is given twice:
    fmpy then treats it as a time event and hands over the slope after it, not the one before."""
    hold, target = pedal_for_normal_force(p, 2.0 * SLIP_LINE), pedal_for_normal_force(p, 0.98 * SLIP_LINE)
    return np.array([(0.0, hold), (0.2, hold), (0.2, hold), (1.2, target), (1.2, target), (2.0, target)],
                    dtype=[("time", float), ("pedalForce", float)])


def run(path, signals, step, stop=2.0):
    return simulate_fmu(path, stop_time=stop, step_size=step, output_interval=step, input=signals,
                        set_input_derivatives=True, output=OUTPUTS)


def test_fmpy_finds_no_problem(hydraulic_fmu_path):
    assert validate_fmu(hydraulic_fmu_path) == []


def test_the_slow_release_crosses_the_slip_line_where_the_library_says(
        hydraulic_fmu_path, start, fmpy_input_derivatives_fixed):
    study = subprocess.run(
        ["cargo", "run", "--quiet", "--release", "-p", "hydraulic-brake", "--example", "release_study"],
        cwd=ROOT, check=True, capture_output=True, text=True).stdout
    crossing = r"slow partial release: pedal .*\n +pad force first at or below slip line at t = ([0-9.]+) s"
    library = float(re.search(crossing, study).group(1))
    result = run(hydraulic_fmu_path, slow_release(start), 1e-3)
    below = result["time"][result["brakeNormalForce"] <= SLIP_LINE]
    assert below.size > 0
    assert abs(below[0] - library) < 0.5e-3, (below[0], library)
    # Ends at the static equilibrium of the final pedal force, just below the slip line.
    assert result["brakeNormalForce"][-1] == pytest.approx(0.98 * SLIP_LINE, rel=1e-6)


def test_communication_steps_agree_within_1e_6(hydraulic_fmu_path, start, fmpy_input_derivatives_fixed):
    signals = slow_release(start)
    coarse = run(hydraulic_fmu_path, signals, 1e-2)
    for step in (1e-3, 1e-4):
        fine = run(hydraulic_fmu_path, signals, step)
        every = round(1e-2 / step)
        common = fine[::every]
        assert np.allclose(common["time"], coarse["time"], atol=1e-9)
        for name in ("caliperPressure", "brakeNormalForce", "pistonTravel", "masterCylinderPressure"):
            scale = np.maximum(np.abs(coarse[name]), np.abs(common[name]))
            relative = np.abs(coarse[name] - common[name]) / np.where(scale > 0, scale, 1.0)
            assert relative.max() < 1e-6, (name, step, relative.max())


@pytest.mark.parametrize("pedal", [25.0, 60.0, 400.0])
def test_starts_at_the_static_equilibrium_of_the_start_pedal_force(hydraulic_fmu_path, start, pedal):
    result = simulate_fmu(hydraulic_fmu_path, stop_time=0.01, step_size=1e-3,
                          start_values={"pedalForce": pedal}, output=OUTPUTS)
    first = result[0]
    assert first["brakeNormalForce"] == pytest.approx(equilibrium_normal_force(start, pedal), rel=1e-9, abs=1e-9)
    assert first["caliperPressure"] == pytest.approx(first["masterCylinderPressure"], rel=1e-12)
    assert abs(first["lineFlow"]) < 1e-15
    # At rest it stays there.
    assert result[-1]["brakeNormalForce"] == pytest.approx(first["brakeNormalForce"], rel=1e-9, abs=1e-9)


@pytest.fixture
def slave(hydraulic_fmu_path, tmp_path):
    md = read_model_description(hydraulic_fmu_path)
    unzipped = extract(hydraulic_fmu_path, str(tmp_path / "fmu"))
    messages = []
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.coSimulation.modelIdentifier,
                    instanceName="hydraulic")
    fmu.instantiate(loggingOn=True, callbacks=None)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu.messages = messages
    fmu.vr = vr
    yield fmu
    fmu.freeInstance()
    shutil.rmtree(unzipped, ignore_errors=True)


def outputs(fmu):
    return fmu.getReal([fmu.vr[n] for n in OUTPUTS])


def test_fmu_state_round_trip_reproduces_the_run(slave):
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    slave.setReal([slave.vr["pedalForce"]], [50.0])
    slave.exitInitializationMode()
    pedal = lambda k: max(50.0 - 400.0 * k * 1e-3, 0.0)  # a release to zero in 125 ms
    for k in range(60):
        slave.setReal([slave.vr["pedalForce"]], [pedal(k)])
        slave.doStep(k * 1e-3, 1e-3)
    saved = bytes(slave.serializeFMUstate(slave.getFMUstate()))
    first = []
    for k in range(60, 200):
        slave.setReal([slave.vr["pedalForce"]], [pedal(k)])
        slave.doStep(k * 1e-3, 1e-3)
        first.append(outputs(slave))
    slave.setFMUstate(slave.deSerializeFMUstate(saved))
    again = []
    for k in range(60, 200):
        slave.setReal([slave.vr["pedalForce"]], [pedal(k)])
        slave.doStep(k * 1e-3, 1e-3)
        again.append(outputs(slave))
    assert np.array_equal(np.array(first), np.array(again))
    # The pads lifted off during the release: the run went somewhere.
    assert first[0][2] > 0.0 and first[-1][2] == 0.0


@pytest.mark.parametrize("bad", [-1.0, 5000.5, 1e9])
def test_a_bad_pedal_force_is_refused_with_a_clear_message(hydraulic_fmu_path, bad):
    messages = []

    def logger(component, instance, status, category, message):
        messages.append((status, category.decode(), message.decode()))

    with pytest.raises(FMICallException):
        simulate_fmu(hydraulic_fmu_path, stop_time=0.01, step_size=1e-3, start_values={"pedalForce": bad},
                     logger=logger, debug_logging=True)
    assert any("pedalForce" in m[2] and "[0, 5000] N" in m[2] for m in messages), messages


def logged_events(path, signals, stop):
    messages = []

    def logger(component, instance, status, category, message):
        if category.decode() == "logEvents":
            messages.append(message.decode())

    simulate_fmu(path, stop_time=stop, step_size=1e-3, input=signals, set_input_derivatives=True,
                 logger=logger, debug_logging=True, output=OUTPUTS)
    return messages


def event_time(messages, what):
    """The end time of the step in which the one logged `what` happened."""
    found = [float(re.match(r"t = ([0-9.]+) s: ", m).group(1)) for m in messages if what in m]
    assert len(found) == 1, messages
    return found[0]


def test_pad_lift_off_is_logged_in_the_step_the_library_finds_it(
        hydraulic_fmu_path, start, fmpy_input_derivatives_fixed):
    # The library's fast full release: held at 2 slip lines, let go to 0 over 50 ms; the pads
    # lift off (pad force 0) within the 1 ms step that ends at 0.217 s (release_study).
    hold = pedal_for_normal_force(start, 2.0 * SLIP_LINE)
    signals = np.array([(0.0, hold), (0.2, hold), (0.2, hold), (0.25, 0.0), (0.25, 0.0), (0.4, 0.0)],
                       dtype=[("time", float), ("pedalForce", float)])
    messages = logged_events(hydraulic_fmu_path, signals, 0.4)
    assert event_time(messages, "pads lift off") == pytest.approx(0.217, abs=1e-9)
    assert not any("pads touch the disc" in m for m in messages)


def test_booster_run_out_is_logged_in_the_step_that_crosses_it(
        hydraulic_fmu_path, start, fmpy_input_derivatives_fixed):
    # Run-out at F_r + F_a,max / ((G - 1) i_p) (docs/hydraulic-brake.md): a ramp of 1000 N/s
    # from 100.5 N below it crosses it inside the step that ends where the ramp passes it.
    run_out = start["pedalResponseForce"] + start["boosterMaxAssist"] / (
        (start["boosterGain"] - 1.0) * start["pedalRatio"])
    crossing = (run_out - 100.5) / 1000.0
    signals = np.array([(0.0, 100.5), (0.3, 400.5)], dtype=[("time", float), ("pedalForce", float)])
    messages = logged_events(hydraulic_fmu_path, signals, 0.3)
    assert event_time(messages, "booster at run-out") == pytest.approx(math.ceil(crossing * 1e3) / 1e3, abs=1e-9)
