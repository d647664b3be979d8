"""Behaviour a refactor of the FMI layer or the solver could break without the other tests
noticing, through fmpy and the packaged FMU: the first breakaway of a run that starts below the
slip line is counted, a backward shear torque breaks away backward, every continuous output's
derivative is its rate (sticking and slipping), and the tunable friction parameters change the
motion from the next step.  Expectations: the SciPy reference (reference.py) and finite
differences of the FMU's own outputs."""
import numpy as np
import pytest

import fmu_driver as drv
import reference as ref

H = 1e-4
SLIP_LINE = 76.8 / (0.12 * 0.6)


@pytest.fixture(scope="module")
def desc(tmp_path_factory, fmu_path):
    return drv.Description(drv.unzip(fmu_path, tmp_path_factory.mktemp("bookkeeping")))


def left_counts(events, grid):
    """stick<->slip switches strictly before each grid time: what the FMU shows there."""
    times = np.array([t for t, kind in events if kind != "reversal"])
    return np.searchsorted(times, grid, side="left")


def test_a_run_starting_below_the_slip_line_counts_its_first_breakaway(desc):
    n = 3000                                            # 0.3 s from 900 N
    inputs = {"brakeNormalForce": 900.0, "driveTorque": 76.8, "slopeTorque": 0.0}
    run = drv.run_held(desc, H, n, lambda i: inputs, name="below_slip_line")
    grid = np.arange(n + 1) * H
    expected = ref.simulate(ref.AT, grid, 900.0, 76.8, 0.0, hold="zoh")
    assert expected["events"][0] == (0.0, "stick->slip")
    # The breakaway at the start time is counted from initialization on.
    assert run.transitions[0] == 1 and not run.sticking[0]
    counts = left_counts(expected["events"], grid)
    assert np.array_equal(run.transitions[1:], counts[1:])
    assert run.transitions[-1] == expected["stickSlipTransitions"][-1] == 20
    assert np.max(np.abs(run["slipVelocity"] - expected["slipVelocity"])) < 1e-7


@pytest.mark.parametrize("h", [1e-2, 1e-3])
def test_a_backward_load_breaks_away_backward(desc, h):
    # The AT force step (1200 N, then 900 N from 0.05 s) with the drive torque reversed.
    n, drop = int(round(0.3 / h)), int(round(0.05 / h))

    def inputs(i):
        return {"brakeNormalForce": 1200.0 if i < drop else 900.0, "driveTorque": -76.8,
                "slopeTorque": 0.0}
    run = drv.run_held(desc, h, n, inputs, name="backward")
    grid = np.arange(n + 1) * h
    force = np.where(np.arange(n + 1) < drop, 1200.0, 900.0)
    expected = ref.simulate(ref.AT, grid, force, -76.8, 0.0, hold="zoh")
    assert expected["events"][0] == (pytest.approx(0.05, abs=1e-15), "stick->slip")
    assert run["slipVelocity"].min() < -0.05          # it slips backward
    assert np.max(np.abs(run["slipVelocity"] - expected["slipVelocity"])) < 1e-7
    assert np.array_equal(run.transitions, left_counts(expected["events"], grid))
    assert run.transitions[-1] >= 4


def paper_force(t):
    return SLIP_LINE + 15.0 - 30.0 * np.tanh(t / 0.4)


def advance_paper(slave, k0, k1):
    for k in range(k0, k1):
        slave.set({"brakeNormalForce": paper_force(k * H)})
        slave.step(k * H, H)


CONTINUOUS = drv.REAL_OUTPUTS


