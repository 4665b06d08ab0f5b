"""Estimator results against simulation truth: error statistics, coverage, detection delay.

``results`` is the estimator's per-sample DataFrame (``Estimator.run`` or ``tyrefric.replay``),
``truth`` the simulator's truth DataFrame; both carry ``t`` [s] on one time axis (``replay``
writes time since the log's first frame, which the simulator puts at the drive's t = 0).
The truth is interpolated onto the result times (the surface μ is held, it is a step).

Validity has one definition everywhere (:func:`valid_mask`): a sample's fused
μ_potential is valid exactly when the estimator's own ``estimate_invalid`` bit is clear
in ``flags_<wheel>``. Nothing else (age of the last update, σ) is second-guessed here.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import List, Optional, Sequence

import numpy as np
import pandas as pd

WHEELS = ("fl", "fr")


def column(df: pd.DataFrame, name: str, wheel: str) -> np.ndarray:
    """Per-wheel column ``<name>_<wheel>`` (or ``<wheel>_<name>``) as float array."""
    for key in (f"{name}_{wheel}", f"{wheel}_{name}", f"{wheel}.{name}"):
        if key in df.columns:
            return df[key].to_numpy(dtype=float)
    raise KeyError(f"no column for {name!r} of wheel {wheel!r} (have: {', '.join(map(str, df.columns[:40]))} ...)")


def has_column(df: pd.DataFrame, name: str, wheel: str) -> bool:
    try:
        column(df, name, wheel)
        return True
    except KeyError:
        return False


def valid_mask(results: pd.DataFrame, wheel: str) -> np.ndarray:
    """Samples whose fused μ_potential the estimator itself reports as valid: the
    ``estimate_invalid`` bit of ``flags_<wheel>`` is clear (``tyrefric.estimator.is_valid``)."""
    from tyrefric.estimator import is_valid

    name = f"flags_{wheel}"
    if name not in results.columns:
        raise ValueError(f"results have no column '{name}' (the estimator's flag word, which says whether "
                         f"the estimate is valid); columns: {', '.join(map(str, results.columns[:12]))} ...")
    flags = results[name].to_numpy()
    if flags.size and not np.all(np.isfinite(flags.astype(float))):
        raise ValueError(f"results column '{name}' has missing or non-finite values")
    return np.asarray(is_valid(flags.astype(np.int64)), dtype=bool)


def check_time_bases(results: pd.DataFrame, truth: pd.DataFrame, *, min_overlap: float = 0.9) -> None:
    """Raise ValueError unless both frames have a finite, increasing ``t`` and the results' time
    range lies (to ``min_overlap`` of its span) inside the truth's: results on another time axis
    (e.g. absolute log time against a truth starting at 0) must not be silently interpolated
    against the truth's last value."""
    for name, frame in (("results", results), ("truth", truth)):
        if "t" not in frame.columns:
            raise ValueError(f"{name} have no column 't' (time [s])")
        if len(frame) < 2:
            raise ValueError(f"{name} have {len(frame)} rows; need at least 2")
        t = frame["t"].to_numpy(dtype=float)
        if not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
            raise ValueError(f"{name} column 't' must be finite and strictly increasing")
    tr = results["t"].to_numpy(dtype=float)
    tt = truth["t"].to_numpy(dtype=float)
    span = max(tr[-1] - tr[0], 1e-9)
    overlap = max(0.0, min(tr[-1], tt[-1]) - max(tr[0], tt[0]))
    if overlap < min_overlap * span:
        raise ValueError(f"time ranges do not overlap: results t = {tr[0]:.6g} ... {tr[-1]:.6g} s, truth t = "
                         f"{tt[0]:.6g} ... {tt[-1]:.6g} s ({overlap / span:.0%} of the results inside the truth; "
                         f"need {min_overlap:.0%}). Results from 'tyrefric replay' use time since the log's first "
                         f"frame; absolute time is in 't_absolute'")


def required_truth_columns(truth: pd.DataFrame, names: Sequence[str], wheels: Sequence[str]) -> None:
    missing = [f"{n}_{w}" for n in names for w in wheels if f"{n}_{w}" not in truth.columns]
    if missing:
        raise ValueError(f"truth has no column(s) {', '.join(missing)} (is it a simulator truth.csv?)")


