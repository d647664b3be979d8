"""One run with its whole time series: `brakegroan.simulate(...)` and `brakegroan run`."""
from __future__ import annotations

import csv
import dataclasses
import hashlib
import json
import math
import pathlib

import numpy as np

from . import isolate
from .analysis import events, metrics
from .engines import sample
from .fmu import default_fmu
from .spec import RELEASE_KEYS, SCENARIO_DEFAULTS, Spec, SpecError


@dataclasses.dataclass
class Simulation:
    """A run: `data` maps "time", every output and every input (the value held over the step
    that ends at that row) to arrays; `metrics` holds the class and metrics (docs/sweeps.md);
    `switches` the (time, "stick->slip" | "slip->stick") seen at the communication points."""
    data: dict
    metrics: dict
    switches: list
    step_size: float
    steady_from: float
    vehicle: str
    units: dict = dataclasses.field(default_factory=dict)      # name: unit (modelDescription)
    record: dict = dataclasses.field(default_factory=dict)     # what produced the run

    def __getitem__(self, name):
        return self.data[name]

    @property
    def time(self):
        return self.data["time"]


def read_force(path) -> tuple:
    """(time, force) from a CSV of two columns, with or without a header row."""
    path = pathlib.Path(path)
    try:
        with open(path, newline="") as f:
            rows = [r for r in csv.reader(f) if r and not r[0].lstrip().startswith("#")]
    except OSError as e:
        raise SpecError(f"{path}: {e.strerror}") from None
    try:
        float(rows[0][0])
    except (ValueError, IndexError):
        rows = rows[1:]
    try:
        t = np.array([float(r[0]) for r in rows])
        f = np.array([float(r[1]) for r in rows])
    except (ValueError, IndexError):
        raise SpecError(f"{path}: expected two numeric columns, time and force") from None
    if t.size < 1 or not np.all(np.isfinite(t)) or not np.all(np.isfinite(f)):
        raise SpecError(f"{path}: no rows, or values that are not finite")
    if np.any(np.diff(t) <= 0):
        raise SpecError(f"{path}: time must increase from row to row")
    return t, f


def simulate(spec=None, *, fmu=None, force=None, engine_name: str = "native", ssv=None,
             time_limit: float = isolate.DEFAULT_TIME_LIMIT, **values) -> Simulation:
    """Runs one case and returns its time series and metrics.

    spec: a Spec, a TOML path or None (the defaults: the paper's AT release);
    force: None (the scenario's release), a (time, force) pair of arrays or a CSV path;
    values: scenario keys (vehicle, beta, tau, force_offset, stop_time, step_size,
    friction_gap, slip_line) or FMU parameters by name, e.g. simulate(vehicle="MT", mu_k=0.45);
    ssv: an SSP parameter set (.ssv) of start values, under `values`.
    A value the release does not use with `force` given (beta, tau, ...) is refused, as is a
    force that does not cover the run's time span.
    """
    if spec is None:
        spec = Spec.from_dict({})
    elif not isinstance(spec, Spec):
        spec = Spec.load(spec)
    if force is not None:
        ignored = [k for k in values if k in RELEASE_KEYS]
        if ignored:
            raise SpecError(f"--set {', '.join(ignored)} with --force: the force from the file "
                            "replaces the release these set; give one or the other")
    if ssv is not None:
        spec = spec.with_parameter_set(ssv)
    spec = spec.with_values(values)
    if spec.coupled:
        for given, what in ((force, "a force (--force)"), (fmu, "an FMU (--fmu)")):
            if given is not None:
                raise SpecError(f'{what} with input = "pedal": the system\'s hydraulics give '
                                "the pad force; give one or the other")
        if engine_name != "native":
            raise SpecError(f'--engine {engine_name}: a coupled system (input = "pedal") runs '
                            "on the native engine only")
        return _simulate_system(spec, time_limit)
    from .sweep import Plan, provenance, read_fmu, refuse

    fmu_path = pathlib.Path(fmu or spec.fmu or default_fmu())
    f = read_fmu(fmu_path)
    d = f.description
    spec.check_names(d)
    h, stop = spec.scenario["step_size"], spec.scenario["stop_time"]
    steps = round(stop / h)
    grid = np.arange(steps + 1) * h
    samples = None
    if force is not None:
        named = isinstance(force, (str, pathlib.Path))
        t_force, f_force = read_force(force) if named else (
            np.asarray(force[0], dtype=float), np.asarray(force[1], dtype=float))
        where = f"{force}: the force" if named else "the force"
        if t_force[0] > 0.0 or t_force[-1] < stop - 1e-9 * stop:
            raise SpecError(f"{where} covers {t_force[0]:g} s to {t_force[-1]:g} s; the run "
                            f"needs 0 s to stop_time = {stop:g} s")
        samples = np.interp(grid, t_force, f_force)
    r = spec.resolve(d, {}, force_samples=samples)
    refuse(f, [{}], [(0, r.case)], time_limit)
    outputs = d.outputs()
    record = [(v.vr, v.type) for v in outputs]
    ok, out = isolate.run(f, engine_name, [r.case], spec.probe(d), record,
                          time_limit=time_limit)[0]
    isolate.stop_children()
    if not ok:
        raise RunFailed(f"the run failed: {out}")
    m = metrics(out, r.stop_time, r.steady_from, step_size=h)
    rows = out["steps_done"] + 1
    trace = np.frombuffer(out["trace"], dtype=float).reshape(rows, len(outputs))
    data = {"time": grid[:rows]}
    for i, v in enumerate(outputs):
        data[v.name] = trace[:, i].copy()
    by_vr = {x.vr: x.name for x in d.variables.values()}
    for vr, kind, vals in r.case[1]:
        data[by_vr[vr]] = _held(kind, vals, h, rows)
    switches = [(t, k) for t, k, _, _ in events(out)]
    if out["error"]:
        m["error"] = out["error"]
    units = {v.name: v.unit for v in d.variables.values() if v.unit}
    units["time"] = "s"
    one = dataclasses.replace(spec, axes=[], ranges={}, samples=None)
    run_record = provenance(Plan(one, f, fmu_path, [{}], [], one.probe(d)), engine_name)
    if force is not None:
        run_record["force"] = (str(pathlib.Path(force).resolve())
                               if isinstance(force, (str, pathlib.Path)) else "given")
        run_record["force_samples_sha256"] = hashlib.sha256(
            np.ascontiguousarray(samples).tobytes()).hexdigest()
    return Simulation(data, m, switches, h, r.steady_from, spec.scenario["vehicle"], units,
                      run_record)


