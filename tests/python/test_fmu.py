"""BrakeGroan.fmu through fmpy, against the FMI 2.0 standard, the issue's bounds and the
independent SciPy reference (tests/python/reference.py).

Output convention of the FMU as an importer sees it: the outputs read at t_k right after the
step that ends there belong to the state x(t_k) and to the mode *before* the inputs of t_k are
applied (a stick that the new inputs at t_k can no longer hold breaks at the start of the next
step).  The reference records the mode *after* re-evaluating it at t_k, so the stick flag and
the transition counter are compared against the reference's event list on the FMU's
(left-continuous) convention: the mode and count from the reference events at times < t_k.
"""
from __future__ import annotations

import math
import os
import sys
import zipfile

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import fmu_driver as D  # noqa: E402
import reference as R  # noqa: E402

T_FIRST = 0.4 * math.atanh(0.5)          # 0.219722 s: the paper force crosses the slip line
WRONG_GUID = "{00000000-1111-2222-3333-444444444444}"
MT_PARAMETERS = dict(Jd=1.19, kd=5385.8, ct=12.25, dd=6.14, dt=600.0)


# --------------------------------------------------------------------------- helpers
def reference_left(events, t_grid):
    """Sticking flag and stick<->slip count on the FMU's convention (events at times < t_k)."""
    tr = [(t, k) for t, k in events if k != "reversal"]
    times = np.array([t for t, _ in tr])
    n = np.searchsorted(times, np.asarray(t_grid), side="left")     # events strictly before t_k
    stick = np.array([True if i == 0 else tr[i - 1][1] == "slip->stick" for i in n])
    return stick, n


def stops_from_outputs(time, sticking, t_min=1.2):
    """Stop times seen in the outputs: the first sample that shows sticking after slipping."""
    s = np.asarray(sticking, dtype=bool)
    k = np.flatnonzero(s[1:] & ~s[:-1]) + 1
    stops = np.asarray(time)[k]
    stops = stops[stops > t_min]
    return stops, np.diff(stops)


def paper_input_table(name, t_end=2.0, dt=1e-4):
    p, Td, Tv = R.SCENARIOS[name]
    n = int(round(t_end / dt))
    t = np.arange(n + 1) * dt                   # the same floats as fmpy's communication points
    Fn = R.paper_brake_force(t, p, Td, Tv)
    sig = np.zeros(t.size, dtype=[("time", np.double), ("brakeNormalForce", np.double),
                                  ("driveTorque", np.double), ("slopeTorque", np.double)])
    sig["time"], sig["brakeNormalForce"] = t, Fn
    sig["driveTorque"], sig["slopeTorque"] = Td, Tv
    return p, t, Fn, Td, Tv, sig


def expect_error(call, *args, **kwargs):
    with pytest.raises(FMICallException) as exc:
        call(*args, **kwargs)
    assert exc.value.status == 3, exc.value     # fmi2Error
    return exc.value


# --------------------------------------------------------------------------- fixtures
@pytest.fixture(scope="module")
def desc(fmu_path, tmp_path_factory):
    return D.Description(D.unzip(fmu_path, tmp_path_factory.mktemp("brakegroan_fmu")))


# --- 3: force step at a communication point
STEP_T_END, STEP_T_DROP, STEP_DT = 0.55, 0.05, 1e-2
STEP_F_HIGH, STEP_F_LOW = 1200.0, 900.0
STEP_TD = 76.8
STEP_SIZES = (1e-2, 1e-3, 1e-4)


def step_inputs(h):
    i_drop = int(round(STEP_T_DROP / h))

    def inputs(i):
        return dict(brakeNormalForce=STEP_F_HIGH if i < i_drop else STEP_F_LOW,
                    driveTorque=STEP_TD, slopeTorque=0.0)
    return inputs


@pytest.fixture(scope="module")
def step_runs(desc):
    runs = {}
    for h in STEP_SIZES:
        runs[h] = D.run_held(desc, h, int(round(STEP_T_END / h)), step_inputs(h), name=f"h{h:g}")
    return runs


@pytest.fixture(scope="module")
def step_reference():
    n = int(round(STEP_T_END / STEP_DT))
    k = np.arange(n + 1)
    t = k * STEP_DT
    Fn = np.where(k < int(round(STEP_T_DROP / STEP_DT)), STEP_F_HIGH, STEP_F_LOW)
    return R.simulate(R.AT, t, Fn, STEP_TD, 0.0, hold="zoh")


