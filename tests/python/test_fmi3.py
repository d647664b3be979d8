"""The FMI 3.0 Co-Simulation FMU through fmpy's FMI 3 support, against the FMI 2.0 FMU as the
reference: the same variables, bit-identical results without early return, intermediate update
and early return at the stick-slip switches the FMI 2.0 FMU logs (logEvents), event mode, FMU
states, refusals, and the FMI 3.0 files (schema check by fmpy validate, exported symbols)."""
import inspect
import pathlib
import re
import shutil
import subprocess
import zipfile

import numpy as np
import pytest
from fmpy import fmi3, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu

import fmu_driver as drv

SLIP_LINE = 76.8 / (0.12 * 0.6)
H = 1e-3          # communication step: several switches fall inside single steps
N = 600           # 0.6 s of the AT release: a dozen switches
STATE = drv.REAL_OUTPUTS


def paper_force(t):
    return SLIP_LINE + 15.0 - 30.0 * np.tanh(t / 0.4)


def inputs(i):
    """Inputs held over the communication interval [i H, (i + 1) H)."""
    return {"brakeNormalForce": paper_force(i * H), "driveTorque": 76.8, "slopeTorque": 0.0}


@pytest.fixture(scope="module")
def fmu3_path(fmu_path) -> str:
    """The FMI 3.0 FMU the packaging step writes beside the FMI 2.0 one, in fmi3/."""
    path = pathlib.Path(fmu_path).parent / "fmi3" / pathlib.Path(fmu_path).name
    assert path.is_file(), path
    return str(path)


@pytest.fixture(scope="module")
def desc2(tmp_path_factory, fmu_path):
    return drv.Description(drv.unzip(fmu_path, tmp_path_factory.mktemp("fmi3-ref")))


@pytest.fixture(scope="module")
def unzipped3(tmp_path_factory, fmu3_path):
    return drv.unzip(fmu3_path, tmp_path_factory.mktemp("fmi3"))


class Slave3:
    """One FMU3Slave instance with recording logMessage and intermediateUpdate callbacks."""

    def __init__(self, unzipdir, event_mode=False, early_return=False, ask=None,
                 token=None, messages=None):
        """ask(time) -> None (no early return) or the earlyReturnTime to request; with ask
        None no intermediateUpdate callback is given at all."""
        md = read_model_description(unzipdir)
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.messages = [] if messages is None else messages   # given: kept if this raises
        self.updates = []      # (intermediateUpdateTime, canReturnEarly)
        self.ask = ask
        self.event_mode = event_mode
        self.fmu = fmi3.FMU3Slave(guid=md.guid if token is None else token,
                                  unzipDirectory=unzipdir,
                                  modelIdentifier=md.coSimulation.modelIdentifier,
                                  instanceName="fmi3")
        self.fmu.instantiate(loggingOn=True, eventModeUsed=event_mode,
                             earlyReturnAllowed=early_return, logMessage=self._log,
                             intermediateUpdate=None if ask is None else self._update)

    def _log(self, env, status, category, message):
        self.messages.append((int(status), category.decode(), message.decode()))

    def _update(self, env, time, set_requested, get_allowed, finished, can_return_early,
                requested, early_time):
        self.updates.append((time, bool(can_return_early)))
        answer = self.ask(time)
        if answer is not None:
            requested[0] = True
            early_time[0] = answer

    def initialize(self, values):
        self.fmu.enterInitializationMode(startTime=0.0)
        self.set(values)
        self.fmu.exitInitializationMode()
        if self.event_mode:   # FMI 3.0 section 4.2: initialization ends in event mode
            assert self.fmu.updateDiscreteStates()[:5] == (False,) * 5
            self.fmu.enterStepMode()

    def set(self, values):
        names = list(values)
        self.fmu.setFloat64([self.vr[n] for n in names], [float(values[n]) for n in names])

    def record(self):
        real = self.fmu.getFloat64([self.vr[n] for n in STATE])
        sticking = bool(self.fmu.getBoolean([self.vr["sticking"]])[0])
        transitions = int(self.fmu.getInt32([self.vr["stickSlipTransitions"]])[0])
        return real, sticking, transitions

    def free(self):
        self.fmu.freeInstance()


def fmi2_run(desc2):
    """The FMI 2.0 FMU's run and the switch times it logs (logEvents, 12 decimals)."""
    with drv.Slave(desc2, name="reference", logging_on=True) as slave:
        run = drv.HeldRun(slave, H, N, inputs)
        while not run.done():
            run.advance()
        switches = [float(m[3].split()[2]) for m in slave.messages
                    if m[2] == "logEvents" and m[3].startswith("t = ")]
        return run.result(), switches


