"""Control-arm Hall angle sensor: differential sensitivity and zero (docs/method.md 7.2, thesis eq. 4.22).

The Bosch Rexroth WS1 has two opposed outputs, linear over -45 deg ... +45 deg; the arm angle
is (U1 - U2 - zero) / sensitivity. From volts at known angles (a protractor or a jig) this
fits U1 - U2 = sensitivity * angle + zero: exactly through two points, by least squares
through more, and reports the linearity error (largest deviation from the line, in degrees
and in percent of the 90 deg span) over the points inside the linear range (+-45 deg, or
``[sensors.arm_angle] range_deg``).

Records hold ``angle_deg`` and either ``differential_v`` or both ``u1_v`` and ``u2_v``.
"""

from __future__ import annotations

import argparse
import dataclasses
from typing import List, Sequence, Tuple, Union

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

NAME = "arm-angle"
SENSITIVITY_KEY = ("sensors", "arm_angle", "differential_sensitivity_v_per_deg")
ZERO_KEY = ("sensors", "arm_angle", "zero_offset_v")
RANGE_KEY = ("sensors", "arm_angle", "range_deg")
RANGE_DEG = (-45.0, 45.0)  # WS1 linear range (thesis 4.4.3), unless the config says otherwise
Z95 = 1.959964


@dataclasses.dataclass
class ArmAngleCalibration(CalibrationResult):
    angle_deg: np.ndarray  # points used (inside +-45 deg)
    differential_v: np.ndarray
    linearity_error_deg: float  # NaN for a two-point calibration (nothing to judge)
    linearity_error_percent_span: float
    range_deg: Tuple[float, float]


def calibrate(data: Union[Record, pd.DataFrame], *, range_deg: Sequence[float] = RANGE_DEG,
              min_span_fraction: float = 0.8) -> ArmAngleCalibration:
    """Sensitivity [V/deg] and zero [V] of the differential output.

    ``range_deg``: the sensor's linear range (lo, hi); points outside are ignored.
    ``min_span_fraction``: warn when the calibration points cover less than this fraction of
    the linear range (the linearity error then says nothing about the rest)."""
    lo, hi = float(min(range_deg)), float(max(range_deg))
    if not hi > lo:
        raise ValueError(f"range_deg must have hi > lo, got {list(range_deg)!r}")
    span_range = hi - lo
    record = as_record(data)
    record.require_rows(2, "a line needs two angles")
    angle = record.numeric("angle_deg")
    warnings: List[str] = []
    if record.has("differential_v"):
        differential = record.numeric("differential_v")
        slopes_single = None
    else:
        record.first_of(["differential_v", "u1_v"])
        u1 = record.numeric("u1_v")
        if not record.has("u2_v"):
            raise record.error("missing column: 'u1_v' needs its opposed output 'u2_v' (or give 'differential_v')",
                               "u2_v")
        u2 = record.numeric("u2_v")
        differential = u1 - u2
        slopes_single = (u1, u2)

    inside = (angle >= lo - 1e-9) & (angle <= hi + 1e-9)
    if not inside.all():
        outside = np.flatnonzero(~inside)
        warnings.append(f"{outside.size} points outside the sensor's {lo:g} ... {hi:g} deg linear range ignored "
                        f"(first: row {outside[0] + 1}, {angle[outside[0]]:g} deg)")
    angle_in, diff_in = angle[inside], differential[inside]
    if np.unique(angle_in).size < 2:
        raise record.error(f"need at least two distinct angles inside {lo:g} ... {hi:g} deg", "angle_deg")

    design = np.column_stack([angle_in, np.ones(angle_in.size)])
    coef, *_ = np.linalg.lstsq(design, diff_in, rcond=None)
    sensitivity, zero = float(coef[0]), float(coef[1])
    if sensitivity == 0.0:
        raise record.error("the differential output does not change with angle", "differential_v")
    residuals = diff_in - design @ coef
    confidence = {}
    dof = angle_in.size - 2
    if dof > 0:
        sigma2 = float(np.sum(residuals ** 2) / dof)
        covariance = sigma2 * np.linalg.inv(design.T @ design)
        confidence["sensitivity_ci95_v_per_deg"] = Z95 * float(np.sqrt(covariance[0, 0]))
        confidence["zero_offset_ci95_v"] = Z95 * float(np.sqrt(covariance[1, 1]))
        linearity_deg = float(np.max(np.abs(residuals)) / abs(sensitivity))
        linearity_pct = 100.0 * linearity_deg / span_range
        confidence["linearity_error_deg"] = linearity_deg
        confidence["linearity_error_percent_span"] = linearity_pct
        if np.unique(angle_in).size == 2:
            warnings.append("only two distinct angles: the residuals show repeatability, not linearity")
    else:
        linearity_deg = float("nan")
        linearity_pct = float("nan")
        warnings.append("two-point calibration: no residual, linearity and confidence unknown")
    span = float(angle_in.max() - angle_in.min())
    if span < min_span_fraction * span_range:
        warnings.append(f"points span {angle_in.min():g} ... {angle_in.max():g} deg, {100 * span / span_range:.0f} % "
                        f"of the {lo:g} ... {hi:g} deg range: linearity outside is not checked")
    if slopes_single is not None:
        s1 = float(np.polyfit(angle_in, slopes_single[0][inside], 1)[0])
        s2 = float(np.polyfit(angle_in, slopes_single[1][inside], 1)[0])
        confidence["u1_sensitivity_v_per_deg"] = s1
        confidence["u2_sensitivity_v_per_deg"] = s2
        if s1 * s2 >= 0.0:
            warnings.append(f"outputs are not opposed (u1 {s1:.4g}, u2 {s2:.4g} V/deg): check the wiring")
        elif abs(abs(s1) - abs(s2)) > 0.05 * max(abs(s1), abs(s2)):
            warnings.append(f"opposed outputs differ in slope by more than 5 % (u1 {s1:.4g}, u2 {s2:.4g} V/deg)")
    return ArmAngleCalibration(
        parameters={SENSITIVITY_KEY: sensitivity, ZERO_KEY: zero}, residuals=residuals, residual_unit="V",
        confidence=confidence, warnings=warnings, angle_deg=angle_in, differential_v=diff_in,
        linearity_error_deg=linearity_deg, linearity_error_percent_span=linearity_pct, range_deg=(lo, hi),
    )