# --- 4, 7: paper scenarios through simulate_fmu
@pytest.fixture(scope="module")
def paper(fmu_path):
    out = {}
    for name in ("AT", "MT"):
        p, t, Fn, Td, Tv, sig = paper_input_table(name)
        start = MT_PARAMETERS if name == "MT" else {}
        fmu = simulate_fmu(fmu_path, start_time=0.0, stop_time=2.0, step_size=1e-4,
                           output_interval=1e-4, input=sig, start_values=dict(start),
                           output=["slipVelocity", "sticking", "stickSlipTransitions",
                                   "brakeTorque"])
        ref = R.simulate(p, t, Fn, Td, Tv, hold="zoh")
        out[name] = dict(fmu=fmu, ref=ref, t=t)
    return out


# =========================================================================== 1. the archive
def test_validate_fmu_reports_no_problem(fmu_path):
    assert validate_fmu(fmu_path) == []


def test_zip_layout(fmu_path):
    with zipfile.ZipFile(fmu_path) as zf:
        assert zf.testzip() is None
        infos = zf.infolist()
        names = [i.filename for i in infos]
        for i in infos:
            assert "\\" not in i.orig_filename, i.orig_filename
            assert not i.orig_filename.startswith("/") and ".." not in i.orig_filename.split("/")
            assert i.compress_type in (zipfile.ZIP_STORED, zipfile.ZIP_DEFLATED), i.filename
        assert len(names) == len(set(names))
        assert "modelDescription.xml" in names
        assert "binaries/linux64/BrakeGroan.so" in names
        assert "documentation/index.html" in names
        assert zf.getinfo("binaries/linux64/BrakeGroan.so").file_size > 0
        assert b"<html" in zf.read("documentation/index.html").lower()


# =========================================================================== 2. GUID check
def test_instantiate_with_right_guid(desc):
    with D.Slave(desc, name="right_guid") as s:
        s.initialize(dict(brakeNormalForce=1200.0, driveTorque=76.8, slopeTorque=0.0))
        s.step(0.0, 1e-3)
        assert s.sticking()
        assert s.error_messages() == []


def test_instantiate_with_wrong_guid_returns_null_and_logs(desc):
    msgs = []
    with pytest.raises(Exception, match="Failed to instantiate"):     # fmi2Instantiate: NULL
        D.Slave(desc, name="wrong_guid", guid=WRONG_GUID, messages=msgs)
    assert msgs, "fmi2Instantiate returned NULL without a message"
    text = " ".join(m[3] for m in msgs)
    assert "GUID" in text and WRONG_GUID in text, msgs
    assert all(m[1] >= 3 for m in msgs)                 # reported as error
    # and a good instance afterwards still works
    with D.Slave(desc, name="after_wrong_guid") as s:
        s.initialize(dict(brakeNormalForce=1200.0, driveTorque=76.8, slopeTorque=0.0))
        s.step(0.0, 1e-3)


# =========================================================================== 3. step independence
def test_slip_velocity_independent_of_importer_step(step_runs):
    base = step_runs[1e-2]
    n = base.time.size
    assert np.any(base["slipVelocity"] != 0.0)          # it does slip
    diffs = {}
    for h in STEP_SIZES[1:]:
        m = int(round(STEP_DT / h))
        r = step_runs[h]
        np.testing.assert_allclose(r.time[::m][:n], base.time, rtol=0, atol=1e-12)
        d = np.abs(r["slipVelocity"][::m][:n] - base["slipVelocity"])
        diffs[h] = float(d.max())
        assert d.max() <= 1e-9, (h, d.max(), base.time[np.argmax(d)])
        # the discrete outputs agree too
        assert np.array_equal(r.sticking[::m][:n], base.sticking)
        assert np.array_equal(r.transitions[::m][:n], base.transitions)
    print(f"\nmax |slip velocity difference| vs h=1e-2: {diffs}")


