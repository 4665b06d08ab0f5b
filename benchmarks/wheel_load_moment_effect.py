"""Issue 18 measurement: does the wheel load's moment about the steering axis in the truth change
the estimator's accuracy, once the estimator models what the tie-rod chain measures?

For each truth tyre (a .tir) the estimator is calibrated on that tyre's own file
(`tyrefric calibrate characteristic`, the user's workflow) and run on simulated drives with the
wheel-load moment in the truth and without it. Reported per tyre and drive set: the median
|fused mu_potential - true mu| over samples after 2 s where estimate_invalid (bit 24 of
flags_fl / flags_fr) is clear and the true utilisation >= 0.3.

    python benchmarks/wheel_load_moment_effect.py [--drives steady_high_mu,steady_low_mu,...]
        [--chassis ideal|realistic] [--duration 6] [--chain piezo|strain_gauge]

Every estimator wheel-load-moment mode is run on the same drives, so the matched pairs
(truth without - estimator none; truth with - estimator relative_to_reset, the piezo chain's
view) and the mismatches can be read off one table.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import pathlib
import sys
import tempfile

import numpy as np

import tyrefric
from tyrefric.cli import main as cli_main
from tyrefric.sim import simulate
from tyrefric.sim.config import load_sim_config

ROOT = pathlib.Path(__file__).resolve().parents[1]
TYRES = {"sedan_pac2002": ROOT / "tests/data/tyres/Sedan_Pac02Tire.tir",
         "pacejka2006_205_60R15": ROOT / "tests/data/tyres/pacejka2006_205_60R15.tir"}
ESTIMATE_INVALID = 1 << 24


def errors(sim, results, t_min=2.0, u_min=0.3):
    truth = sim.truth
    out = []
    for w in ("fl", "fr"):
        t = results["t"].to_numpy()
        mu_true = np.interp(t, truth["t"], truth[f"mu_{w}"])
        util = np.interp(t, truth["t"], truth[f"utilisation_{w}"])
        ok = ((results[f"flags_{w}"].to_numpy().astype(np.int64) & ESTIMATE_INVALID) == 0) & (t >= t_min) & (util >= u_min)
        out.append(np.abs(results[f"mu_potential_{w}"].to_numpy()[ok] - mu_true[ok]))
    return np.concatenate(out)


MODES = ("none", "relative_to_reset", "absolute")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--drives", default="steady_high_mu,steady_low_mu,mu_split,ramp_high_to_low")
    ap.add_argument("--chassis", choices=("realistic", "ideal"), default="ideal",
                    help="ideal (default): no toe, compliance steer, ratio error, relaxation or sensor biases; "
                         "realistic: the bundled sim config")
    ap.add_argument("--duration", type=float, default=None, help="seconds per drive (default: the scenario's)")
    ap.add_argument("--chain", choices=("piezo", "strain_gauge"), default="piezo",
                    help="the truth's tie-rod chain: piezo (zeroed at its reset; the bundled car) or strain_gauge "
                         "(absolute: the pairs without/none and with/absolute are then matched exactly, no reset "
                         "state to model)")
    ap.add_argument("--config", default=str(tyrefric.default_config_path()), help="estimator config to calibrate")
    args = ap.parse_args(argv)
    import tomlkit

    base = load_sim_config()
    if args.chassis == "ideal":
        base = base.ideal_car()
    drives = args.drives.split(",")
    print(f"estimator config {args.config} calibrated on each truth tyre's own .tir; chassis {args.chassis}; "
          f"tie-rod chain {args.chain}; "
          f"drives {', '.join(drives)}")
    print("median |mu_potential - mu| [-] (samples), estimator vertical_load_moment = none / relative_to_reset / absolute")
    print(f"{'truth tyre':<24} {'truth moment':<13} " + " ".join(f"{m:>22}" for m in MODES))
    with tempfile.TemporaryDirectory() as tmp:
        for name, tir in TYRES.items():
            cfg = pathlib.Path(tmp) / f"{name}.toml"
            with contextlib.redirect_stdout(io.StringIO()):
                if cli_main(["calibrate", "characteristic", str(tir), "--config", args.config, "-o", str(cfg)]) != 0:
                    return 1
            configs = {}
            for mode in MODES:
                doc = tomlkit.parse(cfg.read_text())
                doc["estimator"]["vertical_load_moment"] = mode
                path = pathlib.Path(tmp) / f"{name}_{mode}.toml"
                path.write_text(tomlkit.dumps(doc))
                configs[mode] = tyrefric.load_config(path)
            for moment in (False, True):
                errs = {mode: [] for mode in MODES}
                for drive in drives:
                    sim = simulate(drive, base.with_truth_tyre(tir), duration_s=args.duration,
                                   wheel_load_moment=moment, tie_rod_chain=args.chain)
                    for mode in MODES:
                        # A fresh estimator per drive (its state would carry the previous drive's time base).
                        errs[mode].append(errors(sim, tyrefric.Estimator(configs[mode]).run(sim.sensors)))
                cells = []
                for mode in MODES:
                    e = np.concatenate(errs[mode])
                    cells.append(f"{np.median(e) if e.size else float('nan'):.3f} ({e.size:>5})")
                print(f"{name:<24} {'with' if moment else 'without':<13} " + " ".join(f"{c:>22}" for c in cells),
                      flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