def truth_at(truth: pd.DataFrame, t: np.ndarray, name: str, wheel: str, hold: bool = False) -> np.ndarray:
    tt = truth["t"].to_numpy(dtype=float)
    values = column(truth, name, wheel)
    if hold:
        idx = np.clip(np.searchsorted(tt, t, side="right") - 1, 0, tt.size - 1)
        return values[idx]
    return np.interp(t, tt, values)


@dataclass
class WheelErrors:
    wheel: str
    samples: int
    coverage: float          # fraction of samples flagged valid [-]
    mu_true_mean: float      # over the valid samples [-]
    mu_estimate_mean: float  # fused μ_potential over the valid samples [-]
    bias: float              # mean(estimate - truth) [-]
    rmse: float              # [-]
    p95_abs_error: float     # 95th percentile of |estimate - truth| [-]
    mu_used_true_mean: float      # true |Fy|/Fz over the valid samples [-]
    mu_used_estimate_mean: float  # estimator μ_used over the valid samples [-]
    mu_available_true_mean: float      # [-]
    mu_available_estimate_mean: float  # [-]
    mu_used_rmse: float      # estimator μ_used vs true |Fy|/Fz, all samples [-]
    mu_available_rmse: float  # estimator μ_available vs truth, valid samples [-]
    detection_delays_s: List[float]  # per surface change: time until the estimate follows (nan: never)
    changes_unknown: List[bool] = field(default_factory=list)  # per change: nothing valid after it
    # The published lower bound mu_potential_lower over every sample, valid or not (nan without
    # that column): what the estimator still says where the estimate itself is unknown.
    mu_lower_mean: float = float("nan")
    mu_lower_worst_excess: float = float("nan")  # max(bound - truth): must stay <= about 0


def surface_changes(truth: pd.DataFrame, wheel: str, min_step: float = 0.1) -> List[float]:
    """Times [s] at which the wheel's surface μ steps by at least ``min_step``."""
    mu = column(truth, "surface_mu", wheel)
    idx = np.flatnonzero(np.abs(np.diff(mu)) >= min_step) + 1
    return truth["t"].to_numpy(dtype=float)[idx].tolist()


def detection_delay(t: np.ndarray, estimate: np.ndarray, valid: np.ndarray, mu_true: np.ndarray, t_change: float,
                    *, tolerance: float = 0.15, hold_s: float = 0.2, t_end: Optional[float] = None) -> float:
    """Time from a surface change until the valid fused estimate is within ``tolerance`` of the
    new true μ and stays there for ``hold_s`` (nan if it never does before ``t_end``)."""
    t_end = t[-1] if t_end is None else t_end
    within = valid & (np.abs(estimate - mu_true) <= tolerance) & (t >= t_change) & (t <= t_end)
    start = None
    for i in np.flatnonzero(t >= t_change):
        if t[i] > t_end:
            break
        if within[i]:
            if start is None:
                start = t[i]
            if t[i] - start >= hold_s:
                return float(start - t_change)
        elif valid[i] or not np.isfinite(estimate[i]):
            start = None
    return float("nan") if start is None else float(start - t_change)


def stays_unknown(t: np.ndarray, valid: np.ndarray, t_from: float, t_end: float) -> bool:
    """True if no sample from ``t_from`` to ``t_end`` is valid: after a surface change the
    estimator printed nothing (an honest "unknown"), which a follow time of nan alone does not
    tell from an estimate that was valid and wrong ("never")."""
    return not bool(np.any(valid & (t >= t_from) & (t <= t_end)))


def follow_label(delay: Optional[float], unknown: bool, digits: int = 3) -> str:
    """One change's follow time as printed: seconds, "unknown" (nothing valid after it), "never"
    (valid but not followed) or, for ``delay`` None, "unexcited" (nothing to follow)."""
    if delay is None:
        return "unexcited"
    if unknown:
        return "unknown"
    return f"{delay:.{digits}f}" if np.isfinite(delay) else "never"


