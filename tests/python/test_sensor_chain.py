"""The sensor-chain study (tyrefric sensor-chain, docs/sensor_chain.md): each variant changes the
simulated car in exactly the way its name says, and the checked-in numbers are what a rerun gives."""

from __future__ import annotations

import dataclasses
import pathlib

import numpy as np
import pandas as pd
import pytest

from tyrefric import accuracy

ROOT = pathlib.Path(__file__).resolve().parents[2]
SEDAN = ROOT / "tests" / "data" / "tyres" / "Sedan_Pac02Tire.tir"
CHECKED_IN = ROOT / "docs" / "sensor_chain.csv"
BIASED_SENSORS = ("steering_wheel_angle", "ay", "yaw_rate", "optical_velocity", "arm_angle")


def _config(name):
    return accuracy.sim_config_for(SEDAN, name)


def _biases(config):
    return {(sensor, key): value for sensor, values in config.sensors.items() for key, value in values.items()
            if key.startswith("bias")}


def _without_biases(config):
    return {(s, k): v for s, values in config.sensors.items() for k, v in values.items() if not k.startswith("bias")}


def test_the_realistic_car_has_every_deviation_the_variants_take_away():
    real = _config("realistic")
    assert all(v > 0 for v in real.chassis.toe_in_rad)
    assert real.chassis.compliance_steer_rad_per_n > 0
    assert real.chassis.steering_ratio_error_fraction > 0
    assert real.truth_tyre.relaxation != "off"
    assert real.chassis.wheel_load_moment
    biases = _biases(real)
    for sensor in BIASED_SENSORS:
        assert any(v != 0 for (s, _), v in biases.items() if s == sensor), sensor


@pytest.mark.parametrize("sensor", BIASED_SENSORS)
def test_a_no_bias_variant_zeroes_that_sensors_bias_only(sensor):
    name = {"steering_wheel_angle": "no_steering_angle_bias", "optical_velocity": "no_optical_bias"}.get(
        sensor, f"no_{sensor}_bias")
    real, variant = _config("realistic"), _config(name)
    for (s, key), value in _biases(variant).items():
        assert value == (0.0 if s == sensor else _biases(real)[(s, key)]), (s, key)
    assert _without_biases(variant) == _without_biases(real)
    assert variant.chassis == real.chassis and variant.truth_tyre == real.truth_tyre


def test_the_chassis_variants_change_one_field_each():
    real = _config("realistic")
    expected = {
        "toe_zero": {"toe_in_rad": (0.0, 0.0)},
        "toe_double": {"toe_in_rad": tuple(2 * v for v in real.chassis.toe_in_rad)},
        "toe_tolerance": {},
        "toe_zero_tolerance": {"toe_in_rad": (0.0, 0.0)},
        "toe_double_tolerance": {"toe_in_rad": tuple(2 * v for v in real.chassis.toe_in_rad)},
        "no_compliance_steer": {"compliance_steer_rad_per_n": 0.0},
        "no_ratio_error": {"steering_ratio_error_fraction": 0.0},
    }
    for name, changes in expected.items():
        variant = _config(name)
        assert variant.chassis == dataclasses.replace(real.chassis, **changes), name
        assert variant.sensors == real.sensors and variant.truth_tyre == real.truth_tyre, name
    relaxed = _config("no_relaxation")
    assert relaxed.truth_tyre == dataclasses.replace(real.truth_tyre, relaxation="off")
    assert relaxed.chassis == real.chassis and relaxed.sensors == real.sensors


def test_ideal_is_the_simulators_ideal_car_and_the_worse_car_doubles_the_errors():
    real = _config("realistic")
    assert _config("ideal") == real.ideal_car()
    worse = _config("errors_doubled")
    assert worse.chassis.steering_ratio_error_fraction == pytest.approx(2 * real.chassis.steering_ratio_error_fraction)
    assert worse.chassis.compliance_steer_rad_per_n == pytest.approx(2 * real.chassis.compliance_steer_rad_per_n)
    assert worse.chassis.toe_in_rad == real.chassis.toe_in_rad
    assert _biases(worse) == {k: 2 * v for k, v in _biases(real).items()}


def test_every_variant_changes_something_and_names_are_unique():
    names = [v.name for v in accuracy.CHAIN_VARIANTS]
    assert len(set(names)) == len(names) and names[0] == "realistic"
    real = _config("realistic")
    for v in accuracy.CHAIN_VARIANTS[1:]:  # each changes the car, or what the estimator is told
        assert _config(v.name) != real or v.estimator is not None, v.name


