"""Drive BrakeGroan.fmu directly through fmpy's FMU2Slave, with a logger that records what the
FMU sends, so the tests control exactly which input value is held over each step.

Conventions of ``run_held``: the inputs for the step [t_i, t_i + h) are set with fmi2SetReal right
before fmi2DoStep(t_i, h); the outputs recorded for t_i+1 are read right after that step (before
the next inputs are set), as fmpy's own simulate_fmu does.
"""
from __future__ import annotations

import ctypes
import itertools
import zipfile

import numpy as np
from fmpy import calloc, free, read_model_description
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)
from fmpy.logging import addLoggerProxy

INPUTS = ("brakeNormalForce", "driveTorque", "slopeTorque")
REAL_OUTPUTS = ("slipVelocity", "driveAngle", "rotorAngle", "brakeAngle", "tireAngle",
                "driveSpeed", "rotorSpeed", "brakeSpeed", "tireSpeed", "driveAcceleration",
                "rotorAcceleration", "brakeAcceleration", "tireAcceleration", "brakeTorque")

# --------------------------------------------------------------------------- logging
# fmpy's native logger proxy (it formats the variadic "%s" arguments, which ctypes cannot receive)
# keeps ONE Python target in a global.  So every callbacks struct here points to the same Python
# dispatcher, and the dispatcher routes messages by the componentEnvironment the FMU passes back.
_sinks: dict[int, list] = {}
_env_ids = itertools.count(1)


def _dispatch(env, instance_name, status, category, message):
    sink = _sinks.get(env or 0)
    rec = (instance_name.decode("utf-8", "replace") if instance_name else None, int(status),
           category.decode("utf-8", "replace") if category else None,
           message.decode("utf-8", "replace") if message else "")
    if sink is not None:
        sink.append(rec)
    else:   # an instance made by fmpy itself with its default callbacks: print, as fmpy does
        label = ["OK", "WARNING", "DISCARD", "ERROR", "FATAL", "PENDING"][min(max(rec[1], 0), 5)]
        print(f"[{label}] {rec[3]}")


_DISPATCH = fmi2CallbackLoggerTYPE(_dispatch)


def make_callbacks(sink: list) -> fmi2CallbackFunctions:
    """fmi2CallbackFunctions whose logger appends (instanceName, status, category, message)."""
    env = next(_env_ids)
    _sinks[env] = sink
    cb = fmi2CallbackFunctions()
    cb.logger = _DISPATCH
    cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    cb.componentEnvironment = env
    addLoggerProxy(ctypes.byref(cb))        # (re)points the global proxy target at _DISPATCH
    return cb


# --------------------------------------------------------------------------- FMU description
class Description:
    """What the tests need from the modelDescription: GUID, identifier, value references."""

    def __init__(self, unzipdir):
        self.unzipdir = str(unzipdir)
        md = read_model_description(self.unzipdir)
        self.md = md
        self.guid = md.guid
        self.model_identifier = md.coSimulation.modelIdentifier
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.variables = {v.name: v for v in md.modelVariables}


def unzip(fmu_path, target_dir) -> str:
    with zipfile.ZipFile(fmu_path) as zf:
        zf.extractall(target_dir)
    return str(target_dir)


# --------------------------------------------------------------------------- one instance
class Slave:
    """One FMU2Slave instance with a recording logger."""

    def __init__(self, desc: Description, name="brakegroan", guid=None, logging_on=False,
                 messages: list | None = None):
        """messages: the list the logger appends to (given, it is still there when
        fmi2Instantiate fails and this constructor raises)."""
        self.desc = desc
        self.vr = desc.vr
        self.messages: list = [] if messages is None else messages
        self.fmu = FMU2Slave(guid=desc.guid if guid is None else guid,
                             unzipDirectory=desc.unzipdir,
                             modelIdentifier=desc.model_identifier, instanceName=name)
        self.callbacks = make_callbacks(self.messages)
        self.instantiated = False
        try:
            self.fmu.instantiate(callbacks=self.callbacks, loggingOn=logging_on)
        except Exception:
            self.fmu.freeLibrary()
            raise
        self.instantiated = True

    # -- lifecycle
    def initialize(self, inputs: dict, parameters: dict | None = None, start_time=0.0,
                   stop_time=None):
        self.fmu.setupExperiment(startTime=start_time, stopTime=stop_time)
        if parameters:
            self.set(parameters)
        self.fmu.enterInitializationMode()
        self.set(inputs)
        self.fmu.exitInitializationMode()

    def free(self):
        if self.instantiated:
            self.instantiated = False
            self.fmu.freeInstance()             # also unloads (dlclose) the library

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.free()
        return False

    # -- values
    def set(self, values: dict):
        names = list(values)
        self.fmu.setReal([self.vr[n] for n in names], [float(values[n]) for n in names])

    def get(self, names):
        return self.fmu.getReal([self.vr[n] for n in names])

    def sticking(self) -> bool:
        return bool(self.fmu.getBoolean([self.vr["sticking"]])[0])

    def transitions(self) -> int:
        return int(self.fmu.getInteger([self.vr["stickSlipTransitions"]])[0])

    def step(self, t, h):
        self.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)

    def error_messages(self):
        return [m for m in self.messages if m[1] >= 3]


def record(slave: Slave):
    """(Real outputs in REAL_OUTPUTS order, sticking, stickSlipTransitions) now."""
    return slave.get(REAL_OUTPUTS), slave.sticking(), slave.transitions()


class Run:
    """Outputs of a run on the grid t_i = i h, i = 0..n (i = 0: just after initialization)."""

    def __init__(self, t, real, sticking, transitions):
        self.time = np.asarray(t)
        self.real = np.asarray(real)
        self.sticking = np.asarray(sticking, dtype=bool)
        self.transitions = np.asarray(transitions, dtype=int)

    def __getitem__(self, name):
        if name == "time":
            return self.time
        if name == "sticking":
            return self.sticking
        if name == "stickSlipTransitions":
            return self.transitions
        return self.real[:, REAL_OUTPUTS.index(name)]


class HeldRun:
    """Steps one instance over t_i = i h with inputs(i) -> dict held over [t_i, t_i+1)."""

    def __init__(self, slave: Slave, h: float, n: int, inputs, parameters=None):
        self.slave, self.h, self.n, self.inputs = slave, h, n, inputs
        slave.initialize(inputs(0), parameters)
        self.i = 0
        r, s, c = record(slave)
        self.t, self.real, self.stick, self.count = [0.0], [r], [s], [c]

    def advance(self):
        i, h = self.i, self.h
        self.slave.set(self.inputs(i))          # (step 0: same values as set in initialization)
        self.slave.step(i * h, h)
        self.i = i + 1
        r, s, c = record(self.slave)
        self.t.append(self.i * h)
        self.real.append(r)
        self.stick.append(s)
        self.count.append(c)

    def done(self):
        return self.i >= self.n

    def result(self) -> Run:
        return Run(self.t, self.real, self.stick, self.count)


def run_held(desc: Description, h: float, n: int, inputs, parameters=None, name="single") -> Run:
    """A whole run on one fresh instance; see HeldRun."""
    with Slave(desc, name=name) as slave:
        run = HeldRun(slave, h, n, inputs, parameters)
        while not run.done():
            run.advance()
        return run.result()
