"""Calibrated tyre characteristic T(u; Fz[, mu]): apparent trail against utilisation.

t_app = -Mz/Fy and u = |Fy|/(mu Fz) per load, friction level and Fy sign, from

- a Magic Formula property file (``.tir``): evaluated over slip angle at a grid of loads and
  friction scalings (LMUY multipliers); mu of each curve is the formula's
  |PDY1 + PDY2 dfz| LMUY * scaling;
- bench sweeps (CSV/Parquet ``fz_n, slip_angle_deg, fy_n, mz_nm`` with an optional ``mu``
  column): without ``mu``, each load's mu is the mean of the peak |Fy|/Fz of the two slip
  directions (the Magic Formula's vertical shift SVy raises one peak and lowers the other).

Each curve runs from small slip (|Fy| >= ``min_force_fraction`` mu Fz) to the peak of |Fy|
(beyond it u falls again and the curve is not a function of u), resampled on ``points`` u
values. The mu dependence is measured as the error in mu that using one friction level's
curve for another would cause over u in [``u_check_lo``, ``u_check_hi``]; the mu axis is kept
only if that exceeds ``mu_tolerance``. The same test decides whether the two Fy signs need
separate curves (residual torque and shifts make the tyre asymmetric). The table is then
validated by the C++ TyreCharacteristic and written to ``[tyre.characteristic]`` of a config
copy (keys: docs/characteristic.md). The plot shows T for each load with the brush curve
t = a_eff lambda^3/(1 + lambda + lambda^2), u = 1 - lambda^3, a_eff = 3 t0.

For a piezo tie-rod chain (``estimator.vertical_load_moment = "relative_to_reset"``) the
tyre's straight-ahead forces at the reset load (Fy0, Mz0 at the toe's slip angle: conicity, ply steer,
residual torque; 10-15 N m on a real tyre) are part of what the chain's zero removes. They
change with the friction level of the surface the reset happened on, which is not known: they
are evaluated at each friction scaling, the pair at the midpoint of the extreme reset moments is
written as ``vertical_load_reset_lateral_force_n`` / ``vertical_load_reset_aligning_moment_nm``
(so the estimator adds the whole reset force back) and the spread as
``vertical_load_reset_moment_std_nm`` (docs/method.md 3). Where the car's toe is known only to
its alignment spec (``--toe-tolerance-deg``), the spread covers the ends of that tolerance too.
"""

from __future__ import annotations

import argparse
import pathlib
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from tyrefric import characteristic as tc
from tyrefric.calibration import trail as trail_workflow
from tyrefric.calibration._io import add_common_arguments, finish_edit
from tyrefric.calibration._tyre_bench import (
    Sweep,
    TyreBenchError,
    new_figure,
    read_sweeps,
    sweeps_from_tir,
    table_of,
)

NAME = "characteristic"
DEFAULT_SCALINGS = (0.3, 0.6, 1.0)


@dataclass
class CharacteristicCalibration:
    curves: List[tc.Curve]  # what the table keeps
    all_curves: List[tc.Curve]  # every curve measured (all friction levels and both signs)
    mu_spread: float  # max |mu error| from ignoring the mu dependence [-]
    sign_spread: float  # max |mu error| from using one Fy sign's curve for the other [-]
    mu_axis_kept: bool
    sign_split_kept: bool
    observable: Dict[Tuple[float, float, int], Tuple[float, float]]  # (Fz, mu, sign) -> u range
    zero_slip_trail: Dict[float, float]  # Fz -> t0 [m], for the brush comparison
    provenance: str
    min_slope: float
    warnings: List[str] = field(default_factory=list)

    def characteristic(self) -> tc.Characteristic:
        return tc.table(self.curves, min_slope=self.min_slope)

    def summary(self) -> str:
        lines = [f"mu dependence: max mu error if ignored = {100 * self.mu_spread:.2f} % -> mu axis "
                 f"{'kept' if self.mu_axis_kept else 'dropped'}",
                 f"Fy-sign asymmetry: max mu error if ignored = {100 * self.sign_spread:.2f} % -> "
                 f"{'separate curves per sign' if self.sign_split_kept else 'one curve for both signs'}",
                 f"{'Fz [N]':>8} {'mu':>6} {'sign':>4}  observable u"]
        for (fz, mu, sign), (lo, hi) in sorted(self.observable.items()):
            lines.append(f"{fz:8.0f} {mu:6.3f} {sign:+4d}  {lo:.3f} ... {hi:.3f}")
        lines.extend(f"warning: {w}" for w in self.warnings)
        return "\n".join(lines)


