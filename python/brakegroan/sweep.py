"""`brakegroan sweep`: every run of a spec, in batches on Dask (an embedded LocalCluster or an
existing scheduler) or in this process (--serial). Wherever a batch goes, its runs execute in a
child process (brakegroan.isolate), so an FMU that crashes or hangs costs only its own run.
Results go to DIR/runs.parquet as batches finish, with a record of what produced them in the
file's schema metadata; a rerun with the same DIR resumes only when that record matches."""
from __future__ import annotations

import contextlib
import dataclasses
import json
import logging
import math
import os
import pathlib
import signal
import sys
import time

import pyarrow as pa
import pyarrow.parquet as pq

from . import isolate
from .analysis import CLASSES, METRICS, metrics
from .fmu import Fmu, default_fmu
from .spec import Spec, SpecError

# A batch is at most this many runs (about 0.2 s of native work): small enough to keep both
# workers busy to the end and the progress bar moving, large enough that Dask's per-task cost
# (about a millisecond) stays below 1 %.
MAX_BATCH = 64
# A small sweep still sends at least this many runs per task (when every worker gets one):
# a task's round trip costs more than a few native runs.
MIN_BATCH = 8
# Batches per worker at least, so that a slow batch does not leave a worker idle at the end.
BATCHES_PER_WORKER = 4
# runs.parquet is rewritten at most this often (and at the end, however the sweep ends).
FLUSH_SECONDS = 2.0
# Seconds to reach a Dask scheduler given with --scheduler.
CONNECT_SECONDS = 5
# The schema metadata key of runs.parquet (and of a run's timeseries.parquet) that holds the
# record of what produced it.
METADATA_KEY = b"brakegroan"


def version() -> str:
    from importlib.metadata import PackageNotFoundError
    from importlib.metadata import version as installed

    try:
        return installed("brakegroan")
    except PackageNotFoundError:
        return "unknown"


@dataclasses.dataclass
class Plan:
    spec: Spec
    fmu: Fmu
    fmu_path: pathlib.Path
    cases: list          # swept values per run
    items: list          # (run, case tuple, stop_time, steady_from, step_size) per run
    probe: tuple


def read_fmu(path) -> Fmu:
    from .fmu import FmuError

    try:
        return Fmu.read(path)
    except FmuError as e:
        raise SpecError(str(e)) from None


def read_system(path):
    from .coupled import System
    from .fmu import FmuError

    try:
        return System.read(path)
    except FmuError as e:
        raise SpecError(str(e)) from None


def built_system(hydraulics: dict):
    """The system `brakegroan system` builds around the spec's hydraulic FMU (and the default
    BrakeGroan FMU), read into memory; the archive is written into a temporary folder."""
    import tempfile

    from .system import write_system

    with tempfile.TemporaryDirectory(prefix="brakegroan-system-") as folder:
        path = pathlib.Path(folder) / "System.ssp"
        write_system(hydraulics["fmu"], path, force_output=hydraulics["force_output"],
                     pedal_input=hydraulics["pedal_input"])
        return read_system(path)


def default_system() -> pathlib.Path:
    """BrakeSystem.ssp beside the default BrakeGroan FMU (the one this package carries)."""
    return default_fmu().with_name("BrakeSystem.ssp")


def system_of(spec: Spec) -> tuple:
    """(where it was read from, the System) of a coupled spec: its `system` archive, one built
    around its `hydraulics`, or the shipped BrakeSystem.ssp."""
    if spec.hydraulics is not None:
        return pathlib.Path(spec.hydraulics["fmu"]), built_system(spec.hydraulics)
    path = pathlib.Path(spec.system or default_system())
    return path, read_system(path)


def plan(spec: Spec, fmu_path=None, check_values: bool = True,
         time_limit: float = isolate.DEFAULT_TIME_LIMIT) -> Plan:
    """Reads the FMU (or the coupled system) and resolves every run; raises SpecError before
    any run for an unknown name, an empty range or a value the FMU refuses."""
    if spec.coupled:
        if fmu_path is not None:
            raise SpecError('--fmu: with input = "pedal" the FMUs are the system\'s; give '
                            'system = "X.ssp" in the spec')
        path, fmu = system_of(spec)
    else:
        path = pathlib.Path(fmu_path or spec.fmu or default_fmu())
        fmu = read_fmu(path)
    spec.check_names(fmu.description)
    cases = spec.cases()
    items = []
    for i, values in enumerate(cases):
        r = spec.resolve(fmu.description, values)
        items.append((i, r.case, r.stop_time, r.steady_from, r.step_size))
    if check_values:
        refuse(fmu, cases, items, time_limit)
    return Plan(spec, fmu, path, cases, items, spec.probe(fmu.description))


