"""Sweep and run specifications (TOML): the scenario, fixed FMU start values, swept names, and
their resolution into runs the engines execute. Every check that can fail is made here, before
any run."""
from __future__ import annotations

import dataclasses
import itertools
import math
import pathlib
import re
import tomllib

import numpy as np

from .fmu import Description

# The paper's brake release Fn(t) = Fm - beta tanh(t / tau), Fm = slip line + beta/2 + offset;
# or (input = "pedal") the pedal force of a coupled system, pedal_hold - beta tanh(t / tau).
# profile = "cosine" eases by beta over tau seconds instead (a half cosine), then holds.
SCENARIO_DEFAULTS = dict(vehicle="AT", stop_time=2.0, step_size=1e-4, beta=30.0, tau=0.4,
                         force_offset=0.0, friction_gap=None, slip_line=None,
                         force_input="brakeNormalForce", input="force", profile="tanh",
                         pedal_hold=None, exchange="jacobi")
NUMERIC_SCENARIO = ("stop_time", "step_size", "beta", "tau", "force_offset", "friction_gap",
                    "slip_line", "pedal_hold")
INPUTS = ("force", "pedal")
PROFILES = ("tanh", "cosine")
EXCHANGES = ("jacobi", "gauss-seidel")
# The names of BrakeGroan's friction-curve table (`friction_curve`): in a coupled system they
# are the brake component's.
CURVE_NAME = re.compile(r"friction(Speed|Coefficient)\[\d+\]")
# Scenario keys a force release's record leaves out at their defaults (results written before
# the pedal scenario existed resume as before).
PEDAL_KEYS = ("input", "profile", "pedal_hold", "exchange")
# Outputs observed in every run; transitions = "" counts the switches from `sticking`.
ANALYSIS_DEFAULTS = dict(slip_velocity="slipVelocity", sticking="sticking",
                         transitions="stickSlipTransitions", steady_from=None)
# Start values of the two vehicles of the paper (AT: the FMU's defaults, drive torque 76.8 N.m).
PRESETS = {
    "AT": dict(driveTorque=76.8, slopeTorque=0.0),
    "MT": dict(driveTorque=0.0, slopeTorque=76.8, Jd=1.19, kd=5385.8, ct=12.25, dd=6.14,
               dt=600.0),
    "none": {},
}
# The steady window of the analysis starts at this fraction of the run by default: 1.2 s of
# the paper's 2 s runs, where its release has settled (docs/validation.md).
STEADY_FRACTION = 0.6
TOP_LEVEL = ("fmu", "system", "hydraulics", "parameter_set", "scenario", "parameters", "sweep",
             "analysis", "batch_size", "friction_curve")
# The keys of the scenario's release, which a force from a file (`run --force`) replaces.
RELEASE_KEYS = ("beta", "tau", "force_offset", "slip_line")


class SpecError(ValueError):
    """A specification that cannot be run; the message says which name and why."""