def _simulate_system(spec: Spec, time_limit: float) -> Simulation:
    """One run of a coupled system: BrakeGroan's outputs, its inputs (the pad force as the
    hydraulics gave it, held over each step) and the pedal force."""
    from .sweep import Plan, provenance, refuse, system_of

    path, system = system_of(spec)
    d = system.description
    spec.check_names(d)
    r = spec.resolve(d, {})
    refuse(system, [{}], [(0, r.case)], time_limit)
    brake = d.parts[d.brake]
    outputs = brake.outputs()
    record = [(v.vr, v.type) for v in outputs] + [(brake.variables[d.force_input].vr, "Real")]
    ok, out = isolate.run(system, "native", [r.case], spec.probe(d), record,
                          time_limit=time_limit)[0]
    isolate.stop_children()
    if not ok:
        raise RunFailed(f"the run failed: {out}")
    h = r.step_size
    m = metrics(out, r.stop_time, r.steady_from, step_size=h)
    rows = out["steps_done"] + 1
    trace = np.frombuffer(out["trace"], dtype=float).reshape(rows, len(record))
    data = {"time": np.arange(rows) * h}
    for i, v in enumerate(outputs):
        data[v.name] = trace[:, i].copy()
    data[d.force_input] = trace[:, -1].copy()
    by_vr = {x.vr: x.name for x in brake.variables.values()}
    for vr, kind, vals in r.case[0][1]:
        data[by_vr[vr]] = _held(kind, vals, h, rows)
    pedal = f"{d.hydraulics}.{d.pedal_input}"
    data[pedal] = _held(*r.force, h, rows)
    if out["error"]:
        m["error"] = out["error"]
    units = {v.name: v.unit for v in brake.variables.values() if v.unit}
    units.update(time="s", **{pedal: d.parts[d.hydraulics].variables[d.pedal_input].unit})
    one = dataclasses.replace(spec, axes=[], ranges={}, samples=None)
    run_record = provenance(Plan(one, system, path, [{}], [], one.probe(d)), "native")
    return Simulation(data, m, [(t, k) for t, k, _, _ in events(out)], h, r.steady_from,
                      spec.scenario["vehicle"], units, run_record)


class RunFailed(RuntimeError):
    """The run's process crashed or timed out: no time series exists."""


