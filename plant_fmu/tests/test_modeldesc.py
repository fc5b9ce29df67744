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


ENUM = MINIMAL + '''[[variable]]
name = "s"
type = "Enumeration"
declaredType = "State"
causality = "output"
description = "a state"
[[variable]]
name = "m"
type = "Enumeration"
declaredType = "State"
causality = "parameter"
start = 7
[[enumeration]]
name = "State"
description = "states"
items = [{name = "idle", value = 0, description = "at rest"}, {name = "busy", value = 7}]
'''


def test_enumeration_in_both_versions_and_the_header(tmp_path):
    t = _table(tmp_path, ENUM)
    r2, r3 = ET.fromstring(fmi2_xml(t)), ET.fromstring(fmi3_xml(t))
    items = [("idle", "0", "at rest"), ("busy", "7", None)]
    st = r2.find("TypeDefinitions/SimpleType[@name='State']")
    assert st.get("description") == "states"
    assert [(i.get("name"), i.get("value"), i.get("description")) for i in st.find("Enumeration")] == items
    assert r2.find("ModelVariables/ScalarVariable[@name='s']/Enumeration").get("declaredType") == "State"
    assert r2.find("ModelVariables/ScalarVariable[@name='m']/Enumeration").get("start") == "7"
    et = r3.find("TypeDefinitions/EnumerationType[@name='State']")
    assert [(i.get("name"), i.get("value"), i.get("description")) for i in et] == items
    v = r3.find("ModelVariables/Enumeration[@name='s']")
    assert (v.get("declaredType"), v.get("causality")) == ("State", "output")
    # FMI order: TypeDefinitions right after UnitDefinitions
    assert [e.tag for e in r3][1:3] == ["UnitDefinitions", "TypeDefinitions"]
    h = c_header(t)
    assert "#define DEMO_ENUM_STATE_IDLE 0" in h and "#define DEMO_ENUM_STATE_BUSY 7" in h
    assert 'FMU_ENUMERATION, FMU_OUTPUT' in h
    # the items enter the interface token: another value is another interface
    other = _table(tmp_path, ENUM.replace('value = 7', 'value = 8').replace('start = 7', 'start = 8'))
    assert interface_token(other) != interface_token(t)


@pytest.mark.parametrize("change,expect", [
    (('declaredType = "State"\ncausality = "output"', 'causality = "output"'), "declaredType = None"),
    (('declaredType = "State"\ncausality = "output"', 'declaredType = "Nope"\ncausality = "output"'),
     "declaredType = 'Nope'"),
    (('start = 7', 'start = 3'), "start = 3 is not a valid Enumeration"),
    (('value = 7', 'value = 0'), "item values [0, 0] are not unique"),
    (('name = "busy"', 'name = "idle"'), "item names ['idle', 'idle'] are not unique"),
    (('value = 7}', 'value = 7.5}'), "needs a name and an Integer value"),
    (('items = [', 'itms = ['), "items missing or empty"),
])
def test_bad_enumerations_are_named(tmp_path, change, expect):
    assert change[0] in ENUM
    with pytest.raises(TableError, match=re.escape(expect)):
        _table(tmp_path, ENUM.replace(*change))


def test_declared_type_on_another_type_is_rejected(tmp_path):
    with pytest.raises(TableError, match=re.escape("declaredType = 'State'")):
        _table(tmp_path, ENUM.replace('name = "y"\ncausality = "output"',
                                      'name = "y"\ndeclaredType = "State"\ncausality = "output"'))
