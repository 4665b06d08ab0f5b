"""The estimator from Python: closed loop against the brush forward model and the geometry run
backwards, surface step, mirror symmetry, run/step agreement, errors, flags, never NaN."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import tyrefric
from tyrefric import brush, geometry, vehicle
from tyrefric.estimator import INPUT_COLUMNS, OUTPUT_COLUMNS, Flag, decode_flags, stale_mask

C_ALPHA = 70000.0  # any cornering stiffness: the estimate does not depend on it (thesis Fig. 72)


@pytest.fixture(scope="module")
def config():
    return tyrefric.load_config()


@pytest.fixture(scope="module")
def thesis_config():
    """The thesis route: cornering() shares the axle force by wheel load (thesis 6.6) and builds
    Mz with the estimator's own brush, so the default's slip-angle split and model-error sigma
    would test a different estimator (as thesis_route() in tests/cpp/estimator)."""
    document = tyrefric.config.read_document()
    document["estimator"]["lateral_force_split"] = "load"
    document["estimator"]["model_error"] = {"lateral_force_relative": 0.0, "trail_relative": 0.0}
    # The frames carry no noise: a clean chain's sigma_Mz, so that a sample's upper end (a trail
    # one sigma longer, docs/method.md 6) stays bounded up to lambda 0.9 as with a good sensor.
    document["estimator"]["input_std"]["aligning_moment_nm"] = 0.5
    return tyrefric.config_from_mapping(document, "thesis route")


def cornering(config, vx, radius, mu_fl, mu_fr, n=200, dt=0.01, t0=0.0):
    """Steady cornering samples and the true adhesion fraction of each wheel."""
    d = config.to_dict()
    p = d["vehicle"]
    r = vx / radius
    ay = vx * r
    delta = p["wheelbase"] / radius
    beta = -0.005 * np.sign(radius)
    loads = vehicle.load_transfer_wheel_loads(config, ay)
    fy_front = p["mass"] * ay * p["cg_to_rear_axle"] / (p["wheelbase"] * math.cos(delta))
    fz = np.array([loads["fz_fl"], loads["fz_fr"]])
    fy = fy_front * fz / fz.sum()
    mu = np.array([mu_fl, mu_fr])
    a = vehicle.half_contact_length(config, fz)["half_length"]
    lam = np.cbrt(1.0 - np.abs(fy) / (mu * fz))
    alpha = np.sign(fy) * np.arctan((1.0 - lam) * 3.0 * mu * fz / C_ALPHA)
    tyre = brush.forward(mu, fz, a, alpha, C_ALPHA)
    arm = vehicle.arm_angle_from_wheel_load(config, fz)
    force = [float(geometry.tie_rod_force(config, side, fy[i], tyre.mz[i], fz[i], delta, arm[i]))
             for i, side in enumerate(("fl", "fr"))]
    sensor = vehicle.sensor_velocity(config, vx, beta * vx, r)
    row = {
        "steering_wheel_angle": delta * d["steering"]["ratio"], "ay": ay, "yaw_rate": r,
        "vx_sensor": float(sensor["vx_sensor"]), "vy_sensor": float(sensor["vy_sensor"]),
        "tie_rod_force_fl": force[0], "tie_rod_force_fr": force[1],
        "arm_angle_fl": float(arm[0]), "arm_angle_fr": float(arm[1]),
    }
    frame = pd.DataFrame({k: np.full(n, v) for k, v in row.items()})
    frame.insert(0, "t", t0 + np.arange(n) * dt)
    usage = np.abs(fy) / fz
    return frame, lam, usage


@pytest.mark.parametrize("vx", [9.0, 12.0, 15.0])
@pytest.mark.parametrize("radius", [40.0, -40.0])
def test_closed_loop_recovers_mu_within_one_percent(thesis_config, vx, radius):
    config = thesis_config
    _, _, usage = cornering(config, vx, radius, 1.0, 1.0)
    est = tyrefric.Estimator(config)
    for lam in np.linspace(0.1, 0.9, 9):
        lam_fr = 1.0 - lam
        mu = usage / (1.0 - np.array([lam, lam_fr]) ** 3)  # Fy = mu Fz (1 - lambda^3)
        frame, true_lam, _ = cornering(config, vx, radius, mu[0], mu[1])
        np.testing.assert_allclose(true_lam, [lam, lam_fr], atol=1e-9)
        est.reset()
        last = est.run(frame).iloc[-1]
        for i, w in enumerate(("fl", "fr")):
            assert last[f"adhesion_fraction_{w}"] == pytest.approx(true_lam[i], abs=1e-6)
            for column in ("mu_potential", "mu_potential_mz", "mu_potential_fy"):
                assert last[f"{column}_{w}"] == pytest.approx(mu[i], rel=0.01), (column, w, lam)
            assert int(last[f"flags_{w}"]) & int(tyrefric.estimator.BLOCKING_FLAGS) == 0
            assert "measurement_accepted" in decode_flags(int(last[f"flags_{w}"]))


def test_step_change_on_one_wheel_is_followed_within_the_configured_time(thesis_config):
    config = thesis_config
    follow = config.to_dict()["estimator"]["fusion"]["follow_time_s"]
    before, _, _ = cornering(config, 12.0, 40.0, 1.0, 0.9, n=300)
    after, _, _ = cornering(config, 12.0, 40.0, 0.5, 0.9, n=int(round(follow / 0.01)) + 1, t0=3.0)
    out = tyrefric.Estimator(config).run(pd.concat([before, after], ignore_index=True))
    assert out["mu_potential_fl"].iloc[299] == pytest.approx(1.0, rel=0.01)
    assert out["t"].iloc[-1] == pytest.approx(3.0 + follow)
    assert out["mu_potential_fl"].iloc[-1] == pytest.approx(0.5, abs=0.05 * 0.5)
    assert out["mu_potential_fr"].iloc[-1] == pytest.approx(0.9, rel=0.01)


def test_mirror_manoeuvre_gives_mirrored_wheels(config):
    left, _, _ = cornering(config, 11.0, 40.0, 0.8, 0.6)
    right, _, _ = cornering(config, 11.0, -40.0, 0.6, 0.8)
    a = tyrefric.Estimator(config).run(left)
    b = tyrefric.Estimator(config).run(right)
    for x, y in (("fl", "fr"), ("fr", "fl")):
        for column, sign in (("fz", 1), ("fy", -1), ("mz_total", -1), ("mz_tyre", -1), ("trail", 1),
                             ("mu_potential", 1), ("mu_potential_std", 1), ("caster", 1), ("kingpin", 1)):
            np.testing.assert_allclose(a[f"{column}_{x}"], sign * b[f"{column}_{y}"], rtol=1e-9, atol=1e-9)
        np.testing.assert_array_equal(a[f"flags_{x}"], b[f"flags_{y}"])


def test_step_and_run_agree_and_reset_restarts(config):
    frame, _, _ = cornering(config, 12.0, 40.0, 0.7, 0.7, n=50)
    frame["wheel_speed_fl"] = 40.0
    est = tyrefric.Estimator(config)
    by_run = est.run(frame)
    est.reset()
    rows = [est.step(row._asdict()) for row in frame.drop(columns=[]).itertuples(index=False)]
    by_step = pd.DataFrame(rows)[list(OUTPUT_COLUMNS)]
    for column in OUTPUT_COLUMNS:
        np.testing.assert_array_equal(by_run[column].to_numpy(), by_step[column].to_numpy(), err_msg=column)
    assert list(by_run.columns) == list(OUTPUT_COLUMNS)


def test_output_columns_include_the_issue_list():
    required = ["t"] + [f"{c}_{w}" for w in ("fl", "fr") for c in (
        "mu_potential", "mu_potential_std", "mu_potential_mz", "mu_potential_fy", "mu_used", "mu_available",
        "adhesion_fraction", "trail", "half_contact_length", "fz", "fy", "mz_total", "mz_caster", "mz_tyre",
        "flags", "time_since_update", "caster", "kingpin")] + [
        "steering_angle", "vx", "vy", "sideslip_angle", "slip_angle_front", "slip_angle_rear", "fy_front",
        "fy_rear", "yaw_acceleration"]
    assert set(required) <= set(OUTPUT_COLUMNS)


def test_missing_column_and_unknown_key_are_named(config):
    frame, _, _ = cornering(config, 12.0, 40.0, 0.7, 0.7, n=5)
    est = tyrefric.Estimator(config)
    with pytest.raises(KeyError, match="'ay'"):
        est.run(frame.drop(columns=["ay"]))
    sample = frame.iloc[0].to_dict()
    del sample["yaw_rate"]
    with pytest.raises(KeyError, match="missing input 'yaw_rate'"):
        est.step(sample)
    sample = frame.iloc[0].to_dict()
    sample["yawrate"] = 0.0
    with pytest.raises(KeyError, match="unknown input 'yawrate'"):
        est.step(sample)


def test_flags_decoder_and_stale_mask(config):
    assert decode_flags(0) == []
    assert decode_flags(int(Flag.low_speed | Flag.full_sliding)) == ["full_sliding", "low_speed"]
    assert int(Flag.insufficient_excitation) == 1
    frame, _, _ = cornering(config, 12.0, 40.0, 0.7, 0.7, n=3)
    frame["stale_signals"] = stale_mask("tie_rod_force_fr")
    out = tyrefric.Estimator(config).run(frame)
    assert all("stale_input" in decode_flags(f) for f in out["flags_fr"])
    assert not any("stale_input" in decode_flags(f) for f in out["flags_fl"])
    with pytest.raises(ValueError, match="unknown signal"):
        stale_mask("speed")


hostile = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, -0.0, 1e-300, 5e-324, 1e300, -1e300]),
    st.floats(-100.0, 100.0),
)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(values=st.lists(st.tuples(*([hostile] * len(INPUT_COLUMNS))), min_size=1, max_size=30))
def test_never_nan_for_random_and_hostile_inputs(config, values):
    frame = pd.DataFrame(values, columns=list(INPUT_COLUMNS))
    out = tyrefric.Estimator(config).run(frame)
    numeric = out.drop(columns=["flags_fl", "flags_fr", "vehicle_flags"]).to_numpy()
    assert np.isfinite(numeric).all()


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(vx=st.floats(0.0, 60.0), radius=st.sampled_from([30.0, -30.0, 1e6]), noise=st.floats(0.0, 500.0),
       stale=st.integers(0, (1 << 14) - 1), gap=st.booleans())
def test_never_nan_around_real_samples(config, vx, radius, noise, stale, gap):
    frame, _, _ = cornering(config, max(vx, 1e-3), radius, 1.0, 1.0, n=20)
    frame["tie_rod_force_fl"] += noise * np.sin(np.arange(20))
    frame["stale_signals"] = stale
    if gap:
        frame.loc[10:, "t"] += 5.0
    est = tyrefric.Estimator(config)
    out = est.run(frame)
    assert np.isfinite(out.drop(columns=["flags_fl", "flags_fr", "vehicle_flags"]).to_numpy()).all()
    assert np.isfinite(list(est.step(frame.iloc[-1].to_dict()).values())).all()


def _bits(values: np.ndarray) -> np.ndarray:
    """The exact bit patterns (so -0.0 and 0.0, or two NaNs, are told apart)."""
    values = np.ascontiguousarray(values)
    return values.view(np.uint64 if values.dtype == np.float64 else np.uint32)


@pytest.fixture(scope="module")
def simulated_drive():
    from tyrefric import sim

    return sim.simulate("mu_split", duration_s=2.0, frames=False).sensors


def test_run_is_bit_identical_to_the_step_loop_on_a_simulated_drive(config, simulated_drive):
    # run() writes the state's fields into its blocks; step() goes through the column getters
    # into a dict: two independent paths from the same FrictionState.
    by_run = tyrefric.Estimator(config).run(simulated_drive)
    stepper = tyrefric.Estimator(config)
    inputs = [c for c in simulated_drive.columns if c in INPUT_COLUMNS or c in tyrefric.estimator.OPTIONAL_INPUT_COLUMNS]
    rows = [stepper.step(r) for r in simulated_drive[inputs].to_dict("records")]
    by_step = pd.DataFrame(rows)
    assert list(by_run.columns) == list(OUTPUT_COLUMNS)
    assert (by_run["flags_fl"].to_numpy() & int(Flag.measurement_accepted)).any()  # the drive is estimated
    for column in OUTPUT_COLUMNS:
        step_values = by_step[column].to_numpy(by_run[column].dtype)
        np.testing.assert_array_equal(_bits(by_run[column].to_numpy()), _bits(step_values), err_msg=column)


def test_run_fills_a_chosen_subset_with_the_same_values(config, simulated_drive):
    full = tyrefric.Estimator(config).run(simulated_drive)
    chosen = ["flags_fr", "mu_potential_fl", "t", "vehicle_flags", "mz_tyre_fr"]
    part = tyrefric.Estimator(config).run(simulated_drive, columns=chosen)
    assert list(part.columns) == [c for c in OUTPUT_COLUMNS if c in chosen]  # the table's order
    assert part.index.equals(simulated_drive.index)
    for column in chosen:
        assert part[column].dtype == full[column].dtype
        np.testing.assert_array_equal(_bits(part[column].to_numpy()), _bits(full[column].to_numpy()), err_msg=column)
    # No columns still steps the estimator: the next call continues from the same state.
    half = len(simulated_drive) // 2
    est = tyrefric.Estimator(config)
    assert est.run(simulated_drive.iloc[:half], columns=[]).shape == (half, 0)
    rest = est.run(simulated_drive.iloc[half:], columns=("mu_potential_fl",))
    np.testing.assert_array_equal(rest["mu_potential_fl"].to_numpy(), full["mu_potential_fl"].to_numpy()[half:])


def test_run_output_columns_are_contiguous(config, simulated_drive):
    # Each column is one contiguous row of the run's block (not a strided view of a row-major one).
    out = tyrefric.Estimator(config).run(simulated_drive)
    for column in OUTPUT_COLUMNS:
        assert out[column].to_numpy().flags["C_CONTIGUOUS"], column


def test_run_names_an_unknown_or_repeated_output_column(config):
    frame, _, _ = cornering(config, 12.0, 40.0, 0.7, 0.7, n=5)
    est = tyrefric.Estimator(config)
    with pytest.raises(ValueError, match=r"^unknown output column 'mu_potental_fl'; expected some of t, mu_potential_fl, "):
        est.run(frame, columns=["t", "mu_potental_fl"])
    with pytest.raises(ValueError, match=r"^output column 't' requested twice$"):
        est.run(frame, columns=["t", "fy_fl", "t"])
    with pytest.raises(TypeError, match=r"^columns: expected a sequence of output column names, got the string 't'$"):
        est.run(frame, columns="t")


@pytest.mark.parametrize("config_path", ["golf_mk5_variant.toml", "golf_mk5_variant_calibrated.toml"])
def test_wheel_inversion_is_the_estimators_own_per_sample_step(config_path):
    """tyrefric.estimator.wheel_inversion gives what Estimator.run reports per sample (mu_used,
    lambda, the Mz route, the sample's sigma), for both wheels (the right one mirrored), with the
    brush and with a calibrated table; and its sigma of Mz is docs/method.md 6's quadrature sum
    of the sensor noise and the model errors (trail, unmodelled moments, the piezo reset state)."""
    from tyrefric.estimator import wheel_inversion
    from tyrefric.sim.run import simulate

    path = tyrefric.config.default_config_path().with_name(config_path)
    cfg = tyrefric.load_config(path)
    results = tyrefric.Estimator(cfg).run(simulate("steady_low_mu", seed=3, frames=False).sensors)
    checked = 0
    for wheel, mirror in (("fl", 1.0), ("fr", -1.0)):
        fy, mz, fz, a = (results[f"{c}_{wheel}"].to_numpy() for c in ("fy", "mz_tyre", "fz", "half_contact_length"))
        inv = wheel_inversion(cfg, mirror * fy, mirror * mz, fz, a)
        np.testing.assert_allclose(inv["mu_used"], results[f"mu_used_{wheel}"], rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(inv["adhesion_fraction"], results[f"adhesion_fraction_{wheel}"], rtol=1e-9,
                                   atol=1e-12)
        np.testing.assert_allclose(inv["mu_potential_mz"], results[f"mu_potential_mz_{wheel}"], rtol=1e-9,
                                   atol=1e-12)
        np.testing.assert_allclose(inv["mu_potential_std"], results[f"mu_potential_sample_std_{wheel}"], rtol=1e-9,
                                   atol=1e-12)
        checked += int(inv["observable"].sum())
        d = cfg.to_dict()["estimator"]
        model, noise = d["model_error"], d["input_std"]
        expected_mz_std = np.sqrt(noise["aligning_moment"] ** 2 + (model["trail_relative"] * mz) ** 2 +
                                  model["aligning_moment"] ** 2 + model.get("reset_moment", 0.0) ** 2)
        np.testing.assert_allclose(inv["mz_std"], expected_mz_std, rtol=1e-12)
        np.testing.assert_allclose(inv["fy_std"], np.hypot(noise["lateral_force"], model["lateral_force_relative"] * fy),
                                   rtol=1e-12)
    assert checked > 500  # the comparison covers samples that carry a value, not only rejected ones
