"""Size of PFC3D's spin rotation of the stored shear and rolling moment (issue 13, defect 4).

Runs the same drained triaxial test (same specimen, seed and parameters) twice:
with rrlinear's default ``spinRotation on`` (stored shear displacement and rolling
moment turned about the contact normal by the pair's mean spin) and with
``spinRotation off`` (stock LIGGGHTS: projected only). Prints the peak stress
ratio q/p, the axial strain at the peak, the volumetric strain at the end and
the maximum dilatancy rate -d eps_v / d eps_a of each, and their differences.

    python benchmarks/bench_spin_rotation.py [--preset quick] [--sigma3 100] [--void-ratio 0.6] [--growth-friction-deg 0]
"""
from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import numpy as np

import burrow  # noqa: F401  (sets the isolated MPI singleton)
from burrow import liggghts, triaxial
from burrow.triaxial.run import run_into


def spin_off(text: str) -> str:
    """The deck with rrlinear's spinRotation off (wall fixes take model settings after the mesh list)."""
    out = []
    for line in text.splitlines(keepends=True):
        if "rolling_friction ${rolling}" in line:
            line = line.replace("rolling_friction ${rolling}", "rolling_friction rrlinear")
            if "wall/gran" in line:
                line = line.replace('criticalDamping on"', 'criticalDamping on spinRotation off"')
            else:
                line = line.replace("rolling_friction rrlinear", "rolling_friction rrlinear spinRotation off")
        out.append(line)
    return "".join(out)


def one(rundir: Path, deck: Path, params: dict, sigma3: float, preset: dict, cfg: dict) -> dict:
    rundir.mkdir(parents=True)
    exe = liggghts.engine_path(cfg["engine"]["binary"])
    meta = run_into(rundir, params, sigma3, preset, 1, exe, cfg, deck=deck)
    c = np.genfromtxt(rundir / "curve.csv", delimiter=",", names=True)
    ratio = c["deviator_kPa"] / c["mean_kPa"]
    k = int(np.argmax(ratio))
    dil = -np.gradient(c["volumetric_strain"], c["axial_strain"])
    return {"peak_q_over_p": float(ratio[k]), "strain_at_peak": float(c["axial_strain"][k]),
            "eps_v_end": float(c["volumetric_strain"][-1]), "max_dilatancy": float(dil.max()),
            "wall_s": meta["wall_time_s"]}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--preset", default="quick")
    ap.add_argument("--sigma3", type=float, default=100.0)
    ap.add_argument("--void-ratio", type=float, default=0.60)
    ap.add_argument("--growth-friction-deg", type=float, default=0.0,
                    help="friction during the radius growth (0: the dense specimen of tests/test_triaxial.py)")
    args = ap.parse_args()
    cfg = triaxial.load_cfg()
    params = triaxial.normalise_params({"void_ratio": args.void_ratio}, cfg)
    preset = triaxial.resolve_preset({"base": args.preset, "growth_friction_deg": args.growth_friction_deg}, cfg)
    text = triaxial.DECK.read_text()
    assert "rolling_friction ${rolling}" in text
    res = {}
    with tempfile.TemporaryDirectory(prefix="spin-") as tmp:
        for spin in ("on", "off"):
            deck = Path(tmp) / f"in.triaxial_{spin}.liggghts"
            deck.write_text(text if spin == "on" else spin_off(text))
            res[spin] = one(Path(tmp) / spin, deck, params, args.sigma3, preset, cfg)
    print(f"triaxial preset {args.preset}, sigma3 = {args.sigma3:g} kPa, e = {args.void_ratio:g}, seed 1")
    for key in ("peak_q_over_p", "strain_at_peak", "eps_v_end", "max_dilatancy", "wall_s"):
        on, off = res["on"][key], res["off"][key]
        rel = f"{100 * (on - off) / abs(off):+.2f} %" if off else ""
        print(f"  {key:15s} spin rotation on {on:.5g}   off {off:.5g}   difference {on - off:+.4g} {rel}")


if __name__ == "__main__":
    main()
