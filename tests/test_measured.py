"""The tidy measured-curve reader and the LEAP-2015 conversion (no engine needed, < 2 s)."""
import os
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from burrow import DATA, REPO, measured, psd

LEAP = measured.LEAP_DIR
# the data are part of the repository: a missing folder fails the tests, never skips them


def test_the_measured_data_are_in_the_repository():
    assert DATA == REPO / "data" and LEAP.is_relative_to(REPO / "data")
    assert len(sorted(LEAP.glob("ottawa_f65_T[CE]_e*_s*.csv"))) == 16
    assert (DATA / "ottawa_f65_leap2015" / "tests_meta.csv").is_file()
    assert psd.GRADING_DIR_CANDIDATES == (DATA / "ottawa_f65_grading",)
    for readme in ("README.md", "ottawa_f65_grading/README.md", "ottawa_f65_leap2015/README.md"):
        assert (DATA / readme).stat().st_size > 200, readme


def test_burrow_data_points_the_readers_elsewhere(tmp_path):
    code = "from burrow import measured, psd; print(measured.LEAP_DIR); psd.Psd.ottawa_f65()"
    env = dict(os.environ, BURROW_DATA=str(tmp_path))
    p = subprocess.run([sys.executable, "-c", code], cwd=REPO, env=env, capture_output=True, text=True)
    assert p.stdout.strip() == str(tmp_path / "ottawa_f65_leap2015" / "raw")
    assert p.returncode != 0 and f"looked in {tmp_path}" in p.stderr, p.stderr[-1000:]


def _tidy(**over):
    df = pd.DataFrame({
        "test": ["a"] * 4 + ["b"] * 4,
        "sigma3_kPa": [100.0] * 4 + [200.0] * 4,
        "axial_strain": [0, 0.01, 0.02, 0.03] * 2,
        "volumetric_strain": [0, 0.001, 0.0, -0.002] * 2,
        "deviator_kPa": [0, 150, 250, 260, 0, 300, 500, 520],
    })
    for k, v in over.items():
        df[k] = v
    return df


def test_read_tidy_roundtrip(tmp_path):
    f = tmp_path / "m.csv"
    _tidy().to_csv(f, index=False)
    df = measured.read_tidy(f)
    assert list(df.columns[:5]) == list(measured.TIDY_COLUMNS)
    assert df["deviator_kPa"].dtype == float and len(df) == 8


def test_read_tidy_names_missing_column(tmp_path):
    f = tmp_path / "m.csv"
    _tidy().drop(columns=["volumetric_strain"]).to_csv(f, index=False)
    with pytest.raises(measured.MeasuredDataError, match="missing column.*volumetric_strain"):
        measured.read_tidy(f)


def test_read_tidy_names_bad_value(tmp_path):
    f = tmp_path / "m.csv"
    df = _tidy()
    df["deviator_kPa"] = df["deviator_kPa"].astype(object)
    df.loc[5, "deviator_kPa"] = "abc"
    df.to_csv(f, index=False)
    with pytest.raises(measured.MeasuredDataError, match=r"deviator_kPa.*'abc'.*test 'b'.*row 6"):
        measured.read_tidy(f)


@pytest.mark.parametrize("col,val,msg", [
    ("sigma3_kPa", -5.0, "must be > 0"),
    ("axial_strain", [0, 1, 2, 3] * 2, "percent values must be divided by 100"),
])
def test_read_tidy_rejects_out_of_range(tmp_path, col, val, msg):
    f = tmp_path / "m.csv"
    _tidy(**{col: val}).to_csv(f, index=False)
    with pytest.raises(measured.MeasuredDataError, match=msg):
        measured.read_tidy(f)


def test_read_tidy_refuses_a_sigma3_spread_above_the_setting(tmp_path):
    f = tmp_path / "m.csv"
    _tidy(sigma3_kPa=[100.0, 100, 100, 150, 200, 200, 200, 200]).to_csv(f, index=False)
    # test a: 100 .. 150 kPa, 50 % of its median 100: refused, naming the test and the setting
    with pytest.raises(measured.MeasuredDataError, match=r"'a'.*50.00 %.*sigma3_max_spread"):
        measured.read_tidy(f)
    # accepted when the setting allows it
    df = measured.read_tidy(f, sigma3_max_spread=0.6)
    assert df.attrs["sigma3_spread"]["a"]["spread"] == pytest.approx(0.5)


def test_read_tidy_takes_a_logged_sigma3_at_its_median(tmp_path):
    f = tmp_path / "m.csv"
    # a cell pressure logged row by row, drifting by 3 % (within the 5 % default)
    _tidy(sigma3_kPa=[99.0, 100.0, 101.0, 102.0, 200, 200, 200, 200]).to_csv(f, index=False)
    df = measured.read_tidy(f)
    a = df[df["test"] == "a"]["sigma3_kPa"].unique()
    assert a.tolist() == [100.5]                       # the median of 99, 100, 101, 102
    s = df.attrs["sigma3_spread"]["a"]
    assert (s["min_kPa"], s["max_kPa"]) == (99.0, 102.0)
    assert s["spread"] == pytest.approx(3.0 / 100.5)
    assert df.attrs["sigma3_spread"]["b"]["spread"] == 0.0
    with pytest.raises(ValueError, match="sigma3_max_spread"):
        measured.read_tidy(f, sigma3_max_spread=2.0)


def test_read_leap_tc_loose():
    df = measured.read_leap(modes=("TC",), e0=0.724)
    tests = df.groupby("test").first()
    assert len(tests) == 6 and set(tests["mode"]) == {"TC"}
    # row-1 effective cell stress = nominal sigma3' within 0.15 kPa (README)
    nominal = tests.index.str.extract(r"_s(\d+)$")[0].astype(float).to_numpy()
    assert np.allclose(tests["sigma3_kPa"].to_numpy(), nominal, atol=0.15)
    # strains are fractions: 20 % at the end of the 100 kPa test
    t100 = df[df.test == "ottawa_f65_TC_e724_s100"]
    assert t100["axial_strain"].max() == pytest.approx(0.20001, abs=1e-6)
    # end volumetric strain, tests_meta.csv: -4.153 % (dilation negative)
    assert t100["volumetric_strain"].iloc[-1] == pytest.approx(-0.04153, abs=5e-6)
    # max deviator, tests_meta.csv: 306.17 kPa
    assert t100["deviator_kPa"].max() == pytest.approx(306.17, abs=0.01)
    for _, g in df.groupby("test"):
        assert np.all(np.diff(g["axial_strain"].to_numpy()) > 0)


def test_read_leap_te_signs_and_peak_angle():
    df = measured.read_leap(modes=("TE",), e0=0.724)
    assert df["test"].unique().tolist() == ["ottawa_f65_TE_e724_s200"]
    assert (df["axial_strain"].iloc[1:] < 0).all() and df["deviator_kPa"].min() < -100
    # q at max |q|, tests_meta.csv: -139.04 kPa at -6.701 % axial strain
    i = df["deviator_kPa"].idxmin()
    assert df.loc[i, "deviator_kPa"] == pytest.approx(-139.04, abs=0.01)
    assert df.loc[i, "axial_strain"] == pytest.approx(-0.06701, abs=5e-6)


def test_leap_to_tidy_writes_readable_csv(tmp_path):
    out = tmp_path / "leap.csv"
    measured.leap_to_tidy(None, out, e0=0.724, sigma3_kPa=[100, 200, 300])
    df = measured.read_tidy(out)
    assert sorted(df.groupby("test")["sigma3_kPa"].first().round().tolist()) == [100, 200, 300]
    assert not list(tmp_path.glob("*.part"))
