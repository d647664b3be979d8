"""The snippets of docs/coupling.md's "Coupled groan maps" section run: the spec as written,
the sweep of examples/coupled-release.toml and the map script on smaller grids (the first and
last value of each swept name), and the benchmark command for one round; the committed tables
have the rows the script writes."""
import json
import os
import pathlib
import re
import shlex
import shutil
import subprocess
import sys

import pyarrow.parquet as pq

from test_readme_groan_maps import smaller

ROOT = pathlib.Path(__file__).resolve().parents[2]
SECTION = re.search(r"^## Coupled groan maps.*?\n(.*?)(?=^## |\Z)",
                    (ROOT / "docs" / "coupling.md").read_text(), re.S | re.M).group(1)
COMMANDS = [line.split("  #")[0].strip()
            for block in re.findall(r"```sh\n(.*?)```", SECTION, re.S)
            for line in block.splitlines() if line.strip()]
VENV = pathlib.Path(sys.executable).parent


def test_the_section_has_its_commands():
    assert [shlex.split(c)[:2] for c in COMMANDS] == [
        [".venv/bin/brakegroan", "sweep"], [".venv/bin/brakegroan", "run"],
        [".venv/bin/python", "benches/coupled.py"],
        [".venv/bin/python", "scripts/coupling/release_maps.py"]]


def env(fmu_path):
    return {**os.environ, "BRAKEGROAN_FMU": fmu_path}


def test_the_spec_runs_as_written(tmp_path, fmu_path):
    spec = tmp_path / "spec.toml"
    spec.write_text(re.search(r"```toml\n(.*?)```", SECTION, re.S).group(1))
    shutil.copy(pathlib.Path(fmu_path).with_name("BrakeSystem.ssp"), tmp_path)
    done = subprocess.run([str(VENV / "brakegroan"), "sweep", str(spec), "--out", "out",
                           "--serial", "--no-progress"], cwd=tmp_path, capture_output=True,
                          text=True, env=env(fmu_path))
    assert done.returncode == 0, done.stderr
    rows = pq.read_table(tmp_path / "out" / "runs.parquet").to_pylist()
    assert [(r["HydraulicBrake.lineDiameter"], r["BrakeGroan.mu_s"]) for r in rows] == [
        (0.002, 0.55), (0.002, 0.6), (0.003, 0.55), (0.003, 0.6)]
    assert all(r["error"] is None for r in rows)
    assert (tmp_path / "out" / "heatmap-HydraulicBrake.lineDiameter-BrakeGroan.mu_s.png").is_file()


def test_the_sweep_command_runs_on_a_smaller_grid(tmp_path, fmu_path):
    argv = shlex.split(COMMANDS[0])
    spec, runs = smaller(ROOT / argv[2], tmp_path / "spec.toml")
    out = tmp_path / "out"
    done = subprocess.run([str(VENV / "brakegroan"), "sweep", str(spec), "--out", str(out),
                           "--serial", "--no-progress"], capture_output=True, text=True,
                          env=env(fmu_path))
    assert done.returncode == 0, done.stderr
    rows = pq.read_table(out / "runs.parquet").to_pylist()
    assert len(rows) == runs == 8
    assert {r["vehicle"] for r in rows} == {"AT", "MT"}
    assert (out / "heatmap-beta-tau.png").is_file()


def test_the_run_command_writes_the_coupled_time_series(tmp_path, fmu_path):
    argv = shlex.split(COMMANDS[1])
    argv[0] = str(VENV / "brakegroan")
    argv[argv.index("--out") + 1] = str(tmp_path / "one")
    done = subprocess.run(argv + ["--no-figures"], cwd=ROOT, capture_output=True, text=True,
                          env=env(fmu_path), timeout=300)
    assert done.returncode == 0, done.stderr
    header = (tmp_path / "one" / "timeseries.csv").read_text().splitlines()[0].split(",")
    assert {"brakeNormalForce [N]", "HydraulicBrake.pedalForce [N]", "slipVelocity [rad/s]"} \
        <= set(header), header
    assert "\nsustained groan: first slip" in done.stdout, done.stdout


def test_the_benchmark_command_runs_one_round(fmu_path):
    argv = shlex.split(COMMANDS[2])
    assert argv[2:] == ["--rounds", "7", "--runs", "20", "--libcosim-runs", "3"]
    done = subprocess.run([sys.executable, str(ROOT / argv[1]), "--rounds", "1", "--runs", "1",
                           "--libcosim-runs", "1", "--json", "--system",
                           str(pathlib.Path(fmu_path).with_name("BrakeSystem.ssp"))],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    result = json.loads(done.stdout)
    assert result["steps"] == 8000 and result["switches"] > 0


def test_the_map_script_writes_the_documented_tables(tmp_path, fmu_path):
    specs = [smaller(ROOT / "examples" / name, tmp_path / name)[0]
             for name in ("coupled-release.toml", "release-AT.toml", "release-MT.toml")]
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "coupling" /
                                               "release_maps.py"),
                           "--out", str(tmp_path / "out"), "--coupled", str(specs[0]),
                           "--force", str(specs[1]), str(specs[2])],
                          capture_output=True, text=True, timeout=600, env=env(fmu_path))
    assert done.returncode == 0, done.stderr
    written = (tmp_path / "out" / "release-maps.md").read_text()
    documented = SECTION.split("<!-- release maps: begin")[1].split("<!-- release maps: end")[0]

    def shape(text):
        """The tables' header rows and first two cells of every row."""
        return [tuple(line.split("|")[1:3]) for line in text.splitlines()
                if line.startswith("|") and not line.startswith("|---")]

    # The small grid has the documented rows: every vehicle and drive, and (for the coupled
    # map) the first and last release time.
    first_table = lambda text: text.split("\n\n")[1]  # noqa: E731
    assert shape(first_table(written)) == shape(first_table(documented.split("\n", 1)[1]))
    taus = [line for line in shape(documented) if line[1].strip() in ("0.01", "0.8")]
    assert [line for line in shape(written) if line[1].strip() in ("0.01", "0.8")] == taus
    assert (tmp_path / "out" / "coupled-release" / "heatmap-beta-tau.png").is_file()
    # And the runs of the small grid are in the documented classes.
    bands = {(line.split("|")[1].strip(), line.split("|")[2].strip()): line.split("|")[3]
             for line in documented.splitlines() if re.match(r"\| (AT|MT) \| [0-9.]+ \|", line)}
    rows = pq.read_table(tmp_path / "out" / "coupled-release" / "runs.parquet").to_pylist()
    assert len(rows) == 8
    for r in rows:
        assert class_in(bands[(r["vehicle"], f"{r['tau']:.4g}")], r["beta"]) == r["class"], r


def class_in(bands: str, beta: float) -> str:
    """The class a documented band list (`1-3 holds; 3.5-5 sustained groan`) gives beta."""
    for part in bands.strip().split("; "):
        span, name = part.split(" ", 1)
        low, _, high = span.partition("-")
        if float(low) <= beta <= float(high or low):
            return name
    raise AssertionError(f"{beta} in no band of {bands}")
