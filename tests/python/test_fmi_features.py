"""The optional FMI 2.0 Co-Simulation capabilities through fmpy: FMU state and its serialization,
input and output derivatives, reset, status queries, logging, tunable parameters, and the
standard's call-sequence table."""
import ctypes
import json
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import fmi2FMUstate, fmi2LastSuccessfulTime, fmi2Terminated

import fmu_driver as drv
import reference as ref

SLIP_LINE = 76.8 / (0.12 * 0.6)
H = 1e-4


def paper_force(t):
    return SLIP_LINE + 15.0 - 30.0 * np.tanh(t / 0.4)


@pytest.fixture(scope="module")
def desc(tmp_path_factory, fmu_path):
    return drv.Description(drv.unzip(fmu_path, tmp_path_factory.mktemp("fmi-features")))


def started(desc, name="features", logging_on=False, stop_time=None):
    slave = drv.Slave(desc, name=name, logging_on=logging_on)
    slave.initialize({"brakeNormalForce": paper_force(0.0), "driveTorque": 76.8}, stop_time=stop_time)
    return slave


def paper_steps(slave, k0, n):
    """Steps k0 .. k0+n-1 of the AT paper scenario; returns the outputs after each step."""
    rows = []
    for k in range(k0, k0 + n):
        slave.set({"brakeNormalForce": paper_force(k * H)})
        slave.step(k * H, H)
        real, sticking, transitions = drv.record(slave)
        rows.append(list(real) + [sticking, transitions])
    return np.array(rows)


def test_restored_state_reproduces_the_second_second_exactly(desc):
    with started(desc) as slave:
        paper_steps(slave, 0, 10_000)                       # to t = 1 s
        state = slave.fmu.getFMUstate()
        first = paper_steps(slave, 10_000, 10_000)          # to t = 2 s
        slave.fmu.setFMUstate(state)
        again = paper_steps(slave, 10_000, 10_000)
        assert np.array_equal(first, again)
        assert first[-1, -1] > 50, "the run groans"
        # fmi2GetFMUstate with a state passed in reuses it (FMI 2.0 section 2.1.8).
        before = state.value
        slave.fmu.fmi2GetFMUstate(slave.fmu.component, ctypes.byref(state))
        assert state.value == before
        slave.fmu.freeFMUstate(state)
        # fmi2FreeFMUstate of a NULL state is a no-op.
        null = fmi2FMUstate()
        slave.fmu.fmi2FreeFMUstate(slave.fmu.component, ctypes.byref(null))


CONTINUE_ELSEWHERE = textwrap.dedent("""
    import json, sys
    import numpy as np
    sys.path.insert(0, sys.argv[1])
    import fmu_driver as drv
    desc = drv.Description(sys.argv[2])
    data = bytes.fromhex(open(sys.argv[3]).read())
    slave = drv.Slave(desc, name="elsewhere")
    slave.initialize({"brakeNormalForce": 5000.0, "driveTorque": 0.0})   # any state at all
    slave.fmu.setFMUstate(slave.fmu.deSerializeFMUstate(data))
    out = []
    for k in range(10_000, 12_000):
        slave.set({"brakeNormalForce": float(np.float64(76.8 / 0.072 + 15.0 - 30.0 * np.tanh(k * 1e-4 / 0.4)))})
        slave.step(k * 1e-4, 1e-4)
        out.append(list(slave.get(drv.REAL_OUTPUTS)) + [slave.transitions()])
    print(json.dumps(out))
""")


def test_serialized_state_continues_identically_in_another_process(desc, tmp_path):
    with started(desc) as slave:
        paper_steps(slave, 0, 10_000)
        state = slave.fmu.getFMUstate()
        data = slave.fmu.serializeFMUstate(state)
        here = paper_steps(slave, 10_000, 2000)
    (tmp_path / "state.hex").write_text(bytes(data).hex())
    script = tmp_path / "continue.py"
    script.write_text(CONTINUE_ELSEWHERE)
    out = subprocess.run([sys.executable, str(script), str(drv.__file__).rsplit("/", 1)[0],
                          desc.unzipdir, str(tmp_path / "state.hex")],
                         check=True, capture_output=True, text=True).stdout
    elsewhere = np.array(json.loads(out.strip().splitlines()[-1]))
    expected = np.column_stack([here[:, :len(drv.REAL_OUTPUTS)], here[:, -1]])
    assert np.array_equal(elsewhere, expected)


