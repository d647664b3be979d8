"""`brakegroan sweep`: every run of a spec, in batches on Dask (an embedded LocalCluster or an
existing scheduler), each batch one task that runs natively on a worker; results go to
DIR/runs.parquet as batches finish, and a rerun with the same DIR resumes."""
from __future__ import annotations

import contextlib
import dataclasses
import logging
import math
import os
import pathlib
import sys
import time

import pyarrow as pa
import pyarrow.parquet as pq

from .analysis import CLASSES, METRICS, metrics
from .engines import engine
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
# runs.parquet is rewritten at most this often (and at the end).
FLUSH_SECONDS = 2.0


@dataclasses.dataclass
class Plan:
    spec: Spec
    fmu: Fmu
    cases: list          # swept values per run
    items: list          # (run, case tuple, stop_time, steady_from, step_size) per run
    probe: tuple


def plan(spec: Spec, fmu_path=None, check_values: bool = True) -> Plan:
    """Reads the FMU and resolves every run; raises SpecError before any run for an unknown
    name, an empty range or a value the FMU refuses."""
    from .fmu import FmuError

    try:
        fmu = Fmu.read(fmu_path or spec.fmu or default_fmu())
    except FmuError as e:
        raise SpecError(str(e)) from None
    spec.check_names(fmu.description)
    cases = spec.cases()
    items = []
    for i, values in enumerate(cases):
        r = spec.resolve(fmu.description, values)
        items.append((i, r.case, r.stop_time, r.steady_from, r.step_size))
    if check_values:
        refuse(fmu, cases, items)
    return Plan(spec, fmu, cases, items, spec.probe(fmu.description))


def refuse(fmu: Fmu, cases: list, items: list) -> None:
    """Asks the FMU (instantiate, set, initialize) about every distinct set of start values."""
    distinct = {}
    for values, item in zip(cases, items):
        start_values, inputs = item[1][0], item[1][1]
        key = (tuple(start_values), tuple((vr, k, tuple(v[:1])) for vr, k, v in inputs))
        distinct.setdefault(key, (values, item[1]))
    keys = list(distinct)
    answers = engine(fmu, "native").check([distinct[k][1] for k in keys])
    refused = [(distinct[k][0], why) for k, why in zip(keys, answers) if why]
    if refused:
        lines = [f"  {_values_text(v) or '(fixed values)'}: {why}" for v, why in refused[:10]]
        more = f"\n  ... and {len(refused) - 10} more" if len(refused) > 10 else ""
        raise SpecError(f"the FMU refuses {len(refused)} of {len(keys)} distinct value sets:\n"
                        + "\n".join(lines) + more)


def _values_text(values: dict) -> str:
    return ", ".join(f"{k} = {v:g}" if isinstance(v, float) else f"{k} = {v}"
                     for k, v in values.items())


