"""The reference car's own bus (opendbc vw_pq.dbc) through the bundled vw_pq.toml, and the
checksums real VW buses carry, each against frames built with cantools and the checksum
semantics of opendbc (written out here independently of the C++: a table-driven CRC as
opendbc's can/common.cc builds it, and the XOR of its ``xor_checksum``).

The replay test encodes a cornering drive with cantools into a candump log (VW PQ frames
for steering angle, yaw rate, lateral acceleration and wheel speeds; the instrumented
optical and CANopen tie-rod buses as in test_replay.py) and runs ``tyrefric replay`` over it
with the bundled vw_pq config: the result must equal ``Estimator.run`` on the inputs as
cantools decodes them back, converted to SI by hand.
"""

from __future__ import annotations

import math
import pathlib
import subprocess
import sys

import cantools
import numpy as np
import pandas as pd
import pytest

import tyrefric
from test_replay import DT_NS, KMH, SETTLED, T0_NS, crc8_sae_j1850, sensor_frame
from tyrefric import can as tcan
from tyrefric.can import DBC_DIR

DATA = pathlib.Path(__file__).resolve().parents[1] / "data" / "dbc"
CONFIG = pathlib.Path(tyrefric.__file__).resolve().parent / "data" / "vw_pq.toml"
G = 9.80665
ROLLING_RADIUS = 0.305  # [tyre] dynamic_rolling_radius_m, the wheel-speed gain of vw_pq.toml


def _lut(poly: int):
    table = []
    for i in range(256):
        crc = i
        for _ in range(8):
            crc = ((crc << 1) ^ poly) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
        table.append(crc)
    return table


LUT_8H2F, LUT_J1850 = _lut(0x2F), _lut(0x1D)


def opendbc_xor(payload: bytes, checksum_byte: int) -> int:
    """opendbc ``xor_checksum``: XOR of every byte but the checksum's (VW PQ)."""
    x = 0
    for i, b in enumerate(payload):
        if i != checksum_byte:
            x ^= b
    return x


def opendbc_mqb(payload: bytes, data_ids) -> int:
    """opendbc ``volkswagen_mqb_checksum`` = AUTOSAR E2E profile 2: CRC-8H2F over bytes
    1.., then the Data ID of the counter (low nibble of byte 1), final XOR 0xFF."""
    crc = 0xFF
    for b in payload[1:]:
        crc = LUT_8H2F[crc ^ b]
    crc = LUT_8H2F[crc ^ data_ids[payload[1] & 0x0F]]
    return crc ^ 0xFF


def e2e_p1(payload: bytes, data_id: int, mode: str) -> int:
    """AUTOSAR E2E profile 1 (CRC byte 0, counter low nibble of byte 1): CRC-8 SAE J1850
    register from 0x00 over the Data ID bytes the mode selects, then bytes 1..; no final XOR."""
    counter = payload[1] & 0x0F
    lo, hi = data_id & 0xFF, data_id >> 8
    prefix = {"both": [lo, hi], "low": [lo], "alternating": [lo if counter % 2 == 0 else hi], "nibble": [lo, 0]}[mode]
    crc = 0x00
    for b in prefix + list(payload[1:]):
        crc = LUT_J1850[crc ^ b]
    return crc


# opendbc's volkswagen_mqb_crc_constants for ESP_21 (0xFD): one Data ID per counter value.
ESP_21_DATA_IDS = [0xB4, 0xEF, 0xF8, 0x49, 0x1E, 0xE5, 0xC2, 0xC0, 0x97, 0x19, 0x3C, 0xC9, 0xF1, 0x98, 0xD6, 0x61]


def test_crc_check_values() -> None:
    digits = b"123456789"
    crc = 0xFF
    for b in digits:
        crc = LUT_8H2F[crc ^ b]
    assert crc ^ 0xFF == 0xDF  # AUTOSAR CRC8H2F check value
    assert crc8_sae_j1850(digits) == 0x4B


