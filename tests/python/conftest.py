"""Shared fixtures: the packaged FMU (built on demand) and the independent reference."""
import os
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))


def build_fmu() -> pathlib.Path:
    out = subprocess.run(
        ["cargo", "run", "--quiet", "--release", "-p", "packaging"],
        cwd=ROOT, check=True, capture_output=True, text=True,
    ).stdout.strip().splitlines()[-1]
    return pathlib.Path(out)


@pytest.fixture(scope="session")
def fmu_path() -> str:
    """Path of BrakeGroan.fmu: $BRAKEGROAN_FMU (scripts/test.sh packs it first) or a fresh build."""
    given = os.environ.get("BRAKEGROAN_FMU")
    path = pathlib.Path(given) if given else build_fmu()
    assert path.is_file(), path
    return str(path)
