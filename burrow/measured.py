"""Measured triaxial curves in one tidy form, and the LEAP-2015 Ottawa F65 reader.

The tidy form (one row per measured point) is what the calibration and the
missing-effect stages read, whatever laboratory the data came from:

========================  =====================================================
column                    meaning
========================  =====================================================
``test``                  name of the test (one curve); any non-empty string
``sigma3_kPa``            effective confining (cell) stress of that test, kPa,
                          > 0; constant, or logged row by row (the test is
                          taken at its median if the spread (max - min) /
                          median is at most ``sigma3_max_spread``, 5 %)
``axial_strain``          axial strain, fraction (not %), compression positive
``volumetric_strain``     volumetric strain, fraction, **contraction positive**
                          (soil-mechanics sign; dilation is negative)
``deviator_kPa``          q = sigma_axial' - sigma_radial', kPa
========================  =====================================================

Extra columns are kept. :func:`read_tidy` raises :class:`MeasuredDataError`
naming the missing column, or the column, test and row of a bad value; units
are checked (a sigma3 below 1 kPa is taken as MPa, an axial strain above 0.5 as
percent, both refused). :func:`read_compression` is the one reader of the
calibration and the missing-effect workflow: it refuses, besides, a negative
axial strain and an unload-reload loop. The Snakefile reads every measured file
this way when the workflow loads, before any job.

LEAP-2015 (``data/ottawa_f65_leap2015/raw``): :func:`read_leap` converts
the 16 GWU files to the same form, plus ``mode`` (TC|TE) and ``e0``:

- ``sigma3_kPa`` = horizontal_stress - pore_pressure of row 1 (the cell's
  effective stress; stresses in the files are total, row 1 is isotropic);
- strains: % -> fraction, signs as in the files (compression positive;
  volumetric positive in contraction, like the tidy form);
- ``deviator_kPa`` = the files' ``deviator_stress_kPa`` (vertical - horizontal),
  not load/area, which differs by an undocumented strain-proportional
  correction (README caveat 5);
- TE (extension, cell pressure held, vertical stress lowered): the files'
  signs are kept, so TE rows have axial_strain < 0 and deviator_kPa < 0, and
  ``sigma3_kPa`` is still the cell (horizontal) effective stress, which in
  extension is the *major* principal stress. Code that needs the compression
  view of a TE test must flip both signs itself;
- the duplicated last rows of two files (README caveat 8) are dropped, so the
  axial strain of every test is strictly monotonic.
"""
from __future__ import annotations

import io
import re
from pathlib import Path

import numpy as np
import pandas as pd

from . import DATA, REPO

#: largest accepted (max - min) / median of a test's row-by-row sigma3_kPa
SIGMA3_MAX_SPREAD = 0.05
#: smallest accepted confining stress, kPa: below it the file is taken to give MPa (0.1 = 100 kPa)
SIGMA3_MIN_KPA = 1.0
#: largest accepted |axial strain|, a fraction: a triaxial test ends well below 50 %, so a
#: larger value is a strain in percent
AXIAL_STRAIN_MAX = 0.5

TIDY_COLUMNS = ("test", "sigma3_kPa", "axial_strain", "volumetric_strain", "deviator_kPa")
LEAP_DIR = DATA / "ottawa_f65_leap2015" / "raw"
_LEAP_NAME = re.compile(r"ottawa_f65_(?P<mode>TC|TE)_e(?P<e>\d{3})_s(?P<s>\d+)$")


class MeasuredDataError(ValueError):
    """Measured data that cannot be used: the message names the column and the row."""


