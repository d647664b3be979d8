"""Robustness of BrakeGroan.fmu as fmpy loads it (issue 4): the shared library loaded and
unloaded 100 times in one process (fmpy dlclose()s it at every freeInstance), interleaved loads,
instances on short-lived Python threads (thread-local destructors), refusals at instantiation.

The loops run in a child process, so that a crash shows up as a failed test with its exit
signal instead of taking pytest down.
"""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
import textwrap

import pytest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import fmu_driver as D  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))


@pytest.fixture(scope="module")
def desc(fmu_path, tmp_path_factory):
    return D.Description(D.unzip(fmu_path, tmp_path_factory.mktemp("brakegroan_robust")))


def run_child(desc, body: str, timeout=300):
    """Runs `body` in a fresh Python with `desc` (a fmu_driver.Description) and `D` in scope."""
    script = textwrap.dedent("""
        import sys
        sys.path.insert(0, {here!r})
        import fmu_driver as D
        desc = D.Description({unzipdir!r})
    """).format(here=HERE, unzipdir=desc.unzipdir) + textwrap.dedent(body)
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          timeout=timeout)
    assert proc.returncode == 0, (
        f"child exited with {proc.returncode} (negative: killed by that signal)\n"
        f"stdout:\n{proc.stdout[-3000:]}\nstderr:\n{proc.stderr[-3000:]}")
    return proc.stdout


def test_load_instantiate_step_free_unload_100_times(desc):
    out = run_child(desc, """
        from fmpy.fmi2 import FMU2Slave
        vr = desc.vr
        for i in range(100):
            fmu = FMU2Slave(guid=desc.guid, unzipDirectory=desc.unzipdir,
                            modelIdentifier=desc.model_identifier, instanceName=f"cycle{i}")
            fmu.instantiate()
            fmu.setupExperiment(startTime=0.0)
            fmu.enterInitializationMode()
            fmu.setReal([vr["brakeNormalForce"]], [1000.0 + i])
            fmu.exitInitializationMode()
            for k in range(10):
                fmu.doStep(currentCommunicationPoint=k * 1e-3, communicationStepSize=1e-3)
            assert all(v == v for v in fmu.getReal([vr["slipVelocity"], vr["brakeTorque"]]))
            fmu.terminate()
            fmu.freeInstance()          # fmi2FreeInstance, then dlclose
        print("cycles", i + 1)
    """)
    assert "cycles 100" in out


def test_instantiate_free_without_stepping_100_times(desc):
    # Load, instantiate, free, unload: nothing else (the shortest life of the library).
    out = run_child(desc, """
        from fmpy.fmi2 import FMU2Slave
        for i in range(100):
            fmu = FMU2Slave(guid=desc.guid, unzipDirectory=desc.unzipdir,
                            modelIdentifier=desc.model_identifier)
            fmu.instantiate()
            fmu.freeInstance()
        print("cycles", i + 1)
    """)
    assert "cycles 100" in out


def test_interleaved_loads_and_frees(desc):
    # Two handles on the library at once, freed in either order.
    out = run_child(desc, """
        from fmpy.fmi2 import FMU2Slave
        def make(name):
            f = FMU2Slave(guid=desc.guid, unzipDirectory=desc.unzipdir,
                          modelIdentifier=desc.model_identifier, instanceName=name)
            f.instantiate()
            f.setupExperiment(startTime=0.0)
            f.enterInitializationMode()
            f.exitInitializationMode()
            return f
        for i in range(20):
            a, b = make("a"), make("b")
            a.doStep(0.0, 1e-3)
            b.doStep(0.0, 1e-3)
            first, second = (a, b) if i % 2 else (b, a)
            first.terminate(); first.freeInstance()
            second.doStep(1e-3, 1e-3)
            second.terminate(); second.freeInstance()
        print("rounds", i + 1)
    """)
    assert "rounds 20" in out


def test_instances_on_short_lived_threads(desc):
    # Each thread loads, steps, frees and unloads, then exits: Rust thread-local destructors
    # run at thread exit, after the library was dlclose()d (rust-lang/rust #59629).
    out = run_child(desc, """
        import threading
        from fmpy.fmi2 import FMU2Slave
        errors = []
        def work(i):
            try:
                f = FMU2Slave(guid=desc.guid, unzipDirectory=desc.unzipdir,
                              modelIdentifier=desc.model_identifier, instanceName=f"t{i}")
                f.instantiate()
                f.setupExperiment(startTime=0.0)
                f.enterInitializationMode()
                f.exitInitializationMode()
                for k in range(20):
                    f.doStep(k * 1e-3, 1e-3)
                f.terminate()
                f.freeInstance()
            except Exception as e:     # pragma: no cover - reported below
                errors.append(repr(e))
        for i in range(25):
            ts = [threading.Thread(target=work, args=(4 * i + j,)) for j in range(4)]
            for t in ts: t.start()
            for t in ts: t.join()
        assert not errors, errors
        print("threads", 4 * (i + 1))
    """)
    assert "threads 100" in out


def test_library_is_linked_nodelete(desc):
    # dlclose must not unmap Rust code whose thread-local destructors may still be pending.
    readelf = shutil.which("readelf")
    if readelf is None:
        pytest.skip("readelf not installed")
    lib = os.path.join(desc.unzipdir, "binaries", "linux64", desc.model_identifier + ".so")
    dynamic = subprocess.run([readelf, "-d", lib], capture_output=True, text=True,
                             check=True).stdout
    assert "NODELETE" in dynamic, dynamic


@pytest.mark.parametrize("guid, words", [
    ("{00000000-1111-2222-3333-444444444444}", ["GUID"]),
    ("", ["GUID"]),
])
def test_wrong_guid_is_refused_with_a_message(desc, guid, words):
    messages: list = []
    with pytest.raises(Exception):
        D.Slave(desc, guid=guid, messages=messages)
    errors = [m for m in messages if m[1] >= 3]
    assert errors, messages
    assert all(w in errors[-1][3] for w in words), errors


def test_refusals_through_fmpy_leave_the_instance_usable(desc):
    from fmpy.fmi1 import FMICallException
    with D.Slave(desc, name="refusals") as s:
        s.initialize({"brakeNormalForce": 1000.0, "driveTorque": 76.8, "slopeTorque": 0.0})
        for bad in (float("nan"), float("inf"), -float("inf")):
            with pytest.raises(FMICallException):
                s.set({"driveTorque": bad})
        with pytest.raises(FMICallException):
            s.fmu.getReal([999])
        with pytest.raises(FMICallException):
            s.fmu.doStep(currentCommunicationPoint=1.0, communicationStepSize=1e-3)
        assert s.get(["driveTorque"]) == [76.8]
        s.step(0.0, 1e-3)
        names = [m[3] for m in s.error_messages()]
        assert any("driveTorque" in n for n in names), names
        assert any("999" in n for n in names), names