def plot(result: ArmAngleCalibration, path: str) -> None:
    figure, axes = new_figure(2, 1)
    s, z = result.parameters[SENSITIVITY_KEY], result.parameters[ZERO_KEY]
    line = np.linspace(result.range_deg[0], result.range_deg[1], 3)
    axes[0, 0].plot(result.angle_deg, result.differential_v, "o", label="measured")
    axes[0, 0].plot(line, s * line + z, "-", label=f"{s:.5g} V/deg, zero {z:.4g} V")
    axes[0, 0].set_ylabel("U1 - U2 [V]")
    axes[0, 0].legend(fontsize="small")
    axes[0, 0].set_title("arm angle sensor")
    axes[1, 0].plot(result.angle_deg, result.residuals / s, "o")
    axes[1, 0].axhline(0.0, color="k", lw=0.5)
    axes[1, 0].set_xlabel("angle [deg]")
    axes[1, 0].set_ylabel("deviation from line [deg]")
    figure.savefig(path, dpi=100)


def can_mapping_parameters(config_path, sensitivity_v_per_deg: float, zero_offset_v: float) -> dict:
    """The CAN mapping of the ADC's volts to the arm angles must carry the same calibration
    (the loader rejects a [can.signals.arm_angle_*] gain or bias that disagrees): entries for
    each arm-angle signal the config maps, gain [rad/V] = (pi/180)/sensitivity, bias = -zero*gain."""
    gain = np.deg2rad(1.0) / sensitivity_v_per_deg
    mapped = validated_config(config_path).can_signals()
    out = {}
    for wheel in ("fl", "fr"):
        signal = ("can", "signals", f"arm_angle_{wheel}")
        if f"arm_angle_{wheel}" in mapped:
            out[signal + ("gain",)] = float(gain)
            out[signal + ("bias",)] = float(-zero_offset_v * gain)
    return out


def _run(args: argparse.Namespace) -> int:
    range_deg = list(np.degrees(validated_config(args.config).to_dict()["sensors"]["arm_angle"]["range"]))
    result = calibrate(read_record(args.data), range_deg=range_deg)
    result.parameters.update(can_mapping_parameters(args.config, result.parameters[SENSITIVITY_KEY],
                                                    result.parameters[ZERO_KEY]))
    return finish_command(args, result, plot)


def register(subparsers: "argparse._SubParsersAction[argparse.ArgumentParser]") -> None:
    parser = subparsers.add_parser(NAME, help="Hall arm-angle sensor sensitivity and zero (docs/method.md 7.2)",
                                   description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_common_arguments(parser)
    parser.set_defaults(func=_run)