def validate_tidy(df: pd.DataFrame, source: str = "measured data",
                  sigma3_max_spread: float = SIGMA3_MAX_SPREAD) -> pd.DataFrame:
    """Check a tidy table and return it with numeric columns as floats.

    ``sigma3_kPa`` may vary row by row within a test (a logged cell pressure):
    each test is set to its median, and ``df.attrs["sigma3_spread"]`` keeps
    per test the median, min, max and relative spread (max - min) / median. A
    spread above ``sigma3_max_spread`` is refused, naming the test.
    """
    missing = [c for c in TIDY_COLUMNS if c not in df.columns]
    if missing:
        raise MeasuredDataError(
            f"{source}: missing column(s) {', '.join(missing)} "
            f"(required: {', '.join(TIDY_COLUMNS)}; found: {', '.join(map(str, df.columns))})"
        )
    if len(df) == 0:
        raise MeasuredDataError(f"{source}: no data rows")
    df = df.copy()
    names = df["test"]
    bad = names.isna() | (names.astype(str).str.strip() == "")
    if bad.any():
        raise MeasuredDataError(f"{source}: empty test name in row {int(np.flatnonzero(bad)[0]) + 1}")
    df["test"] = names.astype(str)
    for col in TIDY_COLUMNS[1:]:
        num = pd.to_numeric(df[col], errors="coerce")
        bad = num.isna() | ~np.isfinite(num.to_numpy(dtype=float, na_value=np.nan))
        if bad.any():
            i = int(np.flatnonzero(bad.to_numpy())[0])
            raise MeasuredDataError(
                f"{source}: column {col} has a missing or non-numeric value {df[col].iloc[i]!r} "
                f"(test {df['test'].iloc[i]!r}, data row {i + 1}); every value must be a finite number"
            )
        df[col] = num.astype(float)
    if (df["sigma3_kPa"] <= 0).any():
        i = int(np.flatnonzero((df["sigma3_kPa"] <= 0).to_numpy())[0])
        raise MeasuredDataError(
            f"{source}: sigma3_kPa = {df['sigma3_kPa'].iloc[i]} in test {df['test'].iloc[i]!r} "
            f"(data row {i + 1}); the effective confining stress must be > 0 kPa"
        )
    low = df["sigma3_kPa"] < SIGMA3_MIN_KPA
    if low.any():
        i = int(np.flatnonzero(low.to_numpy())[0])
        raise MeasuredDataError(
            f"{source}: sigma3_kPa = {df['sigma3_kPa'].iloc[i]:g} in test {df['test'].iloc[i]!r} (data row {i + 1}) "
            f"is below {SIGMA3_MIN_KPA:g} kPa: a confining stress in MPa? (allowed: kPa, >= {SIGMA3_MIN_KPA:g}; "
            "multiply MPa by 1000)"
        )
    big = df["axial_strain"].abs() > AXIAL_STRAIN_MAX
    if big.any() and not (df["axial_strain"].abs() > 1.0).any():
        i = int(np.flatnonzero(big.to_numpy())[0])
        raise MeasuredDataError(
            f"{source}: axial_strain = {df['axial_strain'].iloc[i]:g} in test {df['test'].iloc[i]!r} (data row {i + 1}) "
            f"is above {AXIAL_STRAIN_MAX:g}: strain in percent? (allowed: fractions, |axial_strain| <= "
            f"{AXIAL_STRAIN_MAX:g}; divide percent values by 100)"
        )
    for col in ("axial_strain", "volumetric_strain"):
        big = df[col].abs() > 1.0
        if big.any():
            i = int(np.flatnonzero(big.to_numpy())[0])
            raise MeasuredDataError(
                f"{source}: {col} = {df[col].iloc[i]} in test {df['test'].iloc[i]!r} (data row {i + 1}); "
                "strains are fractions in [-1, 1]: strain in percent? (percent values must be divided by 100)"
            )
    if not 0.0 <= float(sigma3_max_spread) <= 1.0:
        raise ValueError(f"sigma3_max_spread = {sigma3_max_spread}: allowed 0 .. 1 (a fraction of the median)")
    spread = {}
    for name, g in df.groupby("test", sort=False):
        if len(g) < 3:
            raise MeasuredDataError(f"{source}: test {name!r} has {len(g)} rows; at least 3 points per test")
        # lab records log the cell pressure row by row: the test runs at its median,
        # and the spread (max - min) / median is reported beside it
        s3 = g["sigma3_kPa"]
        med = float(s3.median())
        rel = float((s3.max() - s3.min()) / med)
        if rel > float(sigma3_max_spread) + 1e-12:
            raise MeasuredDataError(
                f"{source}: test {name!r} has sigma3_kPa from {s3.min()} to {s3.max()} (spread {100 * rel:.2f} % "
                f"of its median {med:g}); at most {100 * float(sigma3_max_spread):g} % is accepted as one "
                "confining stress (setting sigma3_max_spread, allowed 0 .. 1)"
            )
        spread[name] = {"median_kPa": med, "min_kPa": float(s3.min()), "max_kPa": float(s3.max()),
                        "spread": rel}
        df.loc[g.index, "sigma3_kPa"] = med
    df = df.reset_index(drop=True)
    df.attrs["sigma3_spread"] = spread
    return df


