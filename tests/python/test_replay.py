"""tyrefric.replay: a sensor DataFrame encoded into a candump log with cantools (the peer
library) and the bundled DBCs gives, through the C++ read/decode/supervise/estimate path,
the same results as Estimator.run on the DataFrame - exactly on the DataFrame quantised to
the DBC steps (decoded back by cantools), and within the quantisation on the original.
Also: per-bus files, python-can messages, the CLI, and tyrefric-ecu on this machine."""

from __future__ import annotations

import math
import os
import pathlib
import shutil
import subprocess
import sys
import sysconfig

import cantools
import numpy as np
import pandas as pd
import pytest

import tyrefric
from tyrefric import brush, geometry, vehicle
from tyrefric.can import DBC_DIR
from tyrefric.estimator import OUTPUT_COLUMNS, Flag

T0_NS = 1_700_000_000 * 1_000_000_000  # on the 5 ms grid
DT_NS = 5_000_000  # 200 Hz = [can.estimator] rate_hz of the bundled config
C_ALPHA = 70000.0
KMH = 1 / 3.6
RPM = 2 * math.pi / 60


@pytest.fixture(scope="module")
def config():
    return tyrefric.load_config()


@pytest.fixture(scope="module")
def thesis_config():
    """sensor_frame() shares the axle force by wheel load (thesis 6.6), as test_estimator.py's
    thesis route does. The default's slip-angle split feeds each wheel's trusted fused mu back
    into its Fy, so the per-sample columns would carry the estimator's history and a reset
    estimator could not reproduce them row for row."""
    document = tyrefric.config.read_document()
    document["estimator"]["lateral_force_split"] = "load"
    return tyrefric.config_from_mapping(document, "thesis route")


@pytest.fixture(scope="module")
def dbs():
    return {name: cantools.database.load_file(str(DBC_DIR / f"{name}.dbc"))
            for name in ("vehicle_esc", "correvit_s350", "bk5150_canopen", "arm_angle_adc", "estimator_output")}


def sensor_frame(config, n=600):
    """Cornering at 12 m/s on R 40 m with the adhesion fraction drifting (brush forward model
    and the steering geometry run backwards, as tests/python/test_estimator.py does)."""
    d = config.to_dict()
    p = d["vehicle"]
    vx, radius = 12.0, 40.0
    r = vx / radius
    ay = vx * r
    delta = p["wheelbase"] / radius
    loads = vehicle.load_transfer_wheel_loads(config, ay)
    fz = np.array([loads["fz_fl"], loads["fz_fr"]])
    fy_front = p["mass"] * ay * p["cg_to_rear_axle"] / (p["wheelbase"] * math.cos(delta))
    fy = fy_front * fz / fz.sum()
    a = vehicle.half_contact_length(config, fz)["half_length"]
    arm = vehicle.arm_angle_from_wheel_load(config, fz)
    sensor = vehicle.sensor_velocity(config, vx, -0.005 * vx, r)
    rows = []
    for k in range(n):
        lam = np.array([0.45 + 0.2 * math.sin(2 * math.pi * k / n), 0.6])
        mu = np.abs(fy) / (fz * (1.0 - lam ** 3))
        alpha = np.sign(fy) * np.arctan((1.0 - lam) * 3.0 * mu * fz / C_ALPHA)
        tyre = brush.forward(mu, fz, a, alpha, C_ALPHA)
        force = [float(geometry.tie_rod_force(config, side, fy[i], tyre.mz[i], fz[i], delta, arm[i]))
                 for i, side in enumerate(("fl", "fr"))]
        rows.append({
            "t": k * DT_NS * 1e-9, "steering_wheel_angle": delta * d["steering"]["ratio"], "ay": ay, "yaw_rate": r,
            "vx_sensor": float(sensor["vx_sensor"]), "vy_sensor": float(sensor["vy_sensor"]),
            "tie_rod_force_fl": force[0], "tie_rod_force_fr": force[1],
            "arm_angle_fl": float(arm[0]), "arm_angle_fr": float(arm[1]),
            "wheel_speed_fl": 40.0, "wheel_speed_fr": 40.5, "wheel_speed_rl": 39.5, "wheel_speed_rr": 40.2,
        })
    return pd.DataFrame(rows)


