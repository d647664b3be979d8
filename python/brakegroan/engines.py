"""The two ways a run goes: `native` (the Rust runner through its PyO3 extension: one call per
batch, no Python per step) and `fmpy` (the same calls, step by step, through fmpy's FMU2Slave,
for checking). Both load the FMU's binary from its unzipped folder once per process and reuse
one instance with fmi2Reset, and both return the same outcome dicts. They run in the child
processes of brakegroan.isolate, where an FMU that crashes takes only its own run with it."""
from __future__ import annotations

import math
import pathlib
import time

from .fmu import Description, binary_in


def make_engine(description: Description, folder, name: str):
    from .coupled import CoupledNativeEngine, is_system

    if is_system(description):
        if name != "native":
            raise ValueError(f"a coupled system runs on the native engine only, not {name}")
        return CoupledNativeEngine(description, pathlib.Path(folder))
    return {"native": NativeEngine, "fmpy": FmpyEngine}[name](description, pathlib.Path(folder))


class NativeEngine:
    def __init__(self, description: Description, folder: pathlib.Path):
        from . import _native

        self.runner = _native.Runner(str(binary_in(folder, description)), description.guid,
                                     folder.joinpath("resources").as_uri())

    def check(self, cases: list) -> list:
        return self.runner.check(cases)

    def run(self, cases: list, probe: tuple, record=()) -> list:
        return self.runner.run(cases, probe, list(record))


ANCHOR = 16     # groan_runner::ANCHOR


def tanh(x: float) -> float:
    """groan_runner::tanh, operation for operation: the engines set bit-identical inputs."""
    e = math.exp(-2.0 * abs(x))
    return math.copysign((1.0 - e) / (1.0 + e), x)


def at(kind: str, values: list, k: int, t: float) -> float:
    """groan_runner::Signal::at."""
    if kind == "constant":
        return values[0]
    if kind == "tanh":
        offset, amplitude, tau, t0 = values
        return offset - amplitude * tanh((t - t0) / tau)
    if kind == "cosine":
        offset, amplitude, tau, t0 = values
        s = min(max((t - t0) / tau, 0.0), 1.0)
        return offset - amplitude * (0.5 * (1.0 - math.cos(math.pi * s)))
    return values[k] if k < len(values) else values[-1]


def sample(kind: str, values: list, start: float, h: float, steps: int) -> list:
    """groan_runner::Signal::sample, operation for operation."""
    if kind == "tanh" and start >= values[3]:
        offset, amplitude, tau, t0 = values
        factor = math.exp(-2.0 * h / tau)
        out, e = [], 0.0
        for k in range(steps + 1):
            x = (start + k * h - t0) / tau
            e = math.exp(-2.0 * abs(x)) if k % ANCHOR == 0 else e * factor
            out.append(offset - amplitude * math.copysign((1.0 - e) / (1.0 + e), x))
        return out
    return [at(kind, values, k, start + k * h) for k in range(steps + 1)]


class FmpyEngine:
    """The native runner's call sequence, written against fmpy."""

    def __init__(self, description: Description, folder: pathlib.Path):
        from ctypes import byref

        from fmpy import fmi2

        self.slave = fmi2.FMU2Slave(guid=description.guid, unzipDirectory=str(folder),
                                    modelIdentifier=description.model_identifier,
                                    instanceName="brakegroan-fmpy")
        # The FMU's messages are kept for a failed run's error, not printed (fmpy's default).
        self.messages = []
        self.callbacks = fmi2.fmi2CallbackFunctions()
        self.callbacks.logger = fmi2.fmi2CallbackLoggerTYPE(self._log)
        self.callbacks.allocateMemory = fmi2.fmi2CallbackAllocateMemoryTYPE(fmi2.calloc)
        self.callbacks.freeMemory = fmi2.fmi2CallbackFreeMemoryTYPE(fmi2.free)
        try:  # fmpy's proxy formats the variadic message, where its native helper exists
            from fmpy.logging import addLoggerProxy

            addLoggerProxy(byref(self.callbacks))
        except Exception:
            pass
        self.slave.instantiate(callbacks=self.callbacks)
        self.used = False

    def _log(self, _env, _instance, _status, category, message):
        if len(self.messages) < 200:
            self.messages.append(f"[{(category or b'').decode(errors='replace')}] "
                                 f"{(message or b'').decode(errors='replace')}")

    def _getter(self, output):
        vr, kind = output
        get = {"Real": self.slave.getReal, "Integer": self.slave.getInteger,
               "Boolean": self.slave.getBoolean}[kind]
        return lambda: float(get([vr])[0])

    def _initialize(self, case):
        start_values, inputs, start, h, steps = case
        if self.used:
            try:
                self.slave.reset()
            except Exception:  # an instance left in error may refuse it: start a new one
                self.slave.freeInstance()
                self.slave.instantiate(callbacks=self.callbacks)
        self.used = True
        vrs = [vr for vr, _ in start_values] + [vr for vr, _, _ in inputs]
        values = [x for _, x in start_values] + [at(k, v, 0, start) for _, k, v in inputs]
        self.slave.setReal(vrs, values)
        self.slave.setupExperiment(startTime=start, stopTime=start + h * steps)
        self.slave.enterInitializationMode()
        self.slave.exitInitializationMode()

    def check(self, cases: list) -> list:
        out = []
        for case in cases:
            try:
                self._initialize(case)
                out.append(None)
            except Exception as e:  # fmpy raises on any error status
                out.append(str(e))
        return out

    def run(self, cases: list, probe: tuple, record=()) -> list:
        return [self._run(case, probe, record) for case in cases]

    def _run(self, case, probe, record) -> dict:
        begin = time.perf_counter()
        self.messages.clear()
        start_values, inputs, start, h, steps = case
        out = dict(initially_sticking=False, switch_times=[], switch_to_sticking=[],
                   max_abs_slip_velocity=0.0, transitions=None, steps_done=0, error=None)
        trace = []
        slip, stick = self._getter(probe[0]), self._getter(probe[1])
        recorders = [self._getter(o) for o in record]
        varying = [(vr, sample(k, v, start, h, steps)) for vr, k, v in inputs if k != "constant"]
        vrs = [vr for vr, _ in varying]
        try:
            self._initialize(case)
            sticking = stick() != 0.0
            out["initially_sticking"] = sticking
            peak = abs(slip())
            out["max_abs_slip_velocity"] = peak
            trace.extend(r() for r in recorders)
            for k in range(steps):
                t = start + k * h
                if varying:
                    self.slave.setReal(vrs, [table[k] for _, table in varying])
                self.slave.doStep(currentCommunicationPoint=t, communicationStepSize=h)
                peak = max(peak, abs(slip()))
                out["max_abs_slip_velocity"] = peak
                now = stick() != 0.0
                trace.extend(r() for r in recorders)
                out["steps_done"] = k + 1
                if now != sticking:
                    out["switch_times"].append(t)
                    out["switch_to_sticking"].append(now)
                    sticking = now
            if probe[2] is not None:
                out["transitions"] = int(self._getter(probe[2])())
            self.slave.terminate()
        except Exception as e:  # an error status of the FMU ends this run only
            out["error"] = "; ".join([str(e)] + self.messages)
        out["wall"] = time.perf_counter() - begin
        import array

        out["trace"] = array.array("d", trace).tobytes()
        return out