def evaluate(results: pd.DataFrame, truth: pd.DataFrame, wheels: Sequence[str] = WHEELS,
             *, follow_tolerance: float = 0.15, estimate: str = "mu_potential") -> List[WheelErrors]:
    check_time_bases(results, truth)
    required_truth_columns(truth, ("mu", "mu_used", "surface_mu"), wheels)
    tt = truth["t"].to_numpy(dtype=float)
    t_all = results["t"].to_numpy(dtype=float)
    inside = (t_all >= tt[0]) & (t_all <= tt[-1])
    results = results.loc[inside]
    t = t_all[inside]
    out = []
    for w in wheels:
        est = column(results, estimate, w)
        valid = valid_mask(results, w) & np.isfinite(est)
        mu_true = truth_at(truth, t, "mu", w)
        err = (est - mu_true)[valid]
        used_true = truth_at(truth, t, "mu_used", w)
        used = column(results, "mu_used", w)
        avail_true = mu_true - used_true
        avail = column(results, "mu_available", w)
        changes = surface_changes(truth, w)
        ends = changes[1:] + [t[-1]]
        delays = [detection_delay(t, est, valid, mu_true, c, tolerance=follow_tolerance, t_end=e)
                  for c, e in zip(changes, ends)]
        unknown = [stays_unknown(t, valid, c, e) for c, e in zip(changes, ends)]
        lower = column(results, "mu_potential_lower", w) if has_column(results, "mu_potential_lower", w) else None
        bounded = np.isfinite(lower) if lower is not None else np.zeros(t.size, dtype=bool)
        n_valid = int(valid.sum())
        nan = float("nan")
        out.append(WheelErrors(
            wheel=w, samples=int(t.size), coverage=n_valid / max(t.size, 1),
            mu_true_mean=float(mu_true[valid].mean()) if n_valid else nan,
            mu_estimate_mean=float(est[valid].mean()) if n_valid else nan,
            bias=float(err.mean()) if n_valid else nan,
            rmse=float(np.sqrt(np.mean(err ** 2))) if n_valid else nan,
            p95_abs_error=float(np.percentile(np.abs(err), 95)) if n_valid else nan,
            mu_used_true_mean=float(used_true[valid].mean()) if n_valid else nan,
            mu_used_estimate_mean=float(used[valid].mean()) if n_valid else nan,
            mu_available_true_mean=float(avail_true[valid].mean()) if n_valid else nan,
            mu_available_estimate_mean=float(avail[valid].mean()) if n_valid else nan,
            mu_used_rmse=float(np.sqrt(np.nanmean((used - used_true) ** 2))),
            mu_available_rmse=float(np.sqrt(np.mean((avail - avail_true)[valid] ** 2))) if n_valid else nan,
            detection_delays_s=delays,
            changes_unknown=unknown,
            mu_lower_mean=float(lower[bounded].mean()) if bounded.any() else nan,
            mu_lower_worst_excess=float((lower - mu_true)[bounded].max()) if bounded.any() else nan,
        ))
    return out


@dataclass(frozen=True)
class FrictionInterval:
    """The friction coefficients a truth tyre cannot rule out for one measured (Fy, Mz, Fz)."""

    lo: float             # smallest consistent mu [-] (nan: none is consistent)
    hi: float             # largest [-]
    unbounded: bool       # hi is the highest level tried: the data bound mu from below only

    @property
    def width(self) -> float:
        return self.hi - self.lo if np.isfinite(self.lo) else float("nan")


