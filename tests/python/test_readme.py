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