def test_an_unknown_variant_is_refused_by_name():
    with pytest.raises(ValueError, match="'no_such_car'.*expected one of realistic"):
        accuracy.sim_config_for(SEDAN, "no_such_car")
    with pytest.raises(ValueError, match="no_such_car"):
        accuracy.run([SEDAN], pathlib.Path("/nonexistent-never-written"), drives=["steady_low_mu"],
                     chains=["no_such_car"])


def test_the_checked_in_study_is_what_a_rerun_gives(tmp_path):
    """A reduced run (the Sedan PAC2002, two drives, three variants, seed 1) must give exactly the rows
    of docs/sensor_chain.csv: the report is regenerated whenever the estimator or the simulator changes."""
    drives, variants = ("circle_mu06_cw", "change_high_to_low"), ("realistic", "no_ratio_error", "toe_zero_tolerance")
    card = accuracy.run([SEDAN], tmp_path, drives=drives, seeds=accuracy.CHAIN_SEEDS,
                        configs=(accuracy.CHAIN_CONFIG,), chains=variants, worn=False, workers=2)
    assert set(card.rows["tyre"]) == {"Sedan_Pac02Tire"}  # the worn tyre is left out
    checked = pd.read_csv(CHECKED_IN)
    key = ["chain", "tyre", "drive", "seed", "config", "wheel"]
    merged = card.rows.merge(checked, on=key, suffixes=("", "_doc"), how="left", validate="one_to_one")
    assert len(merged) == len(card.rows) == len(drives) * len(variants) * 2
    for column in ("coverage", "median_abs_error", "max_abs_error", "within_2sigma", "valid_samples"):
        now = merged[column].to_numpy(dtype=float)
        doc = merged[f"{column}_doc"].to_numpy(dtype=float)
        same = (np.isnan(now) & np.isnan(doc)) | np.isclose(now, doc, rtol=1e-5, atol=1e-6)
        assert same.all(), f"{column}: rerun {now[~same]} vs docs/sensor_chain.csv {doc[~same]} -- rerun tyrefric sensor-chain"


def test_the_report_has_a_line_per_variant_in_the_tables_order():
    rows = pd.read_csv(CHECKED_IN)
    summary = accuracy.chain_summary(rows)
    assert list(summary["chain"]) == [v.name for v in accuracy.CHAIN_VARIANTS]
    assert summary.loc[summary["chain"] == "realistic", "coverage_change"].iloc[0] == 0.0
    text = (ROOT / "docs" / "sensor_chain.md").read_text(encoding="utf-8")
    for v in accuracy.CHAIN_VARIANTS:
        assert f"| {v.name} |" in text, v.name


def test_reset_told_tells_the_truth_tyres_straight_ahead_forces_on_the_reset_surface():
    """The estimator side of `reset_told`: the Magic Formula of the truth file (its left tyre) at the
    straight-ahead slip angle alpha0 = -toe - c_s Fy(alpha0) (solved here by bracketing), at the
    static front wheel load, on the drive's default surface (where the simulator zeroes the chain)."""
    from scipy.optimize import brentq

    from tyrefric import magic_formula as mf
    from tyrefric.sim.scenarios import SCENARIOS
    from tyrefric.sim.vehicle import SimulatedCar

    variant = accuracy.chain_variant("reset_told")
    config = accuracy.sim_config_for(SEDAN, "reset_told")
    assert config == _config("realistic")  # the car is the realistic one
    car = SimulatedCar.from_config(config.vehicle)
    load = car.mass * 9.80665 * car.cg_to_rear / (2.0 * car.wheelbase)
    tyre = mf.load(SEDAN).mounted_on("left")
    toe, compliance = config.chassis.toe_in_rad[0], config.chassis.compliance_steer_rad_per_n
    told = {}
    for drive in ("change_high_to_low", "change_low_to_high"):  # reset on mu 0.4 and on mu 1.0
        mu = SCENARIOS[drive].surface.default_mu
        scaling = mu / float(tyre.friction_coefficient(np.array([tyre.nominal_load]))[0])

        def steer_residual(a, scaling=scaling):
            return a + toe + compliance * float(tyre.evaluate(np.array([a]), np.array([load]), scaling).fy[0])

        alpha0 = brentq(steer_residual, -5.0 * toe, 5.0 * toe, xtol=1e-14)
        r = tyre.evaluate(np.array([alpha0]), np.array([load]), scaling)
        document = {"estimator": {}}
        variant.estimator(document, config, drive, SEDAN)
        est = document["estimator"]
        assert est["vertical_load_reset_load_n"] == pytest.approx(load, rel=1e-12)
        assert est["vertical_load_reset_lateral_force_n"] == pytest.approx(float(r.fy[0]), abs=1e-3)
        assert est["vertical_load_reset_aligning_moment_nm"] == pytest.approx(float(r.mz[0]), abs=1e-4)
        assert est["vertical_load_reset_moment_std_nm"] == 0.0
        told[drive] = est["vertical_load_reset_aligning_moment_nm"]
    assert abs(told["change_high_to_low"] - told["change_low_to_high"]) > 5.0  # the surface matters: N m


