"""Wheel-load lookup table from loading sweeps on scales (docs/method.md 7.3, thesis 4.4.3).

Turnbuckles pull the front axle down onto scales; the arm angle is read at each load, in
five sweeps up and five down. Joint friction makes the up and down curves differ
(hysteresis), so the table is the average of the up mean and the down mean at each load
point, and the hysteresis width (down mean - up mean) is reported per point. Outside some
range the tyre's compliance lets the load change without the arm following (the thesis saw
saturation outside about 200...700 kg): the valid range is where the averaged curve's local
slope stays at least ``saturation_ratio`` of the median slope, found from the data.

Records hold ``sweep`` (run id), ``load_kg`` (scale reading), ``arm_angle_deg`` (or
``differential_v``, converted with the arm-angle sensor calibration), and optionally
``direction`` ("up"/"down"; otherwise read from the load order). Loads within
``load_tolerance_kg`` of each other are one load point.
"""

from __future__ import annotations

import argparse
import dataclasses
from typing import List, Optional, Union

import numpy as np
import pandas as pd

from tyrefric.calibration._io import (
    CalibrationResult,
    Record,
    add_common_arguments,
    as_record,
    finish_command,
    new_figure,
    read_record,
    validated_config,
)

NAME = "wheel-load"
ANGLE_KEY = ("sensors", "wheel_load", "arm_angle_deg")
LOAD_KEY = ("sensors", "wheel_load", "wheel_load_kg")
VALID_KEY = ("sensors", "wheel_load", "valid_kg")
SENSOR_SENSITIVITY_KEY = ("sensors", "arm_angle", "differential_sensitivity_v_per_deg")
SENSOR_ZERO_KEY = ("sensors", "arm_angle", "zero_offset_v")


@dataclasses.dataclass
class WheelLoadCalibration(CalibrationResult):
    load_kg: np.ndarray  # every load point (ascending)
    mean_up_deg: np.ndarray  # NaN where a direction has no reading at that point
    mean_down_deg: np.ndarray
    average_deg: np.ndarray
    hysteresis_deg: np.ndarray  # down mean - up mean
    hysteresis_kg: np.ndarray  # the same width as load, through the local slope
    valid: np.ndarray  # bool per load point: inside the detected valid range
    valid_kg: List[float]
    samples_load_kg: np.ndarray
    samples_angle_deg: np.ndarray
    samples_up: np.ndarray  # bool


def _directions(record: Record, sweeps: np.ndarray, load: np.ndarray) -> np.ndarray:
    """True where the sample belongs to an upward sweep; checks each sweep is monotonic."""
    up = np.zeros(load.size, dtype=bool)
    given = record.strings("direction") if record.has("direction") else None
    for sweep in dict.fromkeys(sweeps.tolist()):
        idx = np.flatnonzero(sweeps == sweep)
        if idx.size < 2:
            raise record.error(f"too short: sweep {sweep} has {idx.size} reading, need at least 2", "sweep",
                               int(idx[0]) + 1)
        if np.any(np.diff(idx) != 1):
            gap = int(idx[np.argmax(np.diff(idx) != 1) + 1])
            raise record.error(f"sweep {sweep} continues after another sweep began", "sweep", gap + 1)
        if given is not None:
            names = {given[i].lower() for i in idx}
            if not names <= {"up", "down"} or len(names) != 1:
                raise record.error(f"sweep {sweep}: direction must be one of 'up'/'down' throughout, got "
                                   f"{sorted(names)}", "direction", int(idx[0]) + 1)
            is_up = names == {"up"}
        else:
            is_up = load[idx[-1]] > load[idx[0]]
        steps = np.diff(load[idx])
        wrong = np.flatnonzero(steps <= 0.0) if is_up else np.flatnonzero(steps >= 0.0)
        if wrong.size:
            row = int(idx[wrong[0] + 1])
            raise record.error(f"loads not monotonic in {'upward' if is_up else 'downward'} sweep {sweep}: "
                               f"{load[row - 1]:g} kg then {load[row]:g} kg", "load_kg", row + 1)
        up[idx] = is_up
    return up