def test_force_step_against_reference(step_runs, step_reference):
    ref = step_reference
    # the reference breaks the stick at the force drop, at t = 0.05 exactly
    assert ref["events"][0] == (pytest.approx(STEP_T_DROP, abs=1e-15), "stick->slip")
    stick_left, count_left = reference_left(ref["events"], ref["time"])
    assert count_left[-1] >= 4                          # several stick-slip cycles in the window
    diffs = {}
    for h, r in step_runs.items():
        m = int(round(STEP_DT / h))
        sv = r["slipVelocity"][::m]
        assert sv.size == ref["time"].size
        d = np.abs(sv - ref["slipVelocity"])
        diffs[h] = float(d.max())
        assert d.max() <= 1e-7, (h, d.max(), ref["time"][np.argmax(d)])
        assert np.array_equal(r.sticking[::m], stick_left), h
        assert np.array_equal(r.transitions[::m], count_left), h
    # and where no stick breaks at a grid point, the reference's own records agree
    same = ref["time"] != STEP_T_DROP
    assert np.array_equal(stick_left[same], ref["sticking"][same])
    assert np.array_equal(count_left[same], ref["stickSlipTransitions"][same])
    print(f"\nmax |slip velocity - reference| by h: {diffs}; transitions {count_left[-1]}")


# =========================================================================== 4. paper scenarios
def _first_slip_checks(run):
    fmu, ref, t = run["fmu"], run["ref"], run["t"]
    k_first = int(np.searchsorted(t, T_FIRST, side="right"))     # first grid point after it
    assert t[k_first] == pytest.approx(0.2198, abs=1e-12)
    # the reference breaks away at that grid point
    t1, kind = ref["events"][0]
    assert kind == "stick->slip" and t1 == pytest.approx(t[k_first], abs=1e-12)
    # the FMU outputs: sticking and no slip up to t[k_first]; slipping from the next sample
    st, sv = fmu["sticking"], fmu["slipVelocity"]
    assert np.all(st[:k_first + 1]) and np.all(sv[:k_first + 1] == 0.0)
    assert not st[k_first + 1] and sv[k_first + 1] > 0.0
    assert fmu["stickSlipTransitions"][k_first] == 0
    assert fmu["stickSlipTransitions"][k_first + 1] == 1
    # a break at the start of that step, not later in it: same slip velocity as the reference
    assert abs(sv[k_first + 1] - ref["slipVelocity"][k_first + 1]) < 1e-7


def _common_checks(run):
    fmu, ref, t = run["fmu"], run["ref"], run["t"]
    assert np.allclose(fmu["time"], t, rtol=0, atol=1e-12)
    _first_slip_checks(run)
    vmax = float(np.max(np.abs(fmu["slipVelocity"])))
    assert 0.1 < vmax < 1.0                                      # a few tenths of a rad/s
    assert vmax == pytest.approx(float(np.max(np.abs(ref["slipVelocity"]))), abs=1e-6)
    stick_left, count_left = reference_left(ref["events"], t)
    assert fmu["stickSlipTransitions"][-1] == count_left[-1]
    # every stop of the reference shows in the FMU's sticking output at the first grid point
    # at or after it, and no other
    ref_stops = np.array([x for x, k in ref["events"] if k == "slip->stick"])
    st = np.asarray(fmu["sticking"], dtype=bool)
    fmu_stops = np.flatnonzero(st[1:] & ~st[:-1]) + 1
    assert np.array_equal(fmu_stops, np.searchsorted(t, ref_stops - 1e-12, side="left"))
    return vmax


def test_AT_paper_scenario_one_stop_orbit(paper):
    run = paper["AT"]
    vmax = _common_checks(run)
    fmu = run["fmu"]
    stops, I = stops_from_outputs(fmu["time"], fmu["sticking"])
    assert stops.size >= 20
    med = float(np.median(I))
    assert np.max(np.abs(I - med)) <= 0.02 * med, I      # all equal within 2 %
    orb = R.stops_per_period(I)
    assert orb["n"] == 1
    # the orbit of the reference: the same period
    _, I_ref = R.stop_intervals(run["ref"]["events"], t_min=1.2)
    assert med == pytest.approx(float(np.median(I_ref)), abs=1.5e-4)
    print(f"\nAT: {stops.size} stops t>1.2, intervals min/median/max "
          f"{I.min()*1e3:.3f}/{med*1e3:.3f}/{I.max()*1e3:.3f} ms (reference median "
          f"{np.median(I_ref)*1e3:.3f}), max slip {vmax:.4f} rad/s, transitions "
          f"{fmu['stickSlipTransitions'][-1]}")


