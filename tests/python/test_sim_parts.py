"""Simulator parts against closed forms and hand calculations (no estimator needed)."""

from __future__ import annotations

import math
import pathlib

import numpy as np
import pytest

from tyrefric.sim import buses
from tyrefric.sim import sensors as sn
from tyrefric.sim.config import DEFAULT_SIM_CONFIG, load_sim_config
from tyrefric.sim.surface import Ring, Strip, SurfaceMap
from tyrefric.sim.truth_tyre import make_truth_tyre
from tyrefric.sim.vehicle import GRAVITY, CirclePath, SimulatedCar, simulate_vehicle


@pytest.fixture(scope="module")
def config():
    return load_sim_config()


def _write_modified(tmp_path: pathlib.Path, old: str, new: str) -> pathlib.Path:
    text = DEFAULT_SIM_CONFIG.read_text()
    assert old in text
    path = tmp_path / "sim.toml"
    path.write_text(text.replace(old, new))
    return path


def test_config_rejects_bad_values_naming_the_key(tmp_path):
    path = _write_modified(tmp_path, "drag_area_m2 = 0.70", "drag_area_m2 = -0.70")
    with pytest.raises(ValueError, match=r"resistance\.drag_area_m2 = -0\.7: expected >= 0"):
        load_sim_config(path)
    path = _write_modified(tmp_path, 'model = "magic_formula"', 'model = "pacejka89"')
    with pytest.raises(ValueError, match=r"truth_tyre\.model = 'pacejka89': expected one of"):
        load_sim_config(path)
    path = _write_modified(tmp_path, "[integration]", "[integration]\nstep = 0.1")
    with pytest.raises(ValueError, match=r"integration: unknown keys \['step'\]"):
        load_sim_config(path)


def test_surface_map_lanes_by_position():
    # Ring lane 40..45 m around the origin, a strip 0..2 m left of the x axis on top.
    surface = SurfaceMap(1.0, (Ring((0.0, 0.0), 40.0, 45.0, 0.4), Strip((0.0, 0.0), 0.0, 0.0, 2.0, 0.7)))
    mu = surface.mu_at([39.9, 40.0, 44.99, 45.0, 0.0, 0.0, 41.0], [-0.5, -0.5, -0.5, -0.5, 1.0, -1.0, 1.0])
    # (41, 1): radius 41.01 is in the ring, but the strip (y in [0, 2)) is the later patch and wins.
    np.testing.assert_array_equal(mu, [1.0, 0.4, 0.4, 1.0, 0.7, 1.0, 0.7])
    with pytest.raises(ValueError, match="r_inner < r_outer"):
        Ring((0, 0), 5.0, 4.0, 0.5)
    with pytest.raises(ValueError, match="mu = 0.0, expected 0 < mu <= 2"):
        SurfaceMap(0.0)


def test_coasting_deceleration_matches_rolling_resistance_and_drag(config):
    """Straight ahead (R = 1e6 m) the model's deceleration is (f_r m g + 1/2 rho cdA v^2) / m."""
    params = SimulatedCar.from_config(config.vehicle)
    tyre = make_truth_tyre(config, config.vehicle)
    v0 = 20.0
    rec = simulate_vehicle(params, config.resistance, config.driver, tyre, SurfaceMap.uniform(1.0),
                           CirclePath((0.0, 0.0), 1.0e6, 1), v0, 1.0, config.step_s, 0.2)
    res = config.resistance
    expected = (res.rolling_resistance_coefficient * params.mass * GRAVITY
                + 0.5 * res.air_density_kg_m3 * res.drag_area_m2 * v0 ** 2) / params.mass
    assert -rec["ax"][0] == pytest.approx(expected, rel=0.01)
    # 0.012 * 9.81 + 0.5 * 1.2 * 0.70 * 400 / 1590 = 0.1177 + 0.1057 = 0.223 m/s^2 (hand calculation)
    assert expected == pytest.approx(0.2234, abs=5e-4)


def test_steady_circle_kinematics_and_load_transfer(config):
    """On a steady circle: r = V/R, ay = V r; the wheel loads sum to m g and the front axle's
    left/right difference is 2 k_F m ay h / t_w (docs/method.md 2)."""
    params = SimulatedCar.from_config(config.vehicle)
    tyre = make_truth_tyre(config, config.vehicle)
    rec = simulate_vehicle(params, config.resistance, config.driver, tyre, SurfaceMap.uniform(1.0),
                           CirclePath((0.0, 0.0), 40.0, 1), 12.0, 0.5, config.step_s, 4.0)
    i = -1
    speed = math.hypot(rec["vx"][i], rec["vy"][i])
    assert rec["yaw_rate"][i] == pytest.approx(speed / 40.0, rel=0.01)
    assert rec["ay"][i] == pytest.approx(speed * rec["yaw_rate"][i], rel=0.02)
    assert rec["fz"][i].sum() == pytest.approx(params.mass * GRAVITY, rel=1e-9)
    diff = rec["fz"][i, 1] - rec["fz"][i, 0]
    expected = 2 * params.front_roll_share * params.mass * rec["ay"][i - 1] * params.cg_height / params.track
    assert diff == pytest.approx(expected, rel=0.02)
    assert np.hypot(rec["x"][i], rec["y"][i]) == pytest.approx(40.0, abs=0.1)


