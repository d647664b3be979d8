"""The friction law's edge cases through the FMU: zero loads, equal coefficients, a brake force
exactly on the slip line, parameters whose time scales floating point cannot hold, and a very
long step of a settled stick. Expectations: the exact law (rest stays rest, a tie holds), the
independent SciPy reference (tests/python/reference.py) and the static equilibrium (Eq. 8).
"""
from __future__ import annotations

import os
import sys

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import fmu_driver as D  # noqa: E402
import reference as R  # noqa: E402

SPEEDS = ("driveSpeed", "rotorSpeed", "brakeSpeed", "tireSpeed")


@pytest.fixture(scope="module")
def desc(fmu_path, tmp_path_factory):
    return D.Description(D.unzip(fmu_path, tmp_path_factory.mktemp("brakegroan_rules")))


@pytest.mark.parametrize("force", [0.0, -0.0, -50.0])
@pytest.mark.parametrize("h", [1e-2, 1e-3, 1e-4, 1.0])
def test_zero_loads_stay_at_rest(desc, force, h):
    n = int(round(0.5 / h)) if h < 1.0 else 3
    inputs = dict(brakeNormalForce=force, driveTorque=0.0, slopeTorque=0.0)
    run = D.run_held(desc, h, n, lambda i: inputs, name=f"rest{h:g}")
    assert np.all(run.sticking)
    assert np.all(run.transitions == 0)
    for name in SPEEDS + ("slipVelocity", "brakeTorque"):
        assert np.all(run[name] == 0.0), name


@pytest.mark.parametrize("h", [1e-2, 1e-3, 1e-4])
def test_releasing_the_brake_with_zero_torques_stays_at_rest(desc, h):
    release = int(round(0.1 / h))

    def inputs(i):
        return dict(brakeNormalForce=1000.0 if i < release else 0.0, driveTorque=0.0,
                    slopeTorque=0.0)
    run = D.run_held(desc, h, 2 * release, inputs, name=f"release{h:g}")
    assert np.all(run.sticking) and np.all(run.transitions == 0)
    for name in SPEEDS:
        assert np.all(run[name] == 0.0), name


@pytest.mark.parametrize("every_step", [False, True])
@pytest.mark.parametrize("h", [1e-2, 1e-3, 1e-4])
def test_a_force_on_the_slip_line_holds(desc, h, every_step):
    # Fn = creep torque / (rb mu_s) in floating point: rb mu_s Fn equals the load to rounding,
    # and the exact law holds (breakaway needs the torque to exceed the limit).
    force = 76.8 / (0.12 * 0.6)
    with D.Slave(desc, name=f"tie{h:g}") as slave:
        inputs = dict(brakeNormalForce=force, driveTorque=76.8, slopeTorque=0.0)
        slave.initialize(inputs)
        for i in range(int(round(0.5 / h))):
            if every_step:
                slave.set(inputs)
            slave.step(i * h, h)
            assert slave.sticking() and slave.transitions() == 0, (i + 1) * h


EQUAL = dict(mu_s=0.4, mu_k=0.4)


@pytest.mark.parametrize("force", [R.fn_hat(R.AT, 76.8, 0.0) + 15.0, 1000.0])
def test_equal_coefficients_agree_with_the_reference_at_every_step(desc, force):
    # mu_s = mu_k: the plain Coulomb law; slip departs tangentially at every breakaway.
    t_end, grid = 0.3, 1e-2
    k = np.arange(int(round(t_end / grid)) + 1)
    p = dict(R.AT, **EQUAL)
    ref = R.simulate(p, k * grid, force, 76.8, 0.0, hold="zoh")
    stick_ref, count_ref = (np.asarray(ref["sticking"]), np.asarray(ref["stickSlipTransitions"]))
    assert count_ref[-1] >= 3, ref["events"]
    inputs = dict(brakeNormalForce=force, driveTorque=76.8, slopeTorque=0.0)
    for h in (1e-2, 1e-3, 1e-4):
        m = int(round(grid / h))
        run = D.run_held(desc, h, m * (k.size - 1), lambda i: inputs, EQUAL, name=f"eq{h:g}")
        sv = run["slipVelocity"][::m]
        assert np.max(np.abs(sv - ref["slipVelocity"])) <= 1e-7, h
        # away from the start (the reference records the break at t = 0 there), the same
        # contact and count on the grid
        assert np.array_equal(run.sticking[::m][1:], stick_ref[1:]), h
        assert np.array_equal(run.transitions[::m][1:], count_ref[1:]), h


def test_parameters_too_far_apart_in_scale_are_refused(desc):
    # Finite and positive, but the eigenvalue iteration cannot converge: refused with the
    # offending inertia named, in bounded time, and nothing loops later either.
    extreme = dict(Jd=9.037e-27, Jt=2.45e-32, kd=2.162e38, kt=3.716e10, dd=9.448e29,
                   dt=8.302e24)
    with D.Slave(desc, name="extreme") as slave:
        slave.fmu.setupExperiment(startTime=0.0)
        slave.set(extreme)
        slave.fmu.enterInitializationMode()
        slave.get(["slipVelocity"])              # outputs in initialization mode: no loop
        with pytest.raises(FMICallException) as exc:
            slave.fmu.exitInitializationMode()
        assert exc.value.status == 3
        text = " ".join(m[3] for m in slave.error_messages())
        assert "Jd" in text and "do not converge" in text, text


def test_a_settled_stick_takes_a_ten_thousand_second_step(desc):
    with D.Slave(desc, name="long") as slave:
        slave.initialize(dict(brakeNormalForce=R.fn_hat(R.AT, 76.8, 0.0) + 15.0,
                              driveTorque=76.8, slopeTorque=0.0))
        slave.step(0.0, 1e4)
        assert slave.sticking()
        names = ["driveAngle", "rotorAngle", "brakeAngle", "tireAngle"]
        angles = np.array(slave.get(names))
        expected = np.asarray(R.static_equilibrium(R.AT, 76.8, 0.0))[:4]
        assert np.allclose(angles, expected, rtol=1e-12, atol=1e-15)
        assert np.all(np.array(slave.get(list(SPEEDS))) == pytest.approx(0.0, abs=1e-12))
