"""candump logs and python-can interop through the C++ reader/decoder.

Expected values come from cantools (encode/decode of the same DBC) and from can-utils'
own log2asc reading the same file.
"""

from __future__ import annotations

import gzip
import shutil
import subprocess

import can as pycan
import cantools
import numpy as np
import pytest

from tyrefric import can as tcan


def _esc_frames(n: int, seed: int = 3):
    db = cantools.database.load_file(str(tcan.bundled_dbc("vehicle_esc")))
    msg = db.get_message_by_name("ESC_Dynamics")
    rng = np.random.default_rng(seed)
    rows = []
    for i in range(n):
        values = {
            "LateralAcceleration": round(float(rng.uniform(-9, 9)), 3),
            "YawRate": round(float(rng.uniform(-50, 50)), 2),
            "LongitudinalAcceleration": round(float(rng.uniform(-5, 5)), 3),
            "DYN_Counter": i % 16,
            "DYN_Status": 0,
            "DYN_Checksum": 0,
        }
        rows.append((1_700_000_000_000_000 + i * 10_000, values, msg.encode(values)))
    return msg, rows


def _candump_line(t_us: int, iface: str, can_id: int, data: bytes) -> str:
    return f"({t_us // 1_000_000:010d}.{t_us % 1_000_000:06d}) {iface} {can_id:03X}#{data.hex().upper()}\n"


def test_read_candump_decodes_cantools_encoded_frames(tmp_path) -> None:
    msg, rows = _esc_frames(200)
    path = tmp_path / "esc.log"
    with open(path, "w") as f:
        for k, (t_us, _, data) in enumerate(rows):
            f.write(_candump_line(t_us, "can0", msg.frame_id, data))
            if k == 10:
                f.write("(1700000000.000110) can0 101#00\n")  # too short for ESC_Dynamics: counted
                f.write("(1700000000.000110) can0 7A1#0011\n")  # unknown id: counted
                f.write("(not a line\n")
    df = tcan.read_candump(path, "vehicle_esc")
    assert len(df) == 200
    assert list(df["message"].unique()) == ["ESC_Dynamics"]
    np.testing.assert_array_equal(df["t_ns"].to_numpy(), [t * 1000 for t, _, _ in rows])
    np.testing.assert_allclose(df["YawRate"], [v["YawRate"] for _, v, _ in rows], atol=1e-9)
    np.testing.assert_allclose(df["LateralAcceleration"], [v["LateralAcceleration"] for _, v, _ in rows], atol=1e-9)
    assert df["WheelSpeed_FL"].isna().all()
    stats = df.attrs["stats"]
    assert stats["too_short"] == 1
    assert stats["unknown_id"] == 1
    assert stats["bad_lines"] == 1
    assert stats["errors"] == [(14, "bad time stamp")]


def test_read_candump_equals_cantools_and_the_python_table(tmp_path) -> None:
    """The DataFrame whose columns C++ writes equals, exactly, the table the Python decode()
    path builds from the frame arrays, and every value is cantools' decode of the frame;
    lines of the fixed candump -l layout and the others (padded names, FD, remote, separators,
    a 29-bit id, CRLF) alike."""
    db = cantools.database.load_file(str(tcan.bundled_dbc("vehicle_esc")))
    rng = np.random.default_rng(11)
    lines = []
    known = []  # (id, payload) of every frame the DBC knows, in file order
    for k in range(3000):
        t_us = 1_700_000_000_000_000 + 997 * k
        can_id = int(rng.choice([0x086, 0x101, 0x102, 0x7A1]))
        data = bytes(rng.integers(0, 256, 8, dtype=np.uint8))
        iface = ["can0", "can1", " can0"][k % 3]
        line = _candump_line(t_us, iface, can_id, data)
        if k % 50 == 7:
            line = line[:-1] + " R\n"  # direction trailer (candump -x)
        if k % 50 == 9:
            line = line[:-1] + "\r\n"
        if k % 50 == 11:
            line = f"({t_us // 1_000_000:010d}.{t_us % 1_000_000:06d}) can1 {can_id:03X}#" + ".".join(
                f"{b:02x}" for b in data) + "\n"
        lines.append(line)
        if can_id != 0x7A1:
            known.append((can_id, data))
        if k % 100 == 0:
            lines.append(f"({t_us // 1_000_000:010d}.{t_us % 1_000_000:06d}) can0 18FEF100##1{'00' * 12}\n")
            lines.append(f"({t_us // 1_000_000:010d}.{t_us % 1_000_000:06d}) can0 086#R8\n")
    path = tmp_path / "mixed.log"
    path.write_text("".join(lines))
    df = tcan.read_candump(path, "vehicle_esc")
    frames = tcan._can.read_candump_frames(str(path))
    interfaces = list(frames["stats"]["interfaces"])
    kept = {k: np.asarray(frames[k]) for k in ("t_ns", "bus", "id", "extended", "length", "data", "kind")}
    reference = tcan.decode(kept, "vehicle_esc", bus_names=interfaces)
    reference = reference[reference["message"].notna()].reset_index(drop=True)
    import pandas as pd

    pd.testing.assert_frame_equal(df, reference, check_exact=True)
    assert len(known) == len(df)
    names = {m.frame_id: [s.name for s in m.signals] for m in db.messages}
    for k, (can_id, data) in enumerate(known):
        decoded = db.decode_message(can_id, data, decode_choices=False)
        assert [df[name].iloc[k] for name in names[can_id]] == [decoded[name] for name in names[can_id]]


