"""Half contact length a(Fz) from static footprints (docs/method.md 4 and 7.4, thesis appendix A2).

Two kinds of record:

- a table of load against length: ``fz_n`` with ``half_length_m`` or ``contact_length_mm``
  (2a), as ``tests/data/reference/contact_length.csv`` (the thesis' footprints);
- raw longitudinal pressure profiles: ``fz_n``, ``x_mm`` and ``pressure`` (any unit), one
  profile per load. 2a is the distance between the two points where the profile crosses
  ``threshold_fraction`` of its peak (linear interpolation between samples) — the thesis'
  "data cursors", made reproducible. On a profile with sloping edges the crossing lies inside
  the true edge: the lower the threshold, the smaller that bias (and the larger the noise's).

Both give the table written to ``[tyre.footprint]`` and a power-law fit a = k * Fz^n
(least squares on a itself, started from the log-log line), with its residuals.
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
)

NAME = "contact-length"
MODEL_KEY = ("tyre", "footprint", "model")
FZ_KEY = ("tyre", "footprint", "fz_n")
HALF_LENGTH_KEY = ("tyre", "footprint", "half_length_m")
K_KEY = ("tyre", "footprint", "power_law_k")
N_KEY = ("tyre", "footprint", "power_law_n")
Z95 = 1.959964


@dataclasses.dataclass
class ContactLengthCalibration(CalibrationResult):
    fz_n: np.ndarray
    half_length_m: np.ndarray
    power_law_k: float  # [m N^-n]
    power_law_n: float  # [-]
    profiles: Optional[List[tuple]]  # (fz, x_m, pressure, front_m, rear_m, threshold) per profile


def _profile_half_lengths(record: Record, threshold_fraction: float):
    fz_all = record.numeric("fz_n")
    x_column = record.first_of(["x_mm", "x_m"])
    x_all = record.numeric(x_column) * (1e-3 if x_column == "x_mm" else 1.0)
    pressure = record.numeric("pressure")
    fz_values, half, profiles = [], [], []
    for fz in dict.fromkeys(fz_all.tolist()):
        idx = np.flatnonzero(fz_all == fz)
        if np.any(np.diff(idx) != 1):
            raise record.error(f"profile at {fz:g} N is interrupted by another load", "fz_n",
                               int(idx[np.argmax(np.diff(idx) != 1) + 1]) + 1)
        if idx.size < 5:
            raise record.error(f"too short: profile at {fz:g} N has {idx.size} samples, need at least 5", "x_mm",
                               int(idx[0]) + 1)
        x, p = x_all[idx], pressure[idx]
        steps = np.diff(x)
        if np.any(steps <= 0.0):
            row = int(idx[np.argmax(steps <= 0.0) + 1])
            raise record.error(f"positions not increasing within the profile at {fz:g} N", x_column, row + 1)
        peak = float(p.max())
        if peak <= 0.0:
            raise record.error(f"profile at {fz:g} N has no positive pressure", "pressure", int(idx[0]) + 1)
        level = threshold_fraction * peak
        above = np.flatnonzero(p >= level)
        i, j = int(above[0]), int(above[-1])
        if i == 0 or j == p.size - 1:
            end = int(idx[0]) if i == 0 else int(idx[-1])
            raise record.error(f"profile at {fz:g} N does not fall below {threshold_fraction:g} of its peak before "
                               "its end: the footprint is cut off", "pressure", end + 1)
        front = x[i - 1] + (level - p[i - 1]) * (x[i] - x[i - 1]) / (p[i] - p[i - 1])
        rear = x[j] + (level - p[j]) * (x[j + 1] - x[j]) / (p[j + 1] - p[j])
        fz_values.append(fz)
        half.append(0.5 * (rear - front))
        profiles.append((fz, x, p, front, rear, level))
    return np.asarray(fz_values), np.asarray(half), profiles


def _power_law(fz: np.ndarray, a: np.ndarray):
    """a = k Fz^n: log-log line to start, then Gauss-Newton on a itself (the residuals that
    matter are lengths, not log-lengths). Returns k, n and their covariance."""
    n_, log_k = np.polyfit(np.log(fz), np.log(a), 1)
    k = float(np.exp(log_k))
    n = float(n_)
    for _ in range(50):
        model = k * fz ** n
        jac = np.column_stack([fz ** n, model * np.log(fz)])
        step, *_ = np.linalg.lstsq(jac, a - model, rcond=None)
        k, n = k + float(step[0]), n + float(step[1])
        if abs(step[0]) <= 1e-12 * abs(k) and abs(step[1]) <= 1e-12:
            break
    model = k * fz ** n
    jac = np.column_stack([fz ** n, model * np.log(fz)])
    residuals = a - model
    dof = fz.size - 2
    sigma2 = float(np.sum(residuals ** 2) / dof) if dof > 0 else float("nan")
    covariance = sigma2 * np.linalg.inv(jac.T @ jac)
    return k, n, residuals, covariance


def calibrate(data: Union[Record, pd.DataFrame], *, threshold_fraction: float = 0.05,
              model: Optional[str] = None) -> ContactLengthCalibration:
    """Footprint table and power-law fit. ``model`` ("table"/"power_law") also sets
    ``[tyre.footprint] model``; None leaves the config's choice alone."""
    if model not in (None, "table", "power_law"):
        raise ValueError(f"model must be 'table' or 'power_law', got {model!r}")
    if not 0.0 < threshold_fraction < 1.0:
        raise ValueError(f"threshold_fraction must be in (0, 1), got {threshold_fraction!r}")
    record = as_record(data)
    profiles = None
    if record.has("pressure"):
        record.require_rows(15, "three profiles of at least five samples")
        fz, half, profiles = _profile_half_lengths(record, threshold_fraction)
        if fz.size < 3:
            raise record.error(f"too short: {fz.size} profiles, need at least 3 loads for a power law", "fz_n")
        order = np.argsort(fz)
        fz, half, profiles = fz[order], half[order], [profiles[i] for i in order]
        if np.any(np.diff(fz) <= 0.0):
            raise record.error("two profiles at the same load", "fz_n")
    else:
        record.require_rows(3, "a power law with residuals needs three loads")
        fz = record.numeric("fz_n")
        column = record.first_of(["half_length_m", "contact_length_mm"])
        half = record.numeric(column) * (1.0 if column == "half_length_m" else 0.5e-3)
        steps = np.diff(fz)
        if np.any(steps <= 0.0):
            row = int(np.argmax(steps <= 0.0)) + 1
            raise record.error(f"loads not increasing: {fz[row - 1]:g} N then {fz[row]:g} N", "fz_n", row + 1)
        for name, values in (("fz_n", fz), (column, half)):
            if np.any(values <= 0.0):
                row = int(np.argmax(values <= 0.0))
                raise record.error("must be positive", name, row + 1)
    warnings: List[str] = []
    if np.any(np.diff(half) <= 0.0):
        row = int(np.argmax(np.diff(half) <= 0.0)) + 1
        warnings.append(f"half length does not grow with load between {fz[row - 1]:g} N and {fz[row]:g} N")
    k, n, residuals, covariance = _power_law(fz, half)
    if not 0.1 < n < 1.0:
        warnings.append(f"power-law exponent {n:.3g} outside 0.1 ... 1 (tyres show about 0.3 ... 0.7)")
    parameters = {FZ_KEY: fz, HALF_LENGTH_KEY: half, K_KEY: k, N_KEY: n}
    if model is not None:
        parameters = {MODEL_KEY: model, **parameters}
    confidence = {
        "power_law_k_ci95": Z95 * float(np.sqrt(covariance[0, 0])),
        "power_law_n_ci95": Z95 * float(np.sqrt(covariance[1, 1])),
        "power_law_max_residual_m": float(np.max(np.abs(residuals))),
    }
    return ContactLengthCalibration(parameters=parameters, residuals=residuals, residual_unit="m",
                                    confidence=confidence, warnings=warnings, fz_n=fz, half_length_m=half,
                                    power_law_k=k, power_law_n=n, profiles=profiles)


