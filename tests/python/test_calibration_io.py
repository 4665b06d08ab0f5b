"""Shared calibration IO: bad files name file, column and row; Parquet reads like CSV; the
config copy keeps everything else; nothing is overwritten without --in-place; the bundled
records are what the documented generator writes."""

from __future__ import annotations

import filecmp
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest
import tomllib

from _calibration_support import BENCH_DIR, CONFIG, GENERATOR
from tyrefric.calibration import (
    CalibrationDataError,
    ConfigWriteError,
    _io,
    contact_length,
    read_record,
    tie_rod,
    wheel_load,
    write_config_copy,
)


def _tie_rod_csv(tmp_path, frame, name="bad.csv"):
    path = tmp_path / name
    frame.to_csv(path, index=False)
    return path


def _tie_rod_frame():
    return pd.read_csv(BENCH_DIR / "tie_rod_drift_noise.csv")


def test_missing_column_names_file_and_column(tmp_path):
    path = _tie_rod_csv(tmp_path, _tie_rod_frame().drop(columns=["reference_force_n"]))
    with pytest.raises(CalibrationDataError) as info:
        tie_rod.calibrate(read_record(path))
    assert str(info.value) == (f"{path}, column 'reference_force_n': missing column "
                               "(columns present: t_s, chain_charge_pc)")
    assert (info.value.file, info.value.column, info.value.row) == (str(path), "reference_force_n", None)


def test_missing_alternative_columns_lists_them(tmp_path):
    path = _tie_rod_csv(tmp_path, _tie_rod_frame().drop(columns=["chain_charge_pc"]))
    with pytest.raises(CalibrationDataError, match=r"column 'chain_charge_pc': missing column: need one of "
                                                   r"'chain_charge_pc', 'chain_output_v'"):
        tie_rod.calibrate(read_record(path))


def test_nan_run_names_column_and_first_row(tmp_path):
    frame = _tie_rod_frame()
    frame.loc[9:12, "reference_force_n"] = np.nan  # data rows 10 ... 13 (CSV lines 11 ... 14)
    path = _tie_rod_csv(tmp_path, frame)
    with pytest.raises(CalibrationDataError) as info:
        tie_rod.calibrate(read_record(path))
    assert str(info.value) == (f"{path}, column 'reference_force_n', row 10: missing values (NaN/inf) in rows 10-13, "
                               "a run of 4")
    assert info.value.row == 10


def test_single_nan_and_later_runs_are_counted(tmp_path):
    frame = _tie_rod_frame()
    frame.loc[4, "chain_charge_pc"] = np.nan
    frame.loc[100:101, "chain_charge_pc"] = np.nan
    with pytest.raises(CalibrationDataError, match=r"column 'chain_charge_pc', row 5: missing values \(NaN/inf\) in "
                                                   r"row 5, a run of 1; 3 missing values in the column in all"):
        tie_rod.calibrate(read_record(_tie_rod_csv(tmp_path, frame)))


def test_text_in_a_numeric_column_names_the_row(tmp_path):
    path = tmp_path / "text.csv"
    path.write_text("fz_n,half_length_m\n1000,0.03\n2000,oops\n3000,0.05\n", encoding="utf-8")
    with pytest.raises(CalibrationDataError, match=rf"^{path}, column 'half_length_m', row 2: not a number: 'oops'$"):
        contact_length.calibrate(read_record(path))


def test_too_short_records(tmp_path):
    path = _tie_rod_csv(tmp_path, _tie_rod_frame().head(20))
    with pytest.raises(CalibrationDataError, match=rf"^{path}: too short: 20 rows, need at least 32"):
        tie_rod.calibrate(read_record(path))
    empty = tmp_path / "empty.csv"
    empty.write_text("", encoding="utf-8")
    with pytest.raises(CalibrationDataError, match=rf"^{empty}: too short: the file holds no header and no rows"):
        read_record(empty)
    two = tmp_path / "two.csv"
    two.write_text("fz_n,half_length_m\n1000,0.03\n2000,0.04\n", encoding="utf-8")
    with pytest.raises(CalibrationDataError, match=r"too short: 2 rows, need at least 3"):
        contact_length.calibrate(read_record(two))