def test_MT_paper_scenario_three_stop_orbit(paper):
    run = paper["MT"]
    vmax = _common_checks(run)
    fmu = run["fmu"]
    stops, I = stops_from_outputs(fmu["time"], fmu["sticking"])
    assert stops.size >= 15
    orb = R.stops_per_period(I)
    assert orb["n"] == 3, orb
    assert orb["fraction"] >= 0.5
    assert orb["fractions"][1] < 0.3 and orb["fractions"][2] < 0.3     # not 1- or 2-periodic
    pat = sorted(orb["pattern"])                        # one long interval and two short ones
    assert pat[2] > 1.3 * pat[1] and pat[1] < 1.1 * pat[0]
    # the same dominant pattern as the reference's (stop times known there exactly)
    orb_ref = R.stops_per_period(R.stop_intervals(run["ref"]["events"], t_min=1.2)[1])
    assert orb_ref["n"] == 3
    # (output stop times are on the 1e-4 grid: each interval within two grid steps)
    np.testing.assert_allclose(sorted(orb["pattern"]), sorted(orb_ref["pattern"]), rtol=0,
                               atol=2e-4)
    print(f"\nMT: {stops.size} stops t>1.2, pattern (ms) {[round(v*1e3, 2) for v in orb['pattern']]}"
          f" (reference {[round(v*1e3, 2) for v in orb_ref['pattern']]}), period "
          f"{orb['period']*1e3:.2f} ms, repeat fractions {orb['fractions']}, max slip "
          f"{vmax:.4f} rad/s, transitions {fmu['stickSlipTransitions'][-1]}")


# =========================================================================== 5. two instances
def at_inputs(h, beta=30.0, Td=76.8, Tv=0.0, p=R.AT):
    def inputs(i):
        return dict(brakeNormalForce=float(R.paper_brake_force(i * h, p, Td, Tv, beta=beta)),
                    driveTorque=Td, slopeTorque=Tv)
    return inputs


def test_two_instances_alternately_bit_identical(desc):
    h, n = 1e-4, 6000                                   # 0.6 s: through the first slip
    cases = {
        "A": dict(inputs=at_inputs(h), parameters=None),
        # the variant: MT parameters, slope torque and a faster release
        "B": dict(inputs=at_inputs(h, beta=45.0, Td=0.0, Tv=76.8, p=R.MT),
                  parameters=dict(MT_PARAMETERS)),
    }
    alone = {k: D.run_held(desc, h, n, c["inputs"], c["parameters"], name=f"alone_{k}")
             for k, c in cases.items()}
    with D.Slave(desc, name="pair_A") as sa, D.Slave(desc, name="pair_B") as sb:
        ra = D.HeldRun(sa, h, n, cases["A"]["inputs"], cases["A"]["parameters"])
        rb = D.HeldRun(sb, h, n, cases["B"]["inputs"], cases["B"]["parameters"])
        while not (ra.done() and rb.done()):
            ra.advance()
            rb.advance()
        together = {"A": ra.result(), "B": rb.result()}
    for k in cases:
        a, b = alone[k], together[k]
        assert a.transitions[-1] >= 2, k               # both runs really stick-slip
        assert np.array_equal(a.real, b.real), (k, np.max(np.abs(a.real - b.real)))
        assert np.array_equal(a.sticking, b.sticking)
        assert np.array_equal(a.transitions, b.transitions)
    # the two cases differ, so a shared state would show
    assert not np.array_equal(alone["A"].real, alone["B"].real)


# =========================================================================== 6. wrong calls
AT_START = dict(brakeNormalForce=1200.0, driveTorque=76.8, slopeTorque=0.0)


def _in_initialization(s):
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()


def _initialized(s):
    s.initialize(AT_START)


def case_step_before_init(s):
    e = expect_error(s.step, 0.0, 1e-3)
    return e, "DoStep"


def case_step_in_init_mode(s):
    _in_initialization(s)
    return expect_error(s.step, 0.0, 1e-3), "DoStep"


def case_step_wrong_time(s):
    _initialized(s)
    e = expect_error(s.step, 0.5, 1e-3)
    return e, "DoStep"


def case_step_repeated_time(s):
    _initialized(s)
    s.step(0.0, 1e-3)
    return expect_error(s.step, 0.0, 1e-3), "DoStep"


