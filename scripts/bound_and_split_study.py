"""Two prototypes measured and not kept (docs/method.md 6 "Why the trail does not tighten the
bound", docs/method.md 8 on `mu_split`), on the estimator's own per-wheel outputs with the
calibrated tables of the scorecard (seed 1 unless --seeds):

    # a lower bound from the shortest trail each sample is consistent with, k sigma short
    python scripts/bound_and_split_study.py lower-bound --k 2
    # "one mu under both front wheels", fitted to both tyre moments (0.5 s means)
    python scripts/bound_and_split_study.py joint-split

lower-bound prints per tyre, wear, drive and wheel the median published bound and the
prototype's, and the worst excess of each over the true mu. joint-split prints the 5th, 50th and
95th percentiles of the smallest chi^2 of the homogeneous hypothesis on the samples where the
two surfaces differ by 0.3 or more ("split") and where they are the same ("homog").
A few minutes each.
"""
from __future__ import annotations

import argparse
import pathlib
import sys
import tempfile

import numpy as np

import tyrefric
from tyrefric import accuracy, evaluation
from tyrefric.brush import Regime
from tyrefric.calibration.characteristic import from_config
from tyrefric.estimator import wheel_inversion
from tyrefric.sim.run import simulate

SPLIT_DRIVES = ("mu_split", "mu_split_low_left", "mu_split_low_right")


def _runs(drives, wears, seeds):
    """(truth tyre, drive, seed, table, config dict, results, truth) for the calibrated tables."""
    work = pathlib.Path(tempfile.mkdtemp(prefix="bound_and_split_"))
    for tyre in sorted(accuracy.default_tyre_dir().glob("*.tir")):
        cfg = tyrefric.load_config(accuracy.estimator_configs(tyre, work / tyre.stem)["calibrated"])
        table = from_config(cfg)
        for tt in accuracy.truth_tyres([tyre], work / "worn"):
            if tt.wear not in wears:
                continue
            for drive in drives:
                for seed in seeds:
                    sim = simulate(drive, accuracy.sim_config_for(tt.property_file), seed=seed, frames=False)
                    yield tt, drive, seed, table, cfg, tyrefric.Estimator(cfg).run(sim.sensors), sim.truth


def lower_bound(args) -> None:
    for tt, drive, seed, table, cfg, res, truth in _runs(args.drives, args.wears, args.seeds):
        t = res["t"].to_numpy()
        settled = t > 2.0
        line = f"{tt.name:40s} {drive:20s} s{seed}"
        for w in ("fl", "fr"):
            fy, mz, fz, a = (res[f"{c}_{w}"].to_numpy() for c in ("fy", "mz_tyre", "fz", "half_contact_length"))
            # The sample's sigma as the estimator's inversion has it (docs/method.md 6): noise and model error.
            sigmas = wheel_inversion(cfg, fy, mz, fz, a)
            s_mz, s_fy = sigmas["mz_std"], sigmas["fy_std"]
            fy_short = np.sign(fy) * np.maximum(np.abs(fy) - args.k * s_fy, 1.0)
            mz_short = np.sign(mz) * np.maximum(np.abs(mz) - args.k * s_mz, 0.0)
            mirror = -1.0 if w == "fr" else 1.0  # the table is the left tyre's; the right reads it mirrored
            r = table.invert(mirror * fy_short, mirror * mz_short, fz)
            on_branch = (r.regime == int(Regime.partial_sliding)) & np.isfinite(r.mu_potential_mz)
            published = res[f"mu_potential_lower_{w}"].to_numpy()
            prototype = np.where(on_branch, np.maximum(published, r.mu_potential_mz), published)
            mu = evaluation.truth_at(truth, t, "mu", w)
            line += (f" | {w} mu {np.mean(mu[settled]):.2f} bound {np.median(published[settled]):.2f}"
                     f"->{np.median(prototype[settled]):.2f} excess {np.max((published - mu)[settled]):+.3f}"
                     f"->{np.max((prototype - mu)[settled]):+.3f}")
        print(line, flush=True)


