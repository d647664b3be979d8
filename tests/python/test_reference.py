"""Self-checks of the independent reference solution (tests/python/reference.py)."""
import math
import os
import sys

import numpy as np
import pytest
from scipy.integrate import cumulative_trapezoid

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import reference as R  # noqa: E402

T_FIRST = 0.4 * math.atanh(0.5)          # 0.219722 s


def grid(t_end, dt=1e-4):
    n = int(round(t_end / dt))
    return np.linspace(0.0, n * dt, n + 1)


@pytest.fixture(scope="module")
def paper_runs():
    return {name: R.paper_scenario(name) for name in ("AT", "MT")}


def test_parameter_dicts():
    for p in (R.AT, R.MT):
        assert set(p) == set(R.PARAM_KEYS)
        assert p["Jb"] == 0.189


@pytest.mark.parametrize("name", ["AT", "MT"])
def test_static_equilibrium(name):
    p, Td, Tv = R.SCENARIOS[name]
    x = R.static_equilibrium(p, Td, Tv)
    q = np.array([x[0], x[1], x[3]])
    np.testing.assert_allclose(R.sticking_stiffness(p) @ q, [Td, 0.0, Tv], atol=1e-9)
    assert x[1] == x[2] and np.all(x[4:] == 0.0)
    # the ground spring kb carries the whole load, and so does the pad
    assert p["kb"] * x[2] == pytest.approx(Td + Tv, rel=1e-12)
    assert R.stick_torque(p, x) == pytest.approx(Td + Tv, rel=1e-12)
    # at rest: all accelerations vanish while sticking
    acc = R.accelerations(p, x, "stick", 0.0, 2000.0, Td, Tv)
    np.testing.assert_allclose(acc, 0.0, atol=1e-9)
    # slip line: breakaway torque at Fn_hat equals the load
    assert R.breakaway(p, R.fn_hat(p, Td, Tv)) == pytest.approx(Td + Tv, rel=1e-12)


@pytest.mark.parametrize("name", ["AT", "MT"])
def test_modes_match_published_table(name):
    p = R.SCENARIOS[name][0]
    pub = R.PUBLISHED_MODES[name]
    fd, fn, z, real = R.modes(p, "slip")
    np.testing.assert_allclose(fd, pub["slip"], rtol=0.01)
    assert np.min(np.abs(real)) < 1e-9           # rigid-body mode while slipping
    fd_st, fn_st, z_st, real_st = R.modes(p, "stick")
    if name == "AT":
        np.testing.assert_allclose(fd_st, pub["stick"], rtol=0.015)
        np.testing.assert_allclose(z, pub["slip_zeta"], atol=0.002)
        np.testing.assert_allclose(z_st, pub["stick_zeta"], atol=0.002)
    else:   # MT first sticking mode: the paper's 2.4 Hz is the undamped frequency
        np.testing.assert_allclose(fn_st[0], pub["stick"][0], rtol=0.01)
        np.testing.assert_allclose(fd_st[1:], pub["stick"][1:], rtol=0.01)


def test_brake_holds_no_motion():
    p, Td, Tv = R.SCENARIOS["AT"]
    t = grid(0.05)
    r = R.simulate(p, t, 2.0 * R.fn_hat(p, Td, Tv), Td, Tv)
    assert r["events"] == [] and r["sticking"].all()
    x0 = R.static_equilibrium(p, Td, Tv)
    assert np.max(np.abs(r["rotorAngle"] - x0[1])) < 1e-12
    assert np.max(np.abs(r["rotorSpeed"])) < 1e-12


def test_negative_normal_force_means_no_friction():
    p, Td, Tv = R.SCENARIOS["AT"]
    t = grid(0.05)
    r = R.simulate(p, t, -100.0, Td, Tv)
    assert r["events"][0] == (0.0, "stick->slip")
    assert not r["sticking"].any()
    assert np.all(r["brakeTorque"] == 0.0)
    # brake disc is then a free damped oscillator at rest in its (loaded) position: it rings
    assert np.max(np.abs(r["brakeSpeed"])) > 0.1


@pytest.mark.parametrize("name", ["AT", "MT"])
@pytest.mark.parametrize("hold", ["zoh", "linear"])
def test_first_slip_time(name, hold):
    p, Td, Tv = R.SCENARIOS[name]
    t = grid(0.3)
    r = R.simulate(p, t, R.paper_brake_force(t, p, Td, Tv), Td, Tv, hold=hold)
    t1, kind = r["events"][0]
    assert kind == "stick->slip"
    assert abs(t1 - T_FIRST) <= 1e-4
    if hold == "zoh":      # breaks at the first grid point where Fn(t_k) < Fn_hat
        assert T_FIRST <= t1 <= T_FIRST + 1e-4
    else:                  # located exactly inside the interval
        assert abs(t1 - T_FIRST) < 1e-7
    # slips in the direction of the load, which is positive in both cases
    k = np.searchsorted(t, t1) + 1
    assert r["slipVelocity"][k] > 0