def run_batch(fmu: Fmu, engine_name: str, items: list, probe: tuple) -> list:
    """Runs one batch on this process's engine; returns one metrics row per run. Runs here on
    the Dask worker: the FMU (its bytes) came with the task."""
    e = engine(fmu, engine_name)
    outcomes = e.run([item[1] for item in items], probe)
    rows = []
    for (run, _, stop, steady, h), outcome in zip(items, outcomes):
        row = metrics(outcome, stop, steady, step_size=h)
        row["run"] = run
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
    """DIR/runs.parquet: one row per finished run, rewritten atomically (sorted by run)."""

    def __init__(self, out: pathlib.Path, plan: Plan, engine_name: str):
        self.path = out / "runs.parquet"
        self.plan, self.engine = plan, engine_name
        self.rows = {}
        self.written = 0.0
        swept = plan.spec.swept
        fields = [pa.field("run", pa.int64())]
        for name in swept:
            kind = pa.string() if name == "vehicle" else pa.float64()
            fields.append(pa.field(name, kind))
        types = {"class": pa.string(), "ends": pa.string(), "error": pa.string(),
                 "stick_slip_transitions": pa.int64(), "stops_per_period": pa.int64()}
        fields += [pa.field(m, types.get(m, pa.float64())) for m in METRICS]
        fields.append(pa.field("engine", pa.string()))
        self.schema = pa.schema(fields)
        if self.path.exists():
            self._load()

    def _load(self) -> None:
        table = pq.read_table(self.path)
        if table.schema.names != self.schema.names:
            raise SpecError(f"{self.path} holds the results of another sweep (columns "
                            f"{', '.join(table.schema.names)}); choose another --out")
        for row in table.to_pylist():
            i = row["run"]
            if i >= len(self.plan.cases) or any(
                    row[n] != v for n, v in self.plan.cases[i].items()):
                raise SpecError(f"{self.path} holds the results of another sweep (run {i} "
                                "has other values); choose another --out")
            self.rows[i] = row

    def add(self, rows: list) -> None:
        for row in rows:
            i = row["run"]
            full = {"run": i, **self.plan.cases[i], **{m: row[m] for m in METRICS},
                    "engine": self.engine}
            self.rows[i] = full
        if time.monotonic() - self.written > FLUSH_SECONDS:
            self.flush()

    def flush(self) -> None:
        table = pa.Table.from_pylist([self.rows[i] for i in sorted(self.rows)],
                                     schema=self.schema)
        tmp = self.path.with_suffix(".parquet.tmp")
        pq.write_table(table, tmp)
        os.replace(tmp, self.path)
        self.written = time.monotonic()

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
def dask_client(workers: int | None, scheduler: str | None):
    """A client of the given scheduler, or of an embedded LocalCluster with one single-threaded
    worker process per core (or `workers`)."""
    from distributed import Client, LocalCluster

    if scheduler:
        with Client(scheduler) as client:
            yield client
        return
    n = workers or os.cpu_count() or 1
    with LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                      dashboard_address=":0", silence_logs=logging.ERROR) as cluster, \
            Client(cluster) as client:
        yield client


def sweep(spec_or_path, out, *, workers: int | None = None, scheduler: str | None = None,
          engine_name: str = "native", serial: bool = False, fmu=None, progress: bool = True,
          plots: bool = True, echo=print) -> list:
    """Runs every run of the spec not yet in OUT/runs.parquet; returns all rows (run order)."""
    spec = spec_or_path if isinstance(spec_or_path, Spec) else Spec.load(spec_or_path)
    p = plan(spec, fmu)
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    results = Results(out, p, engine_name)
    todo = [item for item in p.items if item[0] not in results.rows]
    started = time.perf_counter()
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(p.items), initial=len(p.items) - len(todo), unit="run",
                   file=sys.stderr, dynamic_ncols=True, desc="groan map")

    def finished(rows):
        results.add(rows)
        if bar is not None:
            bar.update(len(rows))

    try:
        if todo and serial:
            for batch in batches(todo, batch_size(spec, len(todo), 1)):
                finished(run_batch(p.fmu, engine_name, batch, p.probe))
        elif todo:
            _on_dask(p, todo, engine_name, workers, scheduler, finished)
    finally:
        results.flush()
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

        for path in heatmaps(rows, spec, out):
            echo(f"groan map -> {path}")
    return rows


def _on_dask(p: Plan, todo: list, engine_name: str, workers, scheduler, finished) -> None:
    from distributed import as_completed

    with dask_client(workers, scheduler) as client:
        n = sum(client.nthreads().values())
        fmu = client.scatter(p.fmu, broadcast=True)
        futures = {}
        for batch in batches(todo, batch_size(p.spec, len(todo), n)):
            f = client.submit(run_batch, fmu, engine_name, batch, p.probe, pure=False)
            futures[f] = batch
        for f in as_completed(futures):
            try:
                rows = f.result()
            except Exception as e:  # a lost worker or a crashed task: its runs are recorded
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