def crc8_sae_j1850(data: bytes) -> int:
    """The supervisor's CRC-8/SAE-J1850 (the one implementation, bound from C++)."""
    return tyrefric._core.can.compute_checksum("crc8_sae_j1850", bytes(data), len(data))


def with_xor(payload: bytes) -> bytes:
    x = 0
    for b in payload[:7]:
        x ^= b
    return payload[:7] + bytes([x])


def encode_log(df, config, dbs, path, interfaces=("can0", "can1", "can2")):
    """One frame of every mapped message per row, stamped on the row's grid point (SYNC,
    then the TxPDO2 it triggers). Returns the DataFrame as cantools decodes the frames
    back, converted to SI the way the config says (unit, gain, sensitivity)."""
    veh, opt, co, adc = dbs["vehicle_esc"], dbs["correvit_s350"], dbs["bk5150_canopen"], dbs["arm_angle_adc"]
    d = config.to_dict()
    n_per_v = d["sensors"]["tie_rod"]["amplifier_scale_pc_per_v"] / d["sensors"]["tie_rod"]["load_washer_sensitivity_pc_per_n"]
    v_per_rad = d["sensors"]["arm_angle"]["differential_sensitivity_v_per_deg"] * 180 / math.pi
    rad_per_v = 0.2181661565  # [can.signals.arm_angle_*] gain of the bundled file
    can0, can1, can2 = interfaces
    lines, decoded = [], []

    def add(t_ns, iface, frame_id, data):
        lines.append(f"({t_ns // 1_000_000_000}.{(t_ns % 1_000_000_000) // 1000:06d}) {iface} "
                     f"{frame_id:03X}#{bytes(data).hex().upper()}")

    for k, row in enumerate(df.itertuples(index=False)):
        t_ns = T0_NS + k * DT_NS
        c4 = k & 0xF
        if k % 20 == 0:
            add(t_ns, can2, 0x701, b"\x05")  # heartbeat: operational
        add(t_ns, can2, 0x181, b"\x03")      # both amplifiers in measure
        sas = with_xor(veh.encode_message("SAS_SteeringWheel", {
            "SteeringWheelAngle": math.degrees(row.steering_wheel_angle), "SteeringWheelSpeed": 0, "SAS_Status": 0,
            "SAS_Counter": c4, "SAS_Checksum": 0}))
        dyn = with_xor(veh.encode_message("ESC_Dynamics", {
            "LateralAcceleration": row.ay, "YawRate": math.degrees(row.yaw_rate), "LongitudinalAcceleration": 0,
            "DYN_Counter": c4, "DYN_Status": 0, "DYN_Checksum": 0}))
        ws = veh.encode_message("ESC_WheelSpeeds", {
            "WheelSpeed_FL": row.wheel_speed_fl / RPM, "WheelSpeed_FR": row.wheel_speed_fr / RPM,
            "WheelSpeed_RL": row.wheel_speed_rl / RPM, "WheelSpeed_RR": row.wheel_speed_rr / RPM,
            "WS_Counter": c4, "WS_Checksum": 0})
        ws = with_xor(ws)
        vel = opt.encode_message("S350_Velocity", {"Vel_X": row.vx_sensor / KMH, "Vel_Y": row.vy_sensor / KMH,
                                                   "Vel": math.hypot(row.vx_sensor, row.vy_sensor) / KMH, "Angle": 0})
        pdo = co.encode_message("TxPDO2_Node1", {"AI1_TieRod_FL": row.tie_rod_force_fl / n_per_v,
                                                 "AI2_TieRod_FR": row.tie_rod_force_fr / n_per_v, "AI3": 0, "AI4": 0})
        arm = bytearray(adc.encode_message("ArmAngle_ADC", {
            "ArmAngle_Udiff_FL": row.arm_angle_fl * v_per_rad, "ArmAngle_Udiff_FR": row.arm_angle_fr * v_per_rad,
            "ADC_Counter": k & 0xFF, "ADC_Status": 0, "ADC_Checksum": 0}))
        arm[7] = crc8_sae_j1850(bytes(arm[:7]))
        add(t_ns, can0, 0x086, sas)
        add(t_ns, can0, 0x101, dyn)
        add(t_ns, can0, 0x102, ws)
        add(t_ns, can1, 0x7E0, vel)
        add(t_ns, can2, 0x080, b"")
        add(t_ns, can2, 0x281, pdo)
        add(t_ns, can2, 0x310, bytes(arm))
        # What the frames carry, decoded by cantools and put into SI by hand.
        s, y, w = veh.decode_message(0x086, sas), veh.decode_message(0x101, dyn), veh.decode_message(0x102, ws)
        v, f, m = opt.decode_message(0x7E0, vel), co.decode_message(0x281, pdo), adc.decode_message(0x310, bytes(arm))
        decoded.append({
            "t": row.t, "steering_wheel_angle": math.radians(s["SteeringWheelAngle"]), "ay": y["LateralAcceleration"],
            "yaw_rate": math.radians(y["YawRate"]), "vx_sensor": v["Vel_X"] * KMH, "vy_sensor": v["Vel_Y"] * KMH,
            "tie_rod_force_fl": f["AI1_TieRod_FL"] * n_per_v, "tie_rod_force_fr": f["AI2_TieRod_FR"] * n_per_v,
            "arm_angle_fl": m["ArmAngle_Udiff_FL"] * rad_per_v, "arm_angle_fr": m["ArmAngle_Udiff_FR"] * rad_per_v,
            "wheel_speed_fl": w["WheelSpeed_FL"] * RPM, "wheel_speed_fr": w["WheelSpeed_FR"] * RPM,
            "wheel_speed_rl": w["WheelSpeed_RL"] * RPM, "wheel_speed_rr": w["WheelSpeed_RR"] * RPM,
        })
    pathlib.Path(path).write_text("\n".join(lines) + "\n")
    return pd.DataFrame(decoded)