def test_vw_pq_xor_on_frames_built_with_cantools() -> None:
    db = cantools.database.load_file(str(DATA / "vw_pq.dbc"), strict=False)
    rng = np.random.default_rng(1)
    for name, checksum in (("Bremse_5", "CHECKSUM"), ("Lenkwinkel_1", "LW1_CRC")):
        message = db.get_message_by_name(name)
        byte = message.get_signal_by_name(checksum).start // 8
        for _ in range(50):
            values = {s.name: 0 for s in message.signals}
            for s in message.signals:
                if s.name != checksum and s.length <= 8:
                    values[s.name] = int(rng.integers(0, 2 ** s.length))
            payload = message.encode(values, scaling=False, strict=False)
            assert tcan.expected_checksum("xor8", payload, byte) == opendbc_xor(payload, byte)


def test_autosar_e2e_profile_2_on_mqb_frames_built_with_cantools() -> None:
    db = cantools.database.load_file(str(DATA / "vw_mqb.dbc"), strict=False)
    message = db.get_message_by_name("ESP_21")
    rng = np.random.default_rng(2)
    for counter in range(16):
        values = {s.name: 0 for s in message.signals}
        values["COUNTER"] = counter
        values["ESP_v_Signal"] = int(rng.integers(0, 2 ** 16))
        payload = bytearray(message.encode(values, scaling=False, strict=False))
        want = opendbc_mqb(bytes(payload), ESP_21_DATA_IDS)
        got = tcan.expected_checksum("autosar_e2e_p2", bytes(payload), 0, counter, data_id_list=ESP_21_DATA_IDS)
        assert got == want, counter
        payload[0] = got  # a frame as the car sends it decodes to the same CHECKSUM with cantools
        assert message.decode(bytes(payload), decode_choices=False)["CHECKSUM"] == want


@pytest.mark.parametrize("mode", ["both", "low", "alternating", "nibble"])
def test_autosar_e2e_profile_1(mode: str) -> None:
    rng = np.random.default_rng(3)
    for counter in range(15):
        payload = bytes([0, counter]) + bytes(rng.integers(0, 256, 6, dtype=np.uint8))
        assert tcan.expected_checksum("autosar_e2e_p1", payload, 0, counter, data_id=0x1234, data_id_mode=mode) == \
            e2e_p1(payload, 0x1234, mode)


def test_bundled_vw_pq_dbc_is_the_reference_file() -> None:
    assert (DBC_DIR / "vw_pq.dbc").read_bytes() == (DATA / "vw_pq.dbc").read_bytes()


# ---------------------------------------------------------------------------------------
# Replay through the bundled vw_pq config.

def _vw_frames(db, row, k):
    """Lenkwinkel_1, Bremse_5, Bremse_2 (ay, mux 0) and Bremse_3 payloads for one row."""
    counter = k & 0xF
    swa_deg = math.degrees(row.steering_wheel_angle)
    lw = db.get_message_by_name("Lenkwinkel_1")
    lw_values = {s.name: 0 for s in lw.signals}
    lw_values.update(LW1_LRW=abs(swa_deg), LW1_LRW_Sign=int(swa_deg < 0), LW1_Zaehler=counter)
    lw_bytes = bytearray(lw.encode(lw_values, strict=False))
    lw_bytes[7] = opendbc_xor(bytes(lw_bytes), 7)
    yaw_deg = math.degrees(row.yaw_rate)
    br5 = db.get_message_by_name("Bremse_5")
    br5_values = {s.name: 0 for s in br5.signals}
    br5_values.update(BR5_Giergeschw=abs(yaw_deg), BR5_Vorzeichen=int(yaw_deg < 0), COUNTER=counter)
    br5_bytes = bytearray(br5.encode(br5_values, strict=False))
    br5_bytes[7] = opendbc_xor(bytes(br5_bytes), 7)
    br2 = db.get_message_by_name("Bremse_2")
    br2_values = {s.name: 0 for s in br2.signals if s.multiplexer_ids is None or 0 in s.multiplexer_ids}
    br2_values.update(Querbeschl__TimerTic=0, Querbeschleunigung=row.ay / G)
    br2_bytes = br2.encode(br2_values, strict=False)
    br3 = db.get_message_by_name("Bremse_3")
    br3_values = {s.name: 0 for s in br3.signals}
    for w, name in (("fl", "VL"), ("fr", "VR"), ("rl", "HL"), ("rr", "HR")):
        br3_values[f"Radgeschw__{name}_4_1"] = getattr(row, f"wheel_speed_{w}") * ROLLING_RADIUS / KMH
    br3_bytes = br3.encode(br3_values, strict=False)
    return {0x0C2: bytes(lw_bytes), 0x4A8: bytes(br5_bytes), 0x5A0: br2_bytes, 0x4A0: br3_bytes}


