"""Zero-slip pneumatic trail t0(Fz) and the effective brush half-length a_eff = 3 t0 (docs/method.md 4).

From tyre bench sweeps (CSV/Parquet: ``fz_n, slip_angle_deg, fy_n, mz_nm``) or a Magic
Formula property file (``.tir``, evaluated at a grid of loads). Per load, t0 is the slope of
the aligning moment against the lateral force near zero slip, Mz = m0 - t0 Fy, fitted by
least squares over |alpha| <= ``linear_range_deg``: the ratio of aligning to cornering
stiffness, which is exactly a/3 for the parabolic brush. The offset m0 (residual torque,
conicity) is fitted and reported, not part of t0. Residuals of that fit are in N m.

Writes ``[tyre.zero_slip_trail] fz_n, trail_m`` (and with ``--use`` sets
``[tyre] half_length_source = "effective_trail"``) into a copy of the config; the plot
shows Mz(alpha) of the data against the brush model with a = a_eff, C_alpha from the data
and mu from the peak force.
"""

from __future__ import annotations

import argparse
import pathlib
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Sequence

import numpy as np

from tyrefric.calibration._io import add_common_arguments, finish_edit
from tyrefric.calibration._tyre_bench import (
    Sweep,
    TyreBenchError,
    new_figure,
    read_sweeps,
    sweeps_from_tir,
    table_of,
)

NAME = "trail"


@dataclass
class TrailCalibration:
    fz_n: np.ndarray  # loads [N]
    trail_m: np.ndarray  # zero-slip trail t0 [m]
    effective_half_length_m: np.ndarray  # a_eff = 3 t0 [m]
    cornering_stiffness_n_per_rad: np.ndarray  # dFy/dalpha at zero slip [N/rad]
    mz_offset_nm: np.ndarray  # m0 of the fit [N m]
    mu_peak: np.ndarray  # peak |Fy|/Fz of each sweep [-]
    residuals: np.ndarray  # all fit residuals [N m]
    residual_rms_nm: np.ndarray  # per load [N m]
    trail_std_m: np.ndarray  # standard error of t0 from the fit's residuals [m]
    sweeps: List[Sweep] = field(repr=False, default_factory=list)
    warnings: List[str] = field(default_factory=list)

    def summary(self) -> str:
        lines = [f"{'Fz [N]':>9} {'t0 [mm]':>8} {'sigma [mm]':>10} {'a_eff [mm]':>10} {'C_alpha [N/rad]':>15} "
                 f"{'m0 [Nm]':>8} {'rms [Nm]':>8}"]
        for i, fz in enumerate(self.fz_n):
            lines.append(f"{fz:9.0f} {1e3 * self.trail_m[i]:8.2f} {1e3 * self.trail_std_m[i]:10.3f} "
                         f"{1e3 * self.effective_half_length_m[i]:10.2f} "
                         f"{self.cornering_stiffness_n_per_rad[i]:15.0f} {self.mz_offset_nm[i]:8.2f} "
                         f"{self.residual_rms_nm[i]:8.3f}")
        lines.extend(f"warning: {w}" for w in self.warnings)
        return "\n".join(lines)

    def config_updates(self) -> Dict[tuple, object]:
        # The estimator reads [tyre.zero_slip_trail] like [tyre.footprint]: a model and its data.
        return {("tyre", "zero_slip_trail", "model"): "table",
                ("tyre", "zero_slip_trail", "fz_n"): [float(f"{v:.9g}") for v in self.fz_n],
                ("tyre", "zero_slip_trail", "trail_m"): [float(f"{v:.6g}") for v in self.trail_m]}


