"""Issue 12 measurement: what the forces can tell, a ceiling on the scorecard's coverage.

For each unworn truth tyre of the scorecard (tests/data/tyres) and each of its drives, the estimator
calibrated on that tyre's own .tir (the scorecard's `calibrated` configuration) runs on the
simulated sensor streams. On the scored samples (after 2 s, true utilisation >= 0.3; every
--stride-th), its per-wheel Fy and Mz, averaged over a centred --window (an estimator that follows
a change within 0.5 s cannot average longer), differ from the truth's by the sensor chain's error.
`tyrefric.evaluation.consistent_friction` then gives the friction levels that the truth tyre
itself (the best characteristic an estimator could have) cannot exclude, for an error ellipse
whose half-widths are set per drive and wheel by the case:

  chain      the RMS of the averaged Fy and Mz errors (what an honest sigma has to cover)
  fy_exact   Fy known (to 1 N), Mz to its RMS error
  mz_exact   Mz known (to 0.05 N m), Fy to its RMS error
  offsets    the errors' spread about their mean on the drive (the chain's constant offsets
             calibrated away: split bias, reset state, zero)

A sample is identifiable to +-k when that interval is no wider than 2k: k = 0.08 is the
estimator's validity limit (max_valid_std), k = 0.15 the scorecard's "confidently wrong" line.
Printed per case: the mean share over drives and wheels (the scorecard's coverage average), next to
the estimator's own coverage on the same samples.

    python benchmarks/observability_ceiling.py [--drives a,b] [--seeds 1] [--window 0.5] [--stride 10]
"""

from __future__ import annotations

import argparse
import pathlib
import sys
import tempfile
from multiprocessing import Pool

import numpy as np
import pandas as pd

import tyrefric
from tyrefric import accuracy, evaluation
from tyrefric.sim.run import simulate
from tyrefric.sim.truth_tyre import make_truth_tyre

ROOT = pathlib.Path(__file__).resolve().parents[1]
TYRES = ("Sedan_Pac02Tire", "pacejka2006_205_60R15", "pacejka2006_205_60R15_ltr05")
CASES = ("chain", "fy_exact", "mz_exact", "offsets")
LIMITS = (0.08, 0.15)
FY_KNOWN, MZ_KNOWN = 1.0, 0.05  # [N], [N m]: "exact" and the floor of every half-width


def half_widths(case: str, fy_error: np.ndarray, mz_error: np.ndarray):
    rms = lambda e: float(np.sqrt(np.mean(e * e)))  # noqa: E731
    if case == "chain":
        return max(rms(fy_error), FY_KNOWN), max(rms(mz_error), MZ_KNOWN)
    if case == "fy_exact":
        return FY_KNOWN, max(rms(mz_error), MZ_KNOWN)
    if case == "mz_exact":
        return max(rms(fy_error), FY_KNOWN), MZ_KNOWN
    return max(float(np.std(fy_error)), FY_KNOWN), max(float(np.std(mz_error)), MZ_KNOWN)


def job(args):
    tyre_name, drive, seed, window, stride, config_path = args
    sim_config = accuracy.sim_config_for(ROOT / "tests/data/tyres" / f"{tyre_name}.tir")
    sim = simulate(drive, sim_config, seed=seed, frames=False)
    estimator_config = tyrefric.load_config(config_path)
    truth_tyre = make_truth_tyre(sim_config, sim.config.vehicle)
    results = tyrefric.Estimator(estimator_config).run(sim.sensors)
    t = results["t"].to_numpy()
    n = max(1, int(round(window / float(np.median(np.diff(t))))))
    rows = []
    for wheel, side in (("fl", "left"), ("fr", "right")):
        truth = {k: evaluation.truth_at(sim.truth, t, k, wheel) for k in ("fy", "mz", "fz", "mu", "utilisation")}
        scored = (t > 2.0) & (truth["utilisation"] >= 0.3)
        if not scored.any():
            continue
        mean = lambda x: pd.Series(x).rolling(n, center=True, min_periods=1).mean().to_numpy()  # noqa: E731
        fy_error = mean(results[f"fy_{wheel}"].to_numpy()) - truth["fy"]
        mz_error = mean(results[f"mz_tyre_{wheel}"].to_numpy()) - truth["mz"]
        picked = np.flatnonzero(scored)[::stride]
        row = {"tyre": tyre_name, "drive": drive, "seed": seed, "wheel": wheel, "samples": len(picked),
               "fy_error_mean": float(np.mean(fy_error[scored])), "mz_error_mean": float(np.mean(mz_error[scored])),
               "coverage": float(np.mean(evaluation.valid_mask(results, wheel)[picked]))}
        for case in CASES:
            hfy, hmz = half_widths(case, fy_error[scored], mz_error[scored])
            widths = np.array([evaluation.consistent_friction(truth_tyre, side, truth["fy"][i], truth["mz"][i],
                                                              truth["fz"][i], hfy, hmz).width for i in picked])
            for k in LIMITS:
                row[f"{case}_{k:g}"] = float(np.mean(widths <= 2.0 * k))  # nan (no fit) counts as not identified
        rows.append(row)
    return rows


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--drives", default="", help="comma-separated scorecard drives (default: all)")
    parser.add_argument("--seeds", default="1")
    parser.add_argument("--window", type=float, default=0.5, help="centred averaging window [s]")
    parser.add_argument("--stride", type=int, default=10, help="every n-th scored sample")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--csv", default="", help="also write the per-drive rows here")
    args = parser.parse_args(argv)
    drives = [d for d in args.drives.split(",") if d] or list(accuracy.all_drives())
    unknown = sorted(set(drives) - set(accuracy.all_drives()))
    if unknown:
        print(f"--drives: unknown drive {unknown[0]!r}", file=sys.stderr)
        return 2
    seeds = [int(s) for s in args.seeds.split(",")]
    with tempfile.TemporaryDirectory() as tmp:
        configs = {name: accuracy.estimator_configs(ROOT / "tests/data/tyres" / f"{name}.tir",
                                                    pathlib.Path(tmp) / name)["calibrated"] for name in TYRES}
        jobs = [(name, d, s, args.window, args.stride, str(configs[name])) for name in TYRES for d in drives for s in seeds]
        with Pool(args.workers) as pool:
            rows = pd.DataFrame([r for rs in pool.map(job, jobs) for r in rs])
    if args.csv:
        rows.to_csv(args.csv, index=False)
    print(f"share of scored samples whose friction an exact truth tyre pins down (mean over {len(rows)} "
          f"drive-wheels; window {args.window:g} s, seeds {args.seeds})")
    print("| case | " + " | ".join(f"to +-{k:g}" for k in LIMITS) + " |")
    print("|---|" + "---|" * len(LIMITS))
    for case in CASES:
        print(f"| {case} | " + " | ".join(f"{rows[f'{case}_{k:g}'].mean():.3f}" for k in LIMITS) + " |")
    print(f"| estimator's own coverage, same samples | {rows['coverage'].mean():.3f} | |")
    by_wheel = rows.groupby("wheel")[[f"chain_{LIMITS[0]:g}", f"offsets_{LIMITS[0]:g}", "coverage"]].mean()
    print("\nper wheel (chain and offsets to +-0.08, estimator coverage):")
    print(by_wheel.round(3).to_string())
    return 0


if __name__ == "__main__":
    sys.exit(main())