def _homogeneous_chi2(table, fy_axle, slip, fz, mz, reset, scale_error, relative, force_error):
    """The smallest chi^2 over mu of 'one mu under both wheels' (docs/method.md 8)."""
    best = np.inf
    for mu in np.arange(0.15, 1.405, 0.01):
        f_left = table.lateral_force(slip[0], fz[0], mu)
        f_right = -table.lateral_force(-slip[1], fz[1], mu)  # the right wheel reads the table mirrored
        if not f_left * f_right > 0.0:
            continue
        fy = (fy_axle * f_left / (f_left + f_right), fy_axle * f_right / (f_left + f_right))
        u = [abs(fy[i]) / (mu * fz[i]) for i in range(2)]
        if max(u) > 1.0:
            continue
        pred, sigma = [], []
        for i, mirror in ((0, 1), (1, -1)):
            sign = int(np.sign(mirror * fy[i]))
            lo, hi = table.observable_utilisation(fz[i], mu, sign)
            trail = float(table.apparent_trail(min(max(u[i], lo), hi), fz[i], mu, sign)) if hi > lo else 0.0
            pred.append(-fy[i] * trail)
            sigma.append(np.sqrt(reset ** 2 + 1.0 + 0.25 + (relative * pred[-1]) ** 2))
        # The common trail scale s (prior 1 +- scale_error): weighted least squares.
        num = sum(mz[i] * pred[i] / sigma[i] ** 2 for i in range(2)) + 1.0 / scale_error ** 2
        den = sum(pred[i] ** 2 / sigma[i] ** 2 for i in range(2)) + 1.0 / scale_error ** 2
        s = num / den
        chi2 = sum(((mz[i] - s * pred[i]) / sigma[i]) ** 2 for i in range(2)) + ((s - 1.0) / scale_error) ** 2
        chi2 += ((fy_axle - f_left - f_right) / (force_error * abs(f_left + f_right))) ** 2
        best = min(best, chi2)
    return best


def joint_split(args) -> None:
    window = 100  # 0.5 s at 200 Hz
    for tt, drive, seed, table, cfg, res, truth in _runs(args.drives, args.wears, args.seeds):
        reset = cfg.to_dict()["estimator"]["model_error"].get("reset_moment", 0.0)
        t = res["t"].to_numpy()
        mean = {c: res[c].rolling(window, min_periods=window).mean().to_numpy()
                for c in ("fy_front", "slip_angle_fl", "slip_angle_fr", "fz_fl", "fz_fr", "mz_tyre_fl", "mz_tyre_fr")}
        gap = np.abs(evaluation.truth_at(truth, t, "surface_mu", "fl") - evaluation.truth_at(truth, t, "surface_mu", "fr"))
        chi2, split = [], []
        for i in range(0, t.size, 20):
            if t[i] < 2.0 or not np.isfinite(mean["fy_front"][i]) or abs(mean["fy_front"][i]) < 500.0:
                continue
            chi2.append(_homogeneous_chi2(
                table, mean["fy_front"][i], (mean["slip_angle_fl"][i], mean["slip_angle_fr"][i]),
                (mean["fz_fl"][i], mean["fz_fr"][i]), (mean["mz_tyre_fl"][i], mean["mz_tyre_fr"][i]),
                reset, 0.15, 0.08, 0.20))
            split.append(gap[i] >= accuracy.SPLIT_MIN)
        chi2, split = np.asarray(chi2), np.asarray(split, dtype=bool)

        def q(a):
            return np.round(np.percentile(a, [5, 50, 95]), 1).tolist() if a.size else "-"

        print(f"{tt.name:40s} {drive:20s} s{seed} split {q(chi2[split])} homog {q(chi2[~split])}", flush=True)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="study", required=True)
    lb = sub.add_parser("lower-bound")
    lb.add_argument("--k", type=float, default=2.0, help="sigmas short of the measured trail and force")
    lb.add_argument("--drives", default=",".join(SPLIT_DRIVES + ("circle_mu03_ccw", "ramp_high_to_low")))
    js = sub.add_parser("joint-split")
    js.add_argument("--drives", default=",".join(SPLIT_DRIVES + ("circle_mu03_ccw", "circle_mu10_ccw", "steady_low_mu")))
    for s in (lb, js):
        s.add_argument("--seeds", default="1")
        s.add_argument("--wears", default=",".join((accuracy.AS_CALIBRATED,) + tuple(accuracy.WEAR_VARIANTS)))
    a = p.parse_args(argv)
    a.drives, a.wears = a.drives.split(","), a.wears.split(",")
    try:
        a.seeds = [int(s) for s in a.seeds.split(",")]
    except ValueError:
        print(f"bound_and_split_study: --seeds {a.seeds!r}: expected comma-separated integers", file=sys.stderr)
        return 2
    (lower_bound if a.study == "lower-bound" else joint_split)(a)
    return 0


if __name__ == "__main__":
    sys.exit(main())