@pytest.fixture(scope="module")
def reference(desc2):
    run, switches = fmi2_run(desc2)
    assert len(switches) >= 10, switches        # the release groans: the test has events
    # The log's initialization lines are at t = 0; the rest are inside steps.
    return run, switches


def fmi3_run(slave: Slave3, restart_at_early_return=True):
    """Steps over t_i = i H with inputs(i) held over [t_i, t_i+1): after an early return the
    master restarts at lastSuccessfulTime with the same inputs, up to t_i+1."""
    slave.initialize(inputs(0))
    t, rows, returns = 0.0, [slave.record()], []
    for i in range(N):
        end = (i + 1) * H
        t, h = i * H, H              # the FMI 2.0 driver's arguments, for bit-identical steps
        while True:
            slave.set(inputs(i))
            event, terminate, early, last = slave.fmu.doStep(t, h)
            assert not terminate
            t, h = last, end - last
            if not early:
                break
            returns.append((last, event))
            if event:
                slave.fmu.enterEventMode()
                assert slave.fmu.updateDiscreteStates()[:5] == (False,) * 5
                slave.fmu.enterStepMode()
        assert abs(t - end) < 1e-15, (t, end)
        rows.append(slave.record())
    real = np.array([r[0] for r in rows])
    return real, np.array([r[1] for r in rows]), np.array([r[2] for r in rows]), returns


def pairs(fmu_path):
    """(FMI 2.0 FMU, FMI 3.0 FMU) of every model the packaging step wrote."""
    fmi2_dir = pathlib.Path(fmu_path).parent
    found = [(fmi2_dir / p.name, p) for p in sorted((fmi2_dir / "fmi3").glob("*.fmu"))]
    assert {p.name for _, p in found} >= {"BrakeGroan.fmu", "HydraulicBrake.fmu"}, found
    return found


def test_fmpy_validate_finds_no_problem(fmu_path):
    for _, fmu3 in pairs(fmu_path):
        assert validate_fmu(str(fmu3)) == [], fmu3


def test_every_fmi2_variable_is_in_the_fmi3_description(fmu_path):
    for fmu2, fmu3 in pairs(fmu_path):
        same_variables(str(fmu2), str(fmu3))


def same_variables(fmu_path, fmu3_path):
    # FMI 3.0 section 2.4.7: typed variables; Real -> Float64, Integer -> Int32.
    md2, md3 = read_model_description(fmu_path), read_model_description(fmu3_path)
    assert md3.fmiVersion == "3.0" and md3.guid == md2.guid
    by_name = {v.name: v for v in md3.modelVariables}
    kinds = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean"}
    for v2 in md2.modelVariables:
        v3 = by_name.pop(v2.name)
        assert (v3.valueReference, v3.causality, v3.variability, v3.unit, v3.start,
                v3.description, v3.type) == (v2.valueReference, v2.causality, v2.variability,
                                             v2.unit, v2.start, v2.description,
                                             kinds[v2.type]), v2.name
    # FMI 3.0 requires exactly one independent variable: time, the only addition.
    assert [(v.name, v.causality, v.valueReference) for v in by_name.values()] == \
        [("time", "independent", 0)]
    assert {u.name for u in md3.unitDefinitions} == {u.name for u in md2.unitDefinitions}
    cs, cs2 = md3.coSimulation, md2.coSimulation
    assert cs.providesIntermediateUpdate and cs.hasEventMode
    # (fmpy reads FMI 3.0's canGetAndSetFMUState into its FMI 2.0 attribute name.)
    assert (cs.canGetAndSetFMUstate, cs.canSerializeFMUstate) == \
        (cs2.canGetAndSetFMUstate, cs2.canSerializeFMUstate)
    assert cs.canReturnEarlyAfterIntermediateUpdate == cs2.canGetAndSetFMUstate
    assert [u.variable.name for u in md3.outputs] == [u.variable.name for u in md2.outputs]


def defined_symbols(library) -> set:
    objdump = shutil.which("objdump")
    if objdump is None:
        pytest.skip("objdump (binutils) not installed")
    out = subprocess.run([objdump, "-T", str(library)], check=True, capture_output=True,
                         text=True).stdout
    return {line.split()[-1] for line in out.splitlines()
            if re.match(r"[0-9a-f]{16} ", line) and "*UND*" not in line}