def test_charge_amplifier_reset_removes_baseline_and_restarts_drift():
    t = np.array([0.0, 1.0, 2.0, 3.0, 4.0])
    x = np.array([500.0, 500.0, 500.0, 600.0, 650.0])
    amp = sn.ChargeAmplifierReset(reset_times=[-1.0, 2.5], baseline=100.0, drift_rate=2.0, reset_duration=0.6)
    out = amp.apply(t, x, np.random.default_rng(0))
    # first reset ends at -0.4 s (before the record): 500 - 100 + 2 N/s * (t + 0.4);
    # second reset 2.5..3.1 s: 0 V at t = 3; after it, x - x(3.1) + 2 * (t - 3.1), x(3.1) = 605 (linear)
    np.testing.assert_allclose(out, [400.8, 402.8, 404.8, 0.0, 650.0 - 605.0 + 2.0 * 0.9])
    np.testing.assert_array_equal(amp.in_reset(t), [False, False, False, True, False])


def test_kl3132_quantisation_step_and_clipping():
    step = sn.adc_step(10.0, 16)
    assert step == pytest.approx(10.0 / 32768)
    chain = [sn.Clip(-10.0, 10.0 * (1 - 2.0 ** -15)), sn.Quantise(step)]
    x = np.array([0.00016, 12.0, -12.0, 1.0])
    for tr in chain:
        x = tr.apply(np.zeros(4), x, np.random.default_rng(0))
    np.testing.assert_allclose(x, [step, 32767 * step, -10.0, round(1.0 / step) * step])


def test_checksums_match_their_specifications():
    # The bus writer calls the supervisor's C++ checksum. CRC-8/SAE-J1850 check value
    # (catalogue of parametrised CRC algorithms): 0x4B over "123456789" (skip byte outside).
    assert buses.checksum("crc8_sae_j1850", b"123456789", 99) == 0x4B
    # The checksum's own byte is skipped wherever it sits: byte 0 here.
    assert buses.checksum("crc8_sae_j1850", b"\xAA123456789", 0) == 0x4B
    # XOR of 01 02 04 08 10 20 40 = 7F; byte 7 is not included.
    assert buses.checksum("xor8", bytes([0x01, 0x02, 0x04, 0x08, 0x10, 0x20, 0x40, 0xFF]), 7) == 0x7F
    with pytest.raises(ValueError, match="checksum_kind: expected none, xor8 or crc8_sae_j1850, got 'crc16'"):
        buses.checksum("crc16", b"\x00", 0)


def test_which_message_carries_which_checksum_comes_from_the_config():
    import tyrefric

    sums = buses.message_checksums(tyrefric.load_config().can_signals())
    # golf_mk5_variant.toml [can.signals.*]: checksum / checksum_kind.
    assert sums == {"SAS_SteeringWheel": ("SAS_Checksum", "xor8"), "ESC_Dynamics": ("DYN_Checksum", "xor8"),
                    "ESC_WheelSpeeds": ("WS_Checksum", "xor8"), "ArmAngle_ADC": ("ADC_Checksum", "crc8_sae_j1850")}


def test_fault_transforms_compose_with_the_normal_chain():
    t = np.arange(0.0, 1.0, 0.1)
    x = np.arange(10.0)
    rng = np.random.default_rng(0)
    chain = [sn.Bias(1.0), sn.OffsetStep(0.5, 100.0), sn.Freeze(0.25, 0.45), sn.NaNBurst(0.85, 0.95)]
    for tr in chain:
        x = tr.apply(t, x, rng)
    expected = np.arange(10.0) + 1.0
    expected[5:] += 100.0
    expected[3:5] = expected[3]  # frozen at the value of t = 0.3 (first sample >= 0.25)
    expected[9] = np.nan
    np.testing.assert_array_equal(x, expected)
    np.testing.assert_allclose(sn.Ramp(0.5, 2.0).apply(t, np.zeros(10), rng), 2.0 * np.clip(t - 0.5, 0, None))