def consistent_friction(tyre, side: str, fy: float, mz: float, fz: float, fy_halfwidth: float,
                        mz_halfwidth: float, *, surface_levels: Optional[np.ndarray] = None,
                        slip_angles: Optional[np.ndarray] = None) -> FrictionInterval:
    """Which friction coefficients even an estimator that knows the truth tyre exactly cannot
    exclude, when the tyre's (Fy, Mz) is known only to within the ellipse
    ((Fy - fy)/fy_halfwidth)^2 + ((Mz - mz)/mz_halfwidth)^2 <= 1 at load fz: every surface level
    whose force curve (Fy(alpha), Mz(alpha)) at fz passes through that ellipse (the curve between
    slip-angle points taken as straight segments), reported as the range of the tyre's own
    friction coefficient (``mu`` of ``tyre.evaluate``) over those levels. A ceiling on what any
    estimator working from these two forces can know (docs/method.md 8, "What the forces can
    tell"). ``tyre``: a simulator truth tyre (``evaluate(alpha, fz, surface_mu, side)``)."""
    levels = np.arange(0.05, 1.8001, 0.01) if surface_levels is None else np.asarray(surface_levels, float)
    alpha = np.radians(np.linspace(-16.0, 16.0, 321)) if slip_angles is None else np.asarray(slip_angles, float)
    if not (fy_halfwidth > 0.0 and mz_halfwidth > 0.0):
        raise ValueError(f"consistent_friction: half-widths must be > 0, got {fy_halfwidth}, {mz_halfwidth}")
    aa, ss = np.meshgrid(alpha, levels)
    out = tyre.evaluate(aa.ravel(), np.full(aa.size, float(fz)), ss.ravel(), side)
    x = ((np.asarray(out.fy) - fy) / fy_halfwidth).reshape(aa.shape)
    y = ((np.asarray(out.mz) - mz) / mz_halfwidth).reshape(aa.shape)
    x0, y0, dx, dy = x[:, :-1], y[:, :-1], np.diff(x, axis=1), np.diff(y, axis=1)
    along = np.clip(-(x0 * dx + y0 * dy) / np.maximum(dx * dx + dy * dy, 1e-300), 0.0, 1.0)
    inside = ((x0 + along * dx) ** 2 + (y0 + along * dy) ** 2 <= 1.0).any(axis=1)
    # Between two neighbouring levels: the ellipse's centre inside a cell of the (level, slip) grid
    # means a level in between passes through it, so both ends count (the grid never hides a fit).
    between = np.zeros(max(levels.size - 1, 0), dtype=bool)
    for tri in ((x[:-1, :-1], y[:-1, :-1], x[1:, :-1], y[1:, :-1], x[1:, 1:], y[1:, 1:]),
                (x[:-1, :-1], y[:-1, :-1], x[1:, 1:], y[1:, 1:], x[:-1, 1:], y[:-1, 1:])):
        between |= _contains_origin(*tri).any(axis=1)
    inside[:-1] |= between
    inside[1:] |= between
    mu = np.asarray(out.mu).reshape(aa.shape)[:, 0]
    if not inside.any():
        return FrictionInterval(float("nan"), float("nan"), False)
    return FrictionInterval(float(mu[inside].min()), float(mu[inside].max()), bool(inside[-1]))


def _contains_origin(ax, ay, bx, by, cx, cy) -> np.ndarray:
    """Whether (0, 0) lies in each triangle abc (either orientation, edges included); a degenerate
    triangle contains nothing (its edges are the segment test's)."""
    d1 = ax * by - ay * bx
    d2 = bx * cy - by * cx
    d3 = cx * ay - cy * ax
    area = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
    return (area != 0.0) & ~(((d1 < 0) | (d2 < 0) | (d3 < 0)) & ((d1 > 0) | (d2 > 0) | (d3 > 0)))


def as_frame(errors: Sequence[WheelErrors], drive: str = "") -> pd.DataFrame:
    rows = []
    for e in errors:
        row = asdict(e)
        unknown = row.pop("changes_unknown") or [False] * len(e.detection_delays_s)
        row["detection_delays_s"] = " ".join(follow_label(d, u) for d, u in zip(e.detection_delays_s, unknown)) or "-"
        if drive:
            row = {"drive": drive, **row}
        rows.append(row)
    return pd.DataFrame(rows)


def format_table(frame: pd.DataFrame) -> str:
    """Fixed-width text table; "-" where a number is not defined (no valid sample to judge)."""
    cols = list(frame.columns)
    cells = [[_fmt(v) for v in row] for row in frame.itertuples(index=False)]
    widths = [max(len(str(c)), *(len(r[i]) for r in cells)) if cells else len(str(c)) for i, c in enumerate(cols)]
    lines = ["  ".join(str(c).rjust(w) for c, w in zip(cols, widths))]
    lines += ["  ".join(v.rjust(w) for v, w in zip(r, widths)) for r in cells]
    return "\n".join(lines)


def _fmt(v) -> str:
    if isinstance(v, float):
        return "-" if not np.isfinite(v) else f"{v:.3f}"
    return str(v)