def test_non_monotonic_loads_in_a_file(tmp_path):
    frame = pd.read_csv(BENCH_DIR / "wheel_load_hysteresis_saturation.csv")
    # Sweep 2 is the first downward sweep (data rows 16 ... 30); swap two of its loads.
    frame.loc[[19, 20], "load_kg"] = frame.loc[[20, 19], "load_kg"].to_numpy()
    path = _tie_rod_csv(tmp_path, frame, "sweeps.csv")
    with pytest.raises(CalibrationDataError, match=rf"^{path}, column 'load_kg', row 21: loads not monotonic in "
                                                   r"downward sweep 2"):
        wheel_load.calibrate(read_record(path))


def test_missing_file():
    with pytest.raises(CalibrationDataError, match=r"nowhere\.csv: no such file"):
        read_record("nowhere.csv")


def test_parquet_reads_like_csv(tmp_path):
    frame = pd.read_csv(BENCH_DIR / "contact_length_table.csv")
    path = tmp_path / "footprint.parquet"
    frame.to_parquet(path)
    from_parquet = contact_length.calibrate(read_record(path))
    from_csv = contact_length.calibrate(read_record(BENCH_DIR / "contact_length_table.csv"))
    assert from_parquet.power_law_n == from_csv.power_law_n
    assert from_parquet.power_law_k == from_csv.power_law_k


# ---------------------------------------------------------------- config copy


def test_config_copy_has_new_values_and_the_rest_unchanged(tmp_path):
    result = tie_rod.calibrate(read_record(BENCH_DIR / "tie_rod_drift_noise.csv"))
    out = write_config_copy(CONFIG, result.parameters, tmp_path / "out.toml")
    before_text = CONFIG.read_text(encoding="utf-8")
    after_text = out.read_text(encoding="utf-8")
    before = tomllib.loads(before_text)
    after = tomllib.loads(after_text)  # valid TOML
    value = after["sensors"]["tie_rod"]["load_washer_sensitivity_pc_per_n"]
    assert value == pytest.approx(result.parameters[tie_rod.SENSITIVITY_KEY], rel=1e-8)
    assert value != before["sensors"]["tie_rod"]["load_washer_sensitivity_pc_per_n"]
    after["sensors"]["tie_rod"]["load_washer_sensitivity_pc_per_n"] = before["sensors"]["tie_rod"][
        "load_washer_sensitivity_pc_per_n"]
    assert after == before
    # Only that one line changed, and its comment survived.
    changed = [(a, b) for a, b in zip(before_text.splitlines(), after_text.splitlines()) if a != b]
    assert len(changed) == 1 and len(before_text.splitlines()) == len(after_text.splitlines())
    old_line, new_line = changed[0]
    assert new_line.startswith("load_washer_sensitivity_pc_per_n = 3.91")
    comment = old_line[old_line.index("#"):]
    assert new_line.endswith(comment)
    assert CONFIG.read_text(encoding="utf-8") == before_text  # the input is untouched


def test_new_tables_and_matrices_are_created(tmp_path):
    updates = {("tie_rod_lever_arm", "steering_angle_deg"): np.array([-10.0, 0.0, 10.0]),
               ("tie_rod_lever_arm", "arm_angle_deg"): np.array([-5.0, 5.0]),
               ("tie_rod_lever_arm", "lever_arm_m"): np.array([[0.13, 0.14], [0.135, 0.145], [0.14, 0.15]])}
    out = write_config_copy(CONFIG, updates, tmp_path / "out.toml")
    table = tomllib.loads(out.read_text(encoding="utf-8"))["tie_rod_lever_arm"]
    assert table["lever_arm_m"] == [[0.13, 0.14], [0.135, 0.145], [0.14, 0.15]]
    assert table["steering_angle_deg"] == [-10.0, 0.0, 10.0]


