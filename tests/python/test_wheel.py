"""The wheel as a user gets it: installed with pip into a fresh venv that has no path of the
checkout on sys.path and no cargo on PATH, used from a folder of its own. Every Python process
of that venv (the commands, their child runners, the Dask scheduler and worker) records any file
of the checkout it opens, lists or runs; none may.

The wheel is scripts/wheel.sh's: $BRAKEGROAN_WHEEL (scripts/test.sh builds it first), else it
is built here."""
import json
import os
import pathlib
import re
import shutil
import subprocess
import sys
import time
import tomllib
import zipfile

import pyarrow.parquet as pq
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
VERSION = tomllib.loads((ROOT / "Cargo.toml").read_text())["workspace"]["package"]["version"]
WHEEL_NAME = re.compile(rf"brakegroan-{re.escape(VERSION)}-cp311-abi3-"
                        r"manylinux2014_x86_64\.manylinux_2_17_x86_64\.whl")

# Put into the venv's site-packages: a .pth line starting with "import" runs at the start of
# every Python process of the venv, so the hook sees the children and the Dask processes too.
AUDIT = r'''
import os
import sys

_checkout = os.environ.get("BRAKEGROAN_TEST_CHECKOUT")
_log = os.environ.get("BRAKEGROAN_TEST_OPENED")
_EVENTS = {"open", "os.listdir", "os.scandir", "os.chdir", "ctypes.dlopen", "subprocess.Popen",
           "os.exec", "os.posix_spawn", "shutil.copyfile", "glob.glob"}


def _paths(args):
    for a in args:
        for b in (a if isinstance(a, (list, tuple)) else [a]):
            if isinstance(b, (str, bytes, os.PathLike)):
                yield b


if _checkout and _log:
    _root = os.path.realpath(_checkout) + os.sep
    _busy = []

    def _hook(event, args):
        if _busy or event not in _EVENTS:
            return
        _busy.append(1)
        try:
            for p in _paths(args):
                full = os.path.realpath(os.fsdecode(p))
                if (full + os.sep).startswith(_root):
                    with open(_log, "a") as f:
                        f.write(f"{os.getpid()} {sys.argv[:2]} {event} {full}\n")
        except Exception:
            pass
        finally:
            _busy.clear()

    sys.addaudithook(_hook)
'''


@pytest.fixture(scope="module")
def wheel() -> pathlib.Path:
    given = os.environ.get("BRAKEGROAN_WHEEL")
    if given:
        path = pathlib.Path(given)
    else:
        built = subprocess.run([str(ROOT / "scripts" / "wheel.sh")], cwd=ROOT, check=True,
                               capture_output=True, text=True, timeout=1800)
        path = pathlib.Path(built.stdout.strip().splitlines()[-1])
    assert path.is_file(), path
    return path


def _clean_env(venv: pathlib.Path) -> dict:
    """The environment of a user's shell with the venv first: no PYTHONPATH, no project
    variables, no Rust toolchain on PATH."""
    env = {k: v for k, v in os.environ.items()
           if k not in ("PYTHONPATH", "VIRTUAL_ENV", "PYTHONHOME", "BRAKEGROAN_FMU",
                        "HYDRAULICBRAKE_FMU", "CARGO", "RUSTUP_TOOLCHAIN", "CARGO_TARGET_DIR")}
    env["PATH"] = os.pathsep.join([str(venv / "bin"), "/usr/bin", "/bin"])
    env["MPLBACKEND"] = "Agg"
    assert shutil.which("cargo", path=env["PATH"]) is None, env["PATH"]
    return env


