"""`tyrefric calibrate <workflow>`: every registered workflow runs end to end on its bundled
record, writes a config copy holding its values and a PNG; user errors exit 2 with the
file/column/row message; the input is never overwritten without --in-place."""

from __future__ import annotations

import shutil

import pytest
import tomllib

from _calibration_support import BENCH_DIR, CONFIG, truths
from tyrefric import calibration
from tyrefric.cli import build_parser, main

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"

CASES = {
    "tie-rod": ("tie_rod_multifrequency.csv", ("sensors", "tie_rod", "load_washer_sensitivity_pc_per_n")),
    "arm-angle": ("arm_angle_multipoint.csv", ("sensors", "arm_angle", "differential_sensitivity_v_per_deg")),
    "wheel-load": ("wheel_load_hysteresis_saturation.csv", ("sensors", "wheel_load", "valid_kg")),
    "contact-length": ("contact_length_profiles.csv", ("tyre", "footprint", "power_law_n")),
    "lever-arm": ("lever_arm_table.csv", ("tie_rod_lever_arm", "lever_arm_m")),
    "trail": ("tyre_mf_sweeps.csv", ("tyre", "zero_slip_trail", "trail_m")),
    # The bench record's loads (3000, 5000 N) do not cover the bundled car's wheel-load range
    # (1961 ... 6865 N), which the estimator's loader requires of the written table, so the
    # property file at loads that do.
    "characteristic": ("../pacejka2006_205_60R15.tir", ("tyre", "characteristic", "kind")),
}
EXTRA_ARGS = {"characteristic": ["--loads", "1900,4400,7000"]}


def _get(document, path):
    for key in path:
        document = document[key]
    return document


def test_every_registered_workflow_has_a_subcommand():
    parser = build_parser()
    sub = next(a for a in parser._subparsers._group_actions if a.dest == "command")  # noqa: SLF001
    workflows = next(a for a in sub.choices["calibrate"]._subparsers._group_actions)  # noqa: SLF001
    names = {module.NAME for module in calibration.workflow_modules()}
    aliases = {a for module in calibration.workflow_modules() for a in getattr(module, "ALIASES", ())}
    assert aliases == {"tierod"}  # the tie-rod workflow's earlier spelling still works
    assert set(workflows.choices) == names | aliases
    assert names == set(CASES)


@pytest.mark.parametrize("workflow", sorted(CASES))
def test_workflow_writes_config_copy_and_plot(workflow, tmp_path, capsys):
    record, key = CASES[workflow]
    out = tmp_path / "out.toml"
    png = tmp_path / "fit.png"
    code = main(["calibrate", workflow, str(BENCH_DIR / record), "--config", str(CONFIG), "-o", str(out),
                 "--plot", str(png)] + EXTRA_ARGS.get(workflow, []))
    assert code == 0
    written = tomllib.loads(out.read_text(encoding="utf-8"))
    original = tomllib.loads(CONFIG.read_text(encoding="utf-8"))
    assert _get(written, key) is not None
    if workflow == "characteristic":  # the piezo reset's straight-ahead tyre forces belong to the tyre
        for k in ("vertical_load_reset_lateral_force_n", "vertical_load_reset_aligning_moment_nm",
                  "vertical_load_reset_moment_std_nm"):
            assert isinstance(written["estimator"].pop(k), float) and k not in original["estimator"]
        # ... and so does the table's trail error in use (--trail-error, default TRAIL_ERROR_IN_USE).
        from tyrefric.calibration.characteristic import TRAIL_ERROR_IN_USE

        assert written["estimator"]["model_error"]["trail_relative"] == TRAIL_ERROR_IN_USE
        assert original["estimator"]["model_error"]["trail_relative"] != TRAIL_ERROR_IN_USE
        written["estimator"]["model_error"]["trail_relative"] = original["estimator"]["model_error"]["trail_relative"]
        # ... and the table's samples without a value are read against the estimate (docs/method.md 6).
        assert written["estimator"]["fusion"]["linearise_lower_bounds"] is True
        assert original["estimator"]["fusion"]["linearise_lower_bounds"] is False
        written["estimator"]["fusion"]["linearise_lower_bounds"] = False
    assert written["vehicle"] == original["vehicle"] and written["estimator"] == original["estimator"]
    assert png.read_bytes()[:8] == PNG_SIGNATURE and png.stat().st_size > 5000
    assert f"wrote {out}" in capsys.readouterr().out