def test_strain_gauge_changes_the_chain_and_tells_the_estimator():
    config = accuracy.sim_config_for(SEDAN, "strain_gauge")
    real = _config("realistic")
    assert real.sensors["tie_rod"]["chain"] == "piezo" and config.sensors["tie_rod"]["chain"] == "strain_gauge"
    assert {k: v for k, v in config.sensors.items() if k != "tie_rod"} == {
        k: v for k, v in real.sensors.items() if k != "tie_rod"}
    document = {"estimator": {"vertical_load_moment": "relative_to_reset"}}
    accuracy.chain_variant("strain_gauge").estimator(document, config, "steady_low_mu", SEDAN)
    assert document["estimator"]["vertical_load_moment"] == "absolute"


def test_the_toe_tolerance_variants_tell_the_estimator_what_calibrate_writes_for_the_spec(tmp_path, capsys):
    """`toe_tolerance` and its two cars: the estimator's reset state is the one `tyrefric calibrate
    characteristic --toe-tolerance-deg` writes for a toe known to the spec, the nominal +- itself
    (docs/method.md 8); the cars are `toe_zero`, `toe_double` and the realistic one."""
    import math

    import tomlkit

    import tyrefric
    from tyrefric.cli import main as cli_main

    toe = tyrefric.load_config().to_dict()["steering"]["toe_in"]
    assert _config("realistic").chassis.toe_in_rad == (toe, toe)  # the car is at the spec it is told
    out = tmp_path / "spec.toml"
    assert cli_main(["calibrate", "characteristic", str(SEDAN), "--config", str(tyrefric.default_config_path()),
                     "--toe-tolerance-deg", repr(math.degrees(toe)), "-o", str(out)]) == 0
    capsys.readouterr()
    written = tomlkit.parse(out.read_text(encoding="utf-8"))["estimator"]
    keys = ("vertical_load_reset_lateral_force_n", "vertical_load_reset_aligning_moment_nm",
            "vertical_load_reset_moment_std_nm")
    plain = tomlkit.parse(out.read_text(encoding="utf-8"))
    for k in keys:  # what the variant starts from: the calibration without the tolerance
        plain["estimator"][k] = 0.0
    for name in ("toe_tolerance", "toe_zero_tolerance", "toe_double_tolerance"):
        document = tomlkit.parse(tomlkit.dumps(plain))
        variant = accuracy.chain_variant(name)
        variant.estimator(document, _config(name), "steady_low_mu", SEDAN)
        for k in keys:
            assert float(document["estimator"][k]) == pytest.approx(float(written[k]), abs=1e-9), (name, k)
    assert float(written["vertical_load_reset_moment_std_nm"]) > 5.0  # N m: the spec's toe costs that much


def test_a_reset_state_over_the_toe_tolerance_keeps_the_cars_at_its_edges_within_0_15():
    """docs/method.md 8 / docs/simulation.md: with the reset state calibrated over the spec's toe
    tolerance no valid sample of the car at the spec or at either edge is more than 0.15 off (at
    u >= 0.3, off the steps or not), where the car at the lower edge with the nominal reset state has
    some; and the tolerance costs the car at its spec coverage. From the checked-in study, whose
    rows a rerun reproduces (above)."""
    summary = accuracy.chain_summary(pd.read_csv(CHECKED_IN)).set_index("chain")
    for name in ("toe_tolerance", "toe_zero_tolerance", "toe_double_tolerance"):
        assert summary.loc[name, "worst_valid_error"] <= accuracy.WRONG_THRESHOLD, name
        assert summary.loc[name, "within_2sigma"] >= 0.99, name
    assert summary.loc["toe_zero", "worst_valid_error"] > accuracy.WRONG_THRESHOLD  # what the tolerance mends
    assert summary.loc["toe_tolerance", "coverage"] < summary.loc["realistic", "coverage"]  # ... and its price