def test_library_exports_every_fmi3_function_and_no_fmi2_one(fmu_path, tmp_path):
    # fmpy resolves every fmi3* function it binds when it loads the library.
    names = set()
    for cls in (fmi3._FMU3, fmi3.FMU3Slave):
        names |= {n for n, _ in inspect.getmembers(cls, inspect.isfunction)
                  if n.startswith("fmi3") and n in vars(cls)}
    assert len(names) == 75 and "fmi3DoStep" in names
    for _, fmu3 in pairs(fmu_path):
        with zipfile.ZipFile(fmu3) as z:
            entry = f"binaries/x86_64-linux/{fmu3.stem}.so"
            library = z.extract(entry, tmp_path / fmu3.stem)
        exported = defined_symbols(library)
        assert {n for n in exported if n.startswith("fmi")} == names, \
            (fmu3, sorted(names - exported), sorted(exported - names))


def test_hydraulic_brake_fmi3_gives_the_fmi2_results_bit_for_bit(fmu_path):
    # The second model on the layer: a pedal force ramp through both versions, fmpy's loop.
    fmu2 = pathlib.Path(fmu_path).parent / "HydraulicBrake.fmu"
    fmu3 = fmu2.parent / "fmi3" / fmu2.name
    t = np.arange(0.0, 0.5 + 1e-9, 1e-3)
    pedal = np.array(list(zip(t, np.minimum(t, 0.2) * 1000.0)),
                     dtype=[("time", float), ("pedalForce", float)])
    names = [v.name for v in read_model_description(str(fmu2)).modelVariables
             if v.causality == "output"]
    runs = [simulate_fmu(str(f), stop_time=0.5, output_interval=1e-3, input=pedal,
                         output=names) for f in (fmu2, fmu3)]
    assert runs[0]["brakeNormalForce"].max() > 100.0, "the pads clamp"
    for name in names:
        assert np.array_equal(runs[0][name], runs[1][name]), name


def test_without_early_return_the_results_are_the_fmi2_results_bit_for_bit(unzipped3, reference):
    run, switches = reference
    for early_return, ask in [(False, None), (True, lambda t: None)]:
        slave = Slave3(unzipped3, early_return=early_return, ask=ask)
        try:
            real, sticking, transitions, returns = fmi3_run(slave)
        finally:
            slave.free()
        assert returns == []
        assert np.array_equal(real, run.real)
        assert np.array_equal(sticking, run.sticking)
        assert np.array_equal(transitions, run.transitions)
        if ask is not None:
            # One intermediate update per switch inside a step, at the logged switch time.
            inside = [s for s in switches if s > 0.0]
            times = [u[0] for u in slave.updates]
            assert len(times) == len(inside)
            assert np.max(np.abs(np.array(times) - inside)) <= 1e-12
            assert all(can_return for _, can_return in slave.updates)


def test_early_return_at_every_switch_returns_the_switch_times(unzipped3, reference):
    run, switches = reference
    slave = Slave3(unzipped3, early_return=True, ask=lambda t: t)
    try:
        real, sticking, transitions, returns = fmi3_run(slave)
        warnings = [m for m in slave.messages if m[0] >= 1]
    finally:
        slave.free()
    inside = [s for s in switches if s > 0.0]
    times = np.array([r[0] for r in returns])
    assert len(times) == len(inside), (times, inside)
    assert np.max(np.abs(times - inside)) <= 1e-12
    # Unrounded: the switch times of the full steps (intermediate update), within the FMU's
    # EVENT_TOLERANCE (1e-13 s); each switch is taken before the return (reported once, not
    # again when the master goes on).
    full = Slave3(unzipped3, ask=lambda t: None)
    try:
        fmi3_run(full)
    finally:
        full.free()
    ahead = times - np.array([u[0] for u in full.updates])
    assert np.max(np.abs(ahead)) <= 1e-13, ahead
    assert len(slave.updates) == len(full.updates)
    assert not any(event for _, event in returns), "no event mode: no eventHandlingNeeded"
    assert warnings == []
    # Restarting at lastSuccessfulTime with the same inputs: the run without early return, up
    # to the rounding of the shorter steps.
    assert np.array_equal(transitions, run.transitions)
    assert np.array_equal(sticking, run.sticking)
    assert np.max(np.abs(real - run.real)) <= 1e-9


def test_event_mode_returns_at_every_switch_with_event_handling_needed(unzipped3, reference):
    run, switches = reference
    slave = Slave3(unzipped3, event_mode=True, early_return=True)
    try:
        real, sticking, transitions, returns = fmi3_run(slave)
    finally:
        slave.free()
    inside = [s for s in switches if s > 0.0]
    assert [event for _, event in returns] == [True] * len(inside)
    assert np.max(np.abs(np.array([r[0] for r in returns]) - inside)) <= 1e-12
    assert np.array_equal(transitions, run.transitions)
    assert np.max(np.abs(real - run.real)) <= 1e-9