@pytest.fixture(scope="module")
def encoded(config, dbs, tmp_path_factory):
    df = sensor_frame(config)
    path = tmp_path_factory.mktemp("replay") / "drive.log"
    quantised = encode_log(df, config, dbs, path)
    return df, quantised, path


# One DBC step of each input in SI (scalings of the bundled DBCs, gains of the bundled config).
QUANTUM = {
    "steering_wheel_angle": math.radians(0.1), "ay": 0.001, "yaw_rate": math.radians(0.01),
    "vx_sensor": 0.01 * KMH, "vy_sensor": 0.01 * KMH,
    "tie_rod_force_fl": 10 / 32768 * 1000.0, "tie_rod_force_fr": 10 / 32768 * 1000.0,
    "arm_angle_fl": 0.0005 * 0.2181661565, "arm_angle_fr": 0.0005 * 0.2181661565,
}

SETTLED = 20  # rows: the amplifier settle time (50 ms) after the first "measure" frame


def test_replay_equals_estimator_run_on_the_quantised_inputs(thesis_config, encoded):
    config = thesis_config
    df, quantised, path = encoded
    out = tyrefric.replay(path, config)
    assert list(out.columns) == list(OUTPUT_COLUMNS) + ["stale_signals", "t_absolute"]
    assert len(out) == len(df)
    # t counts from the log's first frame (the heartbeat at T0_NS); t_absolute is the log's clock.
    # Both come from the double stamp near 1.7e9 s, resolved to 2.4e-7 s.
    assert out.attrs["stats"]["first_frame_ns"] == T0_NS
    np.testing.assert_allclose(out["t"].to_numpy(), np.arange(len(df)) * DT_NS * 1e-9, rtol=0, atol=1e-6)
    np.testing.assert_allclose(out["t_absolute"].to_numpy(), (T0_NS + np.arange(len(df)) * DT_NS) * 1e-9,
                               rtol=0, atol=1e-6)
    assert (out["stale_signals"].iloc[SETTLED:] == 0).all()
    assert out.attrs["stats"]["decode_errors"] == 0 and out.attrs["stats"]["checksum_failures"] == 0
    assert out.attrs["stats"]["counter_gaps"] == 0
    # Estimator.run on the quantised inputs from row SETTLED on (the replay's estimator has
    # seen the stale start-up rows; a reset estimator starts on the first clean one).
    ref = tyrefric.Estimator(config).run(quantised.iloc[SETTLED:].reset_index(drop=True))
    got = out.iloc[SETTLED:].reset_index(drop=True)
    np.testing.assert_allclose(got["t"].to_numpy(), ref["t"].to_numpy(), rtol=0, atol=1e-6)  # one time base
    # The fusion state differs only through the start-up rows; compare the per-sample columns exactly
    # (float rounding of the unit conversions, ~1e-12) and the fused ones after they converge.
    for column in ("mu_potential_mz_fl", "mu_potential_mz_fr", "adhesion_fraction_fl", "adhesion_fraction_fr",
                   "mu_used_fl", "mu_used_fr", "fz_fl", "fz_fr", "fy_fl", "fy_fr", "mz_tyre_fl", "mz_tyre_fr",
                   "vx", "vy", "steering_angle", "trail_fl", "trail_fr"):
        np.testing.assert_allclose(got[column].to_numpy()[1:], ref[column].to_numpy()[1:], rtol=1e-7, atol=1e-9,
                                   err_msg=column)
    # signal_stuck times how long an input has not changed: the synthetic drive holds ay, yaw rate
    # and steering exactly constant, and the replay's estimator has counted since the start-up
    # rows, the reference since row SETTLED, so that one history-dependent bit differs in time.
    blocking = int(tyrefric.estimator.BLOCKING_FLAGS) & ~int(Flag.signal_stuck)
    assert ((got["flags_fl"].to_numpy()[1:].astype(int) & blocking) == (ref["flags_fl"].to_numpy()[1:].astype(int) & blocking)).all()
    np.testing.assert_allclose(got["mu_potential_fl"].to_numpy()[-100:], ref["mu_potential_fl"].to_numpy()[-100:], rtol=2e-3)


