"""Wheel load → control-arm angle of the simulated car (the arm-angle sensor's truth).

The inverse of the configured wheel-load table (docs/method.md 7.3), which is monotonic, so it is
a swap of the table's axes. The moment balance about the steering axes is the simulator's
own (``tyrefric.sim.corner``), not the estimator's geometry.
"""

from __future__ import annotations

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
