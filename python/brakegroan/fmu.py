"""An FMU file: its bytes, their digest, the modelDescription.xml variables, and a per-process
unzipped copy for loading its binary."""
from __future__ import annotations

import atexit
import dataclasses
import hashlib
import io
import os
import pathlib
import shutil
import tempfile
import threading
import xml.etree.ElementTree as ET
import zipfile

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
    unit: str | None = None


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
    """$BRAKEGROAN_FMU, else the BrakeGroan FMU this installation carries (brakegroan.resources:
    the wheel's, or in a checkout the one `cargo run --release -p packaging` writes)."""
    from .resources import fmu_folder

    env = os.environ.get("BRAKEGROAN_FMU")
    return pathlib.Path(env) if env else fmu_folder() / "BrakeGroan.fmu"


def parse_description(xml: bytes) -> Description:
    try:
        root = ET.fromstring(xml)
    except ET.ParseError as e:
        raise FmuError(f"modelDescription.xml: {e}") from None
    cs = root.find("CoSimulation")
    if root.tag != "fmiModelDescription" or root.get("fmiVersion") != "2.0" or cs is None:
        raise FmuError("not an FMI 2.0 Co-Simulation FMU (modelDescription.xml)")
    declared_units = {t.get("name"): t[0].get("unit") for t in root.iter("SimpleType")
                      if len(t) and t[0].tag == "Real"}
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
                     kind.tag, start_value,
                     kind.get("unit") or declared_units.get(kind.get("declaredType")))
        variables[v.name] = v
    return Description(root.get("guid"), cs.get("modelIdentifier"), variables)


def read_with(path, missing: str, parse):
    """`parse` of the file's bytes; a missing file is refused with `missing`, and a refusal of
    `parse` is prefixed with the path."""
    path = pathlib.Path(path)
    if not path.is_file():
        raise FmuError(f"{path}: {missing}")
    try:
        return parse(path.read_bytes())
    except FmuError as e:
        raise FmuError(f"{path}: {e}") from None


@dataclasses.dataclass(frozen=True)
class Fmu:
    """The FMU's bytes (what travels to Dask workers) and its model description."""
    data: bytes
    digest: str
    description: Description

    @staticmethod
    def read(path) -> "Fmu":
        return read_with(path, "no such FMU (build it with `cargo run --release -p packaging`)",
                         Fmu.from_bytes)

    @staticmethod
    def from_bytes(data: bytes) -> "Fmu":
        """Refuses, before any run, what cannot be an FMI 2.0 Co-Simulation FMU for this
        platform: no zip archive, no modelDescription.xml, no binary."""
        try:
            with zipfile.ZipFile(io.BytesIO(data)) as z:
                xml = z.read("modelDescription.xml")
                names = set(z.namelist())
        except zipfile.BadZipFile:
            raise FmuError("not an FMU (not a zip archive)") from None
        except KeyError:
            raise FmuError("not an FMU (no modelDescription.xml in the archive)") from None
        d = parse_description(xml)
        binary = f"binaries/{PLATFORM}/{d.model_identifier}.so"
        if binary not in names:
            raise FmuError(f"the FMU has no {binary} (no binary for this platform, {PLATFORM}; "
                           "it holds " + (", ".join(sorted(n for n in names if n.startswith(
                               "binaries/") and not n.endswith("/"))) or "no binaries") + ")")
        return Fmu(data, hashlib.sha256(data).hexdigest(), d)

    def extract(self, folder: pathlib.Path) -> None:
        with zipfile.ZipFile(io.BytesIO(self.data)) as z:
            z.extractall(folder)


_UNZIPPED: dict = {}
_LOCK = threading.Lock()


@atexit.register
def _remove_unzipped() -> None:
    for folder in _UNZIPPED.values():
        shutil.rmtree(folder, ignore_errors=True)


def unzipped(fmu) -> pathlib.Path:
    """This process's unzipped copy of the FMU, or of a system's FMUs (made once per digest)."""
    with _LOCK:
        if fmu.digest not in _UNZIPPED:
            folder = pathlib.Path(tempfile.mkdtemp(prefix=f"brakegroan-{fmu.digest[:12]}-"))
            fmu.extract(folder)
            _UNZIPPED[fmu.digest] = folder
        return _UNZIPPED[fmu.digest]


def binary_in(folder: pathlib.Path, d: Description) -> pathlib.Path:
    """The FMU's shared library in its unzipped folder (read from disk at every load)."""
    so = pathlib.Path(folder) / "binaries" / PLATFORM / f"{d.model_identifier}.so"
    if not so.is_file():
        raise FmuError(f"{so}: no such file (the FMU's binary)")
    return so