@pytest.fixture(scope="module")
def installed(wheel, tmp_path_factory):
    """(venv, environment for its commands, the log the audit hook writes)."""
    base = tmp_path_factory.mktemp("wheel-user")
    venv = base / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True, timeout=300)
    env = _clean_env(venv)
    done = subprocess.run([str(venv / "bin" / "python"), "-m", "pip", "install", "-q",
                           "--disable-pip-version-check", str(wheel)], env=env, cwd=base,
                          capture_output=True, text=True, timeout=1200)
    assert done.returncode == 0, done.stderr
    site = subprocess.run([str(venv / "bin" / "python"), "-c",
                           "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                          env=env, capture_output=True, text=True, check=True).stdout.strip()
    (pathlib.Path(site) / "_checkout_audit.py").write_text(AUDIT)
    (pathlib.Path(site) / "_checkout_audit.pth").write_text("import _checkout_audit\n")
    log = base / "opened.log"
    env.update(BRAKEGROAN_TEST_CHECKOUT=str(ROOT), BRAKEGROAN_TEST_OPENED=str(log))
    work = base / "work"
    work.mkdir()
    yield venv, env, log, work
    opened = log.read_text() if log.exists() else ""
    assert opened == "", f"the installed package opened files of the checkout:\n{opened}"


def run(installed, *argv, timeout=600):
    """Runs a command of the venv in the work folder; its output. No file of the checkout may
    have been opened by then."""
    venv, env, log, work = installed
    done = subprocess.run([str(venv / "bin" / argv[0]), *argv[1:]], cwd=work, env=env,
                          capture_output=True, text=True, timeout=timeout)
    assert done.returncode == 0, (argv, done.stdout, done.stderr)
    assert not log.exists(), log.read_text()
    return done.stdout


def test_the_wheel_is_named_for_manylinux2014_and_the_workspace_version(wheel):
    assert WHEEL_NAME.fullmatch(wheel.name), wheel.name
    auditwheel = pathlib.Path(sys.executable).parent / "auditwheel"
    shown = subprocess.run([str(auditwheel), "show", str(wheel)], capture_output=True,
                           text=True, timeout=300)
    assert shown.returncode == 0, shown.stderr
    assert '"manylinux_2_17_x86_64"' in " ".join(shown.stdout.split()), shown.stdout


def test_the_wheel_carries_the_fmus_the_ssp_and_the_examples(wheel):
    with zipfile.ZipFile(wheel) as z:
        names = set(z.namelist())
    carried = {n.removeprefix("brakegroan/data/") for n in names
               if n.startswith("brakegroan/data/")}
    examples = {f"examples/{p.name}" for p in (ROOT / "examples").glob("*.toml")}
    assert carried == {"fmu/BrakeGroan.fmu", "fmu/HydraulicBrake.fmu", "fmu/BrakeSystem.ssp",
                       "fmu/fmi3/BrakeGroan.fmu", "fmu/fmi3/HydraulicBrake.fmu"} | examples
    assert not [n for n in names if n.endswith(".so") and "_native" not in n], names


def test_version_is_one_number(installed):
    assert run(installed, "brakegroan", "--version").strip() == f"brakegroan {VERSION}"
    out = run(installed, "brakegroan", "fmu", "--out", "fmus")
    written = [installed[3] / line for line in out.split()]
    assert {p.relative_to(installed[3] / "fmus").as_posix() for p in written} == {
        "BrakeGroan.fmu", "HydraulicBrake.fmu", "BrakeSystem.ssp", "fmi3/BrakeGroan.fmu",
        "fmi3/HydraulicBrake.fmu"}
    for fmu in (p for p in written if p.suffix == ".fmu"):
        with zipfile.ZipFile(fmu) as z:
            xml = z.read("modelDescription.xml").decode()
        assert re.search(r'<fmiModelDescription[^>]*\sversion="([^"]*)"', xml).group(1) == \
            VERSION, fmu


def test_examples_copy_out_as_they_are_in_the_checkout(installed):
    out = run(installed, "brakegroan", "examples", "--out", "examples")
    copied = sorted(pathlib.Path(line).name for line in out.split())
    assert copied == sorted(p.name for p in (ROOT / "examples").glob("*.toml"))
    for name in copied:
        assert (installed[3] / "examples" / name).read_bytes() == \
            (ROOT / "examples" / name).read_bytes()
    again = subprocess.run([str(installed[0] / "bin" / "brakegroan"), "examples", "--out",
                            "examples"], cwd=installed[3], env=installed[1],
                           capture_output=True, text=True, timeout=60)
    assert again.returncode == 2 and "--overwrite" in again.stderr, again.stderr


def three_by_three(installed) -> pathlib.Path:
    """The copied AT release example on a 3 x 3 grid of its two swept names."""
    work = installed[3]
    if not (work / "examples").is_dir():
        run(installed, "brakegroan", "examples", "--out", "examples")
    text = (work / "examples" / "release-AT.toml").read_text()
    head = text[:text.index("[sweep]")]
    spec = work / "release-AT-3x3.toml"
    spec.write_text(head + "[sweep]\nbeta = [20.0, 1500.0, 3000.0]\ntau = [0.05, 0.2, 0.8]\n")
    return spec


def rows(out: pathlib.Path) -> tuple:
    table = pq.read_table(out / "runs.parquet")
    record = json.loads(table.schema.metadata[b"brakegroan"])
    got = sorted((r["beta"], r["tau"], r["class"], r["stick_slip_transitions"])
                 for r in table.to_pylist())
    return got, record


def test_sweep_on_local_workers_and_on_a_dask_scheduler(installed):
    venv, env, _, work = installed
    spec = three_by_three(installed)
    run(installed, "brakegroan", "sweep", spec.name, "--out", "local", "--workers", "2",
        "--no-progress")
    local, record = rows(work / "local")
    # the map's two regimes: a shallow release groans on, a deep one only for a while
    assert len(local) == 9, local
    assert {c for _, _, c, _ in local} == {"transient groan", "sustained groan"}, local
    assert pathlib.Path(record["files"]["fmu"]).is_relative_to(venv), record["files"]
    assert list((work / "local").glob("heatmap-*.png"))

    info = work / "scheduler.json"
    procs = []
    try:
        procs.append(subprocess.Popen(
            [str(venv / "bin" / "dask"), "scheduler", "--host", "127.0.0.1", "--port", "0",
             "--no-dashboard", "--scheduler-file", str(info)], cwd=work, env=env,
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        end = time.monotonic() + 60
        while not info.exists():
            assert time.monotonic() < end, "the scheduler did not start in 60 s"
            time.sleep(0.2)
        (work / "worker").mkdir()
        procs.append(subprocess.Popen(
            [str(venv / "bin" / "dask"), "worker", "--scheduler-file", str(info), "--host",
             "127.0.0.1", "--nthreads", "1", "--no-dashboard", "--local-directory",
             str(work / "worker")], cwd=work / "worker", env=env,
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        address = json.loads(info.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:")
        run(installed, "python", "-c", "import sys; from distributed import Client; "
            "Client(sys.argv[1], timeout=60).wait_for_workers(1, timeout=120)", address,
            timeout=180)
        run(installed, "brakegroan", "sweep", spec.name, "--out", "cluster", "--scheduler",
            address, "--no-progress", timeout=600)
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in procs:
            try:
                p.wait(timeout=30)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait(timeout=30)
    assert rows(work / "cluster")[0] == local


def test_the_coupled_example_runs_the_carried_system(installed):
    """examples/coupled-release.toml names no system: the wheel's own BrakeSystem.ssp is run
    (both its FMUs in the worker's child), on a 2 x 2 grid, each vehicle."""
    venv, _, _, work = installed
    three_by_three(installed)
    text = (work / "examples" / "coupled-release.toml").read_text()
    spec = work / "coupled-2x2.toml"
    spec.write_text(text[:text.index("[sweep]")] + '[sweep]\nvehicle = ["AT", "MT"]\n'
                    "beta = [3.0, 4.5]\ntau = [0.05, 0.8]\n")
    run(installed, "brakegroan", "sweep", spec.name, "--out", "coupled", "--workers", "2",
        "--no-progress")
    table = pq.read_table(work / "coupled" / "runs.parquet")
    record = json.loads(table.schema.metadata[b"brakegroan"])
    assert pathlib.Path(record["files"]["fmu"]).name == "BrakeSystem.ssp"
    assert pathlib.Path(record["files"]["fmu"]).is_relative_to(venv), record["files"]
    # a 3 N release holds (the pedal stays above the slip line's), 4.5 N groans on
    assert {(r["beta"], r["class"]) for r in table.to_pylist()} == {
        (3.0, "holds"), (4.5, "sustained groan")}


def test_run_draws_its_figures(installed):
    work = installed[3]
    three_by_three(installed)
    # the paper's AT release (run ignores the example's [sweep]): a sustained groan, so every
    # figure draws its steady orbit
    out = run(installed, "brakegroan", "run", "examples/release-AT.toml", "--out", "one-run")
    assert "\nsustained groan: " in out, out
    for name in ("slip-velocity.png", "phase-plane.png", "spectrogram.png"):
        assert (work / "one-run" / "figures" / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_a_spec_with_fmu_uses_that_file_relative_to_the_spec(installed):
    venv, _, _, work = installed
    mine = work / "mine"
    mine.mkdir()
    shutil.copyfile(run(installed, "python", "-c", "import brakegroan; "
                        "print(brakegroan.fmu_path('BrakeGroan'))").strip(),
                    mine / "MyBrake.fmu")
    (mine / "spec.toml").write_text('fmu = "MyBrake.fmu"\n[scenario]\nstop_time = 0.5\n')
    run(installed, "brakegroan", "run", "mine/spec.toml", "--out", "mine-run", "--no-figures")
    record = json.loads(pq.read_schema(work / "mine-run" / "timeseries.parquet")
                        .metadata[b"brakegroan"])
    assert record["files"]["fmu"] == str((mine / "MyBrake.fmu").resolve()), record["files"]


def test_system_is_written_from_the_packaged_fmus_alone(installed):
    """`brakegroan system` from the wheel: around the HydraulicBrake.fmu the wheel carries, it
    writes the archive the wheel ships as BrakeSystem.ssp, entry by entry."""
    work = installed[3]
    paths = json.loads(run(installed, "python", "-c", "import json, brakegroan; print(json.dumps("
                           "{m: str(brakegroan.fmu_path(m)) for m in ('HydraulicBrake', "
                           "'BrakeSystem')}))"))
    run(installed, "brakegroan", "system", "--hydraulics", paths["HydraulicBrake"], "--out",
        "Mine.ssp")
    with zipfile.ZipFile(work / "Mine.ssp") as mine, zipfile.ZipFile(paths["BrakeSystem"]) as shipped:
        assert sorted(mine.namelist()) == sorted(shipped.namelist())
        for name in shipped.namelist():
            assert mine.read(name) == shipped.read(name), name


def test_python_api_and_fmpy_use_only_the_venv(installed):
    venv = installed[0]
    code = r"""
import json, pathlib, sys
import fmpy
import brakegroan
paths = {m: str(brakegroan.fmu_path(m)) for m in ("BrakeGroan", "HydraulicBrake", "BrakeSystem")}
paths["BrakeGroan3"] = str(brakegroan.fmu_path("BrakeGroan", fmi_version=3))
md = fmpy.read_model_description(paths["BrakeGroan"])
result = fmpy.simulate_fmu(paths["BrakeGroan"], stop_time=0.01, step_size=1e-4,
                           output=["slipVelocity"])
sim = brakegroan.simulate(vehicle="MT")
modules = sorted({m.__file__ for m in list(sys.modules.values())
                  if getattr(m, "__file__", None)})
print(json.dumps(dict(paths=paths, version=md.version, rows=len(result), cls=sim.metrics["class"],
                      sys_path=sys.path, modules=modules, prefix=sys.prefix,
                      base=sys.base_prefix, package=brakegroan.__file__)))
"""
    got = json.loads(run(installed, "python", "-c", code))
    assert got["version"] == VERSION
    assert got["rows"] == 101
    assert got["cls"] == "sustained groan"
    for p in list(got["paths"].values()) + [got["package"]]:
        assert pathlib.Path(p).is_relative_to(venv), p
    assert not [p for p in got["sys_path"] if p and pathlib.Path(p).resolve().is_relative_to(
        ROOT)], got["sys_path"]
    allowed = (got["prefix"], got["base"])
    assert not [m for m in got["modules"] if not m.startswith(allowed)], got["modules"]


def test_the_readme_user_commands_run_as_written(installed, wheel):
    """The README's groan-map section for users: its pip line names the wheel scripts/wheel.sh
    builds (installed by the fixture), and every other line runs as written, in a folder of
    its own."""
    section = re.search(r"^## Groan maps\n(.*?)(?=^## |\Z)", (ROOT / "README.md").read_text(),
                        re.S | re.M).group(1)
    block = re.search(r"```bash\n(.*?)```", section, re.S).group(1)
    commands = [line.split("  #")[0].strip() for line in block.splitlines() if line.strip()]
    assert commands[0] == f"pip install target/wheels/{wheel.name}"
    assert [c.split()[1] for c in commands[1:]] == ["examples", "fmu", "sweep", "run"]
    folder = installed[3] / "readme"
    folder.mkdir()
    for command in commands[1:]:
        done = subprocess.run(command, shell=True, cwd=folder, env=installed[1],
                              capture_output=True, text=True, timeout=600)
        assert done.returncode == 0, (command, done.stdout, done.stderr)
        assert not installed[2].exists(), installed[2].read_text()
    assert pq.read_table(folder / "results" / "release-AT" / "runs.parquet").num_rows == 192
    assert (folder / "results" / "one-run" / "figures" / "spectrogram.png").is_file()
