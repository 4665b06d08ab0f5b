"""Arm-angle sensor calibration (docs/method.md 7.2) against the generator's known line and bow.

The multipoint record has 19 angles with 0.5 mV noise per output (0.71 mV on U1 - U2):
least squares gives std(s) = sigma / sqrt(sum theta^2) and std(zero) = sigma / sqrt(N) on
this symmetric grid; we accept 4.5 of them. The bow c (theta^2 - mean theta^2) is orthogonal
to the line, so the true linearity error is c max|theta^2 - mean theta^2| / s exactly; the
noise moves the largest residual by at most about 3 sigma / s.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from _calibration_support import BENCH_DIR, truths
from tyrefric.calibration import arm_angle, read_record


def test_multipoint_recovers_sensitivity_zero_and_linearity():
    truth = truths()["arm_angle"]
    result = arm_angle.calibrate(read_record(BENCH_DIR / "arm_angle_multipoint.csv"))
    angles = np.asarray(truth["angles_deg"])
    sigma = math.sqrt(2.0) * truth["noise_v"]
    s = result.parameters[arm_angle.SENSITIVITY_KEY]
    assert s == pytest.approx(truth["differential_sensitivity_v_per_deg"], abs=4.5 * sigma / math.sqrt(np.sum(angles ** 2)))
    assert result.parameters[arm_angle.ZERO_KEY] == pytest.approx(truth["zero_offset_v"],
                                                                  abs=4.5 * sigma / math.sqrt(angles.size))
    assert result.linearity_error_deg == pytest.approx(truth["linearity_error_deg"], abs=3 * sigma / s)
    assert result.linearity_error_percent_span == pytest.approx(100 * result.linearity_error_deg / 90.0)
    assert result.confidence["u1_sensitivity_v_per_deg"] == pytest.approx(truth["u1_sensitivity_v_per_deg"], abs=1e-4)
    assert result.confidence["u2_sensitivity_v_per_deg"] == pytest.approx(truth["u2_sensitivity_v_per_deg"], abs=1e-4)
    assert result.warnings == []


def test_two_point_is_exact_and_says_linearity_is_unknown():
    truth = truths()["arm_angle"]
    result = arm_angle.calibrate(read_record(BENCH_DIR / "arm_angle_two_point.csv"))
    # The CSV carries 10 uV resolution: slope error <= 2 x 5e-6 V / 80 deg.
    assert result.parameters[arm_angle.SENSITIVITY_KEY] == pytest.approx(truth["differential_sensitivity_v_per_deg"],
                                                                         abs=2e-7)
    assert result.parameters[arm_angle.ZERO_KEY] == pytest.approx(truth["zero_offset_v"], abs=1e-5)
    assert math.isnan(result.linearity_error_deg)
    assert any("two-point calibration" in w for w in result.warnings)


def test_points_outside_the_range_and_short_spans_warn():
    angle = np.array([-60.0, -10.0, 0.0, 10.0])
    frame = pd.DataFrame({"angle_deg": angle, "differential_v": 0.1 * angle + 0.2})
    result = arm_angle.calibrate(frame)
    assert result.parameters[arm_angle.SENSITIVITY_KEY] == pytest.approx(0.1)
    assert any("outside the sensor's -45 ... 45 deg linear range" in w and "row 1" in w for w in result.warnings)
    assert any("points span -10 ... 10 deg, 22 % of the -45 ... 45 deg range" in w for w in result.warnings)
    # A narrower configured range takes -60 out too, and judges the span against itself.
    narrow = arm_angle.calibrate(frame, range_deg=(-12.0, 12.0))
    assert not any("points span" in w for w in narrow.warnings)
    assert narrow.linearity_error_percent_span == pytest.approx(100 * narrow.linearity_error_deg / 24.0)


def test_outputs_not_opposed_warn():
    angle = np.array([-40.0, 0.0, 40.0])
    frame = pd.DataFrame({"angle_deg": angle, "u1_v": 2.5 + 0.05 * angle, "u2_v": 2.5 + 0.01 * angle})
    result = arm_angle.calibrate(frame)
    assert any("outputs are not opposed" in w for w in result.warnings)


def test_u1_without_u2_names_the_column():
    frame = pd.DataFrame({"angle_deg": [-40.0, 40.0], "u1_v": [0.7, 4.3]})
    with pytest.raises(ValueError, match=r"<data>, column 'u2_v': missing column"):
        arm_angle.calibrate(frame)