@pytest.fixture(scope="module")
def vw_log(tmp_path_factory):
    config = tyrefric.load_config(CONFIG)
    d = config.to_dict()
    vw = cantools.database.load_file(str(DATA / "vw_pq.dbc"), strict=False)
    opt, co, adc = (cantools.database.load_file(str(DBC_DIR / f"{n}.dbc"))
                    for n in ("correvit_s350", "bk5150_canopen", "arm_angle_adc"))
    n_per_v = d["sensors"]["tie_rod"]["amplifier_scale_pc_per_v"] / d["sensors"]["tie_rod"]["load_washer_sensitivity_pc_per_n"]
    v_per_rad = d["sensors"]["arm_angle"]["differential_sensitivity_v_per_deg"] * 180 / math.pi
    rad_per_v = 0.2181661565
    df = sensor_frame(config, n=400)
    # Steer both ways so the sign bits are exercised.
    df["steering_wheel_angle"] = df["steering_wheel_angle"] * np.where(np.arange(len(df)) % 200 < 100, 1.0, -1.0)
    lines, decoded = [], []

    def add(t_ns, iface, frame_id, data):
        lines.append(f"({t_ns // 1_000_000_000}.{(t_ns % 1_000_000_000) // 1000:06d}) {iface} "
                     f"{frame_id:03X}#{bytes(data).hex().upper()}")

    for k, row in enumerate(df.itertuples(index=False)):
        t_ns = T0_NS + k * DT_NS
        if k % 20 == 0:
            add(t_ns, "can2", 0x701, b"\x05")
        add(t_ns, "can2", 0x181, b"\x03")
        frames = _vw_frames(vw, row, k)
        for frame_id, data in frames.items():
            add(t_ns, "can0", frame_id, data)
        vel = opt.encode_message("S350_Velocity", {"Vel_X": row.vx_sensor / KMH, "Vel_Y": row.vy_sensor / KMH,
                                                   "Vel": math.hypot(row.vx_sensor, row.vy_sensor) / KMH, "Angle": 0})
        pdo = co.encode_message("TxPDO2_Node1", {"AI1_TieRod_FL": row.tie_rod_force_fl / n_per_v,
                                                 "AI2_TieRod_FR": row.tie_rod_force_fr / n_per_v, "AI3": 0, "AI4": 0})
        arm = bytearray(adc.encode_message("ArmAngle_ADC", {
            "ArmAngle_Udiff_FL": row.arm_angle_fl * v_per_rad, "ArmAngle_Udiff_FR": row.arm_angle_fr * v_per_rad,
            "ADC_Counter": k & 0xFF, "ADC_Status": 0, "ADC_Checksum": 0}))
        arm[7] = crc8_sae_j1850(bytes(arm[:7]))
        add(t_ns, "can1", 0x7E0, vel)
        add(t_ns, "can2", 0x080, b"")
        add(t_ns, "can2", 0x281, pdo)
        add(t_ns, "can2", 0x310, bytes(arm))
        # What the frames carry, decoded by cantools and put into SI by hand (sign bit 1 = negative).
        lw = vw.decode_message(0x0C2, frames[0x0C2], decode_choices=False)
        br5 = vw.decode_message(0x4A8, frames[0x4A8], decode_choices=False)
        br2 = vw.decode_message(0x5A0, frames[0x5A0], decode_choices=False)
        br3 = vw.decode_message(0x4A0, frames[0x4A0], decode_choices=False)
        v, f, m = opt.decode_message(0x7E0, vel), co.decode_message(0x281, pdo), adc.decode_message(0x310, bytes(arm))
        wheel = {w: br3[f"Radgeschw__{n}_4_1"] * KMH / ROLLING_RADIUS for w, n in (("fl", "VL"), ("fr", "VR"), ("rl", "HL"), ("rr", "HR"))}
        decoded.append({
            "t": row.t,
            "steering_wheel_angle": math.radians(lw["LW1_LRW"]) * (-1 if lw["LW1_LRW_Sign"] else 1),
            "ay": br2["Querbeschleunigung"] * G,
            "yaw_rate": math.radians(br5["BR5_Giergeschw"]) * (-1 if br5["BR5_Vorzeichen"] else 1),
            "vx_sensor": v["Vel_X"] * KMH, "vy_sensor": v["Vel_Y"] * KMH,
            "tie_rod_force_fl": f["AI1_TieRod_FL"] * n_per_v, "tie_rod_force_fr": f["AI2_TieRod_FR"] * n_per_v,
            "arm_angle_fl": m["ArmAngle_Udiff_FL"] * rad_per_v, "arm_angle_fr": m["ArmAngle_Udiff_FR"] * rad_per_v,
            **{f"wheel_speed_{w}": s for w, s in wheel.items()},
        })
    path = tmp_path_factory.mktemp("vw_pq") / "drive.log"
    path.write_text("\n".join(lines) + "\n")
    return config, df, pd.DataFrame(decoded), path