def test_replay_is_within_the_dbc_quantisation_of_the_original(thesis_config, encoded):
    config = thesis_config
    df, quantised, path = encoded
    out = tyrefric.replay(path, config).iloc[SETTLED:].reset_index(drop=True)
    exact = tyrefric.Estimator(config).run(df.iloc[SETTLED:].reset_index(drop=True))
    # The bound: half a DBC step on each input in turn, propagated through Estimator.run
    # (first order; the steps are tiny), summed with a 50 % margin for the cross terms.
    half = tyrefric.Estimator(config)
    base = df.iloc[SETTLED:].reset_index(drop=True)
    bound = {w: np.zeros(len(base)) for w in ("fl", "fr")}
    for column, s in QUANTUM.items():
        moved = base.copy()
        moved[column] = moved[column] + s / 2
        half.reset()
        shifted = half.run(moved)
        for w in bound:
            bound[w] += np.abs(shifted[f"mu_potential_mz_{w}"].to_numpy() - exact[f"mu_potential_mz_{w}"].to_numpy())
    for wheel in ("fl", "fr"):
        diff = np.abs(out[f"mu_potential_mz_{wheel}"].to_numpy() - exact[f"mu_potential_mz_{wheel}"].to_numpy())
        assert (diff <= 1.5 * bound[wheel] + 1e-9).all(), (wheel, (diff / bound[wheel]).max())
        assert diff.max() > 0.0  # the quantisation is really there
        assert diff.max() < 0.01 * exact[f"mu_potential_mz_{wheel}"].abs().max()
    # The quantised inputs differ from the originals by at most half a DBC step.
    for column, s in QUANTUM.items():
        assert (np.abs(quantised[column] - df[column]) <= s / 2 + 1e-12).all(), column


