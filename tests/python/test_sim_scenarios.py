"""The four thesis drives, headless at reduced duration, against the magnitudes of docs/method.md 9."""

from __future__ import annotations

import pathlib

import numpy as np
import pytest

from tyrefric import accuracy
from tyrefric.sim.run import SENSOR_COLUMNS, simulate

SEDAN = pathlib.Path(__file__).resolve().parents[1] / "data" / "tyres" / "Sedan_Pac02Tire.tir"

DURATIONS = {"steady_high_mu": 3.0, "steady_low_mu": 3.0, "mu_split": 3.0, "ramp_high_to_low": 8.5}


@pytest.fixture(scope="module")
def drives():
    return {name: simulate(name, duration_s=d) for name, d in DURATIONS.items()}


def _window(df, t0, t1):
    return df[(df["t"] >= t0) & (df["t"] <= t1)]


def test_sensor_frame_has_the_method_columns_on_a_uniform_grid(drives):
    for result in drives.values():
        df = result.sensors
        assert tuple(df.columns) == SENSOR_COLUMNS
        assert np.isfinite(df.to_numpy()).all()
        dt = np.diff(df["t"].to_numpy())
        np.testing.assert_allclose(dt, 1.0 / result.config.output_rate_hz, rtol=1e-9)


def test_steady_high_mu_magnitudes(drives):
    """docs/method.md 9, high-mu run: Fz 3-6 kN, Fy 1-4 kN, M_tot up to ~150 N m, mu_used ~0.6 at the
    start, mu_pot ~1.0. Bounds allow the model's wider load transfer (k_F = 0.6, h = 0.58 m from the
    config give 2.5 / 6.6 kN at 0.6 g) and +-20 % on the torque."""
    truth = _window(drives["steady_high_mu"].truth, 0.0, 1.0)
    for w in ("fl", "fr"):
        assert truth[f"fz_{w}"].between(2000.0, 7000.0).all()
        assert truth[f"fy_{w}"].abs().between(1000.0, 4000.0).all()
        assert truth[f"mu_{w}"].between(0.85, 1.1).all()
    # The thesis' M_tot = M_caster + M_pneu (docs/method.md 3) leaves out the wheel load's moment.
    m_tot = max((truth[f"total_moment_{w}"] - truth[f"vertical_moment_{w}"]).abs().max() for w in ("fl", "fr"))
    assert 120.0 <= m_tot <= 180.0
    used = 0.5 * (truth["mu_used_fl"] + truth["mu_used_fr"])
    assert used.mean() == pytest.approx(0.6, abs=0.08)
    # clockwise: yaw rate < 0, the left wheel is the outer, loaded one
    assert (truth["yaw_rate"] < 0).all() and (truth["fz_fl"] > truth["fz_fr"]).all()
    # 55 km/h at the start, decaying (coasting)
    speed = drives["steady_high_mu"].truth["speed"].to_numpy()
    assert speed[0] * 3.6 == pytest.approx(55.0, abs=1.0) and speed[-1] < speed[0] - 1.0


def test_steady_low_mu_magnitudes(drives):
    """Wet concrete, 40 km/h counter-clockwise: mu_used ~0.4 at the start and falling, mu ~0.4."""
    truth = drives["steady_low_mu"].truth
    used = 0.5 * (truth["mu_used_fl"] + truth["mu_used_fr"])
    assert used.iloc[:50].mean() == pytest.approx(0.37, abs=0.05)
    assert used.iloc[-50:].mean() < used.iloc[:50].mean() - 0.02
    for w in ("fl", "fr"):
        assert truth[f"mu_{w}"].between(0.35, 0.45).all()
    assert (truth["yaw_rate"] > 0).all() and (truth["fz_fr"] > truth["fz_fl"]).all()


def test_mu_split_puts_left_wheels_on_asphalt_and_right_on_concrete(drives):
    truth = drives["mu_split"].truth
    for w in ("fl", "rl"):
        assert (truth[f"surface_mu_{w}"] == 1.0).all()
    for w in ("fr", "rr"):
        assert (truth[f"surface_mu_{w}"] == 0.4).all()
    # the right front works much nearer its limit (thesis: fully sliding at first)
    assert (truth["utilisation_fr"] > truth["utilisation_fl"] + 0.3).all()