def _branch_start(t: np.ndarray, u: np.ndarray, min_slope: float) -> int:
    """First index of the decreasing run ending at the curve's top (as the C++ table)."""
    first = t.size - 1
    while first > 0 and (t[first - 1] - t[first]) > min_slope * (u[first] - u[first - 1]):
        first -= 1
    return first


def curve_from_sweep(sweep: Sweep, mu: float, sign: int, points: int = 41,
                     min_force_fraction: float = 0.02) -> Optional[tc.Curve]:
    """t_app(u) on one side of a sweep, from small slip to the |Fy| peak; None if too short."""
    side = (sweep.slip_angle * sign) > 0.0
    alpha = np.abs(sweep.slip_angle[side])
    fy, mz = sweep.fy[side], sweep.mz[side]
    order = np.argsort(alpha)
    alpha, fy, mz = alpha[order], fy[order], mz[order]
    ok = (fy * sign) > 0.0
    alpha, fy, mz = alpha[ok], fy[ok], mz[ok]
    if fy.size < 4:
        return None
    peak = int(np.argmax(np.abs(fy)))
    alpha, fy, mz = alpha[: peak + 1], fy[: peak + 1], mz[: peak + 1]
    u = np.abs(fy) / (mu * sweep.fz)
    t = -mz / fy
    keep = u >= min_force_fraction
    u, t, alpha = u[keep], t[keep], alpha[keep]
    # u (and so alpha with it, the sweep being sorted by |alpha|) must rise strictly: drop samples
    # that do not (flat spots of noisy bench data, repeated slip angles).
    rising = np.concatenate([[True], (np.diff(u) > 0.0) & (np.diff(alpha) > 0.0)])
    while not np.all(rising):
        u, t, alpha = u[rising], t[rising], alpha[rising]
        rising = np.concatenate([[True], (np.diff(u) > 0.0) & (np.diff(alpha) > 0.0)])
    if u.size < 4:
        return None
    if points and u.size > points:
        grid = np.linspace(u[0], u[-1], points)
        t = np.interp(grid, u, t)
        alpha = np.interp(grid, u, alpha)  # the force curve Fy(alpha) at the same points
        u = grid
    return tc.Curve(load=sweep.fz, mu=mu, fy_sign=sign, utilisation=u, apparent_trail=t, slip_angle=alpha)


def _mu_error(reference: tc.Curve, other: tc.Curve, u_lo: float, u_hi: float, min_slope: float) -> float:
    """Max |u_ref/u_other - 1|: the relative mu error of reading ``reference``'s samples with
    ``other``'s curve, over the common monotonic range within [u_lo, u_hi]."""
    ur, tr = np.asarray(reference.utilisation), np.asarray(reference.apparent_trail)
    uo, to = np.asarray(other.utilisation), np.asarray(other.apparent_trail)
    fr, fo = _branch_start(tr, ur, min_slope), _branch_start(to, uo, min_slope)
    lo = max(u_lo, ur[fr], uo[fo])
    hi = min(u_hi, ur[-1], uo[-1])
    if not hi > lo:
        return 0.0
    u = np.linspace(lo, hi, 50)
    t = np.interp(u, ur[fr:], tr[fr:])
    # other's branch is decreasing: invert by interpolation on the reversed arrays.
    u_other = np.interp(t, to[fo:][::-1], uo[fo:][::-1])
    return float(np.max(np.abs(u / u_other - 1.0)))