def test_cli_values_are_the_calibrated_ones(tmp_path):
    truth = truths()["tie_rod_multifrequency.csv"]
    # A config whose amplifier scale is the generator's, so the volts convert to its pC.
    config = calibration.write_config_copy(CONFIG, {("sensors", "tie_rod", "amplifier_scale_pc_per_v"):
                                                    truth["amplifier_scale_pc_per_v"]}, tmp_path / "car.toml")
    out = tmp_path / "out.toml"
    assert main(["calibrate", "tie-rod", str(BENCH_DIR / "tie_rod_multifrequency.csv"), "--config", str(config),
                 "-o", str(out)]) == 0
    tie_rod = tomllib.loads(out.read_text(encoding="utf-8"))["sensors"]["tie_rod"]
    # Tolerance: 4.5 x the spectral std of one 10 s segment (see test_calibration_tie_rod).
    assert tie_rod["load_washer_sensitivity_pc_per_n"] == pytest.approx(truth["sensitivity_pc_per_n"], abs=2e-3)
    assert tie_rod["amplifier_scale_pc_per_v"] == truth["amplifier_scale_pc_per_v"]  # not given: left alone
    assert main(["calibrate", "tie-rod", str(BENCH_DIR / "tie_rod_multifrequency.csv"), "--config", str(config),
                 "-o", str(tmp_path / "scaled.toml"), "--amplifier-scale-pc-per-v", "2000"]) == 0
    scaled = tomllib.loads((tmp_path / "scaled.toml").read_text(encoding="utf-8"))["sensors"]["tie_rod"]
    assert scaled["amplifier_scale_pc_per_v"] == 2000.0  # given: written
    # Volts read with 2000 instead of the true pC/V scale: the sensitivity scales by the same ratio.
    assert scaled["load_washer_sensitivity_pc_per_n"] == pytest.approx(
        truth["sensitivity_pc_per_n"] * 2000.0 / truth["amplifier_scale_pc_per_v"], abs=2e-3)


def test_every_workflow_chained_gives_a_config_the_estimator_loads(tmp_path, capsys):
    """All workflows in turn on one config copy: the result loads in the estimator (C++ loader,
    every key validated) and carries the calibrated values, including the arm-angle
    calibration in the CAN mapping of the ADC volts, which the loader checks for agreement."""
    import math

    import tyrefric

    config = tmp_path / "car.toml"
    shutil.copy(CONFIG, config)
    for workflow in ("tie-rod", "arm-angle", "wheel-load", "contact-length", "lever-arm", "trail"):
        record, _ = CASES[workflow]
        assert main(["calibrate", workflow, str(BENCH_DIR / record), "--config", str(config), "--in-place"]) == 0
    capsys.readouterr()
    tyrefric.load_config(config)  # raises ConfigError naming the key on any inconsistency
    written = tomllib.loads(config.read_text(encoding="utf-8"))
    s = written["sensors"]["arm_angle"]["differential_sensitivity_v_per_deg"]
    assert s == pytest.approx(truths()["arm_angle"]["differential_sensitivity_v_per_deg"], rel=0.01)
    assert written["can"]["signals"]["arm_angle_fl"]["gain"] == pytest.approx(math.radians(1.0) / s, rel=1e-8)
    assert written["tie_rod_lever_arm"]["lever_arm_m"][0][0] < 0  # the left wheel's sign (docs/config.md)


def test_bad_file_exits_2_with_the_message(tmp_path, capsys):
    bad = tmp_path / "bad.csv"
    bad.write_text("angle_deg,differential_v\n-40,-3.5\n,0.1\n40,3.6\n", encoding="utf-8")
    code = main(["calibrate", "arm-angle", str(bad), "--config", str(CONFIG), "-o", str(tmp_path / "o.toml")])
    assert code == 2
    assert capsys.readouterr().err.strip() == (f"tyrefric calibrate arm-angle: error: {bad}, column 'angle_deg', "
                                               "row 2: missing values (NaN/inf) in row 2, a run of 1")
    assert not (tmp_path / "o.toml").exists()


def test_in_place_refusal_and_use(tmp_path, capsys):
    config = tmp_path / "car.toml"
    shutil.copy(CONFIG, config)
    before = config.read_text(encoding="utf-8")
    args = ["calibrate", "arm-angle", str(BENCH_DIR / "arm_angle_two_point.csv"), "--config", str(config)]
    assert main(args + ["-o", str(config)]) == 2
    assert "refusing to overwrite it without --in-place" in capsys.readouterr().err
    assert main(args) == 2
    assert "no output config given" in capsys.readouterr().err
    assert config.read_text(encoding="utf-8") == before
    assert main(args + ["--in-place"]) == 0
    arm = tomllib.loads(config.read_text(encoding="utf-8"))["sensors"]["arm_angle"]
    assert arm["differential_sensitivity_v_per_deg"] == pytest.approx(truths()["arm_angle"][
        "differential_sensitivity_v_per_deg"], abs=2e-7)