def provenance(p: Plan, engine_name: str) -> dict:
    """What produced a result: compared on resume (all but `files`, which says where the
    inputs were read from)."""
    d = p.fmu.description
    return {"spec": p.spec.record(d),
            "fmu": {"sha256": p.fmu.digest, "modelIdentifier": d.model_identifier,
                    "guid": d.guid},
            "engine": engine_name, "brakegroan": version(),
            "files": {"fmu": str(p.fmu_path.resolve()),
                      "parameter_set": (str(p.spec.parameter_set_path.resolve())
                                        if p.spec.parameter_set_path else None)}}


def _flat(record: dict, prefix: str = "") -> dict:
    out = {}
    for k, v in record.items():
        if isinstance(v, dict) and not (prefix == "spec.sweep." and set(v) == {"low", "high"}):
            out.update(_flat(v, f"{prefix}{k}."))
        else:
            out[prefix + k] = v
    return out


def _name(key: str) -> str:
    """A key of the record as the user writes it."""
    for prefix, shown in (("spec.scenario.", ""), ("spec.parameters.", ""),
                          ("spec.analysis.", "[analysis] "), ("spec.sweep.", "[sweep] ")):
        if key.startswith(prefix):
            return shown + key[len(prefix):]
    return {"fmu.sha256": "the FMU's SHA-256", "fmu.modelIdentifier": "modelIdentifier",
            "fmu.guid": "guid", "engine": "engine",
            "brakegroan": "brakegroan version"}.get(key, key)


def differences(old: dict, new: dict) -> list:
    """(name, old value, new value) for every compared key that differs."""
    a = _flat({k: v for k, v in old.items() if k != "files"})
    b = _flat({k: v for k, v in new.items() if k != "files"})
    return [(_name(k), a.get(k, "(not set)"), b.get(k, "(not set)"))
            for k in sorted(set(a) | set(b), key=lambda k: (not k.startswith("spec.scenario"), k))
            if a.get(k, "(not set)") != b.get(k, "(not set)")]


def _shown(v) -> str:
    return v if v == "(not set)" else json.dumps(v)


def refuse(fmu: Fmu, cases: list, items: list,
           time_limit: float = isolate.DEFAULT_TIME_LIMIT) -> None:
    """Asks the FMU (instantiate, set, initialize) about every distinct set of start values,
    in a child process; a refusal names the values it was given."""
    distinct = {}
    for values, item in zip(cases, items):
        distinct.setdefault(_start_key(item[1]), (values, item[1]))
    keys = list(distinct)
    answers = isolate.check(fmu, [distinct[k][1] for k in keys], time_limit)
    refused = [(distinct[k][0], distinct[k][1], why) for k, why in zip(keys, answers) if why]
    if refused:
        lines = [f"  {_values_text(v) or '(fixed values)'}: {why}{_named(fmu, case, why)}"
                 for v, case, why in refused[:10]]
        more = f"\n  ... and {len(refused) - 10} more" if len(refused) > 10 else ""
        raise SpecError(f"the FMU refuses {len(refused)} of {len(keys)} distinct value sets:\n"
                        + "\n".join(lines) + more)


def _start_key(case: tuple) -> tuple:
    """What initialization sees of a case: its start values and the inputs' first values (for
    a coupled case, both FMUs')."""
    if len(case) == 3:
        return tuple(_start_key(c) for c in case[:2])
    start_values, inputs = case[0], case[1]
    return (tuple(start_values), tuple((vr, k, tuple(v[:1])) for vr, k, v in inputs))


def _named(fmu: Fmu, case: tuple, why: str) -> str:
    """The values the run gave to every variable a refusal names (the FMU may name a
    variable it compares against without its value); for a coupled case, those of the
    component the refusal starts with."""
    import re

    from .coupled import is_system

    d = fmu.description
    if is_system(d):
        component = why.partition(":")[0]
        if component not in d.parts:
            return ""
        d, case = d.parts[component], case[0 if component == d.brake else 1]
    by_vr = {v.vr: v.name for v in d.variables.values()}
    given = {by_vr[vr]: x for vr, x in case[0]}
    given.update({by_vr[vr]: v[0] for vr, kind, v in case[1] if kind == "constant"})
    start = {n: v.start for n, v in d.variables.items()}
    named = [n for n in dict.fromkeys(re.findall(r"[A-Za-z_][A-Za-z0-9_.]*", why))
             if n in d.variables]
    shown = [f"{n} = {given.get(n, start.get(n)):g}" for n in named
             if given.get(n, start.get(n)) is not None]
    return f" (the run sets {', '.join(shown)})" if shown else ""