def test_replay_from_vw_pq_frames_equals_estimator_run(vw_log, tmp_path) -> None:
    config, df, quantised, path = vw_log
    # The thesis' load split keeps each row's Fy (and so Mz, mu) free of the estimator's history:
    # the replay's first rows, before every signal has arrived, cannot then leak into the rows
    # compared (the slip-angle split uses the wheel's own fused mu once it is valid).
    from tyrefric.config import read_document, to_toml

    document = read_document(CONFIG)
    document["estimator"]["lateral_force_split"] = "load"
    stateless = tmp_path / "vw_pq_load_split.toml"
    stateless.write_text(to_toml(document), encoding="utf-8")
    out = tyrefric.replay(path, stateless)
    assert len(out) == len(df)
    stats = out.attrs["stats"]
    assert stats["checksum_failures"] == 0 and stats["counter_gaps"] == 0 and stats["decode_errors"] == 0
    assert (out["stale_signals"].iloc[SETTLED:] == 0).all()
    ref = tyrefric.Estimator(tyrefric.load_config(stateless)).run(quantised.iloc[SETTLED:].reset_index(drop=True))
    got = out.iloc[SETTLED:].reset_index(drop=True)
    for column in ("steering_angle", "fy_fl", "fy_fr", "fz_fl", "fz_fr", "mz_tyre_fl", "mz_tyre_fr",
                   "mu_potential_mz_fl", "mu_potential_mz_fr", "vx", "vy"):
        np.testing.assert_allclose(got[column].to_numpy()[1:], ref[column].to_numpy()[1:], rtol=1e-7, atol=1e-9,
                                   err_msg=column)
    # Both steering directions came through the sign bit.
    assert (got["steering_angle"] > 0).any() and (got["steering_angle"] < 0).any()


def test_cli_replay_with_the_vw_pq_config(vw_log, tmp_path) -> None:
    _, df, _, path = vw_log
    out = tmp_path / "out.csv"
    run = subprocess.run([sys.executable, "-m", "tyrefric", "replay", str(path), "--config", str(CONFIG),
                          "--output", str(out)], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    table = pd.read_csv(out)
    assert len(table) == len(df)
