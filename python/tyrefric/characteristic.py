"""Tyre characteristic t_app(u): the ideal brush or a calibrated table (C++ ``TyreCharacteristic``).

The inversion turns measured Fy, Mz, Fz into the friction potential. ``brush()`` is the
thesis' closed form (identical to :func:`tyrefric.brush.invert`); ``table(curves)`` is a
calibrated T(u; Fz[, mu]) of apparent trail t_app = -Mz/Fy against utilisation
u = |Fy|/(mu Fz), built by ``tyrefric calibrate characteristic`` (docs/characteristic.md).
Results are :class:`tyrefric.brush.InversionResult` with :class:`tyrefric.brush.Regime` codes.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Optional, Sequence, Tuple

import numpy as np

from tyrefric import _core
from tyrefric._arrays import broadcast_named, reshape_all
from tyrefric.brush import InversionResult

_ch = _core.characteristic


@dataclass(frozen=True)
class Curve:
    """One curve t_app(u) at one load, friction coefficient and Fy sign (+1, -1; 0 = both)."""

    load: float  # Fz [N]
    mu: float  # friction coefficient of the tyre on this curve [-]
    fy_sign: int
    utilisation: np.ndarray  # strictly increasing [-]
    apparent_trail: np.ndarray  # [m]
    slip_angle: Optional[np.ndarray] = None  # |alpha| at those u, strictly increasing [rad]: the force curve

    def to_core(self) -> "_ch.CharacteristicCurve":
        alpha = [] if self.slip_angle is None else np.asarray(self.slip_angle, dtype=float).tolist()
        return _ch.CharacteristicCurve(float(self.load), float(self.mu), int(self.fy_sign),
                                       np.asarray(self.utilisation, dtype=float).tolist(),
                                       np.asarray(self.apparent_trail, dtype=float).tolist(), alpha)


class Characteristic:
    """A validated characteristic; ``invert`` has the arguments of :func:`tyrefric.brush.invert`."""

    def __init__(self, core: "_ch.TyreCharacteristic"):
        self._core = core

    @property
    def kind(self) -> str:
        return str(self._core.kind)

    @property
    def max_mu_points(self) -> int:
        return int(self._core.max_mu_points())

    def invert(self, fy, mz, fz, a=0.0, fx=0.0, sigma: Optional[Mapping[str, float]] = None, *,
               adhesion_min: float = 0.05, adhesion_max: float = 0.95,
               min_lateral_force: float = 1.0) -> InversionResult:
        sigma = dict(sigma or {})
        unknown = set(sigma) - {"fy", "mz", "fz", "a"}
        if unknown:
            raise ValueError(f"sigma: unknown keys {sorted(unknown)}; expected any of fy, mz, fz, a")
        shape, x = broadcast_named(
            fy=fy, mz=mz, fz=fz, a=a, fx=fx,
            sigma_fy=sigma.get("fy", 0.0), sigma_mz=sigma.get("mz", 0.0),
            sigma_fz=sigma.get("fz", 0.0), sigma_a=sigma.get("a", 0.0),
        )
        out = self._core.invert_batch(
            x["fy"], x["mz"], x["fz"], x["a"], x["fx"], x["sigma_fy"], x["sigma_mz"], x["sigma_fz"],
            x["sigma_a"], float(adhesion_min), float(adhesion_max), float(min_lateral_force))
        return InversionResult(**reshape_all(out, shape))

    def apparent_trail(self, utilisation, fz, mu, fy_sign: int = 1):
        """T(u; Fz, mu) of a table (0 outside its monotonic branch; 0 for the brush)."""
        shape, x = broadcast_named(utilisation=utilisation, fz=fz, mu=mu)
        values = self._core.apparent_trail_batch(x["utilisation"], x["fz"], x["mu"], int(fy_sign))
        return reshape_all({"v": values}, shape)["v"]

    @property
    def has_force_curve(self) -> bool:
        """True for a table whose curves carry slip angles (its force curve Fy(alpha))."""
        return bool(self._core.has_force_curve)

    def lateral_force(self, slip_angle, fz, mu):
        """Fy(alpha; Fz, mu) [N] from a table's force curve, signed like alpha (0 without one)."""
        shape, x = broadcast_named(slip_angle=slip_angle, fz=fz, mu=mu)
        values = self._core.lateral_force_batch(x["slip_angle"], x["fz"], x["mu"])
        return reshape_all({"v": values}, shape)["v"]

    def observable_utilisation(self, fz: float, mu: float, fy_sign: int = 1) -> Tuple[float, float]:
        """The u interval of the monotonic branch at (Fz, mu, side); (0, 0) if there is none."""
        lo, hi = self._core.observable_utilisation(float(fz), float(mu), int(fy_sign))
        return float(lo), float(hi)


def brush() -> Characteristic:
    """The ideal parabolic brush (docs/method.md 5-6): today's behaviour."""
    return Characteristic(_ch.TyreCharacteristic.brush())


def table(curves: Sequence[Curve], *, name: str = "tyre.characteristic", min_slope: float = 1e-4,
          required_load_range: Optional[Tuple[float, float]] = None) -> Characteristic:
    """A calibrated table; bad data raise ``ValueError`` naming ``name`` and the problem."""
    lo, hi = required_load_range if required_load_range is not None else (0.0, 0.0)
    core = _ch.TyreCharacteristic.table([c.to_core() for c in curves], name, float(min_slope), float(lo), float(hi))
    return Characteristic(core)
