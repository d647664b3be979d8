"""Classification of runs against independent expectations: the paper's AT and MT scenarios
groan in limit cycles of 1 and 3 stops per period (paper Figs. 5, 9) at the measured impulse
rate; a force that never reaches the slip line holds; a release far below zero force slides."""
import math

import numpy as np
import pytest

import brakegroan

SLIP_LINE = 76.8 / (0.12 * 0.6)      # N: creep torque / (rb mu_s), both vehicles


@pytest.mark.parametrize("vehicle,stops", [("AT", 1), ("MT", 3)])
def test_paper_scenarios_are_sustained_groan(vehicle, stops, fmu_path):
    sim = brakegroan.simulate(vehicle=vehicle, fmu=fmu_path)
    m = sim.metrics
    assert m["class"] == "sustained groan"
    assert m["stops_per_period"] == stops
    # the stick breaks at the first grid point after tau atanh(1/2), where Fn meets the slip
    # line (docs/validation.md)
    assert m["first_slip_time"] == pytest.approx(math.ceil(0.4 * math.atanh(0.5) / 1e-4) * 1e-4)
    assert m["impulse_rate"] == pytest.approx(2 * m["stick_slip_frequency"])
    if vehicle == "AT":       # the paper's measured groan impulses: about 75 Hz
        assert m["impulse_rate"] == pytest.approx(75.0, rel=0.03)
    assert sim["sticking"].size == 20001


def test_force_above_the_slip_line_holds(fmu_path):
    beta, tau, offset = 30.0, 0.4, 16.0
    sim = brakegroan.simulate(vehicle="MT", beta=beta, tau=tau, force_offset=offset,
                              fmu=fmu_path)
    lowest = SLIP_LINE + beta / 2 + offset - beta * math.tanh(2.0 / tau)
    assert lowest > SLIP_LINE
    assert np.all(sim["brakeNormalForce"] > SLIP_LINE)
    assert sim.metrics["class"] == "holds"
    assert sim.metrics["stick_slip_transitions"] == 0
    assert np.all(sim["sticking"] == 1.0)


@pytest.mark.parametrize("vehicle", ["AT", "MT"])
def test_deep_fast_release_slides(vehicle, fmu_path):
    """beta = 3000 N, tau = 10 ms: the force passes the slip line at tau atanh(1/2) and zero
    (pads lifted, no friction) 7 ms later, and stays there; nothing can stop the slip."""
    beta, tau = 3000.0, 0.01
    sim = brakegroan.simulate(vehicle=vehicle, beta=beta, tau=tau, fmu=fmu_path)
    zero = tau * math.atanh((SLIP_LINE + beta / 2) / beta)
    assert zero < 0.02
    m = sim.metrics
    assert m["class"] == "slides", sim.switches
    assert m["ends"] == "sliding"
    assert m["first_slip_time"] == pytest.approx(math.ceil(tau * math.atanh(0.5) / 1e-4) * 1e-4)
    assert m["stick_slip_transitions"] == 1
