"""The accuracy scorecard (``tyrefric accuracy``): how right is the estimate, and how honest?

A matrix of simulated drives is run through the estimator and judged against the truth:

* **truth tyres**: Magic Formula property files that were not tuned towards the estimator
  (by default every ``.tir`` under ``tests/data/tyres/``), each also *worn* (cornering
  stiffness -12 %, peak trail +15 %, residual torque +20 %) and *worn reversed* (the same
  mismatch the other way: each factor inverted, so the trail is 13 % shorter than calibrated)
  and then driven with the configurations calibrated on the unworn tyre: calibration mismatch,
  as on a real car, in both directions;
* **drives**: the thesis' four plus the scorecard drives of ``tyrefric.sim.scenarios``
  (steady circles at mu 0.3, 0.6, 1.0 both ways, mu-split low left and right, a change of
  surface in both senses), each with several sensor-noise seeds;
* **configurations**: the bundled default, the thesis' brush with the footprint a, the brush
  with a_eff = 3 t0 of the truth tyre, and the characteristic calibrated with ``tyrefric
  calibrate characteristic`` on the truth tyre's own ``.tir`` (the user's normal workflow).

Validity is the estimator's own: a sample counts as an estimate exactly when its
``estimate_invalid`` bit is clear (``tyrefric.evaluation.valid_mask``). Metrics are over
the samples after the first ``SKIP_S`` seconds whose true utilisation u = |Fy|/(mu Fz) is
at least ``MIN_UTILISATION`` (where the tyre is excited enough for an estimate to be
asked for): coverage, median / 95th percentile / worst |error| while valid, the share of
valid samples more than ``WRONG_THRESHOLD`` off ("confidently wrong"), the share inside
2 sigma, and the time to follow each surface change to within ``FOLLOW_TOLERANCE``, counted
from the first sample after the change at which the tyre is excited (u >= ``MIN_UTILISATION``):
issue 12 asks for a change to be followed within ``FOLLOW_GOAL_S`` "once the tyre is excited
again", and no estimator can follow a surface its tyre does not probe.

The estimator runs on the simulated sensor streams (the values the CAN frames carry:
latency, noise, quantisation, charge-amplifier drift), not through the CAN reader, so the
matrix fits in minutes; the demo and the tests cover the CAN chain.
"""

from __future__ import annotations

import concurrent.futures as futures
import dataclasses
import hashlib
import math
import multiprocessing
import os
import pathlib
import time
from dataclasses import dataclass
from typing import Callable, Dict, Iterable, List, Optional, Sequence, Tuple

import numpy as np
import pandas as pd

from tyrefric import evaluation

SKIP_S = 2.0             # settling time excluded from the metrics [s]
MIN_UTILISATION = 0.3    # samples with true u below this are not scored [-]
WRONG_THRESHOLD = 0.15   # |error| above this while valid is "confidently wrong" [-]
FOLLOW_TOLERANCE = 0.1   # a surface change is followed once the valid estimate is this close [-]
FOLLOW_HOLD_S = 0.2      # ... and stays so for this long [s]
FOLLOW_GOAL_S = 0.5      # issue 12: a change is followed within this once the tyre is excited again [s]
SPLIT_MIN = 0.3          # a surface mu difference left/right at least this is a mu-split [-]
# Samples this soon after a truth surface change, which no estimator that reads the forces can
# follow (docs/method.md 8, "A surface step is wrong for one sample"), are left out of the one
# informational column max_abs_error_off_step; every other metric counts them [s].
STEP_GRACE_S = 0.05

#: Wear applied to a truth tyre after calibration: property-file scaling factors multiplied in
#: (tyrefric.sim.truth_tyre.WORN_FACTORS: cornering stiffness -12 %, peak trail +15 %, residual torque +20 %).
from tyrefric.sim.truth_tyre import WORN_FACTORS as WEAR_SCALING  # noqa: E402

AS_CALIBRATED = "as calibrated"
#: The calibration mismatches of the matrix, by name: "worn" (WEAR_SCALING) and "worn_reversed",
#: each factor inverted (stiffer, trail 13 % shorter, residual torque 17 % lower than calibrated,
#: as a tyre inflated above its calibration's pressure would be, say). A trail longer than the
#: table's reads as a lower utilisation and so a higher mu, which the upper-end rules make
#: "unknown" (docs/method.md 6); a shorter one reads as a lower mu, which they do not guard.
WEAR_VARIANTS: Dict[str, Dict[str, float]] = {
    "worn": dict(WEAR_SCALING),
    "worn_reversed": {k: round(1.0 / v, 4) for k, v in WEAR_SCALING.items()},
}

THESIS_DRIVES = ("steady_high_mu", "steady_low_mu", "mu_split", "ramp_high_to_low")
CONFIGS = ("default", "brush_footprint", "brush_effective_trail", "calibrated")
SEEDS = (1, 2, 3)


def all_drives() -> Tuple[str, ...]:
    from tyrefric.sim.scenarios import SCORECARD_SCENARIOS

    return THESIS_DRIVES + tuple(SCORECARD_SCENARIOS)


#: The reduced matrix of the test suite (one seed, fewer drives).
REDUCED_DRIVES = ("mu_split_low_left", "circle_mu03_ccw", "change_low_to_high")


def default_tyre_dir() -> pathlib.Path:
    """``tests/data/tyres`` of the source tree this package was installed from, or of the working
    directory (the scorecard is a development tool run from a checkout)."""
    for base in (pathlib.Path.cwd(), pathlib.Path(__file__).resolve().parents[2]):
        candidate = base / "tests" / "data" / "tyres"
        if candidate.is_dir():
            return candidate
    raise ValueError("no truth tyres: tests/data/tyres not found under the working directory; "
                     "run from a tyrefric checkout or pass --tyres FILE.tir ...")


# --- Truth tyres --------------------------------------------------------------------------

