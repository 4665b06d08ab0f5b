"""The main job (``tyrefric demo``): the thesis' four drives through the whole chain.

For each drive: simulate (truth + sensors + candump log of the four buses) → the
estimator → error statistics against the truth → figures in the thesis' layout.
The chain from the log is ``tyrefric.replay`` (candump → C++ reader and decoder →
signal conversion → estimator) when it is installed; otherwise the estimator runs on the
simulated sensor DataFrame (the values the frames carry), and the report says so.

Three estimator configurations are compared, so the table shows what the tyre
characteristic costs and what calibrating it buys: the thesis' brush inversion with the
footprint half length, the brush inversion with an effective half length a_eff = 3·t0(Fz)
taken from the truth tyre's zero-slip trail (docs/method.md 4, ``half_length_source =
"effective_trail"``), and the calibrated characteristic T(u; Fz, mu) of the truth tyre
(``tyrefric calibrate characteristic`` on its property file with the simulation's LTR/LRES,
docs/characteristic.md; the same table as the bundled ``golf_mk5_variant_calibrated.toml``).
"""

from __future__ import annotations

import copy
import pathlib
import time
from dataclasses import dataclass, field
from typing import Dict, List, Sequence

import numpy as np
import pandas as pd

from tyrefric import _files, evaluation
from tyrefric.progress import ProgressBar
from tyrefric.sim.config import SimConfig, load_sim_config
from tyrefric.sim.run import simulate
from tyrefric.sim.scenarios import SCENARIOS

DRIVES = ("steady_high_mu", "steady_low_mu", "mu_split", "ramp_high_to_low")


def zero_slip_trail_table(sim_config: SimConfig, loads_n: Sequence[float] = (1500, 2500, 3500, 4500, 5500, 6500, 7500),
                          slip_angle: float = np.radians(1.0)) -> Dict[str, List[float]]:
    """Near-linear apparent trail t0(Fz) = -Mz/Fy of the truth tyre at 1 deg slip (utilisation about
    0.2): what the estimator's online t0 learner sees (it accepts mu_used < 0.3, slip < 2 deg). At
    smaller slip the residual torque makes -Mz/Fy grow without bound, so "zero slip" is not usable."""
    from tyrefric.sim.truth_tyre import make_truth_tyre

    tyre = make_truth_tyre(sim_config, sim_config.vehicle)
    fz = np.asarray(loads_n, dtype=float)
    out = tyre.evaluate(np.full(fz.shape, slip_angle), fz, np.ones(fz.shape))
    return {"fz_n": fz.tolist(), "trail_m": np.round(out.apparent_trail, 6).tolist()}


def calibration_loads(valid_min_n: float, valid_max_n: float) -> List[float]:
    """Loads for the characteristic table covering the wheel-load sensor's valid range: the range's
    ends rounded outwards (down to 100 N, up to 1000 N) and the whole kilonewtons between."""
    from tyrefric.calibration.characteristic import covering_loads

    return covering_loads(valid_min_n, valid_max_n)


def calibrated_config(sim_config: SimConfig, base: pathlib.Path, out: pathlib.Path) -> pathlib.Path:
    """``base`` calibrated for the simulation's Magic Formula truth tyre by the user's workflow,
    ``tyrefric calibrate characteristic`` (the table with its force curve, the cornering stiffness,
    the piezo reset state; docs/characteristic.md): its property file with the simulation's LTR and
    LRES, at loads covering the estimator's valid wheel-load range. ``min_slope`` scales with LTR
    (T and its slope scale with it). Written to ``out``."""
    import contextlib
    import io

    from tyrefric.cli import main

    tyre = sim_config.truth_tyre
    valid = sim_config.vehicle["sensors"]["wheel_load"]["valid_kg"]
    loads = calibration_loads(valid[0] * 9.80665, valid[1] * 9.80665)
    if out.exists():
        out.unlink()
    args = ["calibrate", "characteristic", str(tyre.property_file), "--config", str(base), "-o", str(out),
            "--loads", ",".join(f"{v:g}" for v in loads),
            "--tir-scaling", f"LTR={tyre.trail_scaling:g},LRES={tyre.residual_torque_scaling:g}",
            "--min-slope", f"{0.01 * tyre.trail_scaling:g}"]
    with contextlib.redirect_stdout(io.StringIO()) as printed:
        code = main(args)
    if code != 0:
        raise RuntimeError(f"tyrefric {' '.join(args)} failed ({code}): {printed.getvalue()}")
    return out


