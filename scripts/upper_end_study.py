"""The estimate's upper end, measured (docs/method.md 6, "The estimate's upper end").

The scorecard's calibrated matrix (every unworn truth tyre under tests/data/tyres, calibrated on
its own file; the 14 drives), with [estimator] keys set, per seed: coverage (u >= 0.3), worst
p95, and the valid samples after 2 s more than 0.15 off at any utilisation outside the 50 ms
after a surface step, which the scorecard's u >= 0.3 columns leave out.

    python scripts/upper_end_study.py --seeds 1,3 --set model_upper_bound_sigmas=1.0

About a minute per seed on two cores.
"""
from __future__ import annotations

import argparse
import multiprocessing
import pathlib
import sys
import tempfile

import numpy as np

import tyrefric
from tyrefric import accuracy, evaluation
from tyrefric.config import read_document
from tyrefric.sim.run import simulate


def _parse_set(text: str):
    """KEY=NUMBER as (key, number); raises ValueError with the one line to print."""
    key, sep, value = text.partition("=")
    if not sep or not key:
        raise ValueError(f"--set {text!r}: expected KEY=NUMBER")
    try:
        return key, float(value)
    except ValueError:
        raise ValueError(f"--set {key}: expected a number, got {value!r}") from None


def _job(args):
    config_path, levels, tyre_file, drive, seed = args
    doc = read_document(config_path)
    doc["estimator"] = dict(doc["estimator"], **levels)
    sim = simulate(drive, accuracy.sim_config_for(tyre_file), seed=seed, frames=False)
    results = tyrefric.Estimator(tyrefric.config_from_mapping(doc)).run(sim.sensors)
    t = results["t"].to_numpy()
    rows = []
    for wheel in ("fl", "fr"):
        s = accuracy.score(results, sim.truth, wheel)
        mu = evaluation.truth_at(sim.truth, t, "mu", wheel)
        valid = (evaluation.valid_mask(results, wheel) & (t >= t[0] + accuracy.SKIP_S)
                 & ~accuracy.after_step(sim.truth, t, wheel))
        wrong = valid & (np.abs(results[f"mu_potential_{wheel}"].to_numpy() - mu) > accuracy.WRONG_THRESHOLD)
        rows.append((seed, s["coverage"], s["p95_abs_error"], int(wrong.sum())))
    return rows


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", default="1,2,3", help="comma-separated noise seeds")
    parser.add_argument("--set", dest="levels", action="append", default=[],
                        help="an [estimator] key and its number, e.g. model_upper_bound_sigmas=1.0")
    args = parser.parse_args(argv)
    try:
        seeds = [int(s) for s in args.seeds.split(",")]
    except ValueError:
        print(f"--seeds: expected comma-separated integers, got {args.seeds!r}", file=sys.stderr)
        return 2
    try:
        levels = dict(_parse_set(text) for text in args.levels)
    except ValueError as e:
        print(e, file=sys.stderr)
        return 2
    tyres = sorted(accuracy.default_tyre_dir().glob("*.tir"))
    with tempfile.TemporaryDirectory() as tmp:
        configs = {t: accuracy.estimator_configs(t, pathlib.Path(tmp) / t.stem)["calibrated"] for t in tyres}
        try:  # a bad key or value: one line naming it, before the matrix runs
            for path in configs.values():
                doc = read_document(path)
                doc["estimator"] = dict(doc["estimator"], **levels)
                tyrefric.config_from_mapping(doc)
        except tyrefric.ConfigError as e:
            print(f"--set: {e}", file=sys.stderr)
            return 2
        jobs = [(configs[t], levels, t, d, s) for s in seeds for t in tyres for d in accuracy.all_drives()]
        with multiprocessing.Pool(2) as pool:
            rows = [r for rs in pool.map(_job, jobs) for r in rs]
    print(f"[estimator] {levels or 'as bundled'}")
    for seed in seeds:
        mine = [r for r in rows if r[0] == seed]
        print(f"seed {seed}: coverage {np.mean([r[1] for r in mine]):.3f}  "
              f"worst p95 {np.nanmax([r[2] for r in mine]):.3f}  "
              f"valid samples more than {accuracy.WRONG_THRESHOLD:g} off at any u off the steps {sum(r[3] for r in mine)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