@dataclass(frozen=True)
class TruthTyre:
    name: str                     # file stem, plus "_" and the wear variant's name
    property_file: pathlib.Path   # the file the simulator reads
    calibration_file: pathlib.Path  # the unworn file the configurations are calibrated on
    wear: str = AS_CALIBRATED     # AS_CALIBRATED or a WEAR_VARIANTS name

    @property
    def worn(self) -> bool:
        return self.wear != AS_CALIBRATED


def truth_tyres(files: Sequence[pathlib.Path], work_dir: pathlib.Path) -> List[TruthTyre]:
    """Each file as it is, and its WEAR_VARIANTS (written into ``work_dir``)."""
    from tyrefric.sim.truth_tyre import worn_property_text

    out = []
    work_dir.mkdir(parents=True, exist_ok=True)
    for f in files:
        f = pathlib.Path(f)
        if not f.is_file():
            raise ValueError(f"truth tyre {f}: file not found")
        out.append(TruthTyre(f.stem, f, f))
        text = f.read_text(encoding="latin-1")
        for wear, factors in WEAR_VARIANTS.items():
            path = work_dir / f"{f.stem}_{wear}.tir"
            path.write_text(f"$ {f.name} {wear} for the accuracy scorecard: scaling factors x {factors}\n"
                            + worn_property_text(text, factors), encoding="latin-1")
            out.append(TruthTyre(f"{f.stem}_{wear}", path, f, wear))
    return out


#: Integration step of the scorecard's simulations [s]: 2 ms instead of the config's 1 ms halves
#: the cost of the matrix; Heun at 2 ms is far inside the vehicle's and the driver's time scales
#: (the yaw mode settles in about 0.3 s).
STEP_S = 0.002


def sim_config_for(tyre_file: pathlib.Path, chain: str = "realistic"):
    """The bundled simulation config with ``tyre_file`` as its truth tyre, unscaled, its car
    changed as the sensor-chain variant ``chain`` says (``CHAIN_VARIANTS``; "realistic": as bundled)."""
    from tyrefric.sim.config import load_sim_config

    variant = chain_variant(chain)
    config = load_sim_config().with_truth_tyre(tyre_file)  # the realistic car: toe, compliance, ratio error, ...
    return dataclasses.replace(variant.apply(config), step_s=STEP_S)


# --- Sensor-chain variants (tyrefric sensor-chain, docs/sensor_chain.md) --------------------

def _chassis(**changes):
    return lambda c: dataclasses.replace(c, chassis=dataclasses.replace(c.chassis, **changes))


def _scaled_chassis(field: str, factor: float):
    def apply(c):
        value = getattr(c.chassis, field)
        value = tuple(factor * v for v in value) if isinstance(value, tuple) else factor * value
        return dataclasses.replace(c, chassis=dataclasses.replace(c.chassis, **{field: value}))
    return apply


def _biases(factor: float, sensor: Optional[str] = None):
    """Every sensor's bias (or only ``sensor``'s) multiplied by ``factor``."""
    def apply(c):
        sensors = {name: {k: (factor * v if k.startswith("bias") and sensor in (None, name) else v)
                          for k, v in values.items()} for name, values in c.sensors.items()}
        return dataclasses.replace(c, sensors=sensors)
    return apply


def _relaxation_off(c):
    return dataclasses.replace(c, truth_tyre=dataclasses.replace(c.truth_tyre, relaxation="off"))


def _worse(c):
    return _biases(2.0)(_scaled_chassis("steering_ratio_error_fraction", 2.0)(
        _scaled_chassis("compliance_steer_rad_per_n", 2.0)(c)))


def _strain_gauge_car(c):
    sensors = dict(c.sensors)
    sensors["tie_rod"] = {**sensors["tie_rod"], "chain": "strain_gauge"}
    return dataclasses.replace(c, sensors=sensors)


def _strain_gauge_estimator(document, sim_config, drive, calibration_file) -> None:
    document["estimator"]["vertical_load_moment"] = "absolute"  # the chain measures the whole force


def _reset_told_estimator(document, sim_config, drive, calibration_file) -> None:
    """The estimator told the drive's true reset state: the truth tyre's straight-ahead forces on
    the surface the simulator zeroes the piezo chain on (its default friction), with no sigma."""
    from tyrefric.sim.run import reset_tyre_forces
    from tyrefric.sim.scenarios import SCENARIOS
    from tyrefric.sim.truth_tyre import make_truth_tyre
    from tyrefric.sim.vehicle import SimulatedCar

    fz, _, fy, mz = reset_tyre_forces(sim_config, make_truth_tyre(sim_config, sim_config.vehicle),
                                      SimulatedCar.from_config(sim_config.vehicle),
                                      SCENARIOS[drive].surface.default_mu)
    est = document["estimator"]
    est["vertical_load_reset_load_n"] = float(fz)
    est["vertical_load_reset_lateral_force_n"] = float(fy[0])  # the left tyre's (the right is its mirror)
    est["vertical_load_reset_aligning_moment_nm"] = float(mz[0])
    est["vertical_load_reset_moment_std_nm"] = 0.0


def _toe_tolerance_estimator(document, sim_config, drive, calibration_file) -> None:
    """The estimator calibrated for a toe known only to its alignment spec (10' +- 10' total: each
    wheel between 0 and twice the nominal, the edges `toe_zero` and `toe_double` drive): the reset
    state over the nominal toe-in +- itself (`calibrate characteristic --toe-tolerance-deg`)."""
    import tyrefric
    from tyrefric.calibration.characteristic import piezo_reset_state

    config = tyrefric.config_from_mapping(document.unwrap() if hasattr(document, "unwrap") else document)
    reset = piezo_reset_state(config, calibration_file, toe_tolerance=config.to_dict()["steering"]["toe_in"])
    est = document["estimator"]
    est["vertical_load_reset_lateral_force_n"] = round(reset.lateral_force, 3)
    est["vertical_load_reset_aligning_moment_nm"] = round(reset.aligning_moment, 4)
    est["vertical_load_reset_moment_std_nm"] = round(reset.moment_std, 4)


