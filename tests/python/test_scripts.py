"""The helper scripts behave as their documentation says: fuzz.sh installs nothing unasked."""
import os
import pathlib
import shutil
import subprocess

ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_fuzz_sh_does_not_install_cargo_fuzz_unasked(tmp_path):
    # A PATH with the toolchain and the shell's tools but no cargo-fuzz.
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    for tool in ("cargo", "rustc", "bash", "sed", "mkdir", "dirname"):
        found = shutil.which(tool)
        assert found, tool
        (bin_dir / tool).symlink_to(found)
    env = dict(os.environ, PATH=f"{bin_dir}:/usr/bin:/bin", FUZZ_INSTALL="0",
               FUZZ_LOG_DIR=str(tmp_path / "logs"))
    env["PATH"] = ":".join(p for p in env["PATH"].split(":")
                           if not (pathlib.Path(p) / "cargo-fuzz").exists())
    run = subprocess.run([str(ROOT / "scripts" / "fuzz.sh"), "libfuzzer", "1"], cwd=ROOT, env=env,
                         stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=120)
    assert run.returncode == 2, run.stdout + run.stderr
    assert "FUZZ_INSTALL=1" in run.stderr
    assert not (ROOT / "target" / "tools" / "bin" / "cargo-fuzz").exists()
