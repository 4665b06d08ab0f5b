"""The plausibility monitors from Python: flag names and numbers, the fault mask, the optional
drive-torque input, validity, and configuration errors naming the monitor key."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

import tyrefric
from tyrefric.estimator import BLOCKING_FLAGS, FAULT_FLAGS, Flag, decode_flags, is_valid

# The numbering is a contract (logged data, CAN output): bits 13-25, as in estimator/flags.hpp.
MONITOR_FLAGS = [
    "tie_rod_offset_compensated", "tie_rod_offset_drift", "tie_rod_clipping", "amplifier_reset",
    "wheel_load_implausible", "mu_split", "left_right_inconsistent", "signal_stuck", "signal_jump",
    "time_base_fault", "longitudinal_slip", "estimate_invalid", "kinematics_inconsistent",
]


def test_monitor_flags_have_their_documented_bits():
    for i, name in enumerate(MONITOR_FLAGS):
        assert int(Flag[name]) == 1 << (13 + i), name
    assert decode_flags((1 << 15) | (1 << 24)) == ["tie_rod_clipping", "estimate_invalid"]
    # Faults block; informational monitor flags do not.
    assert Flag.tie_rod_clipping in FAULT_FLAGS and Flag.tie_rod_clipping in BLOCKING_FLAGS
    for info in (Flag.tie_rod_offset_compensated, Flag.mu_split, Flag.estimate_invalid):
        assert info not in FAULT_FLAGS and info not in BLOCKING_FLAGS
    assert is_valid(0) and not is_valid(int(Flag.estimate_invalid))
    np.testing.assert_array_equal(is_valid(np.array([0, 1 << 24, 1 << 15], dtype=np.uint32)), [True, False, True])


def straight(n=100, dt=0.01):
    k = np.arange(n)
    d = 1e-4 * np.sin(1.3 * k)  # alive signals
    return pd.DataFrame({
        "t": k * dt, "steering_wheel_angle": d, "ay": 10 * d, "yaw_rate": 0.1 * d, "vx_sensor": 20.0 + d,
        "vy_sensor": d, "tie_rod_force_fl": 100 * d, "tie_rod_force_fr": -100 * d, "arm_angle_fl": 1e-2 * d,
        "arm_angle_fr": -1e-2 * d,
    })


def test_drive_torque_column_raises_longitudinal_slip_for_the_hold_time():
    config = tyrefric.load_config()
    hold = tyrefric.config.read_document()["estimator"]["monitors"]["longitudinal_slip"]["hold_s"]
    frame = straight()
    torque = np.zeros(len(frame))
    torque[20] = 500.0  # above max_drive_torque_nm = 200
    frame["drive_torque"] = torque
    out = tyrefric.Estimator(config).run(frame)
    slipping = (out["flags_fl"].to_numpy() & int(Flag.longitudinal_slip)) != 0
    # Set from sample 20 through the samples within hold_s (0.3 s = 30 steps) after it.
    expected = np.zeros(len(frame), dtype=bool)
    expected[20:20 + int(round(hold / 0.01)) + 1] = True
    np.testing.assert_array_equal(slipping, expected)
    assert (out["vehicle_flags"].to_numpy()[slipping] & int(Flag.longitudinal_slip)).all()


def test_monitor_config_errors_name_the_key():
    doc = tyrefric.config.read_document()
    doc["estimator"]["monitors"]["input_health"]["stuck_time_s"] = -1.0
    with pytest.raises(tyrefric.ConfigError) as info:
        tyrefric.config_from_mapping(doc)
    assert str(info.value) == "estimator.monitors.input_health.stuck_time_s: expected a number > 0, got -1"
    assert info.value.key_path == "estimator.monitors.input_health.stuck_time_s"