@dataclass(frozen=True)
class ChainVariant:
    name: str
    description: str
    apply: Callable  # SimConfig -> SimConfig: the realistic car changed
    # (estimator TOML document, SimConfig, drive, the .tir it was calibrated on) -> None: what the
    # estimator is told instead, if anything
    estimator: Optional[Callable] = None


#: The realistic car with one of its deviations from what the estimator is told taken away (or
#: made worse). The estimator is told the nominal car in every variant (the bundled config's toe-in
#: and compliance steer, no ratio error or bias), so "toe 0" is a car off its spec, not a
#: better-known one; only the variants with an ``estimator`` change tell it something else. One
#: table: the study, its report and its tests iterate it. The deviations' sizes live in the
#: simulation config (sim_golf_mk5.toml), not here.
CHAIN_VARIANTS: Tuple[ChainVariant, ...] = (
    ChainVariant("realistic", "the scorecard's car (docs/accuracy.md): every deviation below", lambda c: c),
    ChainVariant("ideal", "`SimConfig.ideal_car()`: none of them (no toe, compliance steer, ratio error, "
                 "relaxation or bias; noise, drift, the piezo reset and the jacking torque stay). The estimator "
                 "is still told the nominal toe and compliance steer, so this car is also `toe_zero`'s",
                 lambda c: c.ideal_car(wheel_load_moment=c.chassis.wheel_load_moment)),
    ChainVariant("toe_zero", "toe-in 0: the alignment tolerance's lower edge",
                 _chassis(toe_in_rad=(0.0, 0.0))),
    ChainVariant("toe_double", "toe-in twice the realistic: the tolerance's upper edge",
                 _scaled_chassis("toe_in_rad", 2.0)),
    ChainVariant("no_compliance_steer", "no compliance steer", _chassis(compliance_steer_rad_per_n=0.0)),
    ChainVariant("no_ratio_error", "the steering ratio exactly as configured",
                 _chassis(steering_ratio_error_fraction=0.0)),
    ChainVariant("no_relaxation", "no tyre relaxation (the slip angle follows the kinematics at once)",
                 _relaxation_off),
    ChainVariant("no_steering_angle_bias", "no steering-angle sensor bias", _biases(0.0, "steering_wheel_angle")),
    ChainVariant("no_ay_bias", "no lateral-acceleration bias", _biases(0.0, "ay")),
    ChainVariant("no_yaw_rate_bias", "no yaw-rate bias", _biases(0.0, "yaw_rate")),
    ChainVariant("no_optical_bias", "no optical velocity bias", _biases(0.0, "optical_velocity")),
    ChainVariant("no_arm_angle_bias", "no control-arm angle bias", _biases(0.0, "arm_angle")),
    ChainVariant("errors_doubled", "a worse car: ratio error, compliance steer and every bias twice the realistic",
                 _worse),
    ChainVariant("strain_gauge", "a strain-gauge tie-rod chain instead of the piezo (absolute, with its zero "
                 "offset: no reset state), the estimator told so (`vertical_load_moment = \"absolute\"`)",
                 _strain_gauge_car, _strain_gauge_estimator),
    ChainVariant("reset_told", "the piezo chain as realistic, the estimator told each drive's true reset state "
                 "(the straight-ahead forces on the surface it was zeroed on) with no sigma: what not knowing "
                 "that surface costs", lambda c: c, _reset_told_estimator),
    ChainVariant("toe_tolerance", "the car as realistic, the estimator's reset state calibrated for a toe known only "
                 "to its spec, the nominal +- itself per wheel (`calibrate characteristic --toe-tolerance-deg`): "
                 "what not knowing the toe costs", lambda c: c, _toe_tolerance_estimator),
    ChainVariant("toe_zero_tolerance", "toe-in 0 (as `toe_zero`), the estimator calibrated as `toe_tolerance`",
                 _chassis(toe_in_rad=(0.0, 0.0)), _toe_tolerance_estimator),
    ChainVariant("toe_double_tolerance", "toe-in doubled (as `toe_double`), the estimator calibrated as "
                 "`toe_tolerance`", _scaled_chassis("toe_in_rad", 2.0), _toe_tolerance_estimator),
)


def chain_variant(name: str) -> ChainVariant:
    for v in CHAIN_VARIANTS:
        if v.name == name:
            return v
    raise ValueError(f"unknown sensor-chain variant {name!r}; expected one of {', '.join(v.name for v in CHAIN_VARIANTS)}")


# --- Configurations -----------------------------------------------------------------------

def _write_toml(path: pathlib.Path, header: str, document) -> pathlib.Path:
    import tomlkit

    path.write_text(header + tomlkit.dumps(document), encoding="utf-8")
    return path


def estimator_configs(tyre_file: pathlib.Path, out_dir: pathlib.Path) -> Dict[str, pathlib.Path]:
    """The four configurations of the matrix for one (unworn) truth tyre."""
    import tomlkit

    from tyrefric.cli import main as cli_main
    from tyrefric.config import default_config_path
    from tyrefric.sim.demo import zero_slip_trail_table

    out_dir.mkdir(parents=True, exist_ok=True)
    base = default_config_path()
    configs = {"default": base}

    brush = tomlkit.parse(base.read_text(encoding="utf-8"))
    brush["tyre"]["half_length_source"] = "footprint"
    brush["tyre"]["characteristic"] = {"kind": "brush"}
    configs["brush_footprint"] = _write_toml(
        out_dir / "brush_footprint.toml", "# scorecard: the thesis' brush inversion with the footprint a\n", brush)

    effective = tomlkit.parse(base.read_text(encoding="utf-8"))
    effective["tyre"]["half_length_source"] = "effective_trail"
    effective["tyre"]["characteristic"] = {"kind": "brush"}
    effective["tyre"]["zero_slip_trail"] = {"model": "table", **zero_slip_trail_table(sim_config_for(tyre_file))}
    configs["brush_effective_trail"] = _write_toml(
        out_dir / "brush_effective_trail.toml",
        f"# scorecard: the brush with a_eff = 3 t0(Fz) of {tyre_file.name} (apparent trail at 1 deg)\n", effective)

    calibrated = out_dir / "calibrated.toml"
    if calibrated.exists():
        calibrated.unlink()
    # The user's workflow, literally: the command line's calibration of the truth tyre's own file.
    args = ["calibrate", "characteristic", str(tyre_file), "--config", str(base), "-o", str(calibrated)]
    import contextlib
    import io

    log = io.StringIO()
    with contextlib.redirect_stdout(log), contextlib.redirect_stderr(log):
        code = cli_main(args)
    if code != 0 or not calibrated.is_file():
        raise ValueError(f"'tyrefric {' '.join(args)}' failed (exit {code}): {log.getvalue().strip()[-500:]}")
    configs["calibrated"] = calibrated
    return configs


