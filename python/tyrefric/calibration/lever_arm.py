"""Tie-rod lever-arm table over steering angle and suspension travel (docs/method.md 3, beyond the thesis).

The thesis simplified the tie-rod lever arm about the steering axis and recommended taking
it from a kinematics tool instead. This imports such an export — a long-format CSV with
``steering_angle_deg``, ``arm_angle_deg`` and ``lever_arm_m``, one row per grid point, or a
matrix with a ``steering_angle_deg`` column and one column per arm angle whose header is
the angle in degrees (values in metres) — checks that it is a complete rectilinear grid, that it covers the angles the car will see,
and that it is smooth (each interior value against the linear interpolation of its two
neighbours along each axis, minus that axis line's typical curvature term), and writes it to
``[tie_rod_lever_arm]`` with one row per steering angle and one column per arm angle.
"""

from __future__ import annotations

import argparse
import dataclasses
from typing import List, Optional, Sequence, Tuple, Union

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

NAME = "lever-arm"
STEERING_KEY = ("tie_rod_lever_arm", "steering_angle_deg")
ARM_KEY = ("tie_rod_lever_arm", "arm_angle_deg")
LEVER_KEY = ("tie_rod_lever_arm", "lever_arm_m")
WHEEL_LOAD_ARM_KEY = ("sensors", "wheel_load", "arm_angle_deg")


@dataclasses.dataclass
class LeverArmCalibration(CalibrationResult):
    steering_angle_deg: np.ndarray
    arm_angle_deg: np.ndarray
    lever_arm_m: np.ndarray  # shape (steering, arm)
    roughness_m: np.ndarray  # per grid point, the larger of the two axes' deviations (0 at edges)


def _second_deviation(values: np.ndarray, grid: np.ndarray) -> np.ndarray:
    """Along the last axis: value minus the linear interpolation of its two neighbours, for
    interior points (zero at the ends), with each line's median removed so a smoothly curved
    table does not count as rough."""
    dev = np.zeros_like(values)
    if grid.size < 3:
        return dev
    w = (grid[1:-1] - grid[:-2]) / (grid[2:] - grid[:-2])
    interp = values[..., :-2] * (1.0 - w) + values[..., 2:] * w
    inner = values[..., 1:-1] - interp
    inner = inner - np.median(inner, axis=-1, keepdims=True)
    dev[..., 1:-1] = inner
    return dev


def _long_format(record: Record) -> Tuple[Record, np.ndarray]:
    """A matrix export (steering angle per row, arm angle per column header) as long rows,
    with the file's own (1-based data) row of each long row, so messages point into the file."""
    if record.has("arm_angle_deg") or record.has("lever_arm_m") or not record.has("steering_angle_deg"):
        return record, np.arange(1, len(record) + 1)
    angle_columns = [c for c in record.frame.columns if c != "steering_angle_deg"]
    arm_values = []
    for column in angle_columns:
        try:
            arm_values.append(float(column))
        except ValueError:
            raise record.error("neither a long table (arm_angle_deg, lever_arm_m) nor a matrix: this header is "
                               "not an arm angle in degrees", column) from None
    if len(angle_columns) < 2:
        raise record.error("too short: a matrix export needs at least 2 arm-angle columns", "steering_angle_deg")
    steer = record.numeric("steering_angle_deg")
    values = np.column_stack([record.numeric(c) for c in angle_columns])
    long = pd.DataFrame({
        "steering_angle_deg": np.repeat(steer, len(arm_values)),
        "arm_angle_deg": np.tile(arm_values, steer.size),
        "lever_arm_m": values.ravel(),
    })
    return Record(long, record.source), np.repeat(np.arange(1, steer.size + 1), len(arm_values))


