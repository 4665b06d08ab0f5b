"""The stiff-carcass parabolic brush tyre model and its inversion (docs/method.md 5-6).

Scalars and NumPy arrays broadcast; the per-sample loop runs in C++. Bad samples
(non-finite, Fz <= 0, a <= 0, C_alpha <= 0) come back with ``Regime.invalid_input``
and zeros, never NaN, never an exception in the middle of a batch.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import Mapping, Optional

import numpy as np

from tyrefric import _core
from tyrefric._arrays import broadcast_named, reshape_all

_brush = _core.brush


class Regime(enum.IntEnum):
    """Mirror of C++ ``tyrefric::tyre::BrushRegime`` (same numbers)."""

    invalid_input = int(_brush.BrushRegime.invalid_input)
    full_adhesion = int(_brush.BrushRegime.full_adhesion)
    partial_sliding = int(_brush.BrushRegime.partial_sliding)
    full_sliding = int(_brush.BrushRegime.full_sliding)
    inconsistent_sign = int(_brush.BrushRegime.inconsistent_sign)
    trail_above_adhesion_limit = int(_brush.BrushRegime.trail_above_adhesion_limit)


@dataclass(frozen=True)
class ForwardResult:
    fy: np.ndarray  # lateral force [N]
    mz: np.ndarray  # aligning moment [N m]
    trail: np.ndarray  # pneumatic trail [m]
    adhesion_fraction: np.ndarray  # lambda [-]
    transition_point: np.ndarray  # x_t [m]
    regime: np.ndarray  # Regime codes (uint8)


@dataclass(frozen=True)
class InversionResult:
    adhesion_fraction: np.ndarray
    trail: np.ndarray  # [m]
    transition_point: np.ndarray  # [m]
    mu_potential_mz: np.ndarray
    mu_potential_fy: np.ndarray
    mu_used: np.ndarray
    mu_available: np.ndarray
    mu_potential_std: np.ndarray
    regime: np.ndarray  # Regime codes (uint8)


def forward(mu, fz, a, alpha, cornering_stiffness) -> ForwardResult:
    """Fy, Mz, trail, adhesion fraction and transition point for slip angle ``alpha`` [rad]."""
    shape, x = broadcast_named(mu=mu, fz=fz, a=a, alpha=alpha, cornering_stiffness=cornering_stiffness)
    out = _brush.forward_batch(x["mu"], x["fz"], x["a"], x["alpha"], x["cornering_stiffness"])
    return ForwardResult(**reshape_all(out, shape))


def adhesion_from_trail(trail_over_a):
    """Exact adhesion fraction lambda from t/a (inverse of t/a = l^3/(1+l+l^2)), clamped to [0, 1]."""
    shape, x = broadcast_named(trail_over_a=trail_over_a)
    return reshape_all({"v": _brush.adhesion_from_trail_batch(x["trail_over_a"])}, shape)["v"]


def trail_over_length(adhesion_fraction):
    """t/a of the parabolic brush at adhesion fraction lambda."""
    shape, x = broadcast_named(adhesion_fraction=adhesion_fraction)
    return reshape_all({"v": _brush.trail_over_length_batch(x["adhesion_fraction"])}, shape)["v"]


def sensitivity(adhesion_fraction) -> dict:
    """d(Fy/Fz)/dmu and d(|Mz|/(a Fz))/dmu at constant slip angle (thesis Fig. 71)."""
    shape, x = broadcast_named(adhesion_fraction=adhesion_fraction)
    return reshape_all(_brush.sensitivity_batch(x["adhesion_fraction"]), shape)


def invert(
    fy,
    mz,
    fz,
    a,
    fx=0.0,
    sigma: Optional[Mapping[str, float]] = None,
    *,
    adhesion_min: float = 0.05,
    adhesion_max: float = 0.95,
    min_lateral_force: float = 1.0,
) -> InversionResult:
    """Friction potential from measured Fy [N], Mz [N m], Fz [N], a [m] (and Fx [N]).

    ``sigma`` maps any of ``fy, mz, fz, a`` to input standard deviations (scalars or
    arrays); ``mu_potential_std`` is their first-order propagation.
    """
    sigma = dict(sigma or {})
    unknown = set(sigma) - {"fy", "mz", "fz", "a"}
    if unknown:
        raise ValueError(f"sigma: unknown keys {sorted(unknown)}; expected any of fy, mz, fz, a")
    shape, x = broadcast_named(
        fy=fy, mz=mz, fz=fz, a=a, fx=fx,
        sigma_fy=sigma.get("fy", 0.0), sigma_mz=sigma.get("mz", 0.0),
        sigma_fz=sigma.get("fz", 0.0), sigma_a=sigma.get("a", 0.0),
    )
    out = _brush.invert_batch(
        x["fy"], x["mz"], x["fz"], x["a"], x["fx"], x["sigma_fy"], x["sigma_mz"], x["sigma_fz"], x["sigma_a"],
        float(adhesion_min), float(adhesion_max), float(min_lateral_force),
    )
    return InversionResult(**reshape_all(out, shape))


def characteristic_table(step: float = 0.1) -> "list[tuple[float, float]]":
    """(lambda, t/a) pairs on a uniform grid: the thesis' Table 2 when step = 0.1."""
    n = int(round(1.0 / step))
    lambdas = np.linspace(0.0, 1.0, n + 1)
    return list(zip(lambdas.tolist(), np.atleast_1d(trail_over_length(lambdas)).tolist()))
