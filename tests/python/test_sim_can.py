"""The simulated buses: frames decode (C++ decoder and cantools) to the values the sensor layer carries."""

from __future__ import annotations

import numpy as np
import pytest

from tyrefric import can
from tyrefric.sim import buses
from tyrefric.sim.config import load_sim_config
from tyrefric.sim.run import build_channels, bus_plans


@pytest.fixture(scope="module")
def encoded(tmp_path_factory):
    config = load_sim_config()
    channels = build_channels(config, (0.0, 0.0))
    t = np.arange(0.0, 0.6001, 0.001)
    wave = np.sin(2 * np.pi * 1.3 * t)
    truth = {
        "t": t, "steering_wheel_angle": 0.8 * wave, "steering_wheel_speed": 0.8 * 2 * np.pi * 1.3 * np.cos(2 * np.pi * 1.3 * t),
        "ay": 5.0 * wave, "ax": -0.3 + 0 * t, "yaw_rate": 0.4 * wave,
        "vx_sensor": 15.0 + wave, "vy_sensor": 0.3 * wave, "optical_speed": 15.0 + wave, "optical_angle": 0.02 * wave,
        "tie_rod_force_fl": 1500.0 * wave, "tie_rod_force_fr": -800.0 * wave,
        "arm_angle_fl": 0.2 * wave, "arm_angle_fr": -0.2 * wave,
        "amplifier_operate": np.where((t >= 0.2) & (t < 0.4), 0.0, 1.0),
        **{f"wheel_speed_{w}": 50.0 + wave for w in ("fl", "fr", "rl", "rr")},
    }
    rng = np.random.default_rng(7)
    frames = {}
    for plan in bus_plans(config):
        frames[plan.name] = (plan.interface, buses.build_bus(plan, channels, t, truth, 0.6, rng))
    path = tmp_path_factory.mktemp("can") / "can.log"
    buses.write_candump(path, frames)
    return config, channels, frames, path


SIGNALS = {  # column -> (bus, DBC signal)
    "steering_wheel_angle": ("vehicle", "SteeringWheelAngle"), "ay": ("vehicle", "LateralAcceleration"),
    "yaw_rate": ("vehicle", "YawRate"), "wheel_speed_rl": ("vehicle", "WheelSpeed_RL"),
    "vx_sensor": ("optical", "Vel_X"), "vy_sensor": ("optical", "Vel_Y"),
    "tie_rod_force_fl": ("tie_rod", "AI1_TieRod_FL"), "tie_rod_force_fr": ("tie_rod", "AI2_TieRod_FR"),
    "arm_angle_fl": ("arm_angle", "ArmAngle_Udiff_FL"), "arm_angle_fr": ("arm_angle", "ArmAngle_Udiff_FR"),
}


@pytest.mark.parametrize("column", sorted(SIGNALS))
def test_cpp_decoder_reads_the_carried_values_at_the_same_nanoseconds(encoded, column):
    config, channels, frames, path = encoded
    bus, signal = SIGNALS[column]
    interface = config.buses[bus].interface
    table = can.read_candump(path, {interface: can.bundled_dbc(config.buses[bus].dbc)})
    rows = table[table[signal].notna()]
    stream = next(s for s in frames[bus][1] if column in s.values)
    np.testing.assert_array_equal(rows["t_ns"].to_numpy() - buses.LOG_EPOCH_NS, stream.times_ns)
    unit = _unit(config, bus, signal)
    decoded_si = channels[column].from_raw(buses._FROM_UNIT[unit](rows[signal].to_numpy()))
    np.testing.assert_allclose(decoded_si, stream.values[column], rtol=1e-12, atol=1e-12)


def _unit(config, bus, signal):
    import cantools

    db = cantools.database.load_file(str(can.bundled_dbc(config.buses[bus].dbc)))
    for m in db.messages:
        for s in m.signals:
            if s.name == signal:
                return s.unit or ""
    raise KeyError(signal)


def test_counters_and_checksums_as_the_dbc_comments_specify(encoded):
    import cantools

    config, _, frames, _ = encoded
    db = cantools.database.load_file(str(can.bundled_dbc(config.buses["vehicle"].dbc)))
    for stream in frames["vehicle"][1]:
        msg = db.get_message_by_frame_id(stream.can_id)
        counter = next(s.name for s in msg.signals if s.name.endswith("_Counter"))
        for i, payload in enumerate(stream.payloads[:40]):
            assert payload[7] == np.bitwise_xor.reduce(np.frombuffer(payload[:7], dtype=np.uint8))
            assert msg.decode(payload)[counter] == i % 16
    adc = next(s for s in frames["arm_angle"][1] if "arm_angle_fl" in s.values)
    for payload in adc.payloads[:40]:
        assert payload[7] == buses.checksum("crc8_sae_j1850", payload, 7)


def test_canopen_bus_starts_with_nmt_and_sends_one_pdo_per_sync(encoded):
    _, _, frames, path = encoded
    lines = path.read_text().splitlines()
    can2 = [line for line in lines if " can2 " in line]
    assert can2[0].endswith("can2 000#0101")  # NMT: start remote node 1
    syncs = sum(1 for line in can2 if " 080#" in line)
    pdos = sum(1 for line in can2 if " 281#" in line)
    assert syncs == pdos == 300  # 0.6 s at 2 ms
    # every timestamp is on a whole microsecond and lines are in time order
    stamps = [int(line[1:11]) * 10**9 + int(line[12:18]) * 1000 for line in lines]
    assert stamps == sorted(stamps)


def test_amplifier_operate_bit_reports_the_reset_window(encoded):
    config, _, frames, path = encoded
    table = can.read_candump(path, {"can2": can.bundled_dbc("bk5150_canopen")})
    rows = table[table["message"] == "TxPDO1_Node1"] if "message" in table else table
    rows = rows[rows["DI1_AmplifierOperate_FL"].notna()]
    t = (rows["t_ns"].to_numpy() - buses.LOG_EPOCH_NS) / 1e9 - config.buses["tie_rod"].latency_s
    bit = rows["DI1_AmplifierOperate_FL"].to_numpy()
    np.testing.assert_array_equal(bit, np.where((t >= 0.2) & (t < 0.4), 0.0, 1.0))
    assert (bit == 0).sum() == 10  # 0.2 s at the 20 ms PDO period