def test_an_earlier_early_return_time_is_honoured(unzipped3, reference):
    _, switches = reference
    # A switch inside a step (some fall on a communication point, where the held force drops).
    first = next(s for s in switches if s - np.floor(s / H) * H > 1e-6)
    step_start = np.floor(first / H) * H
    wanted = step_start + 0.5 * (first - step_start)
    asked = []

    def ask(t):
        """At the switch: first for the earlier time, then for the switch itself."""
        if abs(t - first) > 1e-11:
            return None
        asked.append(t)
        return wanted if len(asked) == 1 else t

    slave = Slave3(unzipped3, early_return=True, ask=ask)
    try:
        slave.initialize(inputs(0))
        t = 0.0
        for i in range(N):
            slave.set(inputs(i))
            _, _, early, last = slave.fmu.doStep(t, (i + 1) * H - t)
            if early:
                break
            t = (i + 1) * H
        # The switch is still ahead: the FMU stopped where asked, before it.
        transitions = slave.record()[2]
        assert early and last == wanted
        _, _, early, last = slave.fmu.doStep(last, (i + 1) * H - last)
        assert early and abs(last - first) <= 1e-12
        assert slave.record()[2] > transitions
    finally:
        slave.free()


def test_fmu_state_and_its_serialization_repeat_steps_exactly(unzipped3):
    slave = Slave3(unzipped3)
    try:
        slave.initialize(inputs(0))
        for i in range(300):
            slave.set(inputs(i))
            slave.fmu.doStep(i * H, H)
        state = slave.fmu.getFMUState()
        serialized = slave.fmu.serializeFMUState(state)

        def rest():
            rows = []
            for i in range(300, N):
                slave.set(inputs(i))
                slave.fmu.doStep(i * H, H)
                rows.append(slave.record()[0])
            return np.array(rows)

        first = rest()
        slave.fmu.setFMUState(state)
        again = rest()
        restored = slave.fmu.deserializeFMUState(serialized)
        slave.fmu.setFMUState(restored)
        third = rest()
        assert np.array_equal(first, again) and np.array_equal(first, third)
        slave.fmu.freeFMUState(state)
        slave.fmu.freeFMUState(restored)
    finally:
        slave.free()


def test_refusals_name_the_function_and_leave_the_instance_usable(unzipped3):
    slave = Slave3(unzipped3)
    try:
        slave.initialize(inputs(0))
        with pytest.raises(FMICallException):
            slave.fmu.getFloat64([999])
        with pytest.raises(FMICallException):
            slave.fmu.doStep(1.0, H)
        with pytest.raises(FMICallException):
            slave.set({"driveTorque": float("nan")})
        with pytest.raises(FMICallException):
            slave.fmu.enterEventMode()           # eventModeUsed was false
        errors = [m[2] for m in slave.messages if m[0] >= 3]
        assert any(e.startswith("fmi3GetFloat64: ") and "999" in e for e in errors), errors
        assert any(e.startswith("fmi3SetFloat64: driveTorque = NaN") for e in errors), errors
        assert any(e.startswith("fmi3DoStep: currentCommunicationPoint") for e in errors), errors
        assert any(e.startswith("fmi3EnterEventMode: eventModeUsed") for e in errors), errors
        slave.fmu.doStep(0.0, H)
        assert slave.fmu.getFloat64([slave.vr["time"]]) == [H]
    finally:
        slave.free()


def test_a_wrong_instantiation_token_is_refused_with_a_message(unzipped3):
    messages = []
    with pytest.raises(Exception):
        Slave3(unzipped3, token="{00000000-1111-2222-3333-444444444444}", messages=messages)
    assert [m[0] for m in messages] == [3], messages
    assert messages[0][2].startswith("fmi3InstantiateCoSimulation: instantiationToken "
                                     "{00000000-1111-2222-3333-444444444444} does not match")


def test_fmu_documentation_says_its_version_and_which_to_pick(fmu_path, fmu3_path):
    for path, version, platform in [(fmu_path, "2.0", "linux64"),
                                    (fmu3_path, "3.0", "x86_64-linux")]:
        with zipfile.ZipFile(path) as z:
            html = z.read("documentation/index.html").decode()
        assert f"FMI {version} Co-Simulation, platform <code>{platform}</code>" in html
        assert "<h2>FMI 2.0 or FMI 3.0</h2>" in html and "earlyReturnAllowed" in html
        for v in read_model_description(fmu_path).modelVariables:
            assert f"<code>{v.name}</code>" in html, v.name
