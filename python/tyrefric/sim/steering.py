"""The steering and suspension geometry run forwards, through the estimator's C++ geometry.

Forward direction of METHOD.md 3: tyre Fy (at the contact point C) and Mz → total moment
about each steering axis M_tot = M_caster + Mz·ê_z → tie-rod force F_TR = M_tot / lever.
The kinematics (axis from the arm angle, contact point and tie-rod pose under steer) are
the same C++ code the estimator inverts (``tyrefric.geometry``, ``geometry::CornerKinematics``);
nothing is re-derived here. Wheel load → arm angle is the inverse of the configured wheel-load table (METHOD.md
7.3), which is monotonic, so it is a swap of the table's axes.
"""

from __future__ import annotations

from typing import Dict, Tuple

import numpy as np


def arm_angle_from_wheel_load(vehicle_config: dict, fz: np.ndarray) -> np.ndarray:
    """Control-arm angle [rad] at wheel load ``fz`` [N]: inverse of the arm-angle → load table.

    The estimator's own table, inverted in C++ (``vehicle::WheelLoadTable::arm_angle``, via
    :func:`tyrefric.vehicle.arm_angle_from_wheel_load`) on the validated configuration; beyond
    the table the arm keeps the table's edge slope (a real sensor keeps turning; the estimator
    flags such loads as outside the calibrated range)."""
    from tyrefric import vehicle
    from tyrefric.config import config_from_mapping

    config = config_from_mapping(vehicle_config, "sensors.wheel_load of the simulated car")
    return np.asarray(vehicle.arm_angle_from_wheel_load(config, np.asarray(fz, dtype=float)), dtype=float)


class SteeringGeometryForward:
    """Tie-rod forces from tyre forces for both front wheels (the estimator's geometry, C++).

    ``tyrefric.geometry.tie_rod_force`` runs ``geometry::CornerKinematics`` forwards from the
    validated estimator configuration (with its optional lever-arm table and vertical-load
    moment); ``corner_moments`` on that force gives the moment split the estimator will see."""

    def __init__(self, vehicle_config_path):
        import tyrefric

        self._geometry = tyrefric.geometry
        self._config = tyrefric.load_config(str(vehicle_config_path))

    def tie_rod_forces(self, side: str, wheel_steer_angle: np.ndarray, arm_angle: np.ndarray,
                       fy: np.ndarray, mz: np.ndarray, fz=None) -> Dict[str, np.ndarray]:
        """``tie_rod_force`` [N, tension > 0], ``total_moment`` and ``caster_moment`` [N m] per sample."""
        fy = np.asarray(fy, dtype=float)
        fz = np.zeros_like(fy) if fz is None else np.asarray(fz, dtype=float)
        force = np.asarray(self._geometry.tie_rod_force(self._config, side, fy, mz, fz, wheel_steer_angle, arm_angle))
        moments = self._geometry.corner_moments(self._config, side, force, fy, fz, wheel_steer_angle, arm_angle)
        valid = np.asarray(moments["valid"], dtype=bool)
        if not np.all(valid):
            bad = int(np.argmin(valid))
            raise ValueError(f"steering geometry ({side}): undefined at sample {bad} "
                             f"(steer {np.ravel(wheel_steer_angle)[bad]:.3f} rad, arm {np.ravel(arm_angle)[bad]:.3f} rad)")
        return {"tie_rod_force": force, "total_moment": np.asarray(moments["mz_total"]),
                "caster_moment": np.asarray(moments["mz_caster"])}


def reset_baseline(geometry: SteeringGeometryForward, vehicle_config: dict, fz_static: float) -> Tuple[float, float]:
    """Tie-rod force of each side straight ahead with no lateral force: what the reset removes."""
    phi = float(arm_angle_from_wheel_load(vehicle_config, np.array([fz_static]))[0])
    out = []
    for side in ("left", "right"):
        res = geometry.tie_rod_forces(side, np.zeros(1), np.full(1, phi), np.zeros(1), np.zeros(1),
                                      np.full(1, fz_static))
        out.append(float(np.asarray(res["tie_rod_force"])[0]))
    return out[0], out[1]