def calibrate(data: Union[Record, pd.DataFrame], *, steering_range_deg: Optional[Sequence[float]] = None,
              arm_range_deg: Optional[Sequence[float]] = None,
              smoothness_tolerance_m: float = 0.5e-3) -> LeverArmCalibration:
    """Grid, coverage and smoothness checks; the table as config arrays.

    ``steering_range_deg``/``arm_range_deg``: (lo, hi) the table must span (warning if not).
    ``smoothness_tolerance_m``: a point deviating more than this from its neighbours' trend
    is reported as a kink or a spike."""
    record, file_rows = _long_format(as_record(data))
    record.require_rows(4, "a 2 x 2 grid at least")
    steer = record.numeric("steering_angle_deg")
    arm = record.numeric("arm_angle_deg")
    lever = record.numeric("lever_arm_m")
    steering_grid = np.unique(steer)
    arm_grid = np.unique(arm)
    if steering_grid.size < 2 or arm_grid.size < 2:
        raise record.error(f"too short: {steering_grid.size} steering angles x {arm_grid.size} arm angles, "
                           "need at least 2 x 2", "steering_angle_deg" if steering_grid.size < 2 else "arm_angle_deg")
    i = np.searchsorted(steering_grid, steer)
    j = np.searchsorted(arm_grid, arm)
    table = np.full((steering_grid.size, arm_grid.size), np.nan)
    seen = np.full(table.shape, -1, dtype=np.int64)
    for row, (a, b) in enumerate(zip(i, j)):
        if seen[a, b] >= 0:
            raise record.error(f"grid point ({steer[row]:g} deg, {arm[row]:g} deg) repeats row "
                               f"{file_rows[seen[a, b]]}", "steering_angle_deg", int(file_rows[row]))
        seen[a, b] = row
        table[a, b] = lever[row]
    missing = np.argwhere(seen < 0)
    if missing.size:
        listed = ", ".join(f"({steering_grid[a]:g}, {arm_grid[b]:g})" for a, b in missing[:5])
        more = f" and {len(missing) - 5} more" if len(missing) > 5 else ""
        raise record.error(f"incomplete grid: no lever arm at (steering, arm) deg = {listed}{more}", "lever_arm_m")

    warnings: List[str] = []
    for name, grid, wanted in (("steering_angle_deg", steering_grid, steering_range_deg),
                               ("arm_angle_deg", arm_grid, arm_range_deg)):
        if wanted is None:
            continue
        lo, hi = float(min(wanted)), float(max(wanted))
        if grid[0] > lo or grid[-1] < hi:
            warnings.append(f"{name} covers {grid[0]:g} ... {grid[-1]:g} deg, not the required {lo:g} ... {hi:g} deg "
                            "(values outside are clamped by the estimator)")
    if np.any(table == 0.0) or (table.min() < 0.0 < table.max()):
        warnings.append("the lever arm reaches zero or changes sign: tie-rod force cannot be turned into a moment "
                        "there")
    along_arm = _second_deviation(table, arm_grid)
    along_steer = _second_deviation(table.T, steering_grid).T
    roughness = np.where(np.abs(along_arm) >= np.abs(along_steer), along_arm, along_steer)
    rough = np.argwhere(np.abs(roughness) > smoothness_tolerance_m)
    # Worst first: a spike also pushes its neighbours off by half its size.
    rough = rough[np.argsort(-np.abs(roughness[tuple(rough.T)]), kind="stable")]
    for a, b in rough[:5]:
        warnings.append(f"not smooth at steering {steering_grid[a]:g} deg, arm {arm_grid[b]:g} deg (row "
                        f"{file_rows[seen[a, b]]}): {1e3 * roughness[a, b]:+.3f} mm off its neighbours' trend")
    if len(rough) > 5:
        warnings.append(f"... and {len(rough) - 5} more rough points")
    if steering_grid.size < 3 and arm_grid.size < 3:
        warnings.append("grid too small to judge smoothness (need 3 points along an axis)")
    confidence = {
        "max_roughness_m": float(np.max(np.abs(roughness))),
        "steering_min_deg": float(steering_grid[0]), "steering_max_deg": float(steering_grid[-1]),
        "arm_min_deg": float(arm_grid[0]), "arm_max_deg": float(arm_grid[-1]),
    }
    return LeverArmCalibration(
        parameters={STEERING_KEY: steering_grid, ARM_KEY: arm_grid, LEVER_KEY: table},
        residuals=roughness.ravel(), residual_unit="m", confidence=confidence, warnings=warnings,
        steering_angle_deg=steering_grid, arm_angle_deg=arm_grid, lever_arm_m=table, roughness_m=roughness,
    )


def plot(result: LeverArmCalibration, path: str) -> None:
    figure, axes = new_figure(1, 2, size=(11.0, 4.5))
    for k, arm in enumerate(result.arm_angle_deg):
        axes[0, 0].plot(result.steering_angle_deg, 1e3 * result.lever_arm_m[:, k], "o-", ms=3, label=f"arm {arm:g} deg")
    axes[0, 0].set_xlabel("steering angle [deg]")
    axes[0, 0].set_ylabel("lever arm [mm]")
    axes[0, 0].legend(fontsize="x-small", ncol=2)
    axes[0, 0].set_title("tie-rod lever arm")
    image = axes[0, 1].imshow(1e3 * result.roughness_m, aspect="auto", origin="lower", cmap="coolwarm",
                              extent=(result.arm_angle_deg[0], result.arm_angle_deg[-1],
                                      result.steering_angle_deg[0], result.steering_angle_deg[-1]))
    figure.colorbar(image, ax=axes[0, 1], label="deviation from neighbours [mm]")
    axes[0, 1].set_xlabel("arm angle [deg]")
    axes[0, 1].set_ylabel("steering angle [deg]")
    figure.savefig(path, dpi=100)


def _range(values: Optional[List[float]]) -> Optional[Tuple[float, float]]:
    return (values[0], values[1]) if values else None


def _run(args: argparse.Namespace) -> int:
    arm_range = _range(args.arm_range_deg)
    if arm_range is None:
        table = np.degrees(validated_config(args.config).to_dict()["sensors"]["wheel_load"]["arm_angles"])
        if table.size:
            arm_range = (float(table.min()), float(table.max()))  # the suspension travel the wheel-load table uses
    result = calibrate(read_record(args.data), steering_range_deg=_range(args.steering_range_deg),
                       arm_range_deg=arm_range, smoothness_tolerance_m=args.smoothness_tolerance_mm * 1e-3)
    return finish_command(args, result, plot)


def register(subparsers: "argparse._SubParsersAction[argparse.ArgumentParser]") -> None:
    parser = subparsers.add_parser(NAME, help="import a tie-rod lever-arm table from a kinematics tool",
                                   description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_common_arguments(parser)
    parser.add_argument("--steering-range-deg", type=float, nargs=2, metavar=("LO", "HI"),
                        help="steering angles the table must cover")
    parser.add_argument("--arm-range-deg", type=float, nargs=2, metavar=("LO", "HI"),
                        help="arm angles the table must cover (default: the wheel-load table's range)")
    parser.add_argument("--smoothness-tolerance-mm", type=float, default=0.5,
                        help="largest deviation from the neighbours' trend (default 0.5 mm)")
    parser.set_defaults(func=_run)