def calibrate(data: Union[Record, pd.DataFrame], *, sensor_sensitivity_v_per_deg: Optional[float] = None,
              sensor_zero_v: float = 0.0, load_tolerance_kg: float = 5.0,
              saturation_ratio: float = 0.5) -> WheelLoadCalibration:
    """Averaged angle -> load table, hysteresis per point and the valid range."""
    record = as_record(data)
    record.require_rows(6, "at least one sweep up and one down over three load points")
    load = record.numeric("load_kg")
    sweeps = record.numeric("sweep").astype(np.int64)
    column = record.first_of(["arm_angle_deg", "differential_v"])
    if column == "differential_v":
        if not sensor_sensitivity_v_per_deg:
            raise ValueError(f"{record.source}: column 'differential_v' needs the arm-angle sensor calibration "
                             f"[{'.'.join(SENSOR_SENSITIVITY_KEY)}]")
        angle = (record.numeric(column) - sensor_zero_v) / sensor_sensitivity_v_per_deg
    else:
        angle = record.numeric(column)
    up = _directions(record, sweeps, load)
    warnings: List[str] = []
    sweep_up = {int(s) for s in sweeps[up]}
    sweep_down = {int(s) for s in sweeps[~up]}
    if not sweep_up or not sweep_down:
        raise record.error("need sweeps in both directions to average out the hysteresis", "sweep")
    if len(sweep_up) != 5 or len(sweep_down) != 5:
        warnings.append(f"{len(sweep_up)} upward and {len(sweep_down)} downward sweeps (the method asks for 5 + 5)")

    # Load points: cluster the sorted readings wherever they are closer than the tolerance.
    order = np.argsort(load, kind="stable")
    cluster = np.zeros(load.size, dtype=np.int64)
    cluster[order] = np.concatenate(([0], np.cumsum(np.diff(load[order]) > load_tolerance_kg)))
    n_points = int(cluster.max()) + 1
    if n_points < 3:
        raise record.error(f"too short: {n_points} distinct load points, need at least 3", "load_kg")
    point_load = np.empty(n_points)
    mean_up = np.full(n_points, np.nan)
    mean_down = np.full(n_points, np.nan)
    for k in range(n_points):
        members = cluster == k
        if np.ptp(load[members]) > 2 * load_tolerance_kg:
            warnings.append(f"load point {k} spans {np.ptp(load[members]):.1f} kg: readings chain together; "
                            "lower --load-tolerance-kg")
        loads_by_direction = []
        if (members & up).any():
            mean_up[k] = angle[members & up].mean()
            loads_by_direction.append(load[members & up].mean())
        if (members & ~up).any():
            mean_down[k] = angle[members & ~up].mean()
            loads_by_direction.append(load[members & ~up].mean())
        # Equal weight per direction, so unequal numbers of sweeps do not tilt the average.
        point_load[k] = float(np.mean(loads_by_direction))
    one_sided = np.isnan(mean_up) | np.isnan(mean_down)
    if one_sided.any():
        warnings.append("load points read in one direction only (hysteresis not averaged): "
                        + ", ".join(f"{point_load[k]:.0f} kg" for k in np.flatnonzero(one_sided)))
    average = np.where(one_sided, np.nanmean(np.vstack([mean_up, mean_down]), axis=0), 0.5 * (mean_up + mean_down))
    hysteresis = mean_down - mean_up

    # Valid range: the longest run of segments whose slope has the curve's dominant sign and
    # at least saturation_ratio of the median slope magnitude.
    slopes = np.diff(average) / np.diff(point_load)
    sign = np.sign(np.median(slopes))
    if sign == 0.0:
        raise record.error("the arm angle does not follow the load anywhere", column)
    reference = float(np.median(np.abs(slopes)))
    following = (np.sign(slopes) == sign) & (np.abs(slopes) >= saturation_ratio * reference)
    best_start, best_len, start = 0, 0, None
    for i, ok in enumerate(np.append(following, False)):
        if ok and start is None:
            start = i
        elif not ok and start is not None:
            if i - start > best_len:
                best_start, best_len = start, i - start
            start = None
    if best_len == 0:
        raise record.error("no pair of load points where the arm angle follows the load", column)
    first, last = best_start, best_start + best_len  # point indices, inclusive
    valid = np.zeros(n_points, dtype=bool)
    valid[first:last + 1] = True
    valid_kg = [float(point_load[first]), float(point_load[last])]
    if first == 0:
        warnings.append(f"no saturation seen below {point_load[0]:.0f} kg: the valid range ends where the data do")
    if last == n_points - 1:
        warnings.append(f"no saturation seen above {point_load[-1]:.0f} kg: the valid range ends where the data do")
    saturated = np.flatnonzero(~following)
    if saturated.size:
        warnings.append("saturated or not following between " + ", ".join(
            f"{point_load[i]:.0f}-{point_load[i + 1]:.0f} kg" for i in saturated))
    # Monotonicity of each direction's mean inside the valid range (the average is, by construction).
    for name, curve in (("upward", mean_up), ("downward", mean_down)):
        inside = curve[first:last + 1]
        steps = np.diff(inside[~np.isnan(inside)])
        if steps.size and np.any(np.sign(steps) != sign):
            warnings.append(f"the {name} mean curve is not monotonic inside the valid range")

    # Width as load through the slope of the valid part only (one-sided at its ends), so a
    # saturated neighbour does not inflate it.
    hysteresis_kg = np.full(n_points, np.nan)
    hysteresis_kg[valid] = np.abs(hysteresis[valid] / np.gradient(average[valid], point_load[valid]))
    residuals = angle - average[cluster]

    table_angle = average[valid]
    table_load = point_load[valid]
    ascending = np.argsort(table_angle)
    linear = np.polyfit(table_angle, table_load, 1)
    confidence = {
        "max_hysteresis_deg": float(np.nanmax(np.abs(hysteresis[valid]))) if (~one_sided[valid]).any() else float("nan"),
        "max_hysteresis_kg": float(np.nanmax(hysteresis_kg)) if np.isfinite(hysteresis_kg).any() else float("nan"),
        "repeatability_std_deg": float(np.std(angle - np.where(up, mean_up[cluster], mean_down[cluster]))),
        "slope_kg_per_deg": float(linear[0]),
        "linearity_error_kg": float(np.max(np.abs(np.polyval(linear, table_angle) - table_load))),
    }
    return WheelLoadCalibration(
        parameters={ANGLE_KEY: table_angle[ascending], LOAD_KEY: table_load[ascending], VALID_KEY: valid_kg},
        residuals=residuals, residual_unit="deg", confidence=confidence, warnings=warnings,
        load_kg=point_load, mean_up_deg=mean_up, mean_down_deg=mean_down, average_deg=average,
        hysteresis_deg=hysteresis, hysteresis_kg=hysteresis_kg, valid=valid, valid_kg=valid_kg,
        samples_load_kg=load, samples_angle_deg=angle, samples_up=up,
    )