def estimator_configs(sim_config: SimConfig, out_dir: pathlib.Path) -> Dict[str, pathlib.Path]:
    """The estimator configurations the demo compares (written into the output folder)."""
    from tyrefric.config import to_toml

    base = sim_config.vehicle_config_path
    effective = copy.deepcopy(sim_config.vehicle)
    effective["tyre"]["half_length_source"] = "effective_trail"
    trail = zero_slip_trail_table(sim_config)
    effective["tyre"]["zero_slip_trail"] = {"model": "table", **trail}
    path = out_dir / "config_effective_trail.toml"
    path.write_text("# Estimator config for the demo: the bundled car with a_eff = 3 t0(Fz) from the simulation's\n"
                    "# truth tyre (apparent trail at 1 deg slip; docs/method.md 4). Generated by `tyrefric demo`.\n"
                    + to_toml(effective))
    configs = {"brush_footprint": base, "brush_effective_trail": path}
    if sim_config.truth_tyre.model == "magic_formula":
        configs["calibrated_table"] = calibrated_config(sim_config, pathlib.Path(base), out_dir / "config_calibrated.toml")
    return configs


def _chain():
    """(name, callable(sim_result, log_path, config_path) -> results DataFrame): the full chain,
    candump log -> C++ reader and decoder -> signal supervision -> estimator (tyrefric.replay)."""
    from tyrefric.pipeline import replay

    def run(sim, log, cfg):
        # replay's t is the time since the log's first frame, which the simulator puts at the
        # drive's t = 0: the truth's time axis.
        return replay(str(log), config=str(cfg))

    return "candump log -> C++ reader/decoder/supervisor -> estimator (tyrefric.replay)", run


def run_estimator(sensors: pd.DataFrame, config_path) -> pd.DataFrame:
    """``tyrefric.Estimator(load_config(path)).run(sensors)``: the estimator on the simulated
    sensor DataFrame, without the CAN layer (tests that isolate the estimator use it)."""
    import tyrefric

    return tyrefric.Estimator(tyrefric.load_config(str(config_path))).run(sensors)


@dataclass
class DriveReport:
    drive: str
    errors: Dict[str, List[evaluation.WheelErrors]]  # per estimator configuration
    figures: List[pathlib.Path] = field(default_factory=list)
    seconds: float = 0.0
    log_check: str = ""


def check_log(path: pathlib.Path) -> str:
    """Read the candump log back with the C++ reader (``tyrefric._core.can``): every line must parse,
    in time order. Returns a one-line summary; raises ValueError if the log is not clean."""
    from tyrefric import _core

    stats = dict(_core.can.read_candump_frames(str(path), False)["stats"])
    summary = (f"{stats['frames']} frames on {', '.join(stats['interfaces'])}, {stats['bad_lines']} bad lines, "
               f"{stats['time_reversals']} time reversals (C++ candump reader)")
    if stats["bad_lines"] or stats["time_reversals"]:
        raise ValueError(f"{path}: {summary}")
    return summary