def _values_text(values: dict) -> str:
    return ", ".join(f"{k} = {v:g}" if isinstance(v, float) else f"{k} = {v}"
                     for k, v in values.items())


def run_batch(fmu: Fmu, engine_name: str, items: list, probe: tuple,
              time_limit: float = isolate.DEFAULT_TIME_LIMIT) -> list:
    """Runs one batch in this process's child for the FMU; returns one metrics row per run
    (a run whose process crashed or timed out is a failed row that says so)."""
    answers = isolate.run(fmu, engine_name, [item[1] for item in items], probe,
                          time_limit=time_limit)
    rows = []
    for item, (ok, outcome) in zip(items, answers):
        run, _, stop, steady, h = item
        if ok:
            row = metrics(outcome, stop, steady, step_size=h)
            row["run"] = run
        else:
            row = failed_rows([item], outcome)[0]
        rows.append(row)
    return rows


def failed_rows(items: list, error: str) -> list:
    rows = []
    for item in items:
        row = dict.fromkeys(METRICS, math.nan)
        row.update({"class": "failed", "ends": None, "stops_per_period": None,
                    "stick_slip_transitions": None, "error": error, "run": item[0]})
        rows.append(row)
    return rows


class Results:
    """DIR/runs.parquet: one row per finished run, rewritten atomically (sorted by run), with
    the record of what produced it in its schema metadata."""

    def __init__(self, out: pathlib.Path, plan: Plan, engine_name: str,
                 overwrite: bool = False):
        self.path = out / "runs.parquet"
        self.plan, self.engine = plan, engine_name
        self.record = provenance(plan, engine_name)
        self.rows = {}
        self.written, self.dirty = 0.0, False
        swept = plan.spec.swept
        fields = [pa.field("run", pa.int64())]
        for name in swept:
            kind = pa.string() if name == "vehicle" else pa.float64()
            fields.append(pa.field(name, kind))
        types = {"class": pa.string(), "ends": pa.string(), "error": pa.string(),
                 "stick_slip_transitions": pa.int64(), "stops_per_period": pa.int64()}
        fields += [pa.field(m, types.get(m, pa.float64())) for m in METRICS]
        fields.append(pa.field("engine", pa.string()))
        self.schema = pa.schema(fields, metadata={METADATA_KEY: json.dumps(self.record)})
        if self.path.exists() and not overwrite:
            self._load()

    def _refusal(self, why: str) -> SpecError:
        return SpecError(f"{self.path.parent}/ holds {why}: choose another --out or pass "
                         "--overwrite")

    def _load(self) -> None:
        try:
            table = pq.read_table(self.path)
        except (pa.ArrowException, OSError) as e:
            raise self._refusal(f"a runs.parquet that cannot be read ({e})") from None
        raw = (table.schema.metadata or {}).get(METADATA_KEY)
        if raw is None:
            raise self._refusal("a runs.parquet without a record of what produced it")
        old = json.loads(raw)
        diff = differences(old, self.record)
        if diff:
            (name, a, b), rest = diff[0], diff[1:]
            lines = [f"a sweep with {name} = {_shown(a)}; this spec has {_shown(b)}"]
            lines += [f"  and {n} = {_shown(x)}; this spec has {_shown(y)}" for n, x, y in rest]
            raise self._refusal("\n".join(lines))
        if table.schema.names != self.schema.names:
            raise self._refusal(f"the results of another sweep (columns "
                                f"{', '.join(table.schema.names)})")
        for row in table.to_pylist():
            i = row["run"]
            if i >= len(self.plan.cases) or any(
                    row[n] != v for n, v in self.plan.cases[i].items()):
                raise self._refusal(f"the results of another sweep (run {i} has other values)")
            self.rows[i] = row

    def add(self, rows: list) -> None:
        for row in rows:
            i = row["run"]
            full = {"run": i, **self.plan.cases[i], **{m: row[m] for m in METRICS},
                    "engine": self.engine}
            self.rows[i] = full
        self.dirty = True
        if time.monotonic() - self.written > FLUSH_SECONDS:
            self.flush()

    def flush(self) -> None:
        """Writes what changed; nothing at all when no run has finished."""
        if not self.dirty:
            return
        self.path.parent.mkdir(parents=True, exist_ok=True)
        table = pa.Table.from_pylist([self.rows[i] for i in sorted(self.rows)],
                                     schema=self.schema)
        tmp = self.path.with_suffix(".parquet.tmp")
        pq.write_table(table, tmp)
        os.replace(tmp, self.path)
        self.written, self.dirty = time.monotonic(), False

    def table(self) -> list:
        return [self.rows[i] for i in sorted(self.rows)]