def rates_by_difference(slave, t, eps=1e-6):
    """The derivatives the FMU reports at t and at t + eps, and the outputs' change over eps
    (inputs held): their mean times eps is the change, to O(eps^3)."""
    vrs = [slave.vr[n] for n in CONTINUOUS]
    before = np.array(slave.get(CONTINUOUS))
    d0 = np.array(slave.fmu.getRealOutputDerivatives(vrs, [1] * len(vrs)))
    sticking, count = slave.sticking(), slave.transitions()
    slave.step(t, eps)
    assert slave.sticking() == sticking and slave.transitions() == count, "no switch in eps"
    d1 = np.array(slave.fmu.getRealOutputDerivatives(vrs, [1] * len(vrs)))
    change = (np.array(slave.get(CONTINUOUS)) - before) / eps
    return 0.5 * (d0 + d1), change, sticking


def assert_rates(mean, change):
    for name, m, c in zip(CONTINUOUS, mean, change):
        assert abs(m - c) <= 1e-6 * max(abs(m), abs(c)) + 1e-9, (name, m, c)


def test_every_output_derivative_is_the_outputs_rate_while_slipping_and_while_sticking(desc):
    with drv.Slave(desc, name="rates") as slave:
        slave.initialize({"brakeNormalForce": paper_force(0.0), "driveTorque": 76.8})
        advance_paper(slave, 0, 2250)                   # slipping since 0.2198 s
        mean, change, sticking = rates_by_difference(slave, 2250 * H)
        assert not sticking
        assert_rates(mean, change)
    with drv.Slave(desc, name="rates_sticking") as slave:
        slave.initialize({"brakeNormalForce": paper_force(0.0), "driveTorque": 76.8})
        advance_paper(slave, 0, 13000)                  # groaning: sticks and slips in turn
        k = 13000
        while not slave.sticking():                     # to the next stop, and 0.2 ms into it
            advance_paper(slave, k, k + 1)
            k += 1
        advance_paper(slave, k, k + 2)
        mean, change, sticking = rates_by_difference(slave, (k + 2) * H)
        assert sticking
        torque_rate = mean[CONTINUOUS.index("brakeTorque")]
        assert abs(torque_rate) > 100.0, torque_rate   # the shear torque moves while stuck
        assert_rates(mean, change)


@pytest.mark.parametrize("tuned", [{"mu_k": 0.3}, {"rb": 0.11}, {"mu_s": 0.55}],
                         ids=["mu_k", "rb", "mu_s"])
def test_tunable_friction_changes_the_motion_from_the_next_step(desc, tuned):
    k_set, k_end = 2500, 3500                           # set at 0.25 s, run to 0.35 s
    with drv.Slave(desc, name="tuned") as slave:
        slave.initialize({"brakeNormalForce": paper_force(0.0), "driveTorque": 76.8})
        advance_paper(slave, 0, k_set)
        slip_before = slave.get(["slipVelocity"])[0]
        slave.set(tuned)
        assert slave.get(list(tuned)) == list(tuned.values())
        assert slave.get(["slipVelocity"])[0] == slip_before        # nothing moves before a step
        fmu = []
        for k in range(k_set, k_end):
            advance_paper(slave, k, k + 1)
            fmu.append((slave.get(["slipVelocity"])[0], slave.sticking()))
    # The reference: the AT run to 0.25 s, then on from its state with the tuned parameters.
    grid = np.arange(k_set + 1) * H
    first = ref.simulate(ref.AT, grid, paper_force(grid), 76.8, 0.0, hold="zoh")
    x = np.array([first[n][-1] for n in ("driveAngle", "rotorAngle", "brakeAngle", "tireAngle",
                                         "driveSpeed", "rotorSpeed", "brakeSpeed", "tireSpeed")])
    later = np.arange(k_set, k_end + 1) * H
    p = dict(ref.AT, **tuned)
    expected = ref.simulate(p, later, paper_force(later), 76.8, 0.0, hold="zoh", x0=x)
    untuned = ref.simulate(ref.AT, later, paper_force(later), 76.8, 0.0, hold="zoh", x0=x)
    slip = np.array([v for v, _ in fmu])
    assert np.max(np.abs(slip - expected["slipVelocity"][1:])) < 1e-7
    # and the change mattered
    assert np.max(np.abs(untuned["slipVelocity"] - expected["slipVelocity"])) > 1e-2