# --- One job: a truth tyre on a drive with one noise seed, through every configuration ------

@dataclass(frozen=True)
class Job:
    tyre: TruthTyre
    drive: str
    seeds: Tuple[int, ...]
    configs: Dict[str, str]
    keep_series: Tuple[int, ...] = ()  # seeds whose per-sample series are returned (figures)
    chain: Optional[str] = None        # CHAIN_VARIANTS name (None: the realistic car, no "chain" column)


def after_step(truth: pd.DataFrame, t: np.ndarray, wheel: str) -> np.ndarray:
    """The samples in the first STEP_GRACE_S after each of the wheel's truth surface changes."""
    mask = np.zeros(t.size, dtype=bool)
    for c in evaluation.surface_changes(truth, wheel):
        mask |= (t >= c) & (t < c + STEP_GRACE_S)
    return mask


def score(results: pd.DataFrame, truth: pd.DataFrame, wheel: str) -> Dict[str, object]:
    """The scorecard metrics of one wheel (see the module doc)."""
    t = results["t"].to_numpy(dtype=float)
    est = evaluation.column(results, "mu_potential", wheel)
    std = evaluation.column(results, "mu_potential_std", wheel)
    valid = evaluation.valid_mask(results, wheel)
    mu_true = evaluation.truth_at(truth, t, "mu", wheel)
    util = evaluation.truth_at(truth, t, "utilisation", wheel)
    settled = t >= t[0] + SKIP_S
    scored = settled & (util >= MIN_UTILISATION)
    ok = scored & valid
    err = np.abs(est - mu_true)[ok]
    err_any_u = np.abs(est - mu_true)[settled & valid]
    nan = float("nan")
    changes = evaluation.surface_changes(truth, wheel)
    err_off_step = np.abs(est - mu_true)[ok & ~after_step(truth, t, wheel)]
    ends = changes[1:] + [float(t[-1])]
    # Each change's follow time from the first excited sample after it; None: never excited
    # before the record ends or the next change (nothing to follow, said as "unexcited").
    # A change never followed is "unknown" where the estimate stays invalid from that first excited
    # sample on (an honest answer: nothing printed), "never" where it was valid but not right.
    follow: List[Optional[float]] = []
    unknown: List[bool] = []
    for c, e in zip(changes, ends):
        excited = np.flatnonzero((t >= c) & (t < e) & (util >= MIN_UTILISATION))
        follow.append(None if excited.size == 0 else evaluation.detection_delay(
            t, est, valid, mu_true, float(t[excited[0]]), tolerance=FOLLOW_TOLERANCE, hold_s=FOLLOW_HOLD_S, t_end=e))
        unknown.append(excited.size > 0 and evaluation.stays_unknown(t, valid, float(t[excited[0]]), e))
    excited_follow = [d if math.isfinite(d) else math.inf for d in follow if d is not None]
    n = int(scored.sum())
    k = int(ok.sum())
    # The published lower bound must never be above the truth (issue 12: by at most 0.02).
    lower_excess = (evaluation.column(results, "mu_potential_lower", wheel) - mu_true)[settled]
    # Left/right flags against the surfaces under the two wheels (not the tyres' load-dependent mu).
    other = "fr" if wheel == "fl" else "fl" if wheel == "fr" else wheel
    surface_gap = np.abs(evaluation.truth_at(truth, t, "surface_mu", wheel) -
                         evaluation.truth_at(truth, t, "surface_mu", other))
    homogeneous = settled & (surface_gap == 0.0)
    split = settled & (surface_gap >= SPLIT_MIN)
    flags = results[f"flags_{wheel}"].to_numpy().astype(np.int64)
    from tyrefric.estimator import Flag

    def share(flag, where) -> float:
        return float(((flags[where] & int(flag)) != 0).mean()) if where.any() else nan

    return {
        "wheel": wheel, "samples": n, "valid_samples": k,
        "coverage": k / n if n else nan,
        "median_abs_error": float(np.median(err)) if k else nan,
        "p95_abs_error": float(np.percentile(err, 95)) if k else nan,
        "max_abs_error": float(err.max()) if k else nan,
        "max_abs_error_any_u": float(err_any_u.max()) if err_any_u.size else nan,
        "max_abs_error_off_step": float(err_off_step.max()) if err_off_step.size else nan,
        "wrong_samples": int((err > WRONG_THRESHOLD).sum()),
        "confidently_wrong": float((err > WRONG_THRESHOLD).mean()) if k else nan,
        # The same at any utilisation after the settling time: what the u >= 0.3 columns leave out.
        "valid_samples_any_u": int(err_any_u.size),
        "wrong_samples_any_u": int((err_any_u > WRONG_THRESHOLD).sum()),
        "within_2sigma": float((err < 2.0 * std[ok]).mean()) if k else nan,
        "mu_true_mean": float(mu_true[scored].mean()) if n else nan,
        "follow_s": " ".join(evaluation.follow_label(d, u, digits=2) for d, u in zip(follow, unknown)) or "-",
        "follow_worst_s": max(excited_follow) if excited_follow else nan,
        "changes_excited": len(excited_follow),
        "changes_followed": sum(d <= FOLLOW_GOAL_S for d in excited_follow),
        "changes_unknown": sum(unknown),
        "lower_bound_excess": float(lower_excess.max()) if lower_excess.size else nan,
        "homogeneous_samples": int(homogeneous.sum()),
        "split_samples": int(split.sum()),
        "left_right_inconsistent_homogeneous": share(Flag.left_right_inconsistent, homogeneous),
        "mu_split_homogeneous": share(Flag.mu_split, homogeneous),
        "mu_split_on_split": share(Flag.mu_split, split),
    }


