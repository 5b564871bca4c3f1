"""The verification of the missing-effect workflow: DEM runs at the fitted parameters, on fresh packings."""
from __future__ import annotations


def verify_jobs(fitres: dict, dcfg: dict) -> list[dict]:
    """DEM runs at the fitted parameters: the baseline, the best single effect and its
    runner-up, and the best pair; each on the design seed (the curves shown) and on
    every ``verify_seeds`` packing (the gaps judged)."""
    seeds = [int(dcfg["seed"]), *(int(s) for s in dcfg.get("verify_seeds", []))]
    singles = [c for c in fitres["candidates"] if c.get("kind", "single") == "single"]
    pairs = [c for c in fitres["candidates"] if c.get("kind") == "pair" and not c.get("degenerate")]
    who = [fitres["baseline"]] + singles[: 2 if dcfg["verify_runner_up"] else 1] + pairs[:1]
    jobs = []
    for seed in seeds:
        for c in who:
            for s3 in sorted(set(fitres["tests"].values())):
                jobs.append({"group": "verify", "effect": c["name"], "u": c["u"], "t": 0.0,
                             "theta": c["theta"] if c["theta"] is not None else 0.0,
                             "seed": seed, "sigma3_kPa": float(s3), "params": c["model_params"]})
    return jobs
