"""Configuration: the bundled car loads, every required key missing in turn is named, and the
same document through tomllib gives the identical estimator output."""

from __future__ import annotations

import copy
import math

import numpy as np
import pandas as pd
import pytest

import tyrefric
from tyrefric.config import read_document, to_toml

# Keys of the bundled file that may be left out (docs/config.md; same list as the C++ test).
OPTIONAL_KEYS = {"tyre.name", "estimator.vertical_load_moment", "estimator.lateral_force_split", "estimator.mu_max",
                 "estimator.lower_bound_sigmas", "estimator.upper_bound_sigmas", "estimator.model_upper_bound_sigmas",
                 "estimator.model_error.lateral_force_relative",
                 "estimator.model_error.trail_relative", "estimator.model_error.aligning_moment_nm",
                 "estimator.fusion.change_drift_sigma", "estimator.fusion.change_threshold_sigma",
                 "estimator.fusion.min_updates", "estimator.fusion.trail_contradiction_sigma",
                 "estimator.fusion.linearise_lower_bounds", "estimator.fusion.moment_jump_sigmas",
                 "steering.toe_in_rad", "steering.compliance_steer_rad_per_n"}


def leaves(table, prefix=""):
    for key, value in table.items():
        path = f"{prefix}.{key}" if prefix else key
        if isinstance(value, dict):
            yield from leaves(value, path)
        else:
            yield path


def without(document, path):
    doc = copy.deepcopy(document)
    *parents, last = path.split(".")
    t = doc
    for p in parents:
        t = t[p]
    del t[last]
    return doc


def test_default_config_loads_with_a_readable_repr():
    c = tyrefric.load_config()
    text = repr(c)
    assert text.startswith("EstimatorConfig(source='")
    assert "mass=1590 kg" in text and "half_length_source=footprint" in text
    d = c.to_dict()
    assert d["vehicle"]["mass"] == 1590.0
    assert d["sensors"]["tie_rod"]["newton_per_volt"] == pytest.approx(1000.0)
    assert d["sensors"]["wheel_load"]["loads"][2] == pytest.approx(450.0 * 9.80665)
    assert d["suspension"]["right"]["lower_ball_joint"] == pytest.approx([0.010, -0.745, 0.150])


def test_every_required_key_missing_in_turn_is_named():
    document = read_document()
    keys = list(leaves(document))
    assert len(keys) > 60
    for key in keys:
        if key.startswith("can."):
            continue  # the [can] schema's own key-path tests: tests/cpp/can, test_replay.py
        doc = without(document, key)
        if key.startswith("can."):
            continue  # the CAN area's section (its own tests check it)
        if key in OPTIONAL_KEYS or key.startswith("estimator.monitors."):  # monitors: all optional
            tyrefric.config_from_mapping(doc)
            continue
        with pytest.raises(tyrefric.ConfigError) as info:
            tyrefric.config_from_mapping(doc)
        assert str(info.value) == f"{key}: required key is missing"
        assert info.value.key_path == key
        assert isinstance(info.value, ValueError)


def test_shape_and_unknown_key_errors_name_path_value_and_expectation():
    doc = read_document()
    doc["suspension"]["left"]["lower_ball_joint_m"] = [0.01, 0.745]
    with pytest.raises(tyrefric.ConfigError, match=r"^suspension\.left\.lower_ball_joint_m: expected 3 numbers, got 2$"):
        tyrefric.config_from_mapping(doc)
    doc = read_document()
    doc["vehicle"]["mass_lb"] = 3500
    with pytest.raises(tyrefric.ConfigError, match=r"^vehicle\.mass_lb: unknown key$"):
        tyrefric.config_from_mapping(doc)
    doc = read_document()
    doc["tyre"]["characteristic"]["kind"] = "tabel"
    with pytest.raises(tyrefric.ConfigError, match=r'^tyre\.characteristic\.kind: expected one of "brush", "table", got "tabel"$'):
        tyrefric.config_from_mapping(doc)
    doc["tyre"]["characteristic"]["kind"] = "table"
    with pytest.raises(tyrefric.ConfigError, match=r"^tyre\.characteristic\.provenance: required key is missing$"):
        tyrefric.config_from_mapping(doc)


def test_min_updates_is_an_integer_and_a_fraction_is_named_not_truncated():
    doc = read_document()
    assert tyrefric.config_from_mapping(doc).to_dict()["estimator"]["fusion"]["min_updates"] == 30
    for value, message in ((2.5, "expected an integer, got 2.5"), (-1, r"expected an integer in \[0, 1000000\], got -1")):
        doc["estimator"]["fusion"]["min_updates"] = value
        with pytest.raises(tyrefric.ConfigError, match=rf"^estimator\.fusion\.min_updates: {message}$"):
            tyrefric.config_from_mapping(doc)


def test_can_section_is_validated_by_the_can_parser_in_the_same_load():
    doc = read_document()
    doc["can"] = {"vehicle_bus": {"dbc": "x.dbc"}}
    with pytest.raises(tyrefric.ConfigError, match=r"^can\.buses: required key is missing$"):
        tyrefric.config_from_mapping(doc)
    doc = read_document()
    doc["can"]["buses"]["vehicle"]["dbc"] = "no_such.dbc"
    with pytest.raises(tyrefric.ConfigError, match=r"^can\.buses\.vehicle\.dbc: DBC '.*no_such\.dbc': cannot open"):
        tyrefric.config_from_mapping(doc)
    assert tyrefric.config_from_mapping(read_document()).has_can


