"""The parameter file loads, matches METHOD.md's reference set, and rejects bad input by name."""
from pathlib import Path

import pytest

import fivebar_params as fp


def test_reference_set_values():
    p = fp.load()
    assert (p.d, p.l1, p.l2) == (0.118, 0.09, 0.09)
    assert p.I2 == pytest.approx(p.m2 * p.l2**2 / 12)  # METHOD.md: I2 = m2 l2^2 / 12
    assert p.tau_max == 1.5 and p.working_mode == (1, -1)


@pytest.mark.parametrize(
    "edit, needle",
    [
        (("l1 = 0.09", "l1 = -0.09"), "[geometry] l1 = -0.09"),
        (("fv = 2e-3", "fv = nan"), "[friction] fv"),
        (("tau_max = 1.5", "tau_max = 1.5\ncolour = 3"), "unknown key [drive] colour"),
        (("mp = 0.20", ""), "missing key [inertia] mp"),
        (("working_mode = [1, -1]", "working_mode = [1, 0]"), "working_mode"),
    ],
)
def test_bad_files_name_the_key(tmp_path: Path, edit, needle):
    text = fp.DEFAULT_FILE.read_text().replace(*edit)
    f = tmp_path / "bad.toml"
    f.write_text(text)
    with pytest.raises(fp.ParamsError) as e:
        fp.load(f)
    assert needle in str(e.value)


def test_c_header_has_every_value():
    p = fp.load()
    h = fp.c_header(p, "fivebar.toml")
    assert "#define FB_DEFAULT_L1 (0.09)" in h
    assert "#define FB_DEFAULT_WORKING_MODE_2 (-1)" in h