def test_gzip_log_and_interface_mapping(tmp_path) -> None:
    msg, rows = _esc_frames(50)
    text = "".join(_candump_line(t, "can0", msg.frame_id, d) for t, _, d in rows)
    # The same id on another bus means another message there: the TxPDO2 of the tie-rod bus.
    text += "(1700000001.000000) can2 281#FF7F008000000000\n"
    path = tmp_path / "mixed.log.gz"
    with gzip.open(path, "wt") as f:
        f.write(text)
    df = tcan.read_candump(path, {"can0": "vehicle_esc", "can2": "bk5150_canopen"})
    assert len(df) == 51
    last = df.iloc[-1]
    assert last["bus"] == "can2" and last["message"] == "TxPDO2_Node1"
    # 0x7FFF * 10/32768 and 0x8000 -> -10 V
    assert last["AI1_TieRod_FL"] == pytest.approx(32767 * 10 / 32768)
    assert last["AI2_TieRod_FR"] == pytest.approx(-10.0)


def test_strict_reader_raises_with_line_number(tmp_path) -> None:
    path = tmp_path / "bad.log"
    path.write_text("(1.000000) can0 123#00\n(1.000001) can0 123#0\n")
    with pytest.raises(tcan.CandumpParseError, match=r"bad\.log:2: bad data bytes"):
        tcan.read_candump(path, "vehicle_esc", strict=True)


def test_python_can_asc_log_through_cpp_decoder(tmp_path) -> None:
    msg, rows = _esc_frames(100, seed=11)
    path = tmp_path / "esc.asc"
    with pycan.ASCWriter(str(path)) as writer:
        for t_us, _, data in rows:
            writer.on_message_received(pycan.Message(timestamp=t_us / 1e6, arbitration_id=msg.frame_id,
                                                     is_extended_id=False, data=data, channel=0))
    df = tcan.read_log(path, "vehicle_esc")
    assert len(df) == 100
    np.testing.assert_allclose(df["YawRate"], [v["YawRate"] for _, v, _ in rows], atol=1e-9)
    # decode() also takes any python-can Message iterable directly.
    messages = [pycan.Message(timestamp=1.5, arbitration_id=0x281, is_extended_id=False, data=bytes([0x00, 0x40, 0, 0xC0, 0, 0, 0, 0]))]
    df2 = tcan.decode(messages, "bk5150_canopen")
    assert df2["t_ns"].iloc[0] == 1_500_000_000
    assert df2["AI1_TieRod_FL"].iloc[0] == pytest.approx(0x4000 * 10 / 32768)
    assert df2["AI2_TieRod_FR"].iloc[0] == pytest.approx(-0x4000 * 10 / 32768)