def run_job(job: Job) -> Tuple[List[Dict[str, object]], Dict[Tuple[str, int, str], pd.DataFrame]]:
    import tyrefric
    from tyrefric.sim.run import simulate

    variant = chain_variant(job.chain or "realistic")
    sim_config = sim_config_for(job.tyre.property_file, variant.name)
    paths = {label: pathlib.Path(path) for label, path in job.configs.items()}
    if variant.estimator is not None:
        import tomlkit

        for label, path in paths.items():
            document = tomlkit.parse(path.read_text(encoding="utf-8"))
            variant.estimator(document, sim_config, job.drive, job.tyre.calibration_file)
            paths[label] = _write_toml(path.with_name(f"{path.stem}.{variant.name}.{job.drive}.toml"),
                                       f"# sensor-chain variant {variant.name}, drive {job.drive}\n", document)
    estimators = {label: tyrefric.Estimator(tyrefric.load_config(path)) for label, path in paths.items()}
    rows: List[Dict[str, object]] = []
    series: Dict[Tuple[str, int, str], pd.DataFrame] = {}
    record = None
    for seed in job.seeds:
        sim = simulate(job.drive, sim_config, seed=seed, frames=False, record=record)
        record = sim.record  # the vehicle's motion does not depend on the sensor noise: simulate it once
        for label, est in estimators.items():
            est.reset()
            results = est.run(sim.sensors)
            for wheel in evaluation.WHEELS:
                chain = {} if job.chain is None else {"chain": job.chain}
                rows.append({"tyre": job.tyre.name, "wear": job.tyre.wear, "drive": job.drive, "seed": seed,
                             "config": label, **chain, **score(results, sim.truth, wheel)})
            if seed in job.keep_series:
                keep = ["t"] + [f"{c}_{w}" for c in ("mu_potential", "mu_potential_std", "mu_used", "flags")
                                for w in evaluation.WHEELS]
                frame = results[keep].copy()
                for w in evaluation.WHEELS:
                    frame[f"mu_true_{w}"] = evaluation.truth_at(sim.truth, frame["t"].to_numpy(), "mu", w)
                series[(job.drive, seed, label)] = frame
    return rows, series


# --- The matrix ---------------------------------------------------------------------------

@dataclass
class Scorecard:
    rows: pd.DataFrame                      # one row per tyre, drive, seed, config, wheel
    series: Dict[Tuple[str, str, int, str], pd.DataFrame]  # (tyre, drive, seed, config) -> samples
    tyres: List[TruthTyre]
    drives: Tuple[str, ...]
    seeds: Tuple[int, ...]
    seconds: float = 0.0

    def summary(self) -> pd.DataFrame:
        return summarise(self.rows, ["config", "wear"])

    def by_tyre(self) -> pd.DataFrame:
        return summarise(self.rows, ["config", "tyre"])


def _pooled(rows: pd.DataFrame, share: str, count: str) -> float:
    """A per-row share pooled over the rows, weighted by the samples it was taken over."""
    n = rows[count].sum()
    return float((rows[share].fillna(0.0) * rows[count]).sum() / n) if n else float("nan")


def summarise(rows: pd.DataFrame, by: Sequence[str]) -> pd.DataFrame:
    """One line per group: mean coverage, median of medians, worst p95, worst valid error,
    pooled confidently-wrong share (at u >= MIN_UTILISATION and at any u), pooled share inside 2 sigma, worst follow time and the share
    of the excited changes followed within FOLLOW_GOAL_S, the worst
    excess of the lower bound over the truth, and the left/right flags' pooled shares (on
    homogeneous surfaces and on mu-split)."""
    out = []
    for key, g in rows.groupby(list(by), sort=False):
        key = key if isinstance(key, tuple) else (key,)
        scored = g[g["samples"] > 0]
        valid = int(scored["valid_samples"].sum())
        wrong = int(scored["wrong_samples"].sum())
        valid_any_u = int(g["valid_samples_any_u"].sum())
        wrong_any_u = int(g["wrong_samples_any_u"].sum())
        inside = float((scored["within_2sigma"].fillna(0.0) * scored["valid_samples"]).sum())
        follow = scored["follow_worst_s"].dropna()
        out.append({
            **dict(zip(by, key)),
            "coverage": float(scored["coverage"].mean()) if len(scored) else float("nan"),
            "median_of_medians": float(scored["median_abs_error"].median()),
            "worst_p95": float(scored["p95_abs_error"].max()),
            "worst_valid_error": float(scored["max_abs_error"].max()),
            "worst_valid_error_any_u": float(g["max_abs_error_any_u"].max()),
            "worst_valid_error_off_step": float(scored["max_abs_error_off_step"].max()),
            "confidently_wrong": wrong / valid if valid else float("nan"),
            "confidently_wrong_any_u": wrong_any_u / valid_any_u if valid_any_u else float("nan"),
            "within_2sigma": inside / valid if valid else float("nan"),
            "worst_follow_s": float(follow.max()) if len(follow) else float("nan"),  # inf: never followed
            "followed_share": (float(scored["changes_followed"].sum() / scored["changes_excited"].sum())
                               if scored["changes_excited"].sum() else float("nan")),
            "unknown_share": (float(scored["changes_unknown"].sum() / scored["changes_excited"].sum())
                              if scored["changes_excited"].sum() else float("nan")),
            "worst_lower_excess": float(g["lower_bound_excess"].max()),
            "lr_inconsistent_homog": _pooled(g, "left_right_inconsistent_homogeneous", "homogeneous_samples"),
            "mu_split_homog": _pooled(g, "mu_split_homogeneous", "homogeneous_samples"),
            "mu_split_on_split": _pooled(g, "mu_split_on_split", "split_samples"),
            "valid_samples": valid,
        })
    return pd.DataFrame(out)


