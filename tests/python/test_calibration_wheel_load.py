"""Wheel-load table (docs/method.md 7.3) from the generator's sweeps with hysteresis and saturation.

Generator truths: angle = (load - 450 kg) / 16 kg/deg inside 200 ... 700 kg, 10 % of that slope
outside; down sweeps read +0.5 deg, up sweeps -0.5 deg (1 deg hysteresis); noise 0.04 deg;
scale readings jittered by up to +-1.5 kg around 100, 150, ... 800 kg.
Tolerances:
- load points and valid range: the mean of readings jittered by at most 1.5 kg is within 1.5 kg;
- table angles: the up/down offsets cancel exactly in the equal-weight average; the mean of 10
  readings has noise 0.04/sqrt(10) = 0.013 deg, and at the range edges readings that fall on the
  saturated side bend the mean by at most 0.9 x 1.5 kg / 16 kg/deg / 2 = 0.04 deg: 0.1 deg;
- hysteresis: difference of two 5-reading means, noise 0.04 sqrt(2/5) = 0.025 deg, plus the
  up/down jitter difference (std 0.55 kg -> 0.034 deg): 4 x 0.042 = 0.17 deg, i.e. 2.7 kg.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from _calibration_support import BENCH_DIR, truths
from tyrefric.calibration import CalibrationDataError, read_record, wheel_load

RECORD = BENCH_DIR / "wheel_load_hysteresis_saturation.csv"


def test_table_hysteresis_and_valid_range_from_the_data():
    truth = truths()["wheel_load_hysteresis_saturation.csv"]
    result = wheel_load.calibrate(read_record(RECORD))
    assert result.valid_kg == pytest.approx(truth["valid_kg"], abs=1.5)
    assert result.parameters[wheel_load.VALID_KEY] == result.valid_kg
    nominal = np.asarray(truth["load_points_kg"])
    assert result.load_kg == pytest.approx(nominal, abs=1.5)
    lo, hi = truth["valid_kg"]
    expected_valid = (nominal >= lo) & (nominal <= hi)
    assert result.valid.tolist() == expected_valid.tolist()
    table_load = result.parameters[wheel_load.LOAD_KEY]
    table_angle = result.parameters[wheel_load.ANGLE_KEY]
    assert np.all(np.diff(table_angle) > 0.0)  # the table is increasing in angle, as the config wants
    expected_angle = (table_load - truth["load_at_zero_angle_kg"]) / truth["slope_kg_per_deg"]
    assert table_angle == pytest.approx(expected_angle, abs=0.1)
    assert result.hysteresis_deg == pytest.approx(np.full(nominal.size, truth["hysteresis_deg"]), abs=0.17)
    assert result.hysteresis_kg[expected_valid] == pytest.approx(
        np.full(expected_valid.sum(), truth["hysteresis_deg"] * truth["slope_kg_per_deg"]), abs=2.7)
    assert np.isnan(result.hysteresis_kg[~expected_valid]).all()
    assert result.confidence["slope_kg_per_deg"] == pytest.approx(truth["slope_kg_per_deg"], rel=0.01)
    assert any("saturated or not following between 100-150 kg, 150-200 kg, 700-750 kg, 750-800 kg" in w
               for w in result.warnings)


def test_no_saturation_in_the_data_is_reported_not_invented():
    frame = pd.read_csv(RECORD)
    inside = frame[(frame.load_kg > 290) & (frame.load_kg < 610)].reset_index(drop=True)
    result = wheel_load.calibrate(inside)
    assert result.valid_kg == pytest.approx([300.0, 600.0], abs=1.5)
    assert any("no saturation seen below 300 kg" in w for w in result.warnings)
    assert any("no saturation seen above 600 kg" in w for w in result.warnings)


def test_differential_volts_are_converted_with_the_sensor_calibration():
    frame = pd.read_csv(RECORD)
    frame["differential_v"] = 0.05 + 0.0889 * frame.pop("arm_angle_deg")
    volts = wheel_load.calibrate(frame, sensor_sensitivity_v_per_deg=0.0889, sensor_zero_v=0.05)
    degrees = wheel_load.calibrate(read_record(RECORD))
    assert volts.parameters[wheel_load.ANGLE_KEY] == pytest.approx(degrees.parameters[wheel_load.ANGLE_KEY], abs=1e-9)


def test_non_monotonic_load_in_a_sweep_names_file_column_and_row():
    frame = pd.read_csv(RECORD)
    # Sweep 1 goes up; make its 4th reading (data row 4) lower than its 3rd.
    frame.loc[3, "load_kg"] = frame.loc[2, "load_kg"] - 10.0
    with pytest.raises(CalibrationDataError, match=r"^<data>, column 'load_kg', row 4: loads not monotonic in "
                                                   r"upward sweep 1") as info:
        wheel_load.calibrate(frame)
    assert (info.value.column, info.value.row) == ("load_kg", 4)


def test_one_direction_only_is_an_error():
    frame = pd.read_csv(RECORD)
    with pytest.raises(CalibrationDataError, match="need sweeps in both directions"):
        wheel_load.calibrate(frame[frame.direction == "up"].reset_index(drop=True))