def batches(items: list, size: int) -> list:
    return [items[i:i + size] for i in range(0, len(items), size)]


def batch_size(spec: Spec, todo: int, workers: int) -> int:
    """The spec's, else up to MAX_BATCH runs and BATCHES_PER_WORKER batches per worker, but no
    fewer than MIN_BATCH runs where every worker still gets one. Where a size down to half of
    that makes the batch count a multiple of the workers, the largest such is taken: the last
    round of batches then keeps every worker busy instead of one batch running alone."""
    if spec.batch_size:
        return spec.batch_size
    workers = max(1, workers)
    size = min(MAX_BATCH, math.ceil(todo / (BATCHES_PER_WORKER * workers)))
    size = max(1, size, min(MIN_BATCH, math.ceil(todo / workers)))
    balanced = (s for s in range(size, (size + 1) // 2 - 1, -1)
                if math.ceil(todo / s) % workers == 0)
    return next(balanced, size)


@contextlib.contextmanager
def _sigint_ignored():
    """Processes started here ignore Ctrl-C (Python keeps an inherited SIG_IGN): the sweep
    itself answers it, and the workers do not each print a traceback."""
    try:
        old = signal.signal(signal.SIGINT, signal.SIG_IGN)
    except ValueError:      # not the main thread: nothing to hand down
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old)


def reachable(address: str) -> None:
    """Refuses a tcp:// scheduler address nobody answers at, at once and before any work
    (Dask's own connect retries for its whole timeout)."""
    import socket
    from urllib.parse import urlsplit

    parts = urlsplit(address if "://" in address else f"tcp://{address}")
    if parts.scheme != "tcp" or not parts.hostname:
        return
    try:
        with socket.create_connection((parts.hostname, parts.port or 8786),
                                      timeout=CONNECT_SECONDS):
            pass
    except OSError as e:
        raise SpecError(f"cannot reach the Dask scheduler at {address} "
                        f"({e.strerror or type(e).__name__})") from None


@contextlib.contextmanager
def dask_client(workers: int | None, scheduler: str | None):
    """A client of the given scheduler, or of an embedded LocalCluster with one single-threaded
    worker process per core (or `workers`)."""
    from distributed import Client, LocalCluster

    if scheduler:
        try:
            client = Client(scheduler, timeout=CONNECT_SECONDS)
        except (OSError, TimeoutError) as e:
            raise SpecError(f"cannot reach the Dask scheduler at {scheduler} (no answer within "
                            f"{CONNECT_SECONDS} s: {type(e).__name__})") from None
        with client:
            yield client
        return
    n = workers or os.cpu_count() or 1
    with _sigint_ignored():
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                               dashboard_address=":0", silence_logs=logging.CRITICAL)
    with cluster, Client(cluster) as client:
        yield client