def plot(result: WheelLoadCalibration, path: str) -> None:
    figure, axes = new_figure(2, 1)
    top, bottom = axes[0, 0], axes[1, 0]
    top.plot(result.samples_load_kg[result.samples_up], result.samples_angle_deg[result.samples_up], "^",
             ms=3, alpha=0.6, label="upward sweeps")
    top.plot(result.samples_load_kg[~result.samples_up], result.samples_angle_deg[~result.samples_up], "v",
             ms=3, alpha=0.6, label="downward sweeps")
    top.plot(result.load_kg, result.average_deg, "k-", lw=1, label="average (table)")
    for edge in result.valid_kg:
        top.axvline(edge, color="r", lw=0.7, ls="--")
    top.set_ylabel("arm angle [deg]")
    top.set_title(f"wheel load: valid {result.valid_kg[0]:.0f} ... {result.valid_kg[1]:.0f} kg")
    top.legend(fontsize="small")
    bottom.plot(result.load_kg, result.hysteresis_deg, "o-")
    bottom.set_xlabel("wheel load [kg]")
    bottom.set_ylabel("hysteresis (down - up) [deg]")
    figure.savefig(path, dpi=100)


def _run(args: argparse.Namespace) -> int:
    sensor = validated_config(args.config).to_dict()["sensors"]["arm_angle"]
    result = calibrate(
        read_record(args.data),
        sensor_sensitivity_v_per_deg=sensor["differential_sensitivity_v_per_deg"],
        sensor_zero_v=sensor["zero_offset_v"],
        load_tolerance_kg=args.load_tolerance_kg, saturation_ratio=args.saturation_ratio,
    )
    return finish_command(args, result, plot)


def register(subparsers: "argparse._SubParsersAction[argparse.ArgumentParser]") -> None:
    parser = subparsers.add_parser(NAME, help="wheel-load table, hysteresis and valid range (docs/method.md 7.3)",
                                   description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_common_arguments(parser)
    parser.add_argument("--load-tolerance-kg", type=float, default=5.0,
                        help="readings closer than this are one load point (default 5)")
    parser.add_argument("--saturation-ratio", type=float, default=0.5,
                        help="a segment saturates below this fraction of the median slope (default 0.5)")
    parser.set_defaults(func=_run)