@pytest.mark.skipif(shutil.which("log2asc") is None, reason="can-utils log2asc not installed")
def test_reader_agrees_with_can_utils_log2asc(tmp_path) -> None:
    """can-utils' own parser (log2asc) and ours read the same frames from one file."""
    log = tmp_path / "ref.log"
    log.write_text(
        "(1436509052.249713) can0 123#DEADBEEF\n"
        "(1436509052.249800) can0 12345678#R5\n"
        "(1436509052.249900) can0 0F0#11.22.33\n"
        "(1436509052.250000) can0 7FF#\n"
        "(1436509052.250100) can0 1ABCDEF0#0102030405060708\n"
    )
    asc = tmp_path / "ref.asc"
    subprocess.run(["log2asc", "-I", str(log), "-O", str(asc), "can0"], check=True)
    reference = list(pycan.ASCReader(str(asc)))
    ours = tcan._can.read_candump_frames(str(log))
    assert len(reference) == len(ours["id"]) == 5
    t0 = 1436509052249713000
    for i, m in enumerate(reference):
        assert ours["id"][i] == m.arbitration_id
        assert bool(ours["extended"][i]) == m.is_extended_id
        assert (ours["kind"][i] == 1) == m.is_remote_frame
        assert ours["length"][i] == m.dlc
        if not m.is_remote_frame:
            assert bytes(ours["data"][i][: m.dlc]) == bytes(m.data)
        # log2asc writes times relative to the first frame, in microseconds
        assert ours["t_ns"][i] - t0 == round(m.timestamp * 1e6) * 1000


def test_write_candump_round_trip(tmp_path) -> None:
    path = tmp_path / "w.log"
    data = np.zeros((2, 8), np.uint8)
    data[0, :2] = [0xAB, 0xCD]
    tcan._can.write_candump(str(path), np.array([1_000_001_000, 2_000_000_000], np.int64), np.array([0, 1], np.uint8),
                            np.array([0x12, 0x1234567], np.uint32), np.array([0, 1], np.uint8), data,
                            np.array([2, 0], np.uint8), ["can0", "vcan12"])
    assert path.read_text() == ("(0000000001.000001)   can0 012#ABCD\n"
                                "(0000000002.000000) vcan12 01234567#\n")


def test_unknown_bundled_name_is_rejected() -> None:
    with pytest.raises(ValueError, match=r"bundled DBC: expected one of vehicle_esc, .*got 'nope'"):
        tcan.bundled_dbc("nope")


def test_decode_arrays_of_bytes_skips_remote_and_error_frames() -> None:
    """Rows: a good ArmAngle_ADC frame, the same id as a remote frame, and an error frame."""
    frames = {
        "t_ns": np.array([10, 20, 30], np.int64),
        "id": np.array([0x310, 0x310, 0x080], np.uint32),
        "data": [bytes([0xD0, 0x07, 0x30, 0xF8, 1, 0, 0, 0]), b"", bytes(8)],
        "kind": np.array([0, 1, 2], np.uint8),
    }
    df = tcan.decode(frames, "arm_angle_adc")
    assert list(df["t_ns"]) == [10]
    # 0x07D0 = 2000 * 0.5 mV = 1 V; 0xF830 = -2000 -> -1 V
    assert df["ArmAngle_Udiff_FL"].iloc[0] == pytest.approx(1.0)
    assert df["ArmAngle_Udiff_FR"].iloc[0] == pytest.approx(-1.0)
    assert df["ADC_Counter"].iloc[0] == 1


def test_unknown_multiplexer_value_is_flagged_not_guessed(tmp_path) -> None:
    path = tmp_path / "mux.log"
    path.write_text("(1.000000) can2 311#0100FF000A000000\n(1.000100) can2 311#07000000000000\n"
                    "(1.000200) can2 311#0700000000000000\n")
    df = tcan.read_candump(path, "arm_angle_adc")
    # second line is 7 bytes: too short for the 8-byte message, counted and dropped
    assert len(df) == 2
    assert df.attrs["stats"]["too_short"] == 1
    first, second = df.iloc[0], df.iloc[1]
    assert first["BoardTemperature"] == pytest.approx(-256 * 0.01)  # bytes 00 FF: int16 0xFF00 = -256
    assert first["UptimeSeconds"] == 0x0A00
    assert np.isnan(first["SupplyVoltage"])
    assert second["status"] == int(tcan.DecodeStatus.unknown_multiplexer)
    assert second["Diag_Mux"] == 7
    assert np.isnan(second["SupplyVoltage"]) and np.isnan(second["BoardTemperature"])