def plot(result: ContactLengthCalibration, path: str) -> None:
    rows = 3 if result.profiles else 2
    figure, axes = new_figure(rows, 1, size=(8.0, 3.0 * rows))
    fz_line = np.linspace(result.fz_n.min(), result.fz_n.max(), 100)
    axes[0, 0].plot(result.fz_n, 1e3 * result.half_length_m, "o", label="table")
    axes[0, 0].plot(fz_line, 1e3 * result.power_law_k * fz_line ** result.power_law_n, "-",
                    label=f"a = {result.power_law_k:.4g} Fz^{result.power_law_n:.4f}")
    axes[0, 0].set_ylabel("half length a [mm]")
    axes[0, 0].legend(fontsize="small")
    axes[0, 0].set_title("contact length")
    axes[1, 0].plot(result.fz_n, 1e3 * result.residuals, "o-")
    axes[1, 0].axhline(0.0, color="k", lw=0.5)
    axes[1, 0].set_xlabel("Fz [N]")
    axes[1, 0].set_ylabel("power-law residual [mm]")
    if result.profiles:
        for fz, x, p, front, rear, level in result.profiles:
            line, = axes[2, 0].plot(1e3 * x, p, lw=0.8, label=f"{fz:.0f} N")
            axes[2, 0].plot([1e3 * front, 1e3 * rear], [level, level], "|", color=line.get_color(), ms=10)
        axes[2, 0].set_xlabel("x [mm]")
        axes[2, 0].set_ylabel("pressure")
        axes[2, 0].legend(fontsize="x-small", ncol=2)
    figure.savefig(path, dpi=100)


def _run(args: argparse.Namespace) -> int:
    result = calibrate(read_record(args.data), threshold_fraction=args.threshold_fraction, model=args.model)
    return finish_command(args, result, plot)


def register(subparsers: "argparse._SubParsersAction[argparse.ArgumentParser]") -> None:
    parser = subparsers.add_parser(NAME, help="footprint table and power-law fit a = k Fz^n (docs/method.md 4, 7.4)",
                                   description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_common_arguments(parser)
    parser.add_argument("--threshold-fraction", type=float, default=0.05,
                        help="edge of a pressure profile as a fraction of its peak (default 0.05)")
    parser.add_argument("--model", choices=("table", "power_law"), default=None,
                        help="also set [tyre.footprint] model (default: leave it)")
    parser.set_defaults(func=_run)