def case_step_zero(s):
    _initialized(s)
    return expect_error(s.step, 0.0, 0.0), "DoStep"


def case_step_negative(s):
    _initialized(s)
    return expect_error(s.step, 0.0, -1e-3), "DoStep"


def case_step_past_stop_time(s):
    s.initialize(AT_START, stop_time=1e-3)
    for i in range(10):
        s.step(i * 1e-4, 1e-4)
    return expect_error(s.step, 1e-3, 1e-4), "DoStep"


def case_set_fixed_parameter_after_init(s):
    _initialized(s)
    e = expect_error(s.set, dict(Jd=1.19))
    assert s.get(["Jd"]) == [9.54]
    return e, "SetReal"


def case_set_output_initialized(s):
    _initialized(s)
    return expect_error(s.set, dict(slipVelocity=1.0)), "SetReal"


def case_set_output_in_init_mode(s):
    _in_initialization(s)
    return expect_error(s.set, dict(slipVelocity=1.0)), "SetReal"


def case_set_unknown_vr(s):
    _initialized(s)
    return expect_error(s.fmu.setReal, [999], [1.0]), "SetReal"


def case_get_unknown_vr(s):
    _initialized(s)
    return expect_error(s.fmu.getReal, [999]), "GetReal"


def case_get_integer_unknown_vr(s):
    _initialized(s)
    return expect_error(s.fmu.getInteger, [100]), "GetInteger"   # vr 100 is a Real


def case_nan_input(s):
    _initialized(s)
    s.step(0.0, 1e-3)
    e = expect_error(s.set, dict(brakeNormalForce=float("nan")))
    assert s.get(["brakeNormalForce"]) == [1200.0]
    return e, "SetReal"


def case_inf_input(s):
    _initialized(s)
    e = expect_error(s.set, dict(driveTorque=float("inf")))
    assert s.get(["driveTorque"]) == [76.8]
    return e, "SetReal"


def case_nan_parameter_in_init_mode(s):
    _in_initialization(s)
    e = expect_error(s.set, dict(kd=float("nan")))
    assert s.get(["kd"]) == [8788.0]
    return e, "SetReal"


MISUSE = [case_step_before_init, case_step_in_init_mode, case_step_wrong_time,
          case_step_repeated_time, case_step_zero, case_step_negative, case_step_past_stop_time,
          case_set_fixed_parameter_after_init, case_set_output_initialized,
          case_set_output_in_init_mode, case_set_unknown_vr, case_get_unknown_vr,
          case_get_integer_unknown_vr, case_nan_input, case_inf_input,
          case_nan_parameter_in_init_mode]


@pytest.fixture(scope="module")
def short_baseline(desc):
    return D.run_held(desc, 1e-4, 100, lambda i: AT_START, name="baseline")


@pytest.mark.parametrize("case", MISUSE, ids=[c.__name__[5:] for c in MISUSE])
def test_wrong_call_gives_error_and_no_crash(desc, short_baseline, case):
    with D.Slave(desc, name="misuse") as s:
        n_before = len(s.error_messages())
        exc, call_name = case(s)
        errors = s.error_messages()[n_before:]
        assert errors, "error status without a logged message"
        assert any(call_name in m[3] for m in errors), errors     # the message names the call
    again = D.run_held(desc, 1e-4, 100, lambda i: AT_START, name="after_misuse")
    assert np.array_equal(again.real, short_baseline.real)


# =========================================================================== 7. counter sanity
def test_transition_counter_matches_sticking_changes(paper):
    run = paper["AT"]
    fmu, ref, t = run["fmu"], run["ref"], run["t"]
    # precondition, from the reference: no two switches within one output step
    tr = np.array([x for x, k in ref["events"] if k != "reversal"])
    assert tr.size > 50
    cells = np.floor(tr / 1e-4 + 1e-9)
    assert np.all(np.diff(cells) >= 1) and np.min(np.diff(tr)) > 1e-4
    st = np.asarray(fmu["sticking"], dtype=bool)
    changes = np.concatenate([[0], np.cumsum(st[1:] != st[:-1])])
    count = np.asarray(fmu["stickSlipTransitions"])
    assert count[0] == 0 and st[0]
    assert np.array_equal(count, changes)
    assert count[-1] == tr.size