def test_damaged_or_foreign_state_bytes_are_refused_and_change_nothing(desc):
    with started(desc) as slave:
        paper_steps(slave, 0, 3000)
        data = bytes(slave.fmu.serializeFMUstate(slave.fmu.getFMUstate()))
        flipped = bytearray(data)
        flipped[len(data) // 2] ^= 0x01
        for bad in (data[:-1], data[:10], bytes(flipped), b"\x00" * len(data), b"not a state"):
            with pytest.raises(FMICallException):
                slave.fmu.deSerializeFMUstate(bad)
        assert any("FMU state" in m[3] for m in slave.error_messages())
        # Untouched: it goes on exactly like an instance that never saw the bad bytes.
        continued = paper_steps(slave, 3000, 1000)
    with started(desc, name="clean") as clean:
        paper_steps(clean, 0, 3000)
        assert np.array_equal(paper_steps(clean, 3000, 1000), continued)


def test_input_derivatives_follow_a_ramp_through_coarse_steps(desc, fmu_path, fmpy_input_derivatives_fixed):
    # Held at 1200 N, then released at 1000 N/s: the brake breaks away at 0.05 + 0.1333 s, in
    # the middle of a 1e-2 s step. With first-order input derivatives the FMU sees the ramp.
    table_t = np.array([0.0, 0.05, 0.6])
    table_f = np.array([1200.0, 1200.0, 650.0])
    # The torques stay at their start values (AT: 76.8 and 0 N.m). fmpy 0.3.32 cannot set
    # derivatives of more than one input from a table (its derivative buffer has one slot).
    signals = np.array(list(zip(table_t, table_f)), dtype=[("time", float), ("brakeNormalForce", float)])
    h = 1e-2
    result = simulate_fmu(fmu_path, stop_time=0.6, step_size=h, output_interval=h, input=signals,
                          set_input_derivatives=True, output=["slipVelocity", "stickSlipTransitions"])
    grid = np.round(np.arange(0.0, 0.6 + h / 2, h), 12)
    reference = ref.simulate(ref.AT, grid, np.interp(grid, table_t, table_f), 76.8, 0.0, hold="linear")
    assert np.allclose(result["time"], grid, atol=1e-12)
    difference = np.max(np.abs(result["slipVelocity"] - reference["slipVelocity"]))
    assert difference < 1e-7, difference
    first = next(e[0] for e in reference["events"] if e[1] == "stick->slip")
    assert abs(first - (0.05 + (1200.0 - SLIP_LINE) / 1000.0)) < 1e-6
    assert result["stickSlipTransitions"][-1] == reference["stickSlipTransitions"][-1] > 5


def test_output_derivatives_are_the_rates_of_the_outputs(desc):
    with started(desc) as slave:
        paper_steps(slave, 0, 2250)                          # slipping just after 0.2198 s
        names = ["slipVelocity", "rotorSpeed", "brakeAngle", "brakeAcceleration"]
        vrs = [desc.vr[n] for n in names]
        rates = slave.fmu.getRealOutputDerivatives(vrs, [1] * len(vrs))
        acc = slave.get(["rotorAcceleration", "brakeAcceleration", "brakeSpeed"])
        assert rates[0] == pytest.approx(acc[0] - acc[1], rel=1e-9, abs=1e-9)
        assert rates[2] == pytest.approx(acc[2], rel=1e-12, abs=1e-15)
        with pytest.raises(FMICallException):
            slave.fmu.getRealOutputDerivatives(vrs[:1], [2])


def test_reset_reproduces_the_first_run(desc):
    with started(desc) as slave:
        first = paper_steps(slave, 0, 5000)
        slave.set({"mu_k": 0.35})
        slave.fmu.reset()
        slave.initialize({"brakeNormalForce": paper_force(0.0), "driveTorque": 76.8})
        assert np.array_equal(paper_steps(slave, 0, 5000), first)


def test_every_switch_is_logged_with_its_time_direction_and_torque(desc):
    with started(desc, logging_on=True) as slave:
        slave.fmu.setDebugLogging(True, ["logEvents"])
        paper_steps(slave, 0, 20_000)
        events = [m for m in slave.messages if m[2] == "logEvents" and "reversal" not in m[3]]
        assert len(events) == slave.transitions() == 122
        first = events[0][3]
        assert first.startswith("t = 0.219800000000 s: stick -> slip (forward)"), first
        assert "N.m" in first
        with pytest.raises(FMICallException):
            slave.fmu.setDebugLogging(True, ["logNonsense"])


def test_status_queries(desc):
    with started(desc, stop_time=1.0) as slave:
        paper_steps(slave, 0, 10)
        assert slave.fmu.getRealStatus(fmi2LastSuccessfulTime) == pytest.approx(10 * H, abs=1e-15)
        assert slave.fmu.getBooleanStatus(fmi2Terminated) is False or \
            slave.fmu.getBooleanStatus(fmi2Terminated) == 0
        # Kinds a synchronous slave cannot provide: fmi2Discard (fmpy raises on it).
        with pytest.raises(FMICallException) as info:
            slave.fmu.getStatus(0)
        assert info.value.status == 2
        # Stepping past the stop time is an error.
        with pytest.raises(FMICallException):
            slave.step(10 * H, 1.0)


def test_tunable_parameters_apply_from_the_next_step(desc):
    with started(desc) as slave:
        paper_steps(slave, 0, 2500)
        slave.set({"mu_k": 0.3, "rb": 0.12})
        with pytest.raises(FMICallException):
            slave.set({"Jd": 5.0})
        with pytest.raises(FMICallException):
            slave.set({"mu_s": 0.2})                         # below mu_k: refused by name
        assert slave.get(["mu_s", "mu_k"]) == [0.6, 0.3]
        assert any("mu_s" in m[3] for m in slave.error_messages())


# The FMI 2.0 Co-Simulation state table (section 4.2.4): calls that are not allowed in a state.
NOT_ALLOWED = {
    "instantiated": ["doStep", "exitInitializationMode", "terminate", "getReal", "getRealOutputDerivatives"],
    "initializationMode": ["doStep", "setupExperiment", "enterInitializationMode", "terminate",
                           "getRealOutputDerivatives"],
    "stepComplete": ["setupExperiment", "enterInitializationMode", "exitInitializationMode"],
    "terminated": ["doStep", "setReal", "setupExperiment", "enterInitializationMode",
                   "exitInitializationMode", "terminate", "setRealInputDerivatives"],
}


def call(slave, name):
    f, vr = slave.fmu, slave.vr["brakeNormalForce"]
    return {
        "doStep": lambda: f.doStep(0.0, H),
        "exitInitializationMode": f.exitInitializationMode,
        "enterInitializationMode": f.enterInitializationMode,
        "setupExperiment": lambda: f.setupExperiment(startTime=0.0),
        "terminate": f.terminate,
        "getReal": lambda: f.getReal([vr]),
        "setReal": lambda: f.setReal([vr], [1000.0]),
        "getRealOutputDerivatives": lambda: f.getRealOutputDerivatives([slave.vr["slipVelocity"]], [1]),
        "setRealInputDerivatives": lambda: f.setRealInputDerivatives([vr], [1], [0.0]),
    }[name]()


def bring_to(slave, state):
    if state == "instantiated":
        return
    slave.fmu.setupExperiment(startTime=0.0)
    slave.fmu.enterInitializationMode()
    if state == "initializationMode":
        return
    slave.fmu.exitInitializationMode()
    if state == "terminated":
        slave.fmu.terminate()


@pytest.mark.parametrize("state", NOT_ALLOWED)
def test_calls_outside_the_state_table_are_errors_without_a_crash(desc, state):
    for name in NOT_ALLOWED[state]:
        with drv.Slave(desc, name=f"{state}-{name}") as slave:
            bring_to(slave, state)
            with pytest.raises(FMICallException) as info:
                call(slave, name)
            assert info.value.status == 3, name
            assert any(name[0].upper() + name[1:] in m[3] for m in slave.error_messages()), name