def run(tyre_files: Sequence[pathlib.Path], work_dir: pathlib.Path, *, drives: Optional[Sequence[str]] = None,
        seeds: Sequence[int] = SEEDS, configs: Sequence[str] = CONFIGS, workers: Optional[int] = None,
        series_drives: Sequence[str] = ("change_low_to_high", "mu_split_low_left"),
        chains: Optional[Sequence[str]] = None, worn: bool = True, progress=None) -> Scorecard:
    """Run the matrix; ``work_dir`` receives the worn tyres and the configurations. ``chains``
    (names of ``CHAIN_VARIANTS``) repeats it for each variant of the car, with a "chain" column;
    ``worn=False`` leaves the worn tyres out."""
    start = time.monotonic()
    drives = tuple(drives) if drives is not None else all_drives()
    from tyrefric.sim.scenarios import SCENARIOS

    unknown = [d for d in drives if d not in SCENARIOS]
    if unknown:
        raise ValueError(f"unknown drive(s) {', '.join(unknown)}; expected some of {', '.join(sorted(SCENARIOS))}")
    bad = [c for c in configs if c not in CONFIGS]
    if bad:
        raise ValueError(f"unknown configuration(s) {', '.join(bad)}; expected some of {', '.join(CONFIGS)}")
    for chain in chains or ():
        chain_variant(chain)  # an unknown name is refused before any work
    tyres = [t for t in truth_tyres(tyre_files, work_dir / "tyres") if worn or not t.worn]
    config_paths: Dict[pathlib.Path, Dict[str, str]] = {}
    for tyre in tyres:
        if tyre.calibration_file not in config_paths:
            paths = estimator_configs(tyre.calibration_file, work_dir / "configs" / tyre.calibration_file.stem)
            config_paths[tyre.calibration_file] = {k: str(v) for k, v in paths.items() if k in configs}
    jobs = [Job(t, d, tuple(seeds), config_paths[t.calibration_file],
                keep_series=(seeds[0],) if d in series_drives and chain is None else (), chain=chain)
            for chain in (tuple(chains) if chains else (None,)) for t in tyres for d in drives]
    workers = workers or max(1, min(len(jobs), os.cpu_count() or 1))
    rows: List[Dict[str, object]] = []
    series: Dict[Tuple[str, str, int, str], pd.DataFrame] = {}
    done = 0
    if workers == 1:
        results_iter: Iterable = (run_job(j) for j in jobs)
        pool = None
    else:
        pool = futures.ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("fork"))
        results_iter = pool.map(run_job, jobs)
    try:
        for job, (job_rows, job_series) in zip(jobs, results_iter):
            rows.extend(job_rows)
            for (drive, seed, label), frame in job_series.items():
                series[(job.tyre.name, drive, seed, label)] = frame
            done += 1
            if progress is not None:
                progress(done / len(jobs))
    finally:
        if pool is not None:
            pool.shutdown(cancel_futures=True)
    frame = pd.DataFrame(rows)
    return Scorecard(frame, series, tyres, drives, tuple(seeds), time.monotonic() - start)


# --- Report -------------------------------------------------------------------------------

def _fmt(v) -> str:
    if isinstance(v, (float, np.floating)):
        if math.isinf(float(v)):
            return "never"
        return "-" if not math.isfinite(float(v)) else f"{float(v):.3f}"
    return str(v)


def markdown_table(frame: pd.DataFrame) -> str:
    cols = list(frame.columns)
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for row in frame.itertuples(index=False):
        lines.append("| " + " | ".join(_fmt(v) for v in row) + " |")
    return "\n".join(lines)