def test_per_bus_files_and_python_can_messages_give_the_same_rows(config, dbs, encoded, tmp_path):
    df, _, path = encoded
    whole = tyrefric.replay(path, config)
    # One file per bus, with interface names the config does not know.
    files = {"vehicle": tmp_path / "veh.log", "optical": tmp_path / "opt.log", "tie_rod": tmp_path / "tie.log"}
    names = {"can0": "vehicle", "can1": "optical", "can2": "tie_rod"}
    split = {bus: [] for bus in files}
    for line in path.read_text().splitlines():
        iface = line.split()[1]
        split[names[iface]].append(line.replace(f" {iface} ", " slcan0 "))
    for bus, f in files.items():
        f.write_text("\n".join(split[bus]) + "\n")
    per_bus = tyrefric.replay(files, str(tyrefric.default_config_path()))
    pd.testing.assert_frame_equal(per_bus.drop(columns=[]), whole, check_like=False)
    # python-can reads the candump file; its messages go through the same C++ path.
    import can as python_can

    with python_can.CanutilsLogReader(str(path)) as reader:
        messages = list(reader)
    from_messages = tyrefric.replay(iter(messages), config)
    pd.testing.assert_frame_equal(from_messages, whole)
    with pytest.raises(ValueError, match="log for bus 'chassis': expected one of the configured buses"):
        tyrefric.replay({"chassis": files["vehicle"]}, config)
    with pytest.raises(ValueError, match=r"CAN log '.*missing\.log': no such file"):
        tyrefric.replay(tmp_path / "missing.log", config)


def test_a_config_without_can_is_refused(config, tmp_path):
    doc = tyrefric.config.read_document()
    del doc["can"]
    no_can = tyrefric.config_from_mapping(doc, "no-can")
    assert not no_can.has_can and config.has_can
    with pytest.raises(ValueError, match=r"configuration no-can: no \[can\] section"):
        tyrefric.replay(tmp_path / "x.log", no_can)


def test_can_section_errors_carry_the_key_path():
    doc = tyrefric.config.read_document()
    doc["can"]["signals"]["ay"]["timeout_s"] = -1.0
    with pytest.raises(tyrefric.ConfigError) as err:
        tyrefric.config_from_mapping(doc)
    assert err.value.key_path.startswith("can.signals.ay.timeout_s")
    doc = tyrefric.config.read_document()
    doc["can"]["signals"]["arm_angle_fl"]["gain"] = 0.08727
    with pytest.raises(tyrefric.ConfigError, match=r"can\.signals\.arm_angle_fl\.gain: expected 0\.218166"):
        tyrefric.config_from_mapping(doc)


def test_cli_replay_writes_csv_and_plot(encoded, tmp_path):
    _, _, path = encoded
    from tyrefric.cli import main

    csv, png = tmp_path / "results.csv", tmp_path / "out.png"
    assert main(["replay", str(path), "--config", str(tyrefric.default_config_path()), "-o", str(csv),
                 "--plot", str(png)]) == 0
    table = pd.read_csv(csv)
    assert list(table.columns) == list(OUTPUT_COLUMNS) + ["stale_signals", "t_absolute"]
    pd.testing.assert_series_equal(table["mu_potential_fl"], tyrefric.replay(path)["mu_potential_fl"], rtol=1e-15)
    assert png.stat().st_size > 10_000
    assert main(["replay", "vehicle", "--config", str(tyrefric.default_config_path()), "-o", str(csv)]) == 2


def _ecu_program():
    for candidate in (shutil.which("tyrefric-ecu"), pathlib.Path(sysconfig.get_path("scripts")) / "tyrefric-ecu",
                      pathlib.Path(sys.prefix) / "bin" / "tyrefric-ecu"):
        if candidate and pathlib.Path(candidate).is_file():
            return str(candidate)
    pytest.fail("tyrefric-ecu is not installed next to this Python (expected in the scripts directory)")


