"""String variables in the model-description generator (plant_fmu/tools/fmu_modeldesc.py):
schema-valid FMI 2.0 and FMI 3.0 descriptions, the C table row with its start value, and
tables the FMI layer could not honour rejected with the entry named."""
from __future__ import annotations

import re
from pathlib import Path

import pytest
from fmpy import read_model_description

from plant_fmu.tests.conftest import MINIMAL_TABLE
from plant_fmu.tools.fmu_modeldesc import (TableError, c_header, fmi2_xml, fmi3_xml, load_table,
                                            markdown_table)

TABLE = MINIMAL_TABLE.replace('[[variable]]\nname = "y"', '''[[variable]]
name = "traj.file"
type = "String"
causality = "parameter"
start = "dir/caf\u00e9 \\"x\\".csv"
description = "a path"
[[variable]]
name = "y"''')
START = 'dir/caf\u00e9 "x".csv'


def _table(tmp_path: Path, text: str):  # noqa: ANN202
    f = tmp_path / "t.toml"
    f.write_text(text)
    return load_table(f)


@pytest.mark.parametrize("version", [2, 3])
def test_string_in_schema_valid_model_descriptions(tmp_path, version):
    t = _table(tmp_path, TABLE)
    xml = tmp_path / "modelDescription.xml"
    xml.write_text((fmi2_xml if version == 2 else fmi3_xml)(t))
    md = read_model_description(str(xml), validate=True)  # XSD + fmpy's own checks
    v = {x.name: x for x in md.modelVariables}["traj.file"]
    assert (v.type, v.causality, v.variability, v.valueReference) == ("String", "parameter",
                                                                     "fixed", 2)
    assert v.start == START


def test_string_row_and_starts_in_the_c_header(tmp_path):
    h = c_header(_table(tmp_path, TABLE))
    row = re.search(r'\{2u, "traj.file", FMU_STRING, FMU_PARAMETER, FMU_FIXED, (".*")\},', h)
    assert row, h
    # the C literal decodes to the UTF-8 bytes of the start value
    lit = row.group(1)[1:-1]
    decoded = re.sub(rb"\\([0-7]{3})", lambda m: bytes([int(m.group(1), 8)]), lit.encode())
    assert decoded == START.encode()
    assert '{1u, "u", FMU_REAL, FMU_INPUT, FMU_CONTINUOUS, NULL},' in h
    starts = h[h.index("_STARTS[]"):]
    assert "/* traj.file */" not in starts and "/* u */" in starts  # Strings are not doubles
    assert f'`traj.file` | parameter | String |  | "{START}"' in markdown_table(
        _table(tmp_path, TABLE))


@pytest.mark.parametrize("change, expect", [
    (('causality = "parameter"\nstart = "dir', 'causality = "input"\nstart = "dir'), "fixed parameter"),
    (('causality = "parameter"\n', 'causality = "parameter"\nvariability = "tunable"\n'),
     "fixed parameter"),
    (('start = "dir/caf\u00e9 \\"x\\".csv"', "start = 3"), "not a valid String"),
    (('start = "dir/caf\u00e9 \\"x\\".csv"', 'start = "a\\nb"'), "not a valid String"),
    (('start = "dir/caf\u00e9 \\"x\\".csv"', f'start = "{"x" * 4096}"'), "not a valid String"),
    (('start = "dir/caf\u00e9 \\"x\\".csv"\n', ""), "needs a start value"),
])
def test_bad_string_variables_are_named(tmp_path, change, expect):
    assert change[0] in TABLE
    with pytest.raises(TableError, match=rf"variable #2 \('traj.file'\).*{expect}"):
        _table(tmp_path, TABLE.replace(*change, 1))
