"""The README states what the FMU is: its variable table and its fmpy example must hold."""
import pathlib
import re
import xml.etree.ElementTree as ET

ROOT = pathlib.Path(__file__).resolve().parents[2]
README = (ROOT / "README.md").read_text()


def test_variable_table_is_the_model_description():
    rows = re.findall(r"^\| `(\w+)` \| (\d+) \| (\w+) \| (\w+) \| (\w+) \| ([^|]*) \|", README, re.M)
    documented = {name: (int(vr), causality, variability, kind, unit.strip())
                  for name, vr, causality, variability, kind, unit in rows}
    root = ET.parse(ROOT / "modelDescription" / "modelDescription.xml").getroot()
    declared = {}
    for v in root.iter("ScalarVariable"):
        typed = next(iter(v))
        declared[v.get("name")] = (int(v.get("valueReference")), v.get("causality"),
                                   v.get("variability"), typed.tag, typed.get("unit") or "")
    assert documented == declared


def test_fmpy_example_runs_and_prints_what_it_says(fmu_path, capsys):
    code = re.search(r"```python\n(.*?)```", README, re.S).group(1)
    code = code.replace('"target/fmu/BrakeGroan.fmu"', repr(fmu_path))
    exec(compile(code, "README example", "exec"), {})
    peak = float(capsys.readouterr().out.strip().splitlines()[-1].split()[0])
    assert 0.5 < peak < 0.6, peak  # "about 0.55 rad/s"


def _coupling_snippets():
    section = README.split("## Coupling BrakeGroan with your own hydraulic model")[1].split("\n## ")[0]
    return re.findall(r"```python\n(.*?)```", section, re.S)


def test_coupling_example_runs_the_system_and_swapping_keeps_it(fmu_path, capsys, tmp_path):
    import sys
    import zipfile
    sys.path.insert(0, str(ROOT / "scripts" / "coupling"))
    import coupling
    ssp = coupling.ssp_beside(fmu_path)
    if not ssp.is_file():
        import pytest
        pytest.skip("no BrakeSystem.ssp: packaging writes it only when HydraulicBrake.fmu is built")
    run, swap = _coupling_snippets()
    # The swap function, given the archive's own HydraulicBrake.fmu, must give a system that
    # runs the README example to the same pad force.
    namespace = {}
    exec(compile(swap, "README swap", "exec"), namespace)
    hydraulic = tmp_path / "Mine.fmu"
    hydraulic.write_bytes(zipfile.ZipFile(ssp).read("resources/HydraulicBrake.fmu"))
    namespace["swap_hydraulics"](str(ssp), str(hydraulic), str(tmp_path / "Mine.ssp"))
    printed = []
    for archive in (ssp, tmp_path / "Mine.ssp"):
        exec(compile(run.replace('"target/fmu/BrakeSystem.ssp"', repr(str(archive))), "README example", "exec"), {})
        printed.append(float(capsys.readouterr().out.strip().splitlines()[-1].split()[0]))
    # After 0.5 s at 40 N the pad force is HydraulicBrake's static one at 40 N.
    static = coupling.StaticBrake(hydraulic).normal_force(40.0)
    assert printed[0] == printed[1]
    assert abs(printed[0] - static) <= 1e-6 * static