def test_ecu_program_replay_matches_python_replay(encoded, tmp_path):
    _, _, path = encoded
    csv = tmp_path / "ecu.csv"
    run = subprocess.run([_ecu_program(), "--config", str(tyrefric.default_config_path()), "--replay", str(path),
                          "--output", str(csv)], capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stderr
    table = pd.read_csv(csv)
    assert list(table.columns) == list(OUTPUT_COLUMNS)
    expected = tyrefric.replay(path)
    np.testing.assert_array_equal(table["mu_potential_fr"].to_numpy(), expected["mu_potential_fr"].to_numpy())
    np.testing.assert_array_equal(table["flags_fl"].to_numpy(), expected["flags_fl"].to_numpy())
    assert "decode errors: 0" in run.stderr


@pytest.mark.skipif(os.path.exists("/proc/net/can"), reason="this kernel has PF_CAN: EAFNOSUPPORT cannot occur")
def test_ecu_program_live_can_reports_missing_pf_can():
    run = subprocess.run([_ecu_program(), "--config", str(tyrefric.default_config_path()),
                          "--can", "vehicle=can0,optical=can1,tie_rod=can2"], capture_output=True, text=True, timeout=30)
    assert run.returncode == 3
    assert run.stdout == ""
    assert "this kernel has no PF_CAN socket support" in run.stderr
    assert "EAFNOSUPPORT" in run.stderr


def test_pipeline_and_estimator_have_the_same_output_columns():
    from tyrefric import _core

    assert list(_core.pipeline.OUTPUT_COLUMNS) == list(_core.estimator.OUTPUT_COLUMNS)


def test_ecu_output_frames_carry_validity_and_faults(config, dbs, encoded, tmp_path):
    """estimate_invalid reaches the bus: the frames tyrefric-ecu transmits, decoded by cantools
    with the bundled estimator_output.dbc, say what the estimator's state says."""
    _, _, path = encoded
    # The optical bus (can1) silent for 0.4 s: its inputs go stale (a fault) and the estimate
    # becomes unknown, then recovers.
    gap = tmp_path / "gap.log"
    lines = []
    for line in path.read_text().splitlines():
        t = float(line[1:line.index(")")]) - T0_NS * 1e-9
        if not (" can1 " in line and 1.0 <= t < 1.4):
            lines.append(line)
    gap.write_text("\n".join(lines) + "\n")
    csv, tx = tmp_path / "ecu.csv", tmp_path / "tx.log"
    run = subprocess.run([_ecu_program(), "--config", str(tyrefric.default_config_path()), "--replay", str(gap),
                          "--output", str(csv), "--tx-log", str(tx)], capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stderr
    table = pd.read_csv(csv)
    row_of = {round(t * 1e6): i for i, t in enumerate(table["t"].to_numpy())}
    db = dbs["estimator_output"]
    invalid, fault_mask = int(Flag.estimate_invalid), tyrefric.Estimator(config)._core.fault_flags
    seen = {"valid": set(), "fault": set()}
    frames = 0
    for line in tx.read_text().splitlines():
        stamp, _, frame = line.split()
        can_id, data = frame.split("#")
        message = db.get_message_by_frame_id(int(can_id, 16))
        decoded = message.decode(bytes.fromhex(data))
        wheel = message.name[-2:].lower()  # Estimate_FL -> fl
        row = table.iloc[row_of[round(float(stamp[1:-1]) * 1e6)]]
        flags = int(row[f"flags_{wheel}"])
        prefix = wheel.upper() + "_"
        assert decoded[prefix + "Valid"] == (0 if flags & invalid else 1)
        assert decoded[prefix + "Fault"] == (1 if flags & fault_mask else 0)
        assert decoded[prefix + "Flags"] == flags & 0xFFF
        assert decoded[prefix + "MuPotential"] == pytest.approx(min(row[f"mu_potential_{wheel}"], 4.095), abs=0.0005)
        seen["valid"].add(decoded[prefix + "Valid"])
        seen["fault"].add(decoded[prefix + "Fault"])
        frames += 1
    assert frames == 2 * -(-len(table) // 4)  # 50 Hz of the 200 Hz ticks from the first, two messages
    # Both states on the bus (a constant bit would pass the comparisons above only by luck).
    assert seen["valid"] == {0, 1} and seen["fault"] == {0, 1}