@pytest.mark.parametrize("name", ["AT", "MT"])
def test_stick_slip_consistency(paper_runs, name):
    p, Td, Tv = R.SCENARIOS[name]
    r = paper_runs[name]
    Fn = R.paper_brake_force(r["time"], p, Td, Tv)
    st = r["sticking"]
    # sticking keeps rotor and brake together: equal speeds, constant relative angle per phase
    assert np.all(r["rotorSpeed"][st] == r["brakeSpeed"][st])
    assert np.all(r["rotorAcceleration"][st] == r["brakeAcceleration"][st])
    rel = r["rotorAngle"] - r["brakeAngle"]
    edges = np.flatnonzero(np.diff(st.astype(int)) != 0) + 1
    for seg in np.split(np.arange(st.size), edges):
        if st[seg[0]]:
            assert np.ptp(rel[seg]) < 1e-12
    # sticking torque within the friction cone, slipping torque is the kinetic one, with the
    # sign of the slip velocity
    assert np.all(np.abs(r["brakeTorque"][st]) <= p["rb"] * p["mu_s"] * Fn[st] * (1 + 1e-12))
    sl = ~st
    np.testing.assert_allclose(np.abs(r["brakeTorque"][sl]), p["rb"] * p["mu_k"] * Fn[sl], rtol=1e-12)
    moving = sl & (np.abs(r["slipVelocity"]) > 1e-9)
    assert np.all(np.sign(r["brakeTorque"][moving]) == np.sign(r["slipVelocity"][moving]))
    # events alternate stick->slip / slip->stick and the counter matches them
    kinds = [k for _, k in r["events"] if k != "reversal"]
    assert kinds[0] == "stick->slip"
    assert all(a != b for a, b in zip(kinds, kinds[1:]))
    assert r["stickSlipTransitions"][-1] == len(kinds)
    assert np.all(np.diff(r["stickSlipTransitions"]) >= 0)
    times = [t for t, _ in r["events"]]
    assert np.all(np.diff(times) > 0)


@pytest.mark.parametrize("name", ["AT", "MT"])
def test_energy_balance(paper_runs, name):
    """E(t) - E(0) = work of Td, Tv - viscous losses - friction losses (friction dissipates)."""
    p, Td, Tv = R.SCENARIOS[name]
    r = paper_runs[name]
    t = r["time"]
    thd, thr, thb, tht = (r[k] for k in ("driveAngle", "rotorAngle", "brakeAngle", "tireAngle"))
    wd, wr, wb, wt = (r[k] for k in ("driveSpeed", "rotorSpeed", "brakeSpeed", "tireSpeed"))
    E = 0.5 * (p["Jd"] * wd**2 + p["Jr"] * wr**2 + p["Jb"] * wb**2 + p["Jt"] * wt**2) \
        + 0.5 * (p["kd"] * (thd - thr)**2 + p["kt"] * (thr - tht)**2 + p["kb"] * thb**2)
    P_in = Td * wd + Tv * wt
    P_visc = p["cd"] * (wd - wr)**2 + p["ct"] * (wr - wt)**2 + p["cb"] * wb**2 \
        + p["dd"] * wd**2 + p["dt"] * wt**2
    P_fric = np.where(r["sticking"], 0.0, r["brakeTorque"] * r["slipVelocity"])
    assert P_fric.min() >= -1e-9
    W_in = cumulative_trapezoid(P_in, t, initial=0.0)
    residual = E - E[0] - (W_in - cumulative_trapezoid(P_visc + P_fric, t, initial=0.0))
    assert W_in[-1] > 0.5
    assert np.max(np.abs(residual)) < 1e-3 * W_in[-1]


def test_AT_one_stop_per_period(paper_runs):
    stops, I = R.stop_intervals(paper_runs["AT"]["events"], t_min=1.2)
    assert stops.size >= 20
    assert np.ptp(I) < 0.02 * np.median(I)              # all intervals equal within 2 %
    orb = R.stops_per_period(I)
    assert orb["n"] == 1
    assert 0.020 < orb["period"] < 0.035


def test_MT_three_stops_per_period(paper_runs):
    stops, I = R.stop_intervals(paper_runs["MT"]["events"], t_min=1.2)
    assert stops.size >= 15
    orb = R.stops_per_period(I)
    assert orb["n"] == 3
    assert orb["fraction"] >= 0.5
    assert orb["fractions"][1] < 0.3 and orb["fractions"][2] < 0.3   # not 1- or 2-periodic
    # pattern: one long interval and two short ones
    pat = sorted(orb["pattern"])
    assert pat[2] > 1.3 * pat[1] and pat[1] < 1.1 * pat[0]


def test_tolerance_and_hold_insensitive():
    """Results converged: tighter tolerances and linear vs zoh input hold agree closely."""
    p, Td, Tv = R.SCENARIOS["MT"]
    t = grid(0.6)
    Fn = R.paper_brake_force(t, p, Td, Tv)
    a = R.simulate(p, t, Fn, Td, Tv)
    b = R.simulate(p, t, Fn, Td, Tv, rtol=1e-12, atol=1e-14)
    c = R.simulate(p, t, Fn, Td, Tv, hold="linear")
    ta = np.array([x for x, _ in a["events"]])
    for other in (b, c):
        assert [k for _, k in other["events"]] == [k for _, k in a["events"]]
    np.testing.assert_allclose([x for x, _ in b["events"]], ta, atol=1e-9)
    np.testing.assert_allclose(b["slipVelocity"], a["slipVelocity"], atol=1e-7)
    # the linear hold breaks the stick up to one grid step earlier (exact crossing of the slip
    # line); afterwards the response is the same, shifted by that amount
    shift = c["events"][0][0] - ta[0]
    assert -1e-4 < shift <= 0
    np.testing.assert_allclose(np.array([x for x, _ in c["events"]]) - shift, ta, atol=2e-6)
    assert np.max(c["slipVelocity"]) == pytest.approx(np.max(a["slipVelocity"]), rel=1e-3)