def run_demo(out_dir: pathlib.Path, drives: Sequence[str] = DRIVES, *, duration_scale: float = 1.0,
             figures: bool = True, stream=None) -> List[DriveReport]:
    out_dir = pathlib.Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    sim_config = load_sim_config()
    configs = estimator_configs(sim_config, out_dir)
    chain_name, chain = _chain()
    reports = []
    with ProgressBar("demo", stream=stream) as bar:
        n = len(drives)
        for i, drive in enumerate(drives):
            start = time.monotonic()
            scenario = SCENARIOS[drive]
            sim = simulate(drive, sim_config, duration_s=scenario.duration_s * duration_scale,
                           progress=bar.sub(i / n, (i + 0.4) / n))
            paths = sim.write(out_dir / drive)
            log_check = check_log(paths["can"])
            errors = {}
            results_main = None
            for j, (label, cfg) in enumerate(configs.items()):
                results = chain(sim, paths["can"], cfg)
                _files.write_csv(results, out_dir / drive / f"results_{label}.csv", "%.9g")
                errors[label] = evaluation.evaluate(results, sim.truth)
                if results_main is None or label == "brush_effective_trail":
                    results_main = results
                bar((i + 0.4 + 0.2 * (j + 1)) / n)
            if not figures:
                bar((i + 1) / n)
            report = DriveReport(drive, errors, log_check=log_check)
            if figures:
                from tyrefric import plots

                report.figures = plots.drive_figures(drive, sim.sensors, results_main, sim.truth, out_dir / "figures",
                                                     estimator="brush_effective_trail",
                                                     config=configs["brush_effective_trail"].name,
                                                     progress=bar.sub((i + 0.8) / n, (i + 1) / n))
            report.seconds = time.monotonic() - start
            reports.append(report)
            bar((i + 1) / n)
    _print_summary(reports, chain_name, out_dir, stream)
    return reports


def summary_frame(reports: Sequence[DriveReport]) -> pd.DataFrame:
    rows = []
    for rep in reports:
        for label, errs in rep.errors.items():
            frame = evaluation.as_frame(errs, rep.drive)
            frame.insert(1, "estimator", label)
            rows.append(frame)
    return pd.concat(rows, ignore_index=True) if rows else pd.DataFrame()


def _print_summary(reports, chain_name: str, out_dir: pathlib.Path, stream=None) -> None:
    import sys

    stream = stream or sys.stdout
    table = summary_frame(reports)
    table.to_csv(out_dir / "summary.csv", index=False)
    print(f"chain: {chain_name}", file=stream)
    for rep in reports:
        print(f"  {rep.drive}: can.log {rep.log_check}", file=stream)
    print("fused mu_potential against the truth (the simulation's Magic Formula tyre) over the valid stretches;",
          file=stream)
    print("estimator: brush_footprint = thesis brush inversion, footprint a; brush_effective_trail = brush with",
          file=stream)
    print("a_eff = 3 t0; calibrated_table = the truth tyre's calibrated characteristic (docs/characteristic.md)",
          file=stream)
    print("mu_used / mu_available: truth / estimate means; follow: time to follow each surface change [s]", file=stream)
    print("lower: mean of the published lower bound mu_potential_lower over every sample, valid or not", file=stream)
    print("'-': no valid sample to judge (the estimator said 'unknown' throughout); a change 'unknown': "
          "nothing valid after it, 'never': valid after it but not followed", file=stream)
    view = pd.DataFrame({
        "drive": table["drive"], "estimator": table["estimator"], "wheel": table["wheel"],
        "mu_true": table["mu_true_mean"], "mu_pot": table["mu_estimate_mean"], "bias": table["bias"],
        "rmse": table["rmse"], "p95": table["p95_abs_error"], "valid": table["coverage"],
        "used_true": table["mu_used_true_mean"], "used_est": table["mu_used_estimate_mean"],
        "avail_true": table["mu_available_true_mean"], "avail_est": table["mu_available_estimate_mean"],
        "lower": table["mu_lower_mean"],
        "follow_s": table["detection_delays_s"],
    })
    print(evaluation.format_table(view), file=stream)
    print(f"outputs (logs, CSVs, figures): {out_dir.resolve()}", file=stream)