def test_missing_file_and_syntax_error(tmp_path):
    with pytest.raises(FileNotFoundError):
        tyrefric.load_config(tmp_path / "nope.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[vehicle\nmass_kg = 1\n")
    with pytest.raises(tyrefric.ConfigError, match="cannot parse"):
        tyrefric.load_config(bad)


def test_toml_writer_round_trips_the_document():
    import tomllib

    doc = read_document()
    assert tomllib.loads(to_toml(doc)) == doc


def _samples(config, n=400):
    t = np.arange(n) * 0.01
    rng = np.random.default_rng(3)
    swa = 0.6 * np.sin(0.5 * t)
    return pd.DataFrame({
        "t": t,
        "steering_wheel_angle": swa,
        "ay": 4.0 * np.sin(0.5 * t) + 0.05 * rng.standard_normal(n),
        "yaw_rate": 0.3 * np.sin(0.5 * t),
        "vx_sensor": np.full(n, 15.0),
        "vy_sensor": 0.1 * np.sin(0.5 * t),
        "tie_rod_force_fl": -400.0 * np.sin(0.5 * t) + 10 * rng.standard_normal(n),
        "tie_rod_force_fr": 450.0 * np.sin(0.5 * t),
        "arm_angle_fl": -0.04 * np.sin(0.5 * t),
        "arm_angle_fr": 0.04 * np.sin(0.5 * t),
    })


def test_default_config_through_the_path_and_through_tomllib_give_identical_output():
    by_path = tyrefric.load_config()
    by_mapping = tyrefric.config_from_mapping(read_document())
    samples = _samples(by_path)
    a = tyrefric.Estimator(by_path).run(samples)
    b = tyrefric.Estimator(by_mapping).run(samples)
    pd.testing.assert_frame_equal(a, b, check_exact=True)
    assert math.isfinite(a["mu_potential_fl"].sum())


def test_bundled_car_is_built_from_the_reference_data(reference_dir):
    import csv

    import tomllib

    reference = tomllib.loads((reference_dir / "golf_mk5_variant.toml").read_text())
    bundled = read_document()
    for key in ("mass_kg", "yaw_inertia_kgm2", "cg_to_front_axle_m", "cg_to_rear_axle_m", "cg_height_m",
                "track_width_m", "front_roll_stiffness_share"):
        assert bundled["vehicle"][key] == reference["vehicle"][key], key
    assert bundled["steering"]["ratio"] == reference["vehicle"]["steering_ratio"]
    assert bundled["suspension"]["left"] == reference["suspension"]["left"]
    assert bundled["sensors"]["optical_velocity"] == reference["sensors"]["optical_velocity"]
    assert bundled["sensors"]["wheel_load"]["valid_kg"] == reference["sensors"]["arm_angle"]["wheel_load_valid_kg"]
    assert bundled["sensors"]["arm_angle"]["range_deg"] == reference["sensors"]["arm_angle"]["range_deg"]
    rows = [r for r in csv.reader(line for line in (reference_dir / "contact_length.csv").read_text().splitlines()
                                  if line and not line.startswith("#"))][1:]
    assert bundled["tyre"]["footprint"]["fz_n"] == [float(r[0]) for r in rows]
    assert bundled["tyre"]["footprint"]["half_length_m"] == [float(r[2]) for r in rows]
    # Representative load table: 450 kg at 0 deg, 16 kg per degree of bump.
    table = bundled["sensors"]["wheel_load"]
    assert table["wheel_load_kg"][table["arm_angle_deg"].index(0.0)] == 450.0
    assert np.allclose(np.diff(table["wheel_load_kg"]) / np.diff(table["arm_angle_deg"]), 16.0)


def test_vertical_load_moment_modes_and_the_reset_state():
    """estimator.vertical_load_moment: the piezo chain's view is the default of the reference car;
    booleans of older files still read as none / absolute; the reset load defaults to the static
    front wheel load m g l_R / (2 L) and its arm angle comes from the wheel-load table."""
    import tyrefric
    from tyrefric.config import ConfigError, config_from_mapping, read_document

    est = tyrefric.load_config().to_dict()["estimator"]
    assert est["vertical_load_moment"] == "relative_to_reset"
    assert est["vertical_load_reset_load"] == pytest.approx(1590.0 * 9.80665 * 1.48 / (2 * 2.57))
    # 450 kg at 0 deg, 16 kg per deg (the bundled table): 4490 N (457.8 kg) is 0.49 deg.
    load_kg = est["vertical_load_reset_load"] / 9.80665
    assert est["vertical_load_reset_arm_angle"] == pytest.approx(math.radians((load_kg - 450.0) / 16.0), rel=1e-9)
    doc = read_document()
    for value, mode in ((False, "none"), (True, "absolute"), ("absolute", "absolute"), ("none", "none")):
        doc["estimator"]["vertical_load_moment"] = value
        assert config_from_mapping(doc).to_dict()["estimator"]["vertical_load_moment"] == mode
    doc["estimator"]["vertical_load_moment"] = "relative_to_reset"
    doc["estimator"]["vertical_load_reset_load_n"] = 4000.0
    assert config_from_mapping(doc).to_dict()["estimator"]["vertical_load_reset_load"] == 4000.0
    doc["estimator"]["vertical_load_moment"] = "relative"
    with pytest.raises(ConfigError, match="vertical_load_moment"):
        config_from_mapping(doc)
