"""Suspension and steering geometry of a configured car (docs/method.md 3), one front corner at a time.

``side`` is ``"left"``/``"fl"`` or ``"right"``/``"fr"``. Angles in rad, forces in N, moments in
N m. ``tie_rod_force`` runs the moment balance forwards (tyre forces -> measured tie-rod
force), ``corner_moments`` backwards (what the estimator does).
"""

from __future__ import annotations

import numpy as np

from tyrefric import _core
from tyrefric._arrays import broadcast_named, reshape_all

_geo = _core.geometry


def steering_axis(config, side: str, arm_angle: float = 0.0) -> dict:
    """Unit axis, lower ball joint A2, caster and kingpin [rad] at arm angle [rad]."""
    return _geo.steering_axis(config, side, float(arm_angle))


def contact_point(config, side: str, arm_angle: float, wheel_steer_angle: float) -> np.ndarray:
    """Contact-patch centre under bump and steer [m]."""
    return _geo.contact_point(config, side, float(arm_angle), float(wheel_steer_angle))


def moment_about_axis(config, side: str, arm_angle: float, point, force) -> float:
    """e . ((P - A2) x F) [N m]."""
    return _geo.moment_about_axis(config, side, float(arm_angle), np.asarray(point, float), np.asarray(force, float))


def tie_rod_pose(config, side: str, arm_angle: float, wheel_steer_angle: float) -> dict:
    """Outer/inner joint, rack position, lever arm per unit tension [m]."""
    return _geo.tie_rod_pose(config, side, float(arm_angle), float(wheel_steer_angle))


def tie_rod_force(config, side: str, fy, mz, fz, wheel_steer_angle, arm_angle):
    """Tie-rod force [N, tension > 0] that balances Fy [N], the tyre's Mz [N m] and Fz [N]."""
    shape, x = broadcast_named(fy=fy, mz=mz, fz=fz, wheel_steer_angle=wheel_steer_angle, arm_angle=arm_angle)
    out = _geo.tie_rod_force_batch(config, side, x["fy"], x["mz"], x["fz"], x["wheel_steer_angle"], x["arm_angle"])
    return reshape_all({"v": out}, shape)["v"]


def corner_moments(config, side: str, tie_rod_force, fy, fz, wheel_steer_angle, arm_angle) -> dict:
    """M_tot, M_caster, M_vertical, M_pneu, Mz, lever arm, caster, kingpin, valid."""
    shape, x = broadcast_named(tie_rod_force=tie_rod_force, fy=fy, fz=fz, wheel_steer_angle=wheel_steer_angle,
                               arm_angle=arm_angle)
    out = _geo.corner_moments_batch(config, side, x["tie_rod_force"], x["fy"], x["fz"], x["wheel_steer_angle"],
                                    x["arm_angle"])
    return reshape_all(out, shape)
