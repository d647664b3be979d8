"""An FMU file: its bytes, their digest, the modelDescription.xml variables, and a per-process
unzipped copy for loading its binary."""
from __future__ import annotations

import dataclasses
import hashlib
import io
import os
import pathlib
import tempfile
import threading
import xml.etree.ElementTree as ET
import zipfile

ROOT = pathlib.Path(__file__).resolve().parents[2]
PLATFORM = "linux64"


class FmuError(ValueError):
    """The FMU cannot be used: missing file, no Co-Simulation, unknown variable, ..."""


@dataclasses.dataclass(frozen=True)
class Variable:
    name: str
    vr: int
    causality: str
    variability: str
    type: str            # Real, Integer, Boolean, String, Enumeration
    start: float | None


@dataclasses.dataclass(frozen=True)
class Description:
    guid: str
    model_identifier: str
    variables: dict

    def outputs(self, types=("Real", "Integer", "Boolean")) -> list:
        return [v for v in self.variables.values() if v.causality == "output" and v.type in types]

    def real_inputs(self) -> list:
        return [v for v in self.variables.values() if v.causality == "input" and v.type == "Real"]


def default_fmu() -> pathlib.Path:
    """BRAKEGROAN_FMU, else the FMU that `cargo run --release -p packaging` writes."""
    env = os.environ.get("BRAKEGROAN_FMU")
    return pathlib.Path(env) if env else ROOT / "target" / "fmu" / "BrakeGroan.fmu"


def parse_description(xml: bytes) -> Description:
    try:
        root = ET.fromstring(xml)
    except ET.ParseError as e:
        raise FmuError(f"modelDescription.xml: {e}") from None
    cs = root.find("CoSimulation")
    if root.tag != "fmiModelDescription" or root.get("fmiVersion") != "2.0" or cs is None:
        raise FmuError("not an FMI 2.0 Co-Simulation FMU (modelDescription.xml)")
    variables = {}
    for sv in root.iter("ScalarVariable"):
        kind = next((c for c in sv if c.tag in ("Real", "Integer", "Boolean", "String",
                                                  "Enumeration")), None)
        if kind is None:
            continue
        start = kind.get("start")
        try:
            start_value = float(start) if start is not None and kind.tag != "Boolean" else (
                float(start in ("true", "1")) if start is not None else None)
        except ValueError:
            start_value = None
        v = Variable(sv.get("name"), int(sv.get("valueReference")),
                     sv.get("causality", "local"), sv.get("variability", "continuous"),
                     kind.tag, start_value)
        variables[v.name] = v
    return Description(root.get("guid"), cs.get("modelIdentifier"), variables)


@dataclasses.dataclass(frozen=True)
class Fmu:
    """The FMU's bytes (what travels to Dask workers) and its model description."""
    data: bytes
    digest: str
    description: Description

    @staticmethod
    def read(path) -> "Fmu":
        path = pathlib.Path(path)
        if not path.is_file():
            raise FmuError(f"{path}: no such FMU (build it with `cargo run --release -p packaging`)")
        return Fmu.from_bytes(path.read_bytes())

    @staticmethod
    def from_bytes(data: bytes) -> "Fmu":
        try:
            with zipfile.ZipFile(io.BytesIO(data)) as z:
                xml = z.read("modelDescription.xml")
        except (zipfile.BadZipFile, KeyError) as e:
            raise FmuError(f"not an FMU: {e}") from None
        return Fmu(data, hashlib.sha256(data).hexdigest(), parse_description(xml))


_UNZIPPED: dict = {}
_LOCK = threading.Lock()


def unzipped(fmu: Fmu) -> pathlib.Path:
    """This process's unzipped copy of the FMU (made once per digest)."""
    with _LOCK:
        if fmu.digest not in _UNZIPPED:
            folder = pathlib.Path(tempfile.mkdtemp(prefix=f"brakegroan-{fmu.digest[:12]}-"))
            with zipfile.ZipFile(io.BytesIO(fmu.data)) as z:
                z.extractall(folder)
            _UNZIPPED[fmu.digest] = folder
        return _UNZIPPED[fmu.digest]


def library_path(fmu: Fmu) -> pathlib.Path:
    folder = unzipped(fmu)
    so = folder / "binaries" / PLATFORM / f"{fmu.description.model_identifier}.so"
    if not so.is_file():
        raise FmuError(f"the FMU has no binaries/{PLATFORM}/{so.name}")
    return so