def _number(where: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise SpecError(f"{where}: expected a number, got {value!r}")
    x = float(value)
    if not math.isfinite(x):
        raise SpecError(f"{where}: {value!r} is not finite")
    return x


@dataclasses.dataclass
class Resolved:
    """One run as the engines take it, and what its analysis needs."""
    case: tuple                 # (start values, inputs, start time, step, steps) by value reference
    stop_time: float
    step_size: float
    steady_from: float
    force: tuple                # (profile, [Fm, beta, tau, t0]) or ("samples", [...]); the
                                # pedal's for a coupled system
    slip_line: float | None


@dataclasses.dataclass
class Spec:
    scenario: dict
    parameters: dict
    axes: list                  # [(name, values)]: the grid is their product
    samples: int | None         # random sampling instead of a grid: n, seed, {name: (low, high)}
    seed: int
    ranges: dict
    analysis: dict
    fmu: pathlib.Path | None
    batch_size: int | None
    parameter_set: dict = dataclasses.field(default_factory=dict)   # name: value from an SSV
    parameter_set_path: pathlib.Path | None = None
    # How `friction_curve` was turned into the FMU's table (resampling and its error).
    friction_note: str | None = None
    # The coupled system (input = "pedal"): an SSP archive; None: the shipped BrakeSystem.ssp.
    system: pathlib.Path | None = None
    # Or a hydraulic FMU the system is built around: {"fmu": path, "force_output": name,
    # "pedal_input": name or None}, as `brakegroan system` takes them.
    hydraulics: dict | None = None

    @property
    def coupled(self) -> bool:
        return self.scenario["input"] == "pedal"

    # ----------------------------------------------------------------- reading
    @staticmethod
    def load(path) -> "Spec":
        path = pathlib.Path(path)
        try:
            data = tomllib.loads(path.read_text())
        except FileNotFoundError:
            raise SpecError(f"{path}: no such spec file") from None
        except tomllib.TOMLDecodeError as e:
            raise SpecError(f"{path}: {e}") from None
        return Spec.from_dict(data, base=path.parent)

    @staticmethod
    def from_dict(data: dict, base=None) -> "Spec":
        unknown = sorted(set(data) - set(TOP_LEVEL))
        if unknown:
            raise SpecError(f"unknown top-level key(s) {', '.join(unknown)}; known: "
                            f"{', '.join(TOP_LEVEL)}")
        scenario = _table(data, "scenario", SCENARIO_DEFAULTS)
        analysis = _table(data, "analysis", ANALYSIS_DEFAULTS)
        parameters = {}
        for name, value in data.get("parameters", {}).items():
            parameters[name] = _number(f"[parameters] {name}", value)
        friction_note = None
        if "friction_curve" in data:
            from .friction import CurveError, from_source

            try:
                curve, friction_note = from_source(data["friction_curve"], base)
            except CurveError as e:
                raise SpecError(str(e)) from None
            parameters = {**curve, **parameters}
        axes, ranges = [], {}
        sweep = dict(data.get("sweep", {}))
        samples = sweep.pop("samples", None)
        seed = sweep.pop("seed", 0)
        if samples is not None and (isinstance(samples, bool) or not isinstance(samples, int)
                                    or samples < 1):
            raise SpecError(f"[sweep] samples: expected a positive integer, got {samples!r}")
        if isinstance(seed, bool) or not isinstance(seed, int):
            raise SpecError(f"[sweep] seed: expected an integer, got {seed!r}")
        for name, value in sweep.items():
            where = f"[sweep] {name}"
            if samples is not None:
                if not isinstance(value, dict) or set(value) != {"low", "high"}:
                    raise SpecError(f"{where}: with samples = N, give {{ low = .., high = .. }}")
                low, high = _number(f"{where}.low", value["low"]), _number(f"{where}.high",
                                                                           value["high"])
                if not low < high:
                    raise SpecError(f"{where}: empty range (low {low:g} >= high {high:g})")
                ranges[name] = (low, high)
            else:
                axes.append((name, _axis(where, name, value)))
        if samples is not None and not ranges:
            raise SpecError("[sweep] samples = N needs at least one { low, high } range")
        batch = data.get("batch_size")
        if batch is not None and (isinstance(batch, bool) or not isinstance(batch, int)
                                  or batch < 1):
            raise SpecError(f"batch_size: expected a positive integer, got {batch!r}")
        fmu, system = (_path(data, key, base) for key in ("fmu", "system"))
        ssv = data.get("parameter_set")
        values, ssv_path = {}, None
        if ssv is not None:
            if not isinstance(ssv, str):
                raise SpecError(f"parameter_set: expected the path of an SSV file, got {ssv!r}")
            ssv_path = pathlib.Path(ssv)
            if base is not None and not ssv_path.is_absolute():
                ssv_path = pathlib.Path(base) / ssv_path
            values = read_ssv(ssv_path)
        spec = Spec(scenario, parameters, axes, samples, seed, ranges, analysis, fmu, batch,
                    values, ssv_path, friction_note, system, _hydraulics(data, base))
        spec._check_scenario(scenario, "[scenario]")
        spec._check_input(data.get("scenario", {}))
        spec._check_friction()
        return spec

    def with_parameter_set(self, path) -> "Spec":
        """This spec with the start values of an SSV file (as `--ssv` does)."""
        path = pathlib.Path(path)
        return dataclasses.replace(self, parameter_set=read_ssv(path), parameter_set_path=path)

    def _check_input(self, given: dict) -> None:
        """What the pedal scenario needs, and what it cannot use."""
        if not self.coupled:
            for key in ("system", "hydraulics"):
                if getattr(self, key) is not None:
                    raise SpecError(f'{key}: a coupled system runs with [scenario] input = '
                                    '"pedal" (the pedal force is its scenario)')
            if "exchange" in given:
                raise SpecError('[scenario] exchange: applies to a coupled system '
                                '(input = "pedal")')
            if self.scenario["pedal_hold"] is not None or "pedal_hold" in self.swept:
                raise SpecError('[scenario] pedal_hold: applies to input = "pedal"')
            return
        if self.fmu is not None:
            raise SpecError('fmu: with input = "pedal" the FMUs are the system\'s; give '
                            'system = "X.ssp" or hydraulics = "MyBrake.fmu"')
        if self.system is not None and self.hydraulics is not None:
            raise SpecError("system and hydraulics: give the system's archive or the hydraulic "
                            "FMU to build it around, not both")
        if self.scenario["pedal_hold"] is None and "pedal_hold" not in self.swept:
            raise SpecError('[scenario] input = "pedal" needs pedal_hold (N, the pedal force '
                            'held before the release)')
        for key in ("force_offset", "slip_line", "force_input"):
            if key in given or key in self.swept:
                raise SpecError(f'[scenario] {key}: applies to a force release; with input = '
                                '"pedal" the pedal force is pedal_hold - beta tanh(t / tau) '
                                '(or its cosine profile)')

    def _check_friction(self) -> None:
        """friction_gap sets mu_k: a mu_k given as well would be dropped without a word."""
        gap = self.scenario["friction_gap"] is not None or "friction_gap" in self.swept
        if not gap:
            return
        where = (f"friction_gap = {self.scenario['friction_gap']:g}"
                 if "friction_gap" not in self.swept else "a swept friction_gap")
        for source, names in (("[parameters]", self.parameters), ("[sweep]", self.swept),
                              ("the parameter set", self.parameter_set)):
            for name in names:
                if name == "mu_k" or (self.coupled and name.endswith(".mu_k")):
                    given = (f" = {names[name]:g}" if isinstance(names, dict) else "")
                    raise SpecError(f"{where} sets mu_k = mu_s - friction_gap, and {source} "
                                    f"gives {name}{given} too: give one of them")

    # ----------------------------------------------------------------- the runs
    @property
    def swept(self) -> list:
        return [name for name, _ in self.axes] + list(self.ranges)

    def cases(self) -> list:
        """The swept values of every run, in run order (the grid row-major in the order the
        names are given; or the random samples)."""
        if self.samples is not None:
            rng = np.random.default_rng(self.seed)
            columns = {n: rng.uniform(lo, hi, self.samples) for n, (lo, hi) in self.ranges.items()}
            return [{n: float(columns[n][i]) for n in columns} for i in range(self.samples)]
        if not self.axes:
            return [{}]
        names = [n for n, _ in self.axes]
        return [dict(zip(names, combo)) for combo in itertools.product(*(v for _, v in self.axes))]

    def with_values(self, values: dict) -> "Spec":
        """This spec with `values` (scenario keys or FMU names) fixed, as `--set` does."""
        scenario, parameters = dict(self.scenario), dict(self.parameters)
        for name, value in values.items():
            if name in SCENARIO_DEFAULTS:
                scenario[name] = value
            else:
                parameters[name] = _number(name, value)
        spec = dataclasses.replace(self, scenario=scenario, parameters=parameters)
        spec._check_scenario(scenario, "scenario")
        spec._check_friction()
        return spec

    def _check_scenario(self, s: dict, where: str) -> None:
        if s["vehicle"] not in PRESETS:
            raise SpecError(f"{where} vehicle: {s['vehicle']!r}; known: {', '.join(PRESETS)}")
        for key in NUMERIC_SCENARIO:
            if s[key] is not None:
                s[key] = _number(f"{where} {key}", s[key])
        for key in ("stop_time", "step_size", "tau"):
            if s[key] <= 0:
                raise SpecError(f"{where} {key}: must be > 0, got {s[key]:g}")
        steps = round(s["stop_time"] / s["step_size"])
        if steps < 1 or abs(steps * s["step_size"] - s["stop_time"]) > 1e-9 * s["stop_time"]:
            raise SpecError(f"{where} stop_time {s['stop_time']:g} is not a whole number of "
                            f"steps of step_size {s['step_size']:g}")
        if s["slip_line"] is not None and s["slip_line"] <= 0:
            raise SpecError(f"{where} slip_line: must be > 0, got {s['slip_line']:g}")
        if not isinstance(s["force_input"], str):
            raise SpecError(f"{where} force_input: expected a variable name")
        for key, known in (("input", INPUTS), ("profile", PROFILES), ("exchange", EXCHANGES)):
            if s[key] not in known:
                raise SpecError(f"{where} {key}: {s[key]!r}; known: "
                                f"{', '.join(repr(k) for k in known)}")

    def check_names(self, d: Description) -> None:
        """Every FMU name the spec uses exists, with a causality that can take a value."""
        if self.coupled:
            return self._check_system_names(d)
        v = d.variables
        force = self.scenario["force_input"]
        if force not in v or v[force].causality != "input" or v[force].type != "Real":
            raise SpecError(f"[scenario] force_input: the FMU has no Real input {force!r}")
        settable = {n for n, x in v.items() if x.type == "Real" and x.causality in
                    ("parameter", "input") and n != force}

        def need(name, where):
            if name not in settable:
                hint = ("" if name not in v else f" (it is a {v[name].causality} "
                        f"{v[name].type})")
                raise SpecError(f"{where} {name}: the FMU has no Real parameter or input of "
                                f"that name{hint}; scenario keys: {', '.join(NUMERIC_SCENARIO)}")

        for name in PRESETS[self.scenario["vehicle"]]:
            need(name, f"vehicle = {self.scenario['vehicle']!r} sets")
        for name in self.parameter_set:
            need(name, f"parameter_set {self.parameter_set_path}:")
        for name in self.parameters:
            need(name, "[parameters]")
        for name in self.swept:
            if name not in SCENARIO_DEFAULTS or name == "force_input":
                need(name, "[sweep]")
        self._check_outputs(d)

    def _check_system_names(self, d) -> None:
        """The coupled system's names: `Component.name` of a Real parameter or input of one of
        its two components; the vehicle's start values go to the brake component."""
        from .coupled import component_variable, is_system

        if not is_system(d):
            raise SpecError('[scenario] input = "pedal" runs a coupled system: give system = '
                            '"X.ssp", not an FMU')
        for name in PRESETS[self.scenario["vehicle"]]:
            component_variable(d, f"{d.brake}.{name}",
                               f"vehicle = {self.scenario['vehicle']!r} sets")
        for name in self.parameter_set:
            component_variable(d, name, f"parameter_set {self.parameter_set_path}:")
        for name in self.parameters:
            component_variable(d, _owned(name, f"{d.brake}."), "[parameters]")
        for name in self.swept:
            if name not in SCENARIO_DEFAULTS:
                component_variable(d, name, "[sweep]")
        if self.scenario["friction_gap"] is not None or "friction_gap" in self.swept:
            component_variable(d, f"{d.brake}.mu_k", "friction_gap sets")
        self._check_outputs(d.parts[d.brake], f" (component {d.brake})")

    def _check_outputs(self, d: Description, whose: str = "") -> None:
        v = d.variables
        for key in ("slip_velocity", "sticking"):
            name = self.analysis[key]
            if name not in v or v[name].causality != "output":
                raise SpecError(f"[analysis] {key}: the FMU{whose} has no output {name!r}")
        name = self.analysis["transitions"]
        if name and (name not in v or v[name].type != "Integer"):
            raise SpecError(f"[analysis] transitions: the FMU{whose} has no Integer output "
                            f"{name!r} (\"\" counts the switches of the sticking output)")

    def resolve(self, d: Description, values: dict, force_samples=None) -> Resolved:
        """The run with the swept `values`; `force_samples` (one per communication point)
        replaces the scenario's release."""
        if self.coupled:
            return self._resolve_system(d, values)
        s, fixed = self._values_of(values)
        start = {n: x.start for n, x in d.variables.items()}

        def value(name):
            x = fixed.get(name, start.get(name))
            if x is None:
                raise SpecError(f"{name}: no value (the FMU gives no start value)")
            return x

        if s["friction_gap"] is not None:
            fixed["mu_k"] = value("mu_s") - s["friction_gap"]
        if s["slip_line"] is not None:
            slip = s["slip_line"]
        elif force_samples is None:
            slip = abs(value("driveTorque") + value("slopeTorque")) / (value("rb") * value("mu_s"))
        else:
            slip = None
        h, stop = s["step_size"], s["stop_time"]
        steps = round(stop / h)
        if force_samples is None:
            fm = slip + s["beta"] / 2.0 + s["force_offset"]
            force = (s["profile"], [fm, s["beta"], s["tau"], 0.0])
        else:
            force = ("samples", [float(x) for x in force_samples])
        variables = d.variables
        start_values = [(variables[n].vr, float(x)) for n, x in fixed.items()
                        if variables[n].causality == "parameter"]
        inputs = [(variables[n].vr, "constant", [float(x)]) for n, x in fixed.items()
                  if variables[n].causality == "input"]
        inputs.append((variables[s["force_input"]].vr, force[0], force[1]))
        steady = self.analysis["steady_from"]
        steady = STEADY_FRACTION * stop if steady is None else _number("steady_from", steady)
        return Resolved((start_values, inputs, 0.0, h, steps), stop, h, steady, force, slip)

    def _values_of(self, values: dict, prefix: str = "") -> tuple:
        """The scenario with the swept scenario keys of `values`, and the start values by
        name: the vehicle's preset (its names prefixed with `prefix`), then the parameter set,
        [parameters] and the other swept names."""
        s = dict(self.scenario)
        fixed = {prefix + n: x for n, x in PRESETS[values.get("vehicle", s["vehicle"])].items()}
        fixed.update(self.parameter_set)
        fixed.update({_owned(n, prefix): x for n, x in self.parameters.items()})
        for name, value in values.items():
            if name in SCENARIO_DEFAULTS:
                s[name] = value
            else:
                fixed[name] = value
        if values:
            self._check_scenario(s, "swept")
        return s, fixed

    def _resolve_system(self, d, values: dict) -> Resolved:
        """A run of the coupled system: (brake case, hydraulics case, coupling)."""
        s, fixed = self._values_of(values, f"{d.brake}.")
        variables = d.variables
        if s["friction_gap"] is not None:
            mu_s = f"{d.brake}.mu_s"
            fixed[f"{d.brake}.mu_k"] = fixed.get(mu_s, variables[mu_s].start) - s["friction_gap"]
        h, stop = s["step_size"], s["stop_time"]
        steps = round(stop / h)
        pedal = (s["profile"], [s["pedal_hold"], s["beta"], s["tau"], 0.0])
        cases = {}
        for component in (d.brake, d.hydraulics):
            own = {n.partition(".")[2]: float(x) for n, x in fixed.items()
                   if n.partition(".")[0] == component}
            v = d.parts[component].variables
            start_values = [(v[n].vr, x) for n, x in own.items() if v[n].causality == "parameter"]
            inputs = [(v[n].vr, "constant", [x]) for n, x in own.items()
                      if v[n].causality == "input"]
            if component == d.hydraulics:
                inputs.append((v[d.pedal_input].vr, pedal[0], pedal[1]))
            cases[component] = (start_values, inputs, 0.0, h, steps)
        coupling = (d.parts[d.hydraulics].variables[d.force_output].vr,
                    d.parts[d.brake].variables[d.force_input].vr, s["exchange"])
        steady = self.analysis["steady_from"]
        steady = STEADY_FRACTION * stop if steady is None else _number("steady_from", steady)
        return Resolved((cases[d.brake], cases[d.hydraulics], coupling), stop, h, steady, pedal,
                        None)

    def record(self, d: Description) -> dict:
        """Everything that decides the results, resolved: every scenario and analysis key
        (defaults included), the value of every Real parameter and input the runs start from
        (the FMU's start values under the preset, the parameter set and [parameters]), and the
        swept names with their values. Two specs with the same record give the same runs."""
        if self.coupled:
            fixed = self._values_of({}, f"{d.brake}.")[1]
            start = {f"{c}.{n}": fixed.get(f"{c}.{n}", v.start) for c in d.parts
                     for n, v in d.settable(c).items() if f"{c}.{n}" not in self.swept}
            scenario = dict(self.scenario)
        else:
            fixed = self._values_of({})[1]
            force = self.scenario["force_input"]
            start = {n: fixed.get(n, v.start) for n, v in d.variables.items()
                     if v.type == "Real" and v.causality in ("parameter", "input")
                     and n != force and n not in self.swept}
            scenario = {k: v for k, v in self.scenario.items()
                        if k not in PEDAL_KEYS or v != SCENARIO_DEFAULTS[k]}
        if self.samples is None:
            sweep = {name: values for name, values in self.axes}
        else:
            sweep = {"samples": self.samples, "seed": self.seed,
                     **{n: {"low": lo, "high": hi} for n, (lo, hi) in self.ranges.items()}}
        return {"scenario": scenario, "parameters": start,
                "analysis": dict(self.analysis), "sweep": sweep}

    def probe(self, d: Description) -> tuple:
        v = d.parts[d.brake].variables if self.coupled else d.variables

        def out(name):
            return (v[name].vr, v[name].type)

        a = self.analysis
        return (out(a["slip_velocity"]), out(a["sticking"]),
                out(a["transitions"]) if a["transitions"] else None)


SSV = "{http://ssp-standard.org/SSP1/SystemStructureParameterValues}"


def read_ssv(path: pathlib.Path) -> dict:
    """The Real, Integer and Boolean values of an SSP 1.0 parameter set (.ssv), by name."""
    import xml.etree.ElementTree as ET

    try:
        root = ET.parse(path).getroot()
    except FileNotFoundError:
        raise SpecError(f"{path}: no such parameter set file") from None
    except (ET.ParseError, OSError) as e:
        raise SpecError(f"{path}: not an SSV parameter set ({e})") from None
    if root.tag != SSV + "ParameterSet":
        raise SpecError(f"{path}: not an SSV parameter set (the root element is {root.tag}, "
                        "not ssv:ParameterSet)")
    values = {}
    for p in root.iter(SSV + "Parameter"):
        name = p.get("name")
        for kind in ("Real", "Integer", "Boolean"):
            v = p.find(SSV + kind)
            if v is None:
                continue
            text = v.get("value")
            try:
                values[name] = (float(text in ("true", "1")) if kind == "Boolean"
                                else float(text))
            except (TypeError, ValueError):
                raise SpecError(f"{path}: parameter {name}: {text!r} is not a number") from None
    if not values:
        raise SpecError(f"{path}: the parameter set holds no Real, Integer or Boolean value")
    return values


def _owned(name: str, prefix: str) -> str:
    """A name of [parameters] as the run sets it: a friction-curve point written without a
    component is the brake component's (`prefix`) in a coupled system."""
    return prefix + name if prefix and CURVE_NAME.fullmatch(name) else name


HYDRAULICS_KEYS = ("fmu", "force_output", "pedal_input")


def _hydraulics(data: dict, base) -> dict | None:
    """`hydraulics = "MyBrake.fmu"` or `{ fmu = .., force_output = .., pedal_input = .. }`."""
    value = data.get("hydraulics")
    if value is None:
        return None
    table = {"fmu": value} if isinstance(value, str) else value
    if not isinstance(table, dict) or "fmu" not in table or set(table) - set(HYDRAULICS_KEYS):
        raise SpecError("hydraulics: give the hydraulic FMU's path, or { fmu = .., "
                        "force_output = .., pedal_input = .. } (the last two optional)")
    for key, x in table.items():
        if not isinstance(x, str):
            raise SpecError(f"hydraulics.{key}: expected a string, got {x!r}")
    return {"fmu": _path(table, "fmu", base),
            "force_output": table.get("force_output", "brakeNormalForce"),
            "pedal_input": table.get("pedal_input")}


def _path(data: dict, key: str, base) -> pathlib.Path | None:
    """A file named by the spec, relative to the spec's folder."""
    value = data.get(key)
    if value is None:
        return None
    if not isinstance(value, str):
        raise SpecError(f"{key}: expected a file path, got {value!r}")
    path = pathlib.Path(value)
    return pathlib.Path(base) / path if base is not None and not path.is_absolute() else path


def _table(data: dict, name: str, defaults: dict) -> dict:
    """[name] of the spec over its defaults; unknown keys are refused."""
    table = dict(defaults)
    for key, value in data.get(name, {}).items():
        if key not in defaults:
            raise SpecError(f"[{name}] {key}: unknown; known: {', '.join(defaults)}")
        table[key] = value
    return table


def _axis(where: str, name: str, value) -> list:
    if name == "vehicle":
        if not isinstance(value, list) or not value:
            raise SpecError(f"{where}: give a non-empty list of {', '.join(PRESETS)}")
        for x in value:
            if x not in PRESETS:
                raise SpecError(f"{where}: {x!r}; known: {', '.join(PRESETS)}")
        return list(value)
    if isinstance(value, list):
        if not value:
            raise SpecError(f"{where}: empty list")
        return [_number(f"{where}[{i}]", x) for i, x in enumerate(value)]
    if isinstance(value, dict):
        if set(value) != {"start", "stop", "num"}:
            raise SpecError(f"{where}: a range is {{ start = .., stop = .., num = .. }}")
        a, b = _number(f"{where}.start", value["start"]), _number(f"{where}.stop", value["stop"])
        num = value["num"]
        if isinstance(num, bool) or not isinstance(num, int) or num < 1:
            raise SpecError(f"{where}: empty range (num = {num!r}; need an integer >= 1)")
        if num > 1 and a == b:
            raise SpecError(f"{where}: empty range (start = stop = {a:g} with num = {num})")
        return [float(x) for x in np.linspace(a, b, num)]
    return [_number(where, value)]