def sweep(spec_or_path, out, *, workers: int | None = None, scheduler: str | None = None,
          engine_name: str = "native", serial: bool = False, fmu=None, progress: bool = True,
          plots: bool = True, echo=print, overwrite: bool = False,
          time_limit: float = isolate.DEFAULT_TIME_LIMIT) -> list:
    """Runs every run of the spec not yet in OUT/runs.parquet, and again those recorded as
    failed; returns all rows (run order)."""
    if scheduler and not serial:
        reachable(scheduler)
    spec = spec_or_path if isinstance(spec_or_path, Spec) else Spec.load(spec_or_path)
    if spec.coupled and engine_name != "native":
        raise SpecError(f'--engine {engine_name}: a coupled system (input = "pedal") runs on '
                        'the native engine only')
    if not time_limit > 0:
        raise SpecError(f"the wall-time limit must be > 0 s, got {time_limit:g}")
    p = plan(spec, fmu, time_limit=time_limit)
    out = pathlib.Path(out)
    results = Results(out, p, engine_name, overwrite=overwrite)
    retried = sum(1 for r in results.rows.values() if r["class"] == "failed")
    if retried:
        echo(f"retrying the {retried} failed runs in {results.path}")
    todo = [item for item in p.items if item[0] not in results.rows
            or results.rows[item[0]]["class"] == "failed"]
    if overwrite:
        _remove_previous(out)
    started = time.perf_counter()
    bar = None

    def finished(rows):
        results.add(rows)
        if bar is not None:
            bar.update(len(rows))

    with contextlib.ExitStack() as stack:
        client = (stack.enter_context(dask_client(workers, scheduler))
                  if todo and not serial else None)
        out.mkdir(parents=True, exist_ok=True)
        if progress:
            from tqdm import tqdm

            bar = tqdm(total=len(p.items), initial=len(p.items) - len(todo), unit="run",
                       file=sys.stderr, dynamic_ncols=True, desc="groan map")
        try:
            if todo and serial:
                for batch in batches(todo, batch_size(spec, len(todo), 1)):
                    finished(run_batch(p.fmu, engine_name, batch, p.probe, time_limit))
            elif todo:
                _on_dask(client, p, todo, engine_name, time_limit, finished)
        finally:
            results.flush()
            isolate.stop_children()
            if bar is not None:
                bar.close()
    wall = time.perf_counter() - started
    rows = results.table()
    if todo:
        echo(f"{len(todo)} runs in {wall:.1f} s ({len(todo) / wall:.0f} runs/s), "
             f"{len(rows)} of {len(p.items)} in {results.path}")
    else:
        echo(f"all {len(rows)} runs already in {results.path}")
    echo(summary(rows))
    if plots:
        from .plots import heatmaps

        for path in heatmaps(rows, spec, out, p.fmu.description, echo=echo):
            echo(f"groan map -> {path}")
    return rows


def _remove_previous(out: pathlib.Path) -> None:
    """--overwrite: the previous sweep's results and maps go before the new ones come."""
    for path in [out / "runs.parquet", *out.glob("heatmap-*.png"), *out.glob("groan-*.png")]:
        path.unlink(missing_ok=True)


def _on_dask(client, p: Plan, todo: list, engine_name: str, time_limit: float,
             finished) -> None:
    from distributed import as_completed

    from .workers import FmuPlugin, run_on_worker

    plugin = FmuPlugin(p.fmu)
    client.register_plugin(plugin, name=plugin.name)
    n = sum(client.nthreads().values())
    futures = {}
    for batch in batches(todo, batch_size(p.spec, len(todo), n)):
        f = client.submit(run_on_worker, p.fmu.digest, engine_name, batch, p.probe,
                          time_limit, pure=False)
        futures[f] = batch
    for f in as_completed(futures):
        try:
            rows = f.result()
        except Exception as e:  # a task lost with its workers: its runs are recorded as failed
            rows = failed_rows(futures[f], f"batch failed: {type(e).__name__}: {e}")
        finished(rows)


def summary(rows: list) -> str:
    """The terminal table: runs per class, with the ranges of the main metrics."""
    lines = [f"{'class':<16} {'runs':>6} {'share':>7} {'first slip (s)':>17} "
             f"{'stick-slip (Hz)':>17} {'max slip (rad/s)':>17}"]

    def span(values, fmt):
        v = [x for x in values if x is not None and not math.isnan(x)]
        if not v:
            return "-"
        lo, hi = min(v), max(v)
        return f"{lo:{fmt}}" if lo == hi else f"{lo:{fmt}}-{hi:{fmt}}"

    for c in CLASSES:
        sel = [r for r in rows if r["class"] == c]
        if not sel:
            continue
        lines.append(f"{c:<16} {len(sel):>6} {100 * len(sel) / len(rows):>6.1f}% "
                     f"{span([r['first_slip_time'] for r in sel], '.4f'):>17} "
                     f"{span([r['stick_slip_frequency'] for r in sel], '.2f'):>17} "
                     f"{span([r['max_slip_velocity'] for r in sel], '.3f'):>17}")
    errors = sorted({r["error"] for r in rows if r["error"]})
    for e in errors[:3]:
        lines.append(f"failed: {e}")
    return "\n".join(lines)