def figures(card: Scorecard, out_dir: pathlib.Path) -> List[pathlib.Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from tyrefric.plots import shade_invalid

    out_dir.mkdir(parents=True, exist_ok=True)
    paths = []
    rows = card.rows[card.rows["samples"] > 0]
    # 1. Coverage against median error, one marker per drive/wheel/seed, per configuration.
    wears = (AS_CALIBRATED, *WEAR_VARIANTS)
    fig, axes = plt.subplots(1, len(wears), figsize=(5.5 * len(wears), 4.2), sharey=True)
    for ax, wear in zip(axes, wears):
        sub = rows[rows["wear"] == wear]
        for label in CONFIGS:
            s = sub[sub["config"] == label]
            if len(s):
                ax.scatter(s["coverage"], s["max_abs_error"].fillna(-0.05), s=12, alpha=0.6, label=label)
        ax.axhline(WRONG_THRESHOLD, color="k", linewidth=0.8, linestyle="--")
        ax.set_xlabel("coverage (valid share of scored samples) [-]")
        ax.set_title(f"truth tyre {wear.replace('_', ' ')} (calibrated unworn)" if wear != AS_CALIBRATED
                     else "truth tyre as calibrated")
        ax.set_xlim(-0.02, 1.02)
    axes[0].set_ylabel("worst |mu_potential - mu| while valid [-]\n(-0.05: no valid sample)")
    axes[0].legend(loc="upper left", fontsize=8)
    fig.suptitle("accuracy scorecard: every drive, wheel and seed (dashed: 'confidently wrong' threshold)")
    fig.tight_layout()
    paths.append(out_dir / "coverage_vs_error.png")
    fig.savefig(paths[-1], dpi=90)
    plt.close(fig)
    # 2. Time series of the kept drives: truth, estimate, invalid stretches, per configuration.
    keys = sorted({(k[0], k[1], k[2]) for k in card.series})
    as_calibrated = {t.name for t in card.tyres if not t.worn}
    for tyre, drive, seed in keys:
        if tyre not in as_calibrated:
            continue
        labels = [c for c in CONFIGS if (tyre, drive, seed, c) in card.series]
        fig, axes = plt.subplots(len(labels), 2, figsize=(11, 2.3 * len(labels)), sharex=True, squeeze=False)
        for i, label in enumerate(labels):
            frame = card.series[(tyre, drive, seed, label)]
            t = frame["t"].to_numpy()
            for j, w in enumerate(evaluation.WHEELS):
                ax = axes[i, j]
                valid = evaluation.valid_mask(frame, w)
                shade_invalid(ax, t, valid)
                mu = frame[f"mu_potential_{w}"].to_numpy()
                ax.plot(t, np.where(valid, mu, np.nan), color="tab:blue", label="mu_potential (valid)")
                ax.plot(t, np.where(valid, np.nan, mu), color="tab:blue", alpha=0.3, linewidth=0.8,
                        label="mu_potential (estimate_invalid)")
                ax.plot(t, frame[f"mu_true_{w}"], color="k", label="true mu")
                ax.plot(t, frame[f"mu_used_{w}"], color="tab:green", linestyle=":", label="mu_used")
                ax.set_ylabel(f"{label}\n{w.upper()} mu [-]", fontsize=8)
                top = np.nanmax(np.concatenate([mu, frame[f"mu_true_{w}"].to_numpy()]))
                ax.set_ylim(0.0, max(1.2, 1.05 * float(top)))
        axes[0, 0].legend(fontsize=7, loc="lower left")
        for ax in axes[-1]:
            ax.set_xlabel("t [s]")
        fig.suptitle(f"{drive}, truth tyre {tyre}, seed {seed} (grey: estimate_invalid)")
        fig.tight_layout()
        paths.append(out_dir / f"series_{tyre}_{drive}.png")
        fig.savefig(paths[-1], dpi=80)
        plt.close(fig)
    return paths


def report(card: Scorecard, command: str, figure_paths: Sequence[pathlib.Path], doc_dir: pathlib.Path) -> str:
    from tyrefric.sim.scenarios import SCENARIOS

    tyre_lines = "\n".join(f"- `{t.property_file.name}`" + (f" ({t.wear}: " + ", ".join(
        f"{k} x {v:g}" for k, v in WEAR_VARIANTS[t.wear].items()) + ")" if t.worn else "") for t in card.tyres)
    drive_lines = "\n".join(f"- `{d}`: {SCENARIOS[d].description}" for d in card.drives)
    summary = card.summary()
    per_tyre = card.by_tyre()
    worst = card.rows[card.rows["valid_samples"] > 0].sort_values("max_abs_error", ascending=False).head(12)
    worst = worst[["tyre", "drive", "seed", "config", "wheel", "coverage", "median_abs_error", "max_abs_error",
                   "confidently_wrong", "follow_s"]]
    changes = card.rows[card.rows["follow_s"] != "-"][["tyre", "drive", "seed", "config", "wheel", "follow_s"]]
    figs = "\n".join(f"![{p.stem}]({p.relative_to(doc_dir).as_posix()})" for p in figure_paths)
    return f"""# Accuracy scorecard

Generated by `{command}` (do not edit by hand: rerun it). Every number below comes from
that run; a rerun gives the same numbers (fixed seeds).

Judged only through the estimator's own validity: a sample counts as an estimate exactly
when `estimate_invalid` is clear. Scored samples: after the first {SKIP_S:g} s, with true
utilisation u = |Fy|/(mu Fz) >= {MIN_UTILISATION:g}. "Confidently wrong": valid and more than
{WRONG_THRESHOLD:g} off. Follow time: from the first sample after a surface change at which the
tyre is excited (u >= {MIN_UTILISATION:g}; issue 12: "followed within {FOLLOW_GOAL_S:g} s once the tyre is
excited again") until the valid estimate is within {FOLLOW_TOLERANCE:g} of the new mu and stays so for
{FOLLOW_HOLD_S:g} s ("never" if not before the record ends or the next change; "unknown" if it is
never, and the estimate is not valid on any sample from the tyre's excitation to then: an honest
"unknown", nothing printed; "unexcited" if the tyre is not excited before then: nothing to follow,
and no follow time). `worst_follow_s` is the worst over the excited changes ("never" if any of
them is not followed), `followed_share` the share of them followed within {FOLLOW_GOAL_S:g} s, `unknown_share` the share
that stay "unknown" (the rest of them were valid and too slow or wrong). `worst_valid_error_any_u` is the worst valid error over all
samples after {SKIP_S:g} s whatever the utilisation: what a user sees at low excitation, which the
u >= {MIN_UTILISATION:g} metrics leave out; `confidently_wrong_any_u` the share of those valid samples that
are confidently wrong. `worst_valid_error_off_step` is `worst_valid_error` without the
samples in the first {1000 * STEP_GRACE_S:g} ms after a truth surface change, which no estimator that
reads the forces can follow (docs/method.md 8); it is information only: every other column
counts them. `worst_lower_excess`: the largest amount by which the
published `mu_potential_lower` exceeds the true mu (all samples after {SKIP_S:g} s; issue 12 asks for
at most 0.02). The left/right columns are shares of the samples after {SKIP_S:g} s with that flag:
`lr_inconsistent_homog` and `mu_split_homog` where both wheels stand on the same surface (issue 12:
`left_right_inconsistent` < 2 %), `mu_split_on_split` where the surfaces differ by at least
{SPLIT_MIN:g} (it should fire). The estimator runs on the simulated sensor streams (the
values the CAN frames carry); see `python/tyrefric/accuracy.py`.

Truth tyres (Magic Formula; the worn ones are driven with the configurations calibrated on the unworn file):

{tyre_lines}

Drives ({len(card.drives)}; seeds {", ".join(map(str, card.seeds))}):

{drive_lines}

Configurations: `default` = the bundled `golf_mk5_variant.toml` as shipped; `brush_footprint` =
the thesis' brush inversion with the footprint half length; `brush_effective_trail` = the brush
with a_eff = 3 t0(Fz) of the truth tyre; `calibrated` = `tyrefric calibrate characteristic
<truth tyre .tir> --config <default>`.

## Summary per configuration

{markdown_table(summary)}

## Per truth tyre

{markdown_table(per_tyre)}

## The twelve worst valid errors

{markdown_table(worst)}

## Surface changes

{markdown_table(changes)}

## Figures

{figs}
"""


def write_outputs(card: Scorecard, markdown: pathlib.Path, csv: pathlib.Path, command: str) -> List[pathlib.Path]:
    """docs/accuracy.md, its CSV and figures, each written whole (temporary file + rename)."""
    figure_dir = markdown.parent / (markdown.stem + "_figures")
    paths = figures(card, figure_dir)
    text = report(card, command, paths, markdown.parent)
    tmp = markdown.with_name(markdown.name + ".tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, markdown)
    tmp = csv.with_name(csv.name + ".tmp")
    card.rows.to_csv(tmp, index=False, float_format="%.6g")
    os.replace(tmp, csv)
    return [markdown, csv, *paths]


def digest(card: Scorecard) -> str:
    """A short hash of the metric rows (two runs of the same matrix must agree)."""
    text = card.rows.to_csv(index=False, float_format="%.6g")
    return hashlib.sha256(text.encode()).hexdigest()[:16]


# --- The sensor-chain study ---------------------------------------------------------------

#: The study's estimator configuration and seeds: the user's normal workflow (a table calibrated
#: on the tyre's own .tir), one seed (the variants differ far more than the seeds do).
CHAIN_CONFIG = "calibrated"
CHAIN_SEEDS = (1,)
_CHAIN_COLUMNS = ("coverage", "median_of_medians", "worst_p95", "worst_valid_error", "worst_valid_error_off_step",
                  "worst_valid_error_any_u",
                  "confidently_wrong", "confidently_wrong_any_u", "within_2sigma", "worst_lower_excess", "lr_inconsistent_homog",
                  "valid_samples")


def chain_summary(rows: pd.DataFrame) -> pd.DataFrame:
    """One line per sensor-chain variant (in ``CHAIN_VARIANTS`` order), with its coverage less the
    realistic car's (``coverage_change``; NaN when the realistic car was not run)."""
    order = [v.name for v in CHAIN_VARIANTS if v.name in set(rows["chain"])]
    out = summarise(rows, ["chain"]).set_index("chain").loc[order].reset_index()
    base = out.loc[out["chain"] == "realistic", "coverage"]
    out.insert(2, "coverage_change", out["coverage"] - (float(base.iloc[0]) if len(base) else float("nan")))
    return out[["chain", "coverage", "coverage_change", *_CHAIN_COLUMNS[1:]]]


def chain_report(card: Scorecard, command: str) -> str:
    variants = [v for v in CHAIN_VARIANTS if v.name in set(card.rows["chain"])]
    described = "\n".join(f"- `{v.name}`: {v.description}" for v in variants)
    names = [v.name for v in variants]
    told = ", ".join(f"`{v.name}`" for v in variants if v.estimator is not None) or "none"
    per_tyre = card.rows[card.rows["samples"] > 0].pivot_table(index="chain", columns="tyre", values="coverage",
                                                                aggfunc="mean")
    per_tyre = per_tyre.reindex(names).reset_index()
    per_tyre.columns.name = None
    worst = card.rows[card.rows["valid_samples"] > 0].sort_values("max_abs_error", ascending=False)
    worst = worst.drop_duplicates("chain").set_index("chain").reindex(names).dropna(how="all").reset_index()
    worst = worst[["chain", "tyre", "drive", "wheel", "coverage", "median_abs_error", "max_abs_error"]]
    return f"""# Sensor chain: what each of the car's deviations costs the estimate

Generated by `{command}` (do not edit by hand: rerun it; fixed seeds, so a rerun gives the same numbers).

The scorecard's matrix (docs/accuracy.md: the same drives, metrics and validity, samples after
{SKIP_S:g} s with true u >= {MIN_UTILISATION:g}) on the unworn truth tyres, with the `{CHAIN_CONFIG}`
configuration (a table from the tyre's own `.tir`), seeds {", ".join(map(str, card.seeds))}, and the
simulated car changed one deviation at a time. The estimator's configuration is the same in every
line but those told something else ({told}): it is told the nominal car (the bundled config's toe-in and compliance steer,
the steering ratio and the sensors without bias), so `toe_zero` is a car off its spec, not a
better-known one; the jacking torque (the wheel load's moment about the steering axis) is physics and
stays in every line. The deviations' sizes are the simulation config's (docs/simulation.md).
Variants (`tyrefric.accuracy.CHAIN_VARIANTS`):

{described}

## Summary per variant

{markdown_table(chain_summary(card.rows))}

## Coverage per truth tyre

{markdown_table(per_tyre)}

## The worst valid error of each variant

{markdown_table(worst)}
"""


def write_chain_outputs(card: Scorecard, markdown: pathlib.Path, csv: pathlib.Path,
                        command: str) -> List[pathlib.Path]:
    """docs/sensor_chain.md and its CSV, each written whole (temporary file + rename)."""
    for path, text in ((markdown, chain_report(card, command)),
                       (csv, card.rows.to_csv(index=False, float_format="%.6g"))):
        tmp = path.with_name(path.name + ".tmp")
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, path)
    return [markdown, csv]