def test_refuses_to_overwrite_without_in_place(tmp_path):
    config = tmp_path / "car.toml"
    config.write_text(CONFIG.read_text(encoding="utf-8"), encoding="utf-8")
    original = config.read_text(encoding="utf-8")
    updates = {tie_rod.SENSITIVITY_KEY: 3.5}
    with pytest.raises(ConfigWriteError, match=rf"^-o '{config}': is the input config '{config}'; refusing to "
                                               r"overwrite it without --in-place$"):
        write_config_copy(config, updates, config)
    existing = tmp_path / "other.toml"
    existing.write_text("x = 1\n", encoding="utf-8")
    with pytest.raises(ConfigWriteError, match=rf"^-o '{existing}': exists; refusing to overwrite it"):
        write_config_copy(config, updates, existing)
    assert existing.read_text(encoding="utf-8") == "x = 1\n"
    with pytest.raises(ConfigWriteError, match=r"no output config given"):
        write_config_copy(config, updates, None)
    with pytest.raises(ConfigWriteError, match=r"--in-place writes into .*car\.toml; do not also give a different output"):
        write_config_copy(config, updates, existing, in_place=True)
    assert config.read_text(encoding="utf-8") == original
    assert sorted(p.name for p in tmp_path.iterdir()) == ["car.toml", "other.toml"]  # no temporary files left
    write_config_copy(config, updates, None, in_place=True)
    assert tomllib.loads(config.read_text(encoding="utf-8"))["sensors"]["tie_rod"][
        "load_washer_sensitivity_pc_per_n"] == 3.5


def test_non_finite_values_are_not_written(tmp_path):
    with pytest.raises(ConfigWriteError, match="non-finite"):
        write_config_copy(CONFIG, {tie_rod.SENSITIVITY_KEY: float("nan")}, tmp_path / "out.toml")
    assert not (tmp_path / "out.toml").exists()


def test_every_key_a_workflow_writes_is_in_the_contract():
    """The C++ validator rejects unknown keys: each key written (outside the optional
    [tie_rod_lever_arm] table, commented in the contract) must exist in the bundled config."""
    from tyrefric.calibration import arm_angle, lever_arm

    contract = tomllib.loads(CONFIG.read_text(encoding="utf-8"))
    written = [tie_rod.SENSITIVITY_KEY, tie_rod.SCALE_KEY, arm_angle.SENSITIVITY_KEY, arm_angle.ZERO_KEY,
               wheel_load.ANGLE_KEY, wheel_load.LOAD_KEY, wheel_load.VALID_KEY, contact_length.MODEL_KEY,
               contact_length.FZ_KEY, contact_length.HALF_LENGTH_KEY]
    for path in written:
        node = contract
        for key in path:
            assert key in node, f"{'.'.join(path)} is not in {CONFIG.name}"
            node = node[key]
    assert "sensitivity_n_per_v" not in contract["sensors"]["tie_rod"]
    commented = CONFIG.read_text(encoding="utf-8")
    for path in (contact_length.K_KEY, contact_length.N_KEY, lever_arm.STEERING_KEY, lever_arm.ARM_KEY,
                 lever_arm.LEVER_KEY):
        assert f"# {path[-1]} =" in commented, f"{'.'.join(path)} is not documented in {CONFIG.name}"
    assert "# [tie_rod_lever_arm]" in commented


def test_bundled_records_are_what_the_generator_writes(tmp_path):
    subprocess.run([sys.executable, str(GENERATOR), str(tmp_path)], check=True, capture_output=True)
    # data/bench also holds the tyre records of scripts/make_tyre_bench_records.py; compare ours.
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names and all((BENCH_DIR / n).is_file() for n in names)
    match, mismatch, errors = filecmp.cmpfiles(BENCH_DIR, tmp_path, names, shallow=False)
    assert (mismatch, errors) == ([], [])
    assert all((BENCH_DIR / n).stat().st_size < 200_000 for n in names)


def test_summary_lists_parameters_and_warnings():
    result = _io.CalibrationResult(parameters={("a", "b"): 1.5}, residuals=np.array([1.0, -1.0]), residual_unit="V",
                                   confidence={"c": 0.25}, warnings=["w"])
    assert result.summary() == "a.b = 1.5\nresidual rms = 1 V (n = 2)\nc = 0.25\nwarning: w"