def read_tidy(path: str | Path, sigma3_max_spread: float = SIGMA3_MAX_SPREAD) -> pd.DataFrame:
    """Read a tidy CSV of measured curves.

    A line whose first non-blank character is ``#`` is a comment; a ``#`` inside a
    line is data (a test named ``Test #1`` keeps its name). A folder, a binary file or
    a file that is not UTF-8 text is refused, naming the path.
    """
    path = Path(path)
    if path.is_dir():
        raise MeasuredDataError(f"measured data file {path} is a folder, not a CSV file")
    if not path.is_file():
        raise MeasuredDataError(f"measured data file {path} does not exist")
    raw = path.read_bytes()
    try:
        if b"\0" in raw:
            raise UnicodeDecodeError("utf-8", raw, raw.index(b"\0"), raw.index(b"\0") + 1, "NUL byte")
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as err:
        raise MeasuredDataError(f"{path}: not a text CSV file (byte {err.start}: {err.reason}; "
                                f"expected UTF-8 text with a header {','.join(TIDY_COLUMNS)})") from None
    lines = [ln for ln in text.splitlines() if not ln.lstrip().startswith("#")]
    if not any(ln.strip() for ln in lines):
        raise MeasuredDataError(f"{path}: empty file (expected a header {','.join(TIDY_COLUMNS)})")
    header = next(ln for ln in lines if ln.strip())
    if ";" in header and "," not in header:
        raise MeasuredDataError(f"{path}: the header is separated by semicolons ({header.strip()!r}); "
                                f"the file must be comma-separated (header {','.join(TIDY_COLUMNS)})")
    try:
        df = pd.read_csv(io.StringIO("\n".join(lines)), skipinitialspace=True)
    except (pd.errors.ParserError, pd.errors.EmptyDataError) as err:
        raise MeasuredDataError(f"{path}: not a readable CSV table ({' '.join(str(err).split())})") from None
    df.columns = [str(c).strip() for c in df.columns]
    return validate_tidy(df, source=str(path), sigma3_max_spread=sigma3_max_spread)


def check_compression(df: pd.DataFrame, source: str) -> pd.DataFrame:
    """The checks of a tidy table that the model's compression tests need (calibration
    and the missing-effect workflow alike): no negative axial strain (an extension
    test), and each test's axial strain never decreasing (an unload-reload loop: the
    model shears monotonically, so the loop would be read as a second loading)."""
    neg = df["axial_strain"] < 0
    if neg.any():
        i = int(np.flatnonzero(neg.to_numpy())[0])
        raise MeasuredDataError(
            f"{source}: negative axial strain {df['axial_strain'].iloc[i]:g} in test {df['test'].iloc[i]!r} "
            f"(data row {i + 1}; an extension test?); the model shears in compression only "
            "(allowed: axial_strain >= 0, compression positive)")
    for name, g in df.groupby("test", sort=False):
        ea = g["axial_strain"].to_numpy(float)
        back = np.flatnonzero(np.diff(ea) < 0)
        if back.size:
            j = int(back[0]) + 1
            raise MeasuredDataError(
                f"{source}: test {name!r} unloads at data row {int(g.index[j]) + 1} (axial strain {ea[j - 1]:g} "
                f"then {ea[j]:g}: an unload-reload loop?); the model shears monotonically "
                "(allowed: each test's axial strain never decreasing; give the monotonic loading branch only)")
    return df


def read_compression(path: str | Path, sigma3_max_spread: float = SIGMA3_MAX_SPREAD) -> pd.DataFrame:
    """:func:`read_tidy` and :func:`check_compression`: the one reader of measured
    compression tests, for the calibration and the missing-effect workflow."""
    return check_compression(read_tidy(path, sigma3_max_spread), str(path))


def content_key(path: str | Path, n: int = 10) -> str:
    """The first ``n`` hex digits of the file's SHA-256 (an output folder keyed by content)."""
    import hashlib

    return hashlib.sha256(Path(path).read_bytes()).hexdigest()[:n]


def calibration_folder(cfg: dict) -> str:
    """The calibration's output folder: ``{results_root}/calibration`` for the LEAP-2015
    tests, ``{results_root}/calibration/<stem>-<content key>`` for a
    ``calibration.measured.file`` (relative to the repository, as calibration.fit reads
    it), so the fits of two files never share a folder. The calibrate rules write there,
    and a study run with ``study.contact: calibrated`` reads its calibration.json there."""
    root = f"{cfg['results_root']}/calibration"
    file = ((cfg.get("calibration") or {}).get("measured") or {}).get("file")
    if not file:
        return root
    path = Path(file) if Path(file).is_absolute() else REPO / file
    return f"{root}/{path.stem}-{content_key(path)}"