def calibrate(sweeps: Sequence[Sweep], *, points: int = 41, min_force_fraction: float = 0.02,
              mu_tolerance: float = 0.005, u_check: Tuple[float, float] = (0.45, 0.95),
              min_slope: Optional[float] = None, provenance: str = "bench data",
              linear_range_deg: float = 1.0) -> CharacteristicCalibration:
    if not sweeps:
        raise TyreBenchError("no sweeps")
    warnings: List[str] = []
    t0 = trail_workflow.calibrate(sweeps, linear_range_deg)
    if min_slope is None:
        # Flat means flat for this tyre: a quarter of its zero-slip trail per unit of utilisation
        # (0.01 m for a tyre with t0 = 40 mm; a small-trail tyre keeps its observable range).
        min_slope = 0.25 * float(np.median(np.asarray(t0.trail_m, dtype=float)))
    # mu of each sweep: known, or the mean of the two peaks per load.
    curves: List[tc.Curve] = []
    for s in sweeps:
        mu = s.mu
        if mu is None:
            peaks = [np.max(np.abs(s.fy[(s.slip_angle * k) > 0])) for k in (1, -1) if np.any((s.slip_angle * k) > 0)]
            mu = float(np.mean(peaks)) / s.fz
        for sign in (1, -1):
            c = curve_from_sweep(s, mu, sign, points, min_force_fraction)
            if c is None:
                warnings.append(f"{s.fz:g} N, mu {mu:.3f}, Fy sign {sign:+d}: too few points before the force peak")
            else:
                curves.append(c)
    if not curves:
        raise TyreBenchError("no usable curve: every sweep is too short before its force peak")
    loads = sorted({c.load for c in curves})
    signs_present = {c.fy_sign for c in curves}
    # mu dependence: each friction level's curve against the middle level's, per load and sign.
    mu_spread = 0.0
    sign_spread = 0.0
    for fz in loads:
        for sign in signs_present:
            group = sorted([c for c in curves if c.load == fz and c.fy_sign == sign], key=lambda c: c.mu)
            if len(group) > 1:
                ref = group[len(group) // 2]
                for c in group:
                    mu_spread = max(mu_spread, _mu_error(c, ref, *u_check, min_slope))
        pos = sorted([c for c in curves if c.load == fz and c.fy_sign == 1], key=lambda c: c.mu)
        neg = sorted([c for c in curves if c.load == fz and c.fy_sign == -1], key=lambda c: c.mu)
        for p, n in zip(pos, neg):
            sign_spread = max(sign_spread, _mu_error(p, n, *u_check, min_slope), _mu_error(n, p, *u_check, min_slope))
    mu_axis = mu_spread > mu_tolerance
    split = sign_spread > mu_tolerance and signs_present == {1, -1}
    kept: List[tc.Curve] = []
    for fz in loads:
        for sign in ((1, -1) if split else (1,)):
            group = sorted([c for c in curves if c.load == fz and c.fy_sign == sign], key=lambda c: c.mu)
            if not group:
                group = sorted([c for c in curves if c.load == fz], key=lambda c: c.mu)
            chosen = group if mu_axis else [group[len(group) // 2]]
            for c in chosen:
                kept.append(tc.Curve(c.load, c.mu, sign if split else 0, c.utilisation, c.apparent_trail,
                                     c.slip_angle))
    table = tc.table(kept, min_slope=min_slope)  # validates (raises ValueError naming the problem)
    observable = {}
    for c in kept:
        for sign in ((c.fy_sign,) if split else (1,)):
            observable[(c.load, c.mu, sign if split else 0)] = table.observable_utilisation(c.load, c.mu, sign)
    for (fz, mu, sign), (lo, hi) in observable.items():
        if lo > u_check[0] or hi < u_check[1]:
            warnings.append(f"{fz:g} N, mu {mu:.3f}, sign {sign:+d}: observable u {lo:.3f} ... {hi:.3f} does not "
                            f"cover {u_check[0]:g} ... {u_check[1]:g}")
    # t0 (above) is also the zero-slip trail per load for the brush comparison.
    return CharacteristicCalibration(
        curves=kept, all_curves=curves, mu_spread=mu_spread, sign_spread=sign_spread, mu_axis_kept=mu_axis,
        sign_split_kept=split, observable=observable,
        zero_slip_trail={float(f): float(t) for f, t in zip(t0.fz_n, t0.trail_m)},
        provenance=(f"tyrefric calibrate characteristic from {provenance}; {len(kept)} curves, loads "
                    f"{loads[0]:g}...{loads[-1]:g} N; mu axis {'kept' if mu_axis else 'dropped'} (spread "
                    f"{100 * mu_spread:.2f} %), Fy-sign split {'kept' if split else 'dropped'} (spread "
                    f"{100 * sign_spread:.2f} %), tolerance {100 * mu_tolerance:.2g} %"),
        min_slope=min_slope, warnings=warnings)


def calibrate_source(source, loads: Optional[Sequence[float]] = None,
                     friction_scalings: Sequence[float] = DEFAULT_SCALINGS,
                     scaling_coefficients: Optional[Dict[str, float]] = None, **options) -> CharacteristicCalibration:
    """``source``: a ``.tir`` property file (``scaling_coefficients`` override its LTR, LRES, ...,
    e.g. to match the simulator's truth tyre) or a bench record (CSV/Parquet)."""
    path = pathlib.Path(source)
    if path.suffix.lower() == ".tir":
        loads = list(loads or trail_workflow.default_loads(path))
        sweeps = sweeps_from_tir(path, loads, friction_scalings, max_slip_deg=20.0, step_deg=0.02,
                                 scaling_coefficients=scaling_coefficients)
        scal = ", ".join(f"{s:g}" for s in friction_scalings)
        extra = "".join(f", {k} = {v:g}" for k, v in (scaling_coefficients or {}).items())
        provenance = f"property file {path.name} (friction scalings {scal}{extra})"
    else:
        if scaling_coefficients:
            raise TyreBenchError("--tir-scaling applies to .tir property files only")
        sweeps = read_sweeps(path)
        provenance = f"bench record {path.name}"
    return calibrate(sweeps, provenance=provenance, **options)


def straight_ahead_forces(sweeps: Sequence[Sweep], load: float, toe_in: float = 0.0,
                          compliance_steer: float = 0.0) -> Dict[Optional[float], Tuple[float, float]]:
    """(Fy0, Mz0) per friction level: the left tyre's lateral force [N] and aligning moment [N m]
    driving straight at ``load`` [N], interpolated over slip angle then load (clamped at the
    loads' ends). Keyed by the sweeps' friction scaling (``None`` for bench sweeps without one).
    Straight ahead the left wheel's slip angle is not zero but its steer angle
    alpha0 = -toe_in - c Fy(alpha0) (toe-in [rad], compliance steer c [rad/N]; docs/method.md 2):
    the fixed point, a contraction while c dFy/dalpha < 1 (any car: 0.2 for the bundled one)."""
    crossing = [s for s in sweeps if s.slip_angle[0] < 0.0 < s.slip_angle[-1]]
    if not crossing:
        raise TyreBenchError("no sweep crosses zero slip angle: the straight-ahead forces at the piezo reset "
                             "are unknown")
    out: Dict[Optional[float], Tuple[float, float]] = {}
    for level in sorted({s.friction_scaling for s in crossing}, key=lambda v: -1.0 if v is None else v):
        at = sorted((s for s in crossing if s.friction_scaling == level), key=lambda s: s.fz)
        fz = np.array([s.fz for s in at])
        alpha0 = []
        for s in at:
            a = -toe_in
            for _ in range(20):
                a = -toe_in - compliance_steer * float(np.interp(a, s.slip_angle, s.fy))
            alpha0.append(a)
        fy0 = np.array([np.interp(a, s.slip_angle, s.fy) for a, s in zip(alpha0, at)])
        mz0 = np.array([np.interp(a, s.slip_angle, s.mz) for a, s in zip(alpha0, at)])
        out[level] = (float(np.interp(load, fz, fy0)), float(np.interp(load, fz, mz0)))
    return out


@dataclass(frozen=True)
class ResetState:
    """The tyre's straight-ahead forces at the piezo reset, on a surface of unknown friction."""

    lateral_force: float      # Fy0 written to the config [N] (left tyre)
    aligning_moment: float    # Mz0 written to the config [N m] (left tyre)
    moment_std: float         # sigma of the moment those leave unexplained [N m]
    levels: Dict[Tuple[float, Optional[float]], Tuple[float, float]]  # (toe-in, friction scaling) -> (Fy0, Mz0)
    toe_tolerance: float = 0.0  # the alignment tolerance the levels span, +- about the nominal toe [rad]


def reset_state(levels: Dict[Tuple[float, Optional[float]], Tuple[float, float]], caster_moment_per_n: float,
                toe_tolerance: float = 0.0) -> ResetState:
    """Where the friction level of the reset is unknown (docs/method.md 3): the Magic Formula's
    straight-ahead forces change with it (its shifts scale with LMUY), so the reset moment
    M = c Fy0 + Mz0 (c: the caster moment per newton of Fy at the reset pose) lies between its
    values at the extreme levels. The midpoint of those two is written; sigma is that of a
    uniform distribution over the range, half-range / sqrt(3), so 2 sigma covers all of it.
    ``levels`` is keyed by (toe-in, friction scaling): where the toe is known only to a tolerance
    the range spans it too."""
    moment = {k: caster_moment_per_n * fy0 + mz0 for k, (fy0, mz0) in levels.items()}
    lo, hi = min(moment, key=moment.get), max(moment, key=moment.get)
    fy0 = 0.5 * (levels[lo][0] + levels[hi][0])
    mz0 = 0.5 * (levels[lo][1] + levels[hi][1])
    return ResetState(float(fy0), float(mz0), float(0.5 * (moment[hi] - moment[lo]) / np.sqrt(3.0)), dict(levels),
                      float(toe_tolerance))


#: The largest alignment tolerance `--toe-tolerance-deg` accepts: beyond it a car is out of any
#: alignment spec, and the straight-ahead fixed point (docs/method.md 2) leaves the range the
#: reset sweeps cover (max_slip_deg = 1) [deg].
MAX_TOE_TOLERANCE_DEG = 0.5


def toe_tolerance_rad(degrees: float, name: str = "--toe-tolerance-deg") -> float:
    """A toe tolerance in degrees checked and in radians; a bad value raises TyreBenchError naming
    ``name`` (the CLI option, or the argument of the function that was given it)."""
    if not (np.isfinite(degrees) and 0.0 <= degrees <= MAX_TOE_TOLERANCE_DEG):
        raise TyreBenchError(f"{name} {degrees:g}: expected 0 to {MAX_TOE_TOLERANCE_DEG:g} deg "
                             "(the alignment's tolerance per wheel)")
    return float(np.radians(degrees))


def piezo_reset_state(config, data, scalings: Sequence[float] = DEFAULT_SCALINGS,
                      scaling_coefficients: Optional[Dict[str, float]] = None,
                      toe_tolerance: float = 0.0) -> ResetState:
    """The reset state a piezo chain's zero removes (docs/method.md 3), for the car ``config``
    (what :func:`tyrefric.load_config` returns) on the tyre ``data`` (a .tir, or bench sweeps):
    its straight-ahead forces at the reset load at each friction scaling and, where the toe is
    known only to ``toe_tolerance`` [rad] (the alignment spec's +- per wheel), at the nominal
    toe-in and at both ends of that tolerance. A toe error moves the reset moment by about as
    much as the friction level does (Sedan PAC2002: 5 N m per 5', against a 3.4 N m sigma), so a
    car aligned only to its spec needs the wider sigma to stay honest (docs/method.md 8)."""
    toe_tolerance_rad(np.degrees(toe_tolerance), "piezo_reset_state: toe_tolerance (in degrees)")
    d = config.to_dict()
    reset_load = float(d["estimator"]["vertical_load_reset_load"])
    path = pathlib.Path(data)
    sweeps = (sweeps_from_tir(path, [0.8 * reset_load, reset_load, 1.2 * reset_load], scalings, max_slip_deg=1.0,
                              step_deg=0.01, scaling_coefficients=scaling_coefficients)
              if path.suffix.lower() == ".tir" else read_sweeps(path))
    toe, compliance = d["steering"]["toe_in"], d["steering"]["compliance_steer"]
    toes = (toe,) if toe_tolerance == 0.0 else (toe - toe_tolerance, toe, toe + toe_tolerance)
    levels = {(t, level): forces for t in toes
              for level, forces in straight_ahead_forces(sweeps, reset_load, t, compliance).items()}
    return reset_state(levels, _reset_caster_moment_per_n(config, reset_load), toe_tolerance)


def cornering_stiffness_table(property_file, loads: Sequence[float],
                              scaling_coefficients: Optional[Dict[str, float]] = None) -> Dict[str, List[float]]:
    """``[tyre.cornering_stiffness]`` of a property file: C(Fz) = dFy/dalpha at 0.5 deg (central
    difference, so a horizontal shift cancels), at ``loads`` [N] (docs/method.md 2)."""
    from tyrefric.magic_formula import MagicFormulaTyre, with_scaling_coefficients

    text = pathlib.Path(property_file).read_text(encoding="latin-1")
    if scaling_coefficients:
        text = with_scaling_coefficients(text, scaling_coefficients)
    tyre = MagicFormulaTyre.from_tir_text(text, str(property_file))
    fz = np.asarray(sorted(float(v) for v in loads), dtype=float)
    alpha = np.radians(0.5)
    up = tyre.evaluate(np.full(fz.size, alpha), fz)
    down = tyre.evaluate(np.full(fz.size, -alpha), fz)
    stiffness = (np.asarray(up.fy) - np.asarray(down.fy)) / (2.0 * alpha)
    if not np.all(np.isfinite(stiffness)) or np.any(stiffness <= 0.0):
        raise TyreBenchError(f"{property_file}: cornering stiffness not positive at loads {fz.tolist()} N")
    return {"fz_n": [float(v) for v in fz], "stiffness_n_per_rad": [float(f"{v:.6g}") for v in stiffness]}


def config_tables(result: CharacteristicCalibration):
    """The ``[tyre.characteristic]`` table as a tomlkit table (keys: docs/characteristic.md)."""
    import tomlkit

    table = tomlkit.table()
    table["kind"] = "table"
    table["provenance"] = result.provenance
    table["min_slope_m"] = result.min_slope
    curves = tomlkit.aot()
    for c in result.curves:
        entry = tomlkit.table()
        entry["fz_n"] = float(c.load)
        entry["mu"] = float(f"{c.mu:.9g}")
        entry["fy_sign"] = int(c.fy_sign)
        entry["utilisation"] = [float(f"{v:.9g}") for v in np.asarray(c.utilisation)]
        entry["apparent_trail_m"] = [float(f"{v:.9g}") for v in np.asarray(c.apparent_trail)]
        if c.slip_angle is not None:
            entry["slip_angle_rad"] = [float(f"{v:.9g}") for v in np.asarray(c.slip_angle)]
        curves.append(entry)
    table["curve"] = curves
    return table


def from_config(config) -> tc.Characteristic:
    """The characteristic a configuration's ``[tyre.characteristic]`` gives, as the estimator's
    loader validated it (``config``: what :func:`tyrefric.load_config` returns, or a path)."""
    from tyrefric.calibration._io import validated_config
    from tyrefric.config import EstimatorConfig

    cfg = config if isinstance(config, EstimatorConfig) else validated_config(config)
    tyre = cfg.to_dict()["tyre"]
    if tyre["characteristic"] == "brush":
        return tc.brush()
    t = tyre["characteristic_table"]
    curves = [tc.Curve(float(c["load"]), float(c["mu"]), int(c["fy_sign"]), np.asarray(c["utilisation"], dtype=float),
                       np.asarray(c["apparent_trail"], dtype=float),
                       np.asarray(c["slip_angle"], dtype=float) if "slip_angle" in c else None) for c in t["curves"]]
    return tc.table(curves, name="tyre.characteristic", min_slope=float(t["min_slope"]))


def plot(result: CharacteristicCalibration, path: str) -> None:
    loads = sorted({c.load for c in result.all_curves})
    cols = min(3, len(loads))
    rows = (len(loads) + cols - 1) // cols
    figure, axes = new_figure(rows, cols, size=(4.5 * cols, 3.8 * rows))
    lam = np.linspace(0.0, 1.0, 200)
    for k, fz in enumerate(loads):
        ax = axes[k // cols, k % cols]
        for c in (c for c in result.all_curves if c.load == fz):
            style = "-" if c.fy_sign > 0 else "--"
            ax.plot(c.utilisation, 1e3 * np.asarray(c.apparent_trail), style, lw=1,
                    label=f"mu {c.mu:.2f}, Fy {'+' if c.fy_sign > 0 else '-'}")
        t0 = result.zero_slip_trail.get(fz)
        if t0 is not None:
            ax.plot(1.0 - lam ** 3, 1e3 * 3.0 * t0 * lam ** 3 / (1.0 + lam + lam ** 2), "k:", lw=1.5,
                    label="brush, a_eff = 3 t0")
        ax.set_title(f"Fz = {fz:.0f} N")
        ax.set_xlabel("u = |Fy|/(mu Fz)")
        ax.set_ylabel("t_app = -Mz/Fy [mm]")
        ax.set_ylim(bottom=min(0.0, ax.get_ylim()[0]), top=min(ax.get_ylim()[1], 120.0))
        ax.legend(fontsize="xx-small")
    for k in range(len(loads), rows * cols):
        axes[k // cols, k % cols].set_visible(False)
    figure.savefig(path, dpi=100)


def parse_scaling(text: Optional[str]) -> Dict[str, float]:
    """``"LTR=0.5,LRES=0.5"`` -> {"LTR": 0.5, "LRES": 0.5} (None or "" -> {})."""
    out: Dict[str, float] = {}
    for item in (text or "").split(","):
        if not item.strip():
            continue
        key, sep, value = item.partition("=")
        try:
            out[key.strip()] = float(value)
        except ValueError:
            sep = ""
        if not sep:
            raise TyreBenchError(f"--tir-scaling {item!r}: expected NAME=VALUE, e.g. LTR=0.5")
    return out


def covering_loads(valid_min_n: float, valid_max_n: float) -> List[float]:
    """Loads for a characteristic table covering the wheel-load sensor's valid range: the range's
    ends rounded outwards (down to 100 N, up to 1000 N) and the whole kilonewtons between."""
    lo = 100.0 * np.floor(valid_min_n / 100.0)
    hi = 1000.0 * np.ceil(valid_max_n / 1000.0)
    inner = [k * 1000.0 for k in range(int(np.floor(lo / 1000.0 + 0.5)) + 1, int(hi / 1000.0))]
    return [float(lo)] + inner + [float(hi)]


def _reset_caster_moment_per_n(config, reset_load: float) -> float:
    """The caster moment per newton of the left tyre's Fy at the reset pose (straight ahead, the arm
    angle of the reset load), as a tyre aligning moment [N m / N]: the estimator's own corner
    model (docs/method.md 3)."""
    from tyrefric import geometry
    from tyrefric.vehicle import arm_angle_from_wheel_load

    arm = float(np.asarray(arm_angle_from_wheel_load(config, reset_load)))
    m = {k: float(np.asarray(v)) for k, v in geometry.corner_moments(config, "left", 0.0, 1000.0, reset_load, 0.0,
                                                                      arm).items()}
    # In units of the tyre's own Mz: the axis sees Mz through the projection mz_pneumatic / mz_tyre.
    return m["mz_caster"] / (m["mz_pneumatic"] / m["mz_tyre"]) / 1000.0


def _run(args: argparse.Namespace) -> int:
    toe_tolerance = toe_tolerance_rad(args.toe_tolerance_deg)  # refused before any work
    loads = [float(v) for v in args.loads.split(",")] if args.loads else None
    from tyrefric.config import load_config

    loaded = load_config(args.config)
    config = loaded.to_dict()
    if loads is None and pathlib.Path(args.data).suffix.lower() == ".tir":
        # Default grid: the estimator needs the table over the config's valid wheel-load range.
        valid = config["sensors"]["wheel_load"]["valid"]
        loads = covering_loads(valid[0], valid[1])
    scalings = [float(v) for v in args.friction_scalings.split(",")]
    result = calibrate_source(args.data, loads, scalings, scaling_coefficients=parse_scaling(args.tir_scaling),
                              points=args.points, mu_tolerance=args.mu_tolerance, min_slope=args.min_slope)
    print(result.summary())
    estimator = config["estimator"]
    reset = None
    if estimator["vertical_load_moment"] == "relative_to_reset":
        # What the piezo chain's zero removes includes the tyre's own straight-ahead forces.
        reset_load = float(estimator["vertical_load_reset_load"])
        reset = piezo_reset_state(loaded, args.data, scalings, parse_scaling(args.tir_scaling), toe_tolerance)
        for (toe, level), (fy0, mz0) in reset.levels.items():
            name = "bench" if level is None else f"friction scaling {level:g}"
            print(f"straight ahead at the piezo reset (Fz = {reset_load:.0f} N, toe-in {60.0 * np.degrees(toe):.1f}', "
                  f"{name}): Fy0 = {fy0:+.1f} N, Mz0 = {mz0:+.2f} N m (left tyre)")
        toe_note = (f", toe-in within +-{60.0 * args.toe_tolerance_deg:.1f}'" if args.toe_tolerance_deg > 0.0 else "")
        print(f"reset state written: Fy0 = {reset.lateral_force:+.1f} N, Mz0 = {reset.aligning_moment:+.2f} N m, "
              f"moment sigma {reset.moment_std:.2f} N m (friction level at the reset unknown{toe_note})")
    table = config_tables(result)
    stiffness = None
    if pathlib.Path(args.data).suffix.lower() == ".tir":
        grid = sorted(set(loads or trail_workflow.default_loads(pathlib.Path(args.data))) | {1000.0, 8000.0})
        stiffness = cornering_stiffness_table(args.data, grid, parse_scaling(args.tir_scaling))

    import tomlkit

    # A table is exact for the tyre it came from; in use the trail drifts from it (wear, pressure).
    trail_error = tomlkit.item(args.trail_error)
    trail_error.comment("the table's trail in use (wear, pressure), of |Mz|: calibrate characteristic --trail-error")

    # A table's trail prediction holds beyond its inversion's reach (the brush's a/3 limit does not,
    # its real trail being longer): samples it cannot invert are read against the estimate.
    linearise = tomlkit.item(True)
    linearise.comment("samples without a value enter linearised at the estimate: calibrate characteristic")

    def edit(document) -> None:
        table_of(document, "tyre")["characteristic"] = table
        table_of(document, "estimator", "model_error")["trail_relative"] = trail_error
        table_of(document, "estimator", "fusion")["linearise_lower_bounds"] = linearise
        if stiffness is not None:
            table_of(document, "tyre")["cornering_stiffness"] = stiffness
        if reset is not None:
            estimator_table = table_of(document, "estimator")
            estimator_table["vertical_load_reset_lateral_force_n"] = round(reset.lateral_force, 3)
            estimator_table["vertical_load_reset_aligning_moment_nm"] = round(reset.aligning_moment, 4)
            estimator_table["vertical_load_reset_moment_std_nm"] = round(reset.moment_std, 4)

    return finish_edit(args, edit, lambda path: plot(result, path))


#: The trail error a calibrated table carries in use: the tyre drifts from its calibration (wear,
#: inflation pressure) either way, and a trail shorter than the table's reads as a lower mu that no
#: other check guards but sigma. Measured on the scorecard's worn tyres (trail +15 % and -13 %),
#: with the samples without a value linearised (linearise_lower_bounds): 10 % keeps them within
#: 2 sigma on 0.93 of the valid samples and the tyre as calibrated within its p95 of 0.10; 5 % does
#: not (p95 0.109), 15 % costs a fifth of the coverage (docs/method.md 6, "Model error").
TRAIL_ERROR_IN_USE = 0.10


def register(subparsers) -> None:
    parser = subparsers.add_parser(NAME, help="calibrated trail-utilisation characteristic T(u; Fz[, mu])",
                                   description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_common_arguments(parser, data_help="bench record (CSV/Parquet) or a .tir property file",
                         plot_help="save a PNG of T per load with the brush curve")
    parser.add_argument("--loads", metavar="FZ1,FZ2,...",
                        help=".tir only: loads [N] (default: covering the config's valid wheel-load range)")
    parser.add_argument("--friction-scalings", default="0.3,0.6,1.0", metavar="S1,S2,...",
                        help=".tir only: LMUY multipliers (default 0.3,0.6,1.0)")
    parser.add_argument("--tir-scaling", metavar="NAME=V,...",
                        help=".tir only: override the file's scaling coefficients, e.g. LTR=0.5,LRES=0.5 "
                             "(the simulator's truth tyre)")
    parser.add_argument("--points", type=int, default=41, help="u samples per curve (default 41)")
    parser.add_argument("--min-slope", type=float, default=None, metavar="M",
                        help="|dT/du| [m] below which T counts as flat (not observable; default: a quarter of the "
                             "tyre's median zero-slip trail, 0.01 m for t0 = 40 mm)")
    parser.add_argument("--trail-error", type=float, default=TRAIL_ERROR_IN_USE, metavar="F",
                        help="the table's trail error in use, of |Mz| (wear and pressure between calibration and "
                             "use, either way), written as [estimator.model_error] trail_relative "
                             f"(default {TRAIL_ERROR_IN_USE:g}: the scorecard's worn tyres, docs/method.md 6)")
    parser.add_argument("--toe-tolerance-deg", type=float, default=0.0, metavar="DEG",
                        help="piezo chain: the alignment's toe tolerance per wheel, +- about [steering] toe_in_rad "
                             "[deg]; the reset state's sigma then spans it as well (default 0: the toe is known, "
                             "e.g. measured on an alignment rig; the Golf's spec, 10' +- 10' total, is 0.083 per "
                             "wheel; docs/method.md 8)")
    parser.add_argument("--mu-tolerance", type=float, default=0.005,
                        help="keep the mu axis / sign split when ignoring it errs by more (default 0.005)")
    parser.set_defaults(func=_run)
