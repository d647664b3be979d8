"""The `brakegroan system` commands of the README's coupling section and of docs/coupling.md run
as written, on a hydraulic FMU that is not ours (LagBrake, compiled here, saved under the name
the docs use), and print what they say; the masters table for LagBrake in docs/coupling.md is
what scripts/coupling/masters.py prints for that system; the section's coupled sweep runs as
written and gives the classes its text states."""
import os
import pathlib
import re
import shlex
import subprocess
import sys
import zipfile

import pyarrow.parquet as pq
import pytest
from fmpy.ssp.ssd import read_ssd

import lag_brake

ROOT = pathlib.Path(__file__).resolve().parents[2]
README = (ROOT / "README.md").read_text()
COUPLING = (ROOT / "docs" / "coupling.md").read_text()
SECTION = re.search(r"^## Coupling BrakeGroan with your own hydraulic model\n(.*?)(?=^## |\Z)",
                    README, re.S | re.M).group(1)
VENV_TOOL = ".venv/bin/brakegroan"


def system_commands(text):
    """(command, the text it prints or None) for each `brakegroan system` line in sh blocks."""
    found = []
    for m in re.finditer(r"```sh\n(.*?)```(?:\s*\n\s*prints\s*\n\s*```text\n(.*?)```)?", text, re.S):
        for line in m.group(1).splitlines():
            if line.startswith(f"{VENV_TOOL} system "):
                found.append((line, m.group(2)))
    return found


@pytest.mark.parametrize("text", [SECTION, COUPLING], ids=["README", "docs-coupling"])
def test_the_system_command_runs_as_written(text, fmu_path, tmp_path):
    commands = system_commands(text)
    assert commands
    for command, printed in commands:
        words = shlex.split(command)
        hydraulics = words[words.index("--hydraulics") + 1]
        out = words[words.index("--out") + 1]
        lag_brake.build(tmp_path / "build", name=hydraulics)
        (tmp_path / hydraulics).write_bytes((tmp_path / "build" / hydraulics).read_bytes())
        words[0] = str(pathlib.Path(sys.executable).parent / "brakegroan")
        done = subprocess.run(words, cwd=tmp_path, capture_output=True, text=True, timeout=120,
                              env={**os.environ, "BRAKEGROAN_FMU": fmu_path})
        assert done.returncode == 0, done.stderr
        if printed is not None:
            assert done.stdout == printed
        system = read_ssd(str(tmp_path / out)).system
        assert {e.name for e in system.elements} == {"LagBrake", "BrakeGroan"}
        assert zipfile.ZipFile(tmp_path / out).read("resources/LagBrake.fmu") == \
            (tmp_path / hydraulics).read_bytes()


def test_the_masters_table_for_lagbrake_is_what_the_script_prints(fmu_path, tmp_path):
    fmu = lag_brake.build(tmp_path)
    ssp = tmp_path / "LagSystem.ssp"
    subprocess.run([str(pathlib.Path(sys.executable).parent / "brakegroan"), "system",
                    "--hydraulics", str(fmu), "--force-output", "padForce", "--pedal-input",
                    "pedal_N", "--out", str(ssp)], check=True, timeout=120,
                   env={**os.environ, "BRAKEGROAN_FMU": fmu_path})
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "coupling" / "masters.py"), str(ssp)],
                          check=True, capture_output=True, text=True, timeout=900)
    rows = [line for line in done.stdout.splitlines() if re.match(r"\| \d", line)]
    documented = COUPLING.split("A system the command built around LagBrake")[1].split("\n\n")[1]
    assert rows == [line for line in documented.splitlines() if re.match(r"\| \d", line)]


def test_the_coupled_sweep_runs_as_written_and_gives_what_the_text_says(fmu_path, tmp_path):
    spec = re.search(r"```toml\n(.*?)```", SECTION, re.S).group(1)
    name = re.match(r"# (\S+):", spec).group(1)
    (tmp_path / name).write_text(spec)
    command = next(line for block in re.findall(r"```sh\n(.*?)```", SECTION, re.S)
                   for line in block.splitlines() if " sweep " in line)
    words = shlex.split(command)
    assert words[:3] == [VENV_TOOL, "sweep", name]
    words[0] = str(pathlib.Path(sys.executable).parent / "brakegroan")
    done = subprocess.run(words + ["--serial", "--no-progress"], cwd=tmp_path,
                          capture_output=True, text=True, timeout=300,
                          env={**os.environ, "BRAKEGROAN_FMU": fmu_path})
    assert done.returncode == 0, done.stderr
    out = tmp_path / words[words.index("--out") + 1]
    classes = {(r["beta"], r["HydraulicBrake.boosterGain"]): r["class"]
               for r in pq.read_table(out / "runs.parquet").to_pylist()}
    assert len(classes) == 9
    assert (classes[(3.0, 5.0)], classes[(3.0, 4.0)]) == ("holds", "sustained groan")
    assert (classes[(6.0, 5.0)], classes[(6.0, 6.0)]) == ("transient groan", "sustained groan")