def _read_leap_file(f: Path) -> pd.DataFrame:
    m = _LEAP_NAME.match(f.stem)
    if not m:
        raise MeasuredDataError(f"{f}: not a LEAP file name (ottawa_f65_<TC|TE>_e<NNN>_s<kPa>.csv)")
    raw = pd.read_csv(f, comment="#")
    need = ["vertical_strain_pct", "volumetric_strain_pct", "deviator_stress_kPa",
            "pore_pressure_kPa", "horizontal_stress_kPa"]
    missing = [c for c in need if c not in raw.columns]
    if missing:
        raise MeasuredDataError(f"{f}: missing column(s) {', '.join(missing)}")
    sigma3 = float(raw["horizontal_stress_kPa"].iloc[0] - raw["pore_pressure_kPa"].iloc[0])
    ea = raw["vertical_strain_pct"].to_numpy(float) / 100.0
    # keep rows whose axial strain moves on (drops the repeated last rows)
    sign = 1.0 if m["mode"] == "TC" else -1.0
    keep = np.ones(len(ea), bool)
    last = -np.inf
    for i, v in enumerate(sign * ea):
        if v <= last:
            keep[i] = False
        else:
            last = v
    out = pd.DataFrame({
        "test": f.stem,
        "sigma3_kPa": sigma3,
        "axial_strain": ea,
        "volumetric_strain": raw["volumetric_strain_pct"].to_numpy(float) / 100.0,
        "deviator_kPa": raw["deviator_stress_kPa"].to_numpy(float),
        "mode": m["mode"],
        "e0": int(m["e"]) / 1000.0,
    })[keep]
    return out


def read_leap(dir: str | Path | None = None, modes=("TC",), e0=None) -> pd.DataFrame:
    """The LEAP-2015 Ottawa F65 tests in the tidy form, plus ``mode`` and ``e0``.

    ``modes``: which of "TC", "TE" to read; ``e0``: a void ratio (0.584, 0.604,
    0.724), a list of them, or None for all. Tests are ordered by e0, mode, sigma3.
    """
    d = Path(dir) if dir is not None else LEAP_DIR
    if not d.is_dir():
        raise MeasuredDataError(f"LEAP folder {d} does not exist")
    modes = (modes,) if isinstance(modes, str) else tuple(modes)
    bad = [m for m in modes if m not in ("TC", "TE")]
    if bad:
        raise MeasuredDataError(f"read_leap: mode(s) {bad} (allowed: TC, TE)")
    wanted = None
    if e0 is not None:
        wanted = [float(e0)] if np.isscalar(e0) else [float(x) for x in e0]
    parts = []
    for f in sorted(d.glob("ottawa_f65_*.csv")):
        m = _LEAP_NAME.match(f.stem)
        if not m or m["mode"] not in modes:
            continue
        e = int(m["e"]) / 1000.0
        if wanted is not None and not any(abs(e - w) < 5e-4 for w in wanted):
            continue
        parts.append(_read_leap_file(f))
    if not parts:
        raise MeasuredDataError(f"read_leap: no test in {d} with modes {modes} and e0 {e0}")
    df = pd.concat(parts, ignore_index=True)
    order = df.groupby("test", sort=False).first()[["e0", "mode", "sigma3_kPa"]].sort_values(
        ["e0", "mode", "sigma3_kPa"]).index
    df["test"] = pd.Categorical(df["test"], categories=list(order), ordered=True)
    df = df.sort_values("test", kind="stable")
    df["test"] = df["test"].astype(str)
    return validate_tidy(df.reset_index(drop=True), source=str(d))


def leap_to_tidy(dir: str | Path | None, out_csv: str | Path, modes=("TC",), e0=None,
                 sigma3_kPa=None) -> pd.DataFrame:
    """Convert LEAP files to a tidy CSV (written as ``.part``, then renamed).

    ``sigma3_kPa``: optional list of nominal confining stresses to keep (within 1 kPa).
    """
    df = read_leap(dir, modes=modes, e0=e0)
    if sigma3_kPa is not None:
        keep = np.zeros(len(df), bool)
        for s in np.atleast_1d(sigma3_kPa):
            keep |= np.abs(df["sigma3_kPa"].to_numpy() - float(s)) <= 1.0
        if not keep.any():
            raise MeasuredDataError(f"leap_to_tidy: no test at sigma3 {list(np.atleast_1d(sigma3_kPa))} kPa")
        df = df[keep].reset_index(drop=True)
    out = Path(out_csv)
    out.parent.mkdir(parents=True, exist_ok=True)
    part = out.with_name(out.name + ".part")
    with open(part, "w") as fh:
        fh.write("# Ottawa F65, LEAP-2015 GWU drained triaxial tests, converted by burrow.measured.leap_to_tidy\n")
        fh.write("# sigma3_kPa = horizontal - pore pressure of row 1; strains are fractions, compression "
                 "positive, volumetric positive in contraction; deviator_kPa = vertical - horizontal\n")
        df.to_csv(fh, index=False, float_format="%.8g")
    part.replace(out)
    return df
