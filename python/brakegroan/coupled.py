"""A coupled system for `[scenario] input = "pedal"`: an SSP archive (BrakeSystem.ssp, or one
`brakegroan system` built) whose hydraulic component's pad-force output feeds BrakeGroan's
`brakeNormalForce`. Read from its SystemStructure.ssd: the two components, the force
connection and the component input the system's `pedalForce` drives. The native engine runs
both FMUs in one process and exchanges the force at every communication point
(groan_runner::Coupled)."""
from __future__ import annotations

import dataclasses
import hashlib
import io
import pathlib
import xml.etree.ElementTree as ET
import zipfile

from .fmu import Fmu, FmuError, binary_in, read_with

SSD = "{http://ssp-standard.org/SSP1/SystemStructureDescription}"
PAD_FORCE = "brakeNormalForce"      # BrakeGroan's input the hydraulics feed
PEDAL = "pedalForce"                # the system input of the pedal
# How the force is exchanged: libcosim's order by default (docs/coupling.md).
EXCHANGES = ("jacobi", "gauss-seidel")


@dataclasses.dataclass(frozen=True)
class SystemDescription:
    """The two components of the system and how they are connected. `variables` holds every
    variable of both as `Component.name` (units for the maps)."""
    brake: str                  # component names
    hydraulics: str
    parts: dict                 # component name: Description
    force_output: str           # the hydraulics' output connected to the brake's force input
    force_input: str
    pedal_input: str            # the hydraulics' input the system's pedalForce drives

    @property
    def variables(self) -> dict:
        return {f"{c}.{n}": v for c, d in self.parts.items() for n, v in d.variables.items()}

    @property
    def guid(self) -> str:
        return "+".join(self.parts[c].guid for c in (self.brake, self.hydraulics))

    @property
    def model_identifier(self) -> str:
        return "+".join(self.parts[c].model_identifier for c in (self.brake, self.hydraulics))

    def settable(self, component: str) -> dict:
        """The component's Real parameters and inputs a spec may give, by name (the coupled
        force input and the pedal input are driven by the system)."""
        driven = {self.brake: self.force_input, self.hydraulics: self.pedal_input}[component]
        return {n: v for n, v in self.parts[component].variables.items()
                if v.type == "Real" and v.causality in ("parameter", "input") and n != driven}


@dataclasses.dataclass(frozen=True)
class System:
    """The archive's bytes (what travels to Dask workers), their digest, the description, and
    the component FMUs."""
    data: bytes
    digest: str
    description: SystemDescription
    fmus: dict                  # component name: Fmu

    @staticmethod
    def read(path) -> "System":
        return read_with(path, "no such system (an SSP archive: the shipped BrakeSystem.ssp, or "
                         "one `brakegroan system --hydraulics FMU --out X.ssp` writes)",
                         System.from_bytes)

    @staticmethod
    def from_bytes(data: bytes) -> "System":
        try:
            archive = zipfile.ZipFile(io.BytesIO(data))
        except zipfile.BadZipFile:
            raise FmuError("not an SSP archive (not a zip archive)") from None
        with archive:
            try:
                root = ET.fromstring(archive.read("SystemStructure.ssd"))
            except KeyError:
                raise FmuError("not an SSP archive (no SystemStructure.ssd)") from None
            except ET.ParseError as e:
                raise FmuError(f"SystemStructure.ssd: {e}") from None
            system = root.find(SSD + "System")
            components = {} if system is None else {
                c.get("name"): c.get("source") for c in system.iter(SSD + "Component")}
            connections = [] if system is None else [
                (c.get("startElement", ""), c.get("startConnector"), c.get("endElement", ""),
                 c.get("endConnector")) for c in system.iter(SSD + "Connection")]
            force = [(a, b, c, d) for a, b, c, d in connections
                     if a in components and c in components and d == PAD_FORCE]
            if len(components) != 2 or len(force) != 1:
                raise FmuError(f"SystemStructure.ssd: expected two components, one of them fed "
                               f"its {PAD_FORCE} by the other (as `brakegroan system` writes); "
                               f"it has components {', '.join(components) or 'none'} and "
                               f"{len(force)} such connection(s)")
            hydraulics, force_output, brake, force_input = force[0]
            pedal = [d for a, b, c, d in connections if a == "" and b == PEDAL and c == hydraulics]
            if len(pedal) != 1:
                raise FmuError(f"SystemStructure.ssd: no system input {PEDAL} connected to "
                               f"{hydraulics}")
            fmus = {}
            for name in (brake, hydraulics):
                source = components[name] or ""
                try:
                    fmus[name] = Fmu.from_bytes(archive.read(source))
                except KeyError:
                    raise FmuError(f"component {name}: its source {source!r} is not in the "
                                   "archive") from None
                except FmuError as e:
                    raise FmuError(f"component {name} ({source}): {e}") from None
        parts = {n: f.description for n, f in fmus.items()}
        for name, var, causality in ((hydraulics, force_output, "output"),
                                     (brake, force_input, "input"),
                                     (hydraulics, pedal[0], "input")):
            v = parts[name].variables.get(var)
            if v is None or v.type != "Real" or v.causality != causality:
                raise FmuError(f"component {name} has no Real {causality} {var!r}")
        d = SystemDescription(brake, hydraulics, parts, force_output, force_input, pedal[0])
        return System(data, hashlib.sha256(data).hexdigest(), d, fmus)

    def extract(self, folder: pathlib.Path) -> None:
        """Each component's FMU unzipped into folder/<component>/."""
        for name, fmu in self.fmus.items():
            fmu.extract(pathlib.Path(folder) / name)


def component_variable(d: SystemDescription, name: str, where: str) -> tuple:
    """`Component.name` split into (component, Variable) of a settable variable; anything else
    is refused naming the component and listing what it has."""
    from .spec import SpecError

    component, dot, var = name.partition(".")
    if not dot or component not in d.parts:
        owners = [c for c in d.parts if name in d.settable(c)]
        hint = (" (give Component.name" + (f": {', '.join(f'{c}.{name}' for c in owners)}"
                                           if owners else "") + ")") if not dot else ""
        raise SpecError(f"{where} {name}: the system has no component {component!r}{hint}; "
                        f"its components: {', '.join(d.parts)}")
    settable = d.settable(component)
    if var not in settable:
        v = d.parts[component].variables.get(var)
        hint = "" if v is None else f" (it is a {v.causality} {v.type})"
        raise SpecError(f"{where} {name}: component {component} has no Real parameter or input "
                        f"{var!r}{hint}; it has {', '.join(settable)}")
    return component, settable[var]


class CoupledNativeEngine:
    """groan_runner::Coupled through the extension: both binaries loaded once per process."""

    def __init__(self, description: SystemDescription, folder: pathlib.Path):
        from . import _native

        def part(name):
            sub = pathlib.Path(folder) / name
            d = description.parts[name]
            return (str(binary_in(sub, d)), d.guid, sub.joinpath("resources").as_uri(), name)

        self.runner = _native.SystemRunner(part(description.brake), part(description.hydraulics))

    def check(self, cases: list) -> list:
        return self.runner.check(cases)

    def run(self, cases: list, probe: tuple, record=()) -> list:
        return self.runner.run(cases, probe, list(record))


def is_system(description) -> bool:
    return isinstance(description, SystemDescription)