def _held(kind: str, values: list, h: float, rows: int) -> np.ndarray:
    """The input value the FMU held over the step ending at each row (row 0: the start)."""
    at_points = np.asarray(sample(kind, values, 0.0, h, rows - 1))
    return np.concatenate([at_points[:1], at_points[:-1]])


# ----------------------------------------------------------------------------- files
def write(sim: Simulation, out: pathlib.Path, figures: bool = True, echo=print) -> list:
    """timeseries.csv/.parquet, metrics.json, switches.csv and the figures into `out`."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    out.mkdir(parents=True, exist_ok=True)
    names = list(sim.data)
    paths = [out / "timeseries.csv", out / "timeseries.parquet", out / "metrics.json",
             out / "switches.csv"]
    matrix = np.column_stack([sim.data[n] for n in names])
    header = [f"{n} [{sim.units[n]}]" if sim.units.get(n) else n for n in names]
    np.savetxt(paths[0], matrix, delimiter=",", header=",".join(header), comments="",
               fmt="%.17g")
    from .sweep import METADATA_KEY

    table = pa.table({n: sim.data[n] for n in names})
    fields = [pa.field(n, table.schema.field(n).type,
                       metadata={b"unit": sim.units[n]} if sim.units.get(n) else None)
              for n in names]
    table = table.cast(pa.schema(fields, metadata={METADATA_KEY: json.dumps(sim.record)}))
    pq.write_table(table, paths[1])
    paths[2].write_text(json.dumps({k: (None if isinstance(v, float) and math.isnan(v) else v)
                                    for k, v in sim.metrics.items()}, indent=2) + "\n")
    with open(paths[3], "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["time [s]", "switch"])
        w.writerows([(repr(t), k) for t, k in sim.switches])
    if figures:
        paths += draw(sim, out / "figures", echo)
    return paths


def draw(sim: Simulation, folder: pathlib.Path, echo=print) -> list:
    """Slip velocity, phase planes and spectrogram (brakegroan.figures)."""
    need = ("slipVelocity", "rotorAngle", "brakeAngle", "tireAngle", "rotorSpeed",
            "brakeSpeed", "brakeAcceleration")
    missing = [n for n in need if n not in sim.data]
    if missing:
        echo(f"figures skipped: the FMU has no {', '.join(missing)}")
        return []
    from . import figures
    from .timeseries import Run, spectrum, switch_times

    run = Run(sim.vehicle, sim.step_size, sim.data,
              [(t, k, math.nan, math.nan) for t, k in sim.switches])
    m = sim.metrics
    s = dict(first_slip=None if math.isnan(m["first_slip_time"]) else m["first_slip_time"],
             steady_start=None if math.isnan(m["steady_start"]) else m["steady_start"],
             orbit=None, harmonic=None)
    if m["class"] == "sustained groan":
        # the classifier's orbit, with the stops of the steady window it was found in
        stops = switch_times(run, "slip->stick")
        stops = stops[stops > sim.steady_from]
        o = dict(n=m["stops_per_period"], period=m["period"], stops=stops,
                 intervals=np.diff(stops))
        f, a = spectrum(run["time"], run["brakeAcceleration"], t_min=sim.steady_from)
        sel = (f > 5.0) & (f < 500.0)
        k = int(np.argmax(np.where(sel, a, 0.0)))
        s.update(orbit=o, harmonic=dict(frequency=float(f[k]), orbit_frequency=1 / o["period"],
                                        harmonic=int(round(f[k] * o["period"]))))
    folder.mkdir(parents=True, exist_ok=True)
    return [figures.slip_velocity(run, s, folder / "slip-velocity.png", None),
            figures.phase_plane(run, s, folder / "phase-plane.png", None),
            figures.spectrogram(run, s, folder / "spectrogram.png", t_steady=sim.steady_from)]


def parse_set(items: list) -> dict:
    """NAME=VALUE pairs of --set; numbers but for the names of `vehicle`, `force_input`,
    `input`, `profile` and `exchange`."""
    values = {}
    for item in items or []:
        name, sep, text = item.partition("=")
        if not sep or not name:
            raise SpecError(f"--set {item!r}: expected NAME=VALUE")
        if name in ("vehicle", "force_input", "input", "profile", "exchange"):
            values[name] = text
            continue
        try:
            values[name] = float(text)
        except ValueError:
            raise SpecError(f"--set {name}: {text!r} is not a number") from None
    return values


__all__ = ["Simulation", "simulate", "write", "SCENARIO_DEFAULTS"]
