"""Wheel load → control-arm angle of the simulated car (the arm-angle sensor's truth).

The inverse of the configured wheel-load table (METHOD.md 7.3), which is monotonic, so it is
a swap of the table's axes. The moment balance about the steering axes is the simulator's
own (``tyrefric.sim.corner``), not the estimator's geometry.
"""

from __future__ import annotations

import numpy as np

from tyrefric.sim.vehicle import GRAVITY


def arm_angle_from_wheel_load(vehicle_config: dict, fz: np.ndarray) -> np.ndarray:
    """Control-arm angle [rad] at wheel load ``fz`` [N]: inverse of the arm-angle → load table.

    Beyond the table the arm keeps the table's edge slope (a real sensor keeps turning;
    the estimator flags such loads as outside the calibrated range)."""
    table = vehicle_config["sensors"]["wheel_load"]
    load_n = np.asarray(table["wheel_load_kg"], dtype=float) * GRAVITY
    angle = np.radians(np.asarray(table["arm_angle_deg"], dtype=float))
    if np.any(np.diff(load_n) <= 0) or np.any(np.diff(angle) <= 0):
        raise ValueError("sensors.wheel_load: arm_angle_deg and wheel_load_kg must both increase")
    fz = np.asarray(fz, dtype=float)
    out = np.interp(fz, load_n, angle)
    lo_slope = (angle[1] - angle[0]) / (load_n[1] - load_n[0])
    hi_slope = (angle[-1] - angle[-2]) / (load_n[-1] - load_n[-2])
    out = np.where(fz < load_n[0], angle[0] + (fz - load_n[0]) * lo_slope, out)
    return np.where(fz > load_n[-1], angle[-1] + (fz - load_n[-1]) * hi_slope, out)