def test_ramp_enters_low_mu_left_then_right_at_the_thesis_times(drives):
    """Thesis 7.3: steering ramp from 5 s; left front on low mu at about 6.0 s, right at about 7.5 s."""
    truth = drives["ramp_high_to_low"].truth
    t = truth["t"].to_numpy()
    enter = {w: t[np.argmax(truth[f"surface_mu_{w}"].to_numpy() < 0.5)] for w in ("fl", "fr")}
    assert enter["fl"] == pytest.approx(6.0, abs=0.35)
    assert enter["fr"] == pytest.approx(7.5, abs=0.35)
    before = _window(truth, 3.0, 5.0)
    after = _window(truth, 8.0, 8.5)
    assert (before["surface_mu_fl"] == 1.0).all() and (after["surface_mu_fl"] == 0.4).all()
    used_after = 0.5 * (after["mu_used_fl"] + after["mu_used_fr"])
    assert used_after.mean() == pytest.approx(0.4, abs=0.07)


def test_truth_at_a_lane_edge_is_one_surface_not_a_mixture():
    """The scorecard's output grid (200 Hz) does not fall on its integration steps (2 ms,
    accuracy.STEP_S): a sample between the
    two steps that straddle a lane edge must carry one surface's state, held like the surface mu,
    not an interpolation of the two (which no tyre had). So mu / surface_mu (the tyre's own load
    dependence) is continuous through every change and u = |Fy| / (mu Fz) holds at every sample."""
    for drive in ("change_high_to_low", "change_low_to_high"):
        truth = simulate(drive, accuracy.sim_config_for(SEDAN), duration_s=4.0).truth
        for w in ("fl", "fr", "rl", "rr"):
            surface = truth[f"surface_mu_{w}"].to_numpy()
            assert np.abs(np.diff(surface)).max() >= 0.5, (drive, w)  # the change is in the record
            ratio = truth[f"mu_{w}"].to_numpy() / surface
            assert np.abs(np.diff(ratio)).max() < 0.01, (drive, w)
            u = truth[f"fy_{w}"].abs() / (truth[f"mu_{w}"] * truth[f"fz_{w}"])
            # 1e-4: linear interpolation of a ratio between 2 ms steps (a straddling sample was 0.6 off)
            np.testing.assert_allclose(truth[f"utilisation_{w}"], u, rtol=1e-4, err_msg=f"{drive} {w}")


def test_seeded_and_reproducible(tmp_path):
    a = simulate("steady_low_mu", duration_s=0.5)
    b = simulate("steady_low_mu", duration_s=0.5)
    c = simulate("steady_low_mu", duration_s=0.5, seed=99)
    assert a.sensors.equals(b.sensors)
    assert a.write_candump(tmp_path / "a.log").read_bytes() == b.write_candump(tmp_path / "b.log").read_bytes()
    assert not a.sensors["ay"].equals(c.sensors["ay"])
    assert a.truth.equals(c.truth)  # the noise changes, the drive does not


def test_sensor_values_follow_the_truth_within_their_documented_imperfections(drives):
    result = drives["steady_high_mu"]
    s, truth, cfg = result.sensors, result.truth, result.config.sensors
    t = s["t"].to_numpy()
    # ay: latency 10 ms + hold <= 10 ms, noise 0.05 m/s^2 (config); the signal changes slowly
    ay_true = np.interp(t - 0.015, truth["t"], truth["ay"])
    assert np.std(s["ay"] - ay_true) < 2 * cfg["ay"]["noise_std_m_s2"] + 0.02
    # tie rod: relative to the true force at the reset state (piezo chain), noise 15 N, drift since
    # the end of the reset at -0.8 s plus a random walk (config)
    tr = cfg["tie_rod"]
    err = (s["tie_rod_force_fl"] - np.interp(t - 0.001, truth["t"], truth["tie_rod_force_fl"])
           + result.tie_rod_reset_force[0])
    since = t + 1.0 - tr["reset_duration_s"]
    drift = tr["drift_n_per_s"] * since
    bound = 5 * tr["noise_std_n"] + 4 * tr["drift_random_walk_n_per_sqrt_s"] * np.sqrt(since[-1]) + 5.0
    assert np.abs(err - drift).max() < bound