def calibrate(sweeps: Sequence[Sweep], linear_range_deg: float = 1.0) -> TrailCalibration:
    """t0 and a_eff per load from sweeps (one per load; several friction levels: the first is used)."""
    if not linear_range_deg > 0.0:
        raise ValueError(f"linear_range_deg must be > 0, got {linear_range_deg!r}")
    by_load: Dict[float, Sweep] = {}
    for s in sweeps:
        by_load.setdefault(s.fz, s)
    if not by_load:
        raise TyreBenchError("no sweeps")
    fz_out, t0, c_alpha, m0, mu_peak, rms, residuals, t0_std = [], [], [], [], [], [], [], []
    warnings: List[str] = []
    for fz in sorted(by_load):
        s = by_load[fz]
        near = np.abs(s.slip_angle) <= np.radians(linear_range_deg)
        if np.count_nonzero(near) < 3 or not (np.any(s.slip_angle[near] > 0) and np.any(s.slip_angle[near] < 0)):
            raise TyreBenchError(f"sweep at {fz:g} N: need at least 3 samples within +-{linear_range_deg:g} deg on "
                                 "both sides of zero slip for the zero-slip trail")
        fy, mz, alpha = s.fy[near], s.mz[near], s.slip_angle[near]
        design = np.column_stack([np.ones_like(fy), fy])
        coef, *_ = np.linalg.lstsq(design, mz, rcond=None)
        res = mz - design @ coef
        dof = max(fy.size - 2, 1)
        covariance = float(np.sum(res ** 2)) / dof * np.linalg.inv(design.T @ design)
        t0_std.append(float(np.sqrt(covariance[1, 1])))
        slope, *_ = np.linalg.lstsq(np.column_stack([np.ones_like(alpha), alpha]), fy, rcond=None)
        trail = -float(coef[1])
        if trail <= 0.0:
            warnings.append(f"{fz:g} N: Mz does not oppose Fy near zero slip (t0 = {1e3 * trail:.2f} mm)")
        fz_out.append(fz)
        t0.append(trail)
        m0.append(float(coef[0]))
        c_alpha.append(float(slope[1]))
        mu_peak.append(float(np.max(np.abs(s.fy)) / fz))
        rms.append(float(np.sqrt(np.mean(res ** 2))))
        residuals.append(res)
    t0_arr = np.asarray(t0)
    return TrailCalibration(fz_n=np.asarray(fz_out), trail_m=t0_arr, effective_half_length_m=3.0 * t0_arr,
                            cornering_stiffness_n_per_rad=np.asarray(c_alpha), mz_offset_nm=np.asarray(m0),
                            mu_peak=np.asarray(mu_peak), residuals=np.concatenate(residuals),
                            residual_rms_nm=np.asarray(rms), trail_std_m=np.asarray(t0_std), sweeps=[by_load[f] for f in sorted(by_load)],
                            warnings=warnings)


def default_loads(tir_path) -> List[float]:
    from tyrefric.magic_formula import load as load_tir

    fz0 = load_tir(tir_path).nominal_load
    return [fz0 * f for f in (0.5, 0.75, 1.0, 1.25, 1.5)]


def calibrate_source(source, loads: Optional[Sequence[float]] = None, linear_range_deg: float = 1.0):
    """``source``: a ``.tir`` property file or a bench record (CSV/Parquet)."""
    path = pathlib.Path(source)
    if path.suffix.lower() == ".tir":
        sweeps = sweeps_from_tir(path, loads or default_loads(path), (1.0,), max_slip_deg=15.0, step_deg=0.05)
    else:
        sweeps = read_sweeps(path)
    return calibrate(sweeps, linear_range_deg)


def plot(result: TrailCalibration, path: str) -> None:
    from tyrefric import brush

    figure, axes = new_figure(2, 1, size=(8.0, 8.0))
    ax = axes[0, 0]
    for i, s in enumerate(result.sweeps):
        line, = ax.plot(np.degrees(s.slip_angle), s.mz, ".", ms=3, label=f"data {s.fz:.0f} N")
        alpha = np.linspace(s.slip_angle.min(), s.slip_angle.max(), 400)
        model = brush.forward(result.mu_peak[i], s.fz, max(result.effective_half_length_m[i], 1e-6), alpha,
                              max(result.cornering_stiffness_n_per_rad[i], 1.0))
        ax.plot(np.degrees(alpha), model.mz, "-", color=line.get_color(), lw=1)
    ax.set_xlabel("slip angle [deg]")
    ax.set_ylabel("Mz [N m]")
    ax.set_title("aligning moment: data (dots) and brush with a = a_eff = 3 t0 (lines)")
    ax.legend(fontsize="x-small", ncol=2)
    ax = axes[1, 0]
    ax.plot(result.fz_n, 1e3 * result.trail_m, "o-", label="t0")
    ax.plot(result.fz_n, 1e3 * result.effective_half_length_m, "s-", label="a_eff = 3 t0")
    ax.set_xlabel("Fz [N]")
    ax.set_ylabel("[mm]")
    ax.legend(fontsize="small")
    figure.savefig(path, dpi=100)


def _run(args: argparse.Namespace) -> int:
    loads = [float(v) for v in args.loads.split(",")] if args.loads else None
    result = calibrate_source(args.data, loads, args.linear_range_deg)
    print(result.summary())
    updates = result.config_updates()

    def edit(document) -> None:
        table = table_of(document, "tyre", "zero_slip_trail")
        for key, value in updates.items():
            table[key[-1]] = value
        if args.use:
            table_of(document, "tyre")["half_length_source"] = "effective_trail"

    return finish_edit(args, edit, lambda path: plot(result, path))


def register(subparsers) -> None:
    parser = subparsers.add_parser(NAME, help="zero-slip trail t0(Fz) and a_eff = 3 t0 from bench data or a .tir",
                                   description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_common_arguments(parser, data_help="bench record (CSV/Parquet) or a .tir property file",
                         plot_help="save a PNG of data and brush model")
    parser.add_argument("--loads", metavar="FZ1,FZ2,...", help=".tir only: loads [N] (default FNOMIN x 0.5...1.5)")
    parser.add_argument("--linear-range-deg", type=float, default=1.0,
                        help="|slip angle| range of the zero-slip fit [deg] (default 1)")
    parser.add_argument("--use", action="store_true",
                        help='also set [tyre] half_length_source = "effective_trail"')
    parser.set_defaults(func=_run)
