"""The reusable model-description generator (plant_fmu/tools/fmu_modeldesc.py)."""
from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from plant_fmu.tests.conftest import MINIMAL_TABLE
from plant_fmu.tools.fmu_modeldesc import (TableError, c_header, fmi2_xml, fmi3_xml,
                                            interface_token, load_table, markdown_table)

TABLE = Path(__file__).resolve().parents[1] / "model" / "variables.toml"

MINIMAL = MINIMAL_TABLE


def _table(tmp_path: Path, text: str):  # noqa: ANN202
    f = tmp_path / "t.toml"
    f.write_text(text)
    return load_table(f)


def test_fiveBar_table_header_matches_xml():
    t = load_table(TABLE)
    h = c_header(t, "variables.toml")
    root2 = ET.fromstring(fmi2_xml(t))
    root3 = ET.fromstring(fmi3_xml(t))
    vr2 = {sv.get("name"): int(sv.get("valueReference")) for sv in root2.iter("ScalarVariable")}
    vr3 = {e.get("name"): int(e.get("valueReference")) for e in root3.find("ModelVariables")}
    assert vr2 == vr3
    pairs = {n: int(v) for v, n in re.findall(r"#define FB_VR_\w+ (\d+)u /\* (.+?) \*/", h)}
    assert pairs == {k: v for k, v in vr2.items() if k != "time"}
    assert len(set(vr2.values())) == len(vr2)


def test_minimal_table(tmp_path):
    t = _table(tmp_path, MINIMAL)
    x2 = fmi2_xml(t)
    token = interface_token(t)
    assert f'guid="{token}"' in x2 and '<Unit name="N.m">' in x2
    assert f'instantiationToken="{token}"' in fmi3_xml(t)
    assert "#define DEMO_VR_U 1u" in c_header(t)


@pytest.mark.parametrize("change,expect", [
    (('unit = "rad"', 'unit = "furlong"'), "unit = 'furlong'"),
    (('causality = "input"', 'causality = "sideways"'), "causality = 'sideways'"),
    (('start = 0.0', ''), "needs a start value"),
    (('name = "y"', 'name = "u"'), "also used"),
    (('modelIdentifier = "Demo"', ''), "modelIdentifier missing"),
])
def test_bad_tables_are_named(tmp_path, change, expect):
    with pytest.raises(TableError, match=re.escape(expect)):
        _table(tmp_path, MINIMAL.replace(*change))


def test_output_with_start_is_rejected(tmp_path):
    with pytest.raises(TableError, match="must not have a start"):
        _table(tmp_path, MINIMAL + "start = 1.0\n")


def test_readme_variable_table_is_current():
    readme = (TABLE.parents[1] / "README.md").read_text()
    assert readme.endswith(markdown_table(load_table(TABLE))), \
        "plant_fmu/README.md's variable table is stale: regenerate it with --markdown"


DEPS = MINIMAL.replace('[[variable]]\nname = "u"', '[[variable]]\nname = "p"\ncausality = "parameter"\n'
                       'start = 1.0\n[[variable]]\nname = "u"') + '[[variable]]\nname = "z"\ncausality = "output"\n'


def _structure(xml: str) -> dict[str, str | None]:
    """FMI 2: index of each output -> its dependencies attribute, Outputs and InitialUnknowns."""
    root = ET.fromstring(xml)
    ms = root.find("ModelStructure")
    return {f"{part}{u.get('index')}": u.get("dependencies")
            for part in ("Outputs", "InitialUnknowns") for u in ms.find(part)}


def test_dependencies_undeclared_by_default(tmp_path):
    st = _structure(fmi2_xml(_table(tmp_path, DEPS)))
    assert st and all(d is None for d in st.values())  # FMI: then on every known


def test_dependencies_from_model_defaults_and_overrides(tmp_path):
    # time = 1, p = 2, u = 3, y = 4, z = 5 (ModelVariables indices)
    text = DEPS.replace('description = "demo"\n', 'description = "demo"\noutputDependencies = []\n')
    text = text.replace('name = "y"\ncausality = "output"\n',
                        'name = "y"\ncausality = "output"\ndependencies = ["u"]\n')
    st = _structure(fmi2_xml(_table(tmp_path, text)))
    assert st == {"Outputs4": "3", "Outputs5": "", "InitialUnknowns4": "2 3", "InitialUnknowns5": "2"}
    text = text.replace('outputDependencies = []\n', 'outputDependencies = []\n'
                        'initialOutputDependencies = ["u"]\ninitialDependsOnParameters = false\n')
    st = _structure(fmi2_xml(_table(tmp_path, text)))
    assert st == {"Outputs4": "3", "Outputs5": "", "InitialUnknowns4": "3", "InitialUnknowns5": "3"}
    root3 = ET.fromstring(fmi3_xml(_table(tmp_path, text)))  # FMI 3: value references
    assert [(e.tag, e.get("valueReference"), e.get("dependencies"))
            for e in root3.find("ModelStructure")] == [
        ("Output", "3", "2"), ("Output", "4", ""), ("InitialUnknown", "3", "2"),
        ("InitialUnknown", "4", "2")]


@pytest.mark.parametrize("change,expect", [
    (('name = "y"\ncausality = "output"\n', 'name = "y"\ncausality = "output"\ndependencies = ["p"]\n'),
     "are not inputs"),
    (('name = "u"\ncausality = "input"\n', 'name = "u"\ncausality = "input"\ndependencies = []\n'),
     "only an output has them"),
    (('description = "demo"\n', 'description = "demo"\noutputDependencies = "u"\n'),
     "must be a list of input names"),
    (('name = "y"\ncausality = "output"\n',
      'name = "y"\ncausality = "output"\ninitial_dependencies = ["u"]\n'),
     "initial_dependencies without dependencies"),
])
def test_bad_dependencies_are_named(tmp_path, change, expect):
    with pytest.raises(TableError, match=re.escape(expect)):
        _table(tmp_path, DEPS.replace(*change))
