"""brakegroan run and simulate(): a force from a CSV, --set, the files it writes, and the same
time series through both engines."""
import json
import os
import pathlib
import subprocess
import sys

import numpy as np
import pyarrow.parquet as pq
import pytest

import brakegroan
from brakegroan.spec import SpecError


def test_run_with_a_force_csv_and_set(tmp_path, fmu_path):
    t = np.linspace(0.0, 0.5, 6)
    force = 1100.0 - 100.0 * t                      # N, crosses the slip line 1066.7 N
    csv = tmp_path / "force.csv"
    csv.write_text("time,force\n" + "".join(f"{a:.17g},{b:.17g}\n" for a, b in zip(t, force)))
    spec = tmp_path / "spec.toml"
    spec.write_text("[scenario]\nstop_time = 0.5\nstep_size = 1e-3\n")
    out = tmp_path / "out"
    done = subprocess.run([str(pathlib.Path(sys.executable).parent / "brakegroan"), "run",
                           str(spec), "--force", str(csv), "--set", "mu_k=0.45", "--out",
                           str(out), "--no-figures"], capture_output=True, text=True,
                          env={**os.environ, "BRAKEGROAN_FMU": fmu_path})
    assert done.returncode == 0, done.stderr
    table = pq.read_table(out / "timeseries.parquet").to_pydict()
    grid = np.arange(501) * 1e-3
    assert np.allclose(table["time"], grid, rtol=0, atol=1e-12)
    # the force held over the step that ends at each row: the CSV interpolated at the
    # previous point
    held = np.interp(grid, t, force)
    assert np.allclose(table["brakeNormalForce"][1:], held[:-1], rtol=0, atol=1e-9)
    metrics = json.loads((out / "metrics.json").read_text())
    # the brake slips at the first point where the force is below the slip line
    slip_line = 76.8 / (0.12 * 0.6)
    first = grid[np.argmax(held < slip_line)]
    assert metrics["first_slip_time"] == pytest.approx(first)
    # slipping, the friction torque is rb mu_k Fn with the --set mu_k
    slipping = np.asarray(table["sticking"]) == 0
    torque = np.asarray(table["brakeTorque"])[slipping]
    assert np.allclose(np.abs(torque), 0.12 * 0.45 * np.asarray(table["brakeNormalForce"])
                       [slipping], rtol=1e-12)
    csv_rows = np.loadtxt(out / "timeseries.csv", delimiter=",", skiprows=1)
    assert np.array_equal(csv_rows[:, 0], table["time"])


def test_engines_give_the_same_time_series(fmu_path):
    native = brakegroan.simulate(vehicle="AT", stop_time=0.4, fmu=fmu_path)
    fmpy = brakegroan.simulate(vehicle="AT", stop_time=0.4, fmu=fmu_path, engine_name="fmpy")
    assert native.switches == fmpy.switches and native.switches
    for name in ("slipVelocity", "rotorSpeed", "brakeTorque", "sticking"):
        assert np.allclose(native[name], fmpy[name], rtol=1e-9, atol=1e-12), name


def test_unknown_set_name_is_refused(fmu_path):
    with pytest.raises(SpecError, match="mu_q: the FMU has no Real parameter"):
        brakegroan.simulate(mu_q=0.3, fmu=fmu_path)
