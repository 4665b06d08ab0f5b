"""Run a scenario: vehicle → truth tyre → steering geometry → sensors → buses → DataFrames and logs."""

from __future__ import annotations

import dataclasses
import pathlib
from dataclasses import dataclass, field
from typing import Callable, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import pandas as pd

from tyrefric import _files
from tyrefric.config import load_config
from tyrefric.sim import buses as busmod
from tyrefric.sim import sensors as sn
from tyrefric.sim.config import SimConfig, load_sim_config
from tyrefric.sim.corner import CornerModel, corners_from_config
from tyrefric.sim.scenarios import SCENARIOS, Scenario
from tyrefric.sim.steering import arm_angle_from_wheel_load
from tyrefric.sim.truth_tyre import make_truth_tyre
from tyrefric.sim.vehicle import GRAVITY, WHEELS, SimulatedCar, WheelSteer, simulate_vehicle

#: Sensor-level DataFrame columns (docs/method.md section 1), in order.
SENSOR_COLUMNS = ("t", "steering_wheel_angle", "ay", "yaw_rate", "vx_sensor", "vy_sensor",
                  "tie_rod_force_fl", "tie_rod_force_fr", "arm_angle_fl", "arm_angle_fr",
                  "wheel_speed_fl", "wheel_speed_fr", "wheel_speed_rl", "wheel_speed_rr")


@dataclass
class SimResult:
    scenario: Scenario
    truth: pd.DataFrame                     # truth on the output grid (see ``truth_columns``)
    sensors: pd.DataFrame                   # docs/method.md 1 columns on the output grid
    buses: Dict[str, Tuple[str, List[busmod.MessageStream]]]  # bus -> (interface, frames)
    config: SimConfig = field(repr=False, default=None)  # type: ignore[assignment]
    # The vehicle's integrated motion (simulate_vehicle's arrays): independent of the sensor noise,
    # so another seed of the same drive and truth tyre can reuse it (``simulate(record=...)``).
    record: Optional[Dict[str, np.ndarray]] = field(repr=False, default=None)
    frames_encoded: bool = True  # False: simulate(frames=False), the streams carry values but no payloads
    # True tie-rod force (fl, fr) at the piezo chain's reset state [N]: what its zero removes.
    tie_rod_reset_force: Tuple[float, float] = (0.0, 0.0)

    def write_candump(self, path: Union[str, pathlib.Path]) -> pathlib.Path:
        """The four buses as one candump log (one interface per bus, as in ``[can.buses]``)."""
        if not self.frames_encoded:
            raise ValueError("this simulation was run with frames=False: it has no CAN payloads to write")
        busmod.write_candump(path, self.buses)
        return pathlib.Path(path)

    def write(self, directory: Union[str, pathlib.Path]) -> Dict[str, pathlib.Path]:
        """sensors.csv, truth.csv and the merged candump log ``can.log`` (one interface per bus)."""
        out = pathlib.Path(directory)
        out.mkdir(parents=True, exist_ok=True)
        paths = {"sensors": out / "sensors.csv", "truth": out / "truth.csv", "can": out / "can.log"}
        _files.write_csv(self.sensors, paths["sensors"], "%.9g")
        _files.write_csv(self.truth, paths["truth"], "%.9g")
        self.write_candump(paths["can"])
        return paths


def _validated(config: SimConfig):
    """The estimator configuration the simulated car uses, as validated by the C++ loader."""
    from tyrefric.config import load_config

    return load_config(config.vehicle_config_path)


def _arm_volts(vehicle_config: dict) -> Tuple[float, float]:
    """(V per deg, V at zero angle) of the arm-angle sensors' differential output.

    The log must decode to the configured angles, so the CAN area's conversion of the
    ``ArmAngle_Udiff`` signal (``[can.signals.arm_angle_fl]``: angle = gain * U + bias) wins
    when present; otherwise ``sensors.arm_angle`` of the estimator config."""
    signal = vehicle_config.get("can", {}).get("signals", {}).get("arm_angle_fl")
    if signal is not None and "gain" in signal:
        gain = float(signal["gain"])                    # rad per V
        bias = float(signal.get("bias", 0.0))           # rad
        return float(np.radians(1.0)) / gain, -bias / gain
    arm = vehicle_config["sensors"].get("arm_angle", {})
    return float(arm.get("differential_sensitivity_v_per_deg", 0.08)), float(arm.get("zero_offset_v", 0.0))


def build_channels(config: SimConfig, tie_rod_baseline: Tuple[float, float]) -> Dict[str, sn.Channel]:
    """Every transmitted signal with its imperfections (values from the simulation config)."""
    s = config.sensors
    ch: Dict[str, sn.Channel] = {}

    def add(column, physical=(), raw=(), to_raw=None, from_raw=None, hold=False):
        c = sn.Channel(column, list(physical), list(raw), hold=hold)
        if to_raw is not None:
            c.to_raw, c.from_raw = to_raw, from_raw
        ch[column] = c

    swa = s["steering_wheel_angle"]
    arm = s["arm_angle"]
    add("steering_wheel_angle", [sn.Bias(swa["bias_rad"]), sn.WhiteNoise(swa["noise_std_rad"])])
    add("steering_wheel_speed")
    add("ay", [sn.Bias(s["ay"]["bias_m_s2"]), sn.WhiteNoise(s["ay"]["noise_std_m_s2"])])
    add("ax", [sn.WhiteNoise(s["ay"]["noise_std_m_s2"])])
    add("yaw_rate", [sn.Bias(s["yaw_rate"]["bias_rad_s"]), sn.WhiteNoise(s["yaw_rate"]["noise_std_rad_s"])])
    for w in WHEELS:
        add(f"wheel_speed_{w}", [sn.WhiteNoise(s["wheel_speed"]["noise_std_rad_s"])])
    opt = s["optical_velocity"]
    for c in ("vx_sensor", "vy_sensor"):
        add(c, [sn.Bias(opt["bias_m_s"]), sn.WhiteNoise(opt["noise_std_m_s"])])
    add("amplifier_operate", hold=True)  # KL1002 read-back of the 5073A reset/measure state (1 = measure)
    add("optical_speed")
    add("optical_angle")

    tr = s["tie_rod"]
    # The chain and the ADC of the validated sensors.tie_rod (TieRodSensorConfig::newton_per_volt).
    tie_rod = _validated(config).to_dict()["sensors"]["tie_rod"]
    v_per_n = 1.0 / float(tie_rod["newton_per_volt"])
    bits = int(tie_rod["adc_bits"])
    full_scale = float(tie_rod["amplifier_output_range_v"])
    for w, baseline in zip(("fl", "fr"), tie_rod_baseline):
        if tr["chain"] == "piezo":
            # Charge amplifier: relative to its reset state, drifting from each reset.
            chain = [sn.ChargeAmplifierReset(tr["reset_times_s"], baseline, tr["drift_n_per_s"],
                                             tr["drift_random_walk_n_per_sqrt_s"], tr["reset_duration_s"])]
        else:
            # Strain-gauge bridge: the absolute force, with its zero offset and thermal drift.
            chain = [sn.Bias(tr["bias_n"]), sn.Ramp(0.0, tr["drift_n_per_s"])]
        add(f"tie_rod_force_{w}", chain + [sn.WhiteNoise(tr["noise_std_n"])],
            # KL3132: 16-bit signed over +-10 V; 0x7FFF / 0x8000 when saturated.
            [sn.Clip(-tr["clip_v"], tr["clip_v"] * (1 - 2.0 ** (1 - bits))), sn.Quantise(sn.adc_step(full_scale, bits))],
            to_raw=lambda f, k=v_per_n: f * k, from_raw=lambda v, k=v_per_n: v / k)
    v_per_deg, zero_v = _arm_volts(config.vehicle)
    for w in ("fl", "fr"):
        add(f"arm_angle_{w}", [sn.Bias(arm["bias_rad"]), sn.WhiteNoise(arm["noise_std_rad"])],
            [sn.Clip(-arm["adc_full_scale_v"], arm["adc_full_scale_v"]),
             sn.Quantise(sn.adc_step(arm["adc_full_scale_v"], int(arm["adc_bits"])))],
            to_raw=lambda a, k=v_per_deg, z=zero_v: z + k * np.degrees(a),
            from_raw=lambda u, k=v_per_deg, z=zero_v: np.radians((u - z) / k))
    return ch


def bus_plans(config: SimConfig) -> List[busmod.BusPlan]:
    """Which DBC message carries which channel on each bus (layouts from the bundled DBCs)."""
    b = config.buses
    # Which message carries which checksum: the [can.signals] of the validated configuration.
    sums = busmod.message_checksums(_validated(config).can_signals())
    return [
        busmod.BusPlan("vehicle", b["vehicle"].dbc, b["vehicle"].interface, b["vehicle"].latency_s, [
            busmod.MessagePlan("SAS_SteeringWheel", {"SteeringWheelAngle": "steering_wheel_angle",
                                                     "SteeringWheelSpeed": "steering_wheel_speed"},
                               counter="SAS_Counter", checksum=sums.get("SAS_SteeringWheel")),
            busmod.MessagePlan("ESC_Dynamics", {"LateralAcceleration": "ay", "YawRate": "yaw_rate",
                                                "LongitudinalAcceleration": "ax"},
                               counter="DYN_Counter", checksum=sums.get("ESC_Dynamics"), offset_s=0.002),
            busmod.MessagePlan("ESC_WheelSpeeds", {f"WheelSpeed_{w.upper()}": f"wheel_speed_{w}" for w in WHEELS},
                               counter="WS_Counter", checksum=sums.get("ESC_WheelSpeeds"), offset_s=0.004),
        ]),
        busmod.BusPlan("optical", b["optical"].dbc, b["optical"].interface, b["optical"].latency_s, [
            busmod.MessagePlan("S350_Velocity", {"Vel_X": "vx_sensor", "Vel_Y": "vy_sensor", "Vel": "optical_speed",
                                                 "Angle": "optical_angle"}, offset_s=0.001),
            busmod.MessagePlan("S350_Status", constants={"Illumination": 80, "VelocityValid": 1, "LampOk": 1,
                                                         "SensorTemperature": 25},
                               counter="Status_Counter", offset_s=0.003),
        ]),
        busmod.BusPlan("tie_rod", b["tie_rod"].dbc, b["tie_rod"].interface, b["tie_rod"].latency_s, [
            # SYNC from the master, then one TxPDO2 per SYNC (transmission type 1) 200 us later.
            busmod.MessagePlan("SYNC", offset_s=0.0010),
            busmod.MessagePlan("TxPDO2_Node1", {"AI1_TieRod_FL": "tie_rod_force_fl", "AI2_TieRod_FR": "tie_rod_force_fr"},
                               offset_s=0.0012, period_s=0.002),  # = the SYNC period (DBC comment)
            busmod.MessagePlan("TxPDO1_Node1", {"DI1_AmplifierOperate_FL": "amplifier_operate",
                                                "DI2_AmplifierOperate_FR": "amplifier_operate"},
                               period_s=0.02, offset_s=0.0005),  # representative: event PDO with a 20 ms inhibit
            busmod.MessagePlan("Heartbeat_Node1", constants={"NMT_State": 5}, offset_s=0.0007),
        ], one_shot=[(0.0, "NMT_Command", {"NMT_CommandSpecifier": 1, "NMT_NodeId": 1})]),
        busmod.BusPlan("arm_angle", b["arm_angle"].dbc, b["arm_angle"].interface, b["arm_angle"].latency_s, [
            busmod.MessagePlan("ArmAngle_ADC", {"ArmAngle_Udiff_FL": "arm_angle_fl", "ArmAngle_Udiff_FR": "arm_angle_fr"},
                               counter="ADC_Counter", checksum=sums.get("ArmAngle_ADC"), offset_s=0.0015),
        ]),
    ]


def truth_signals(rec: Dict[str, np.ndarray], tyre, corners: Dict[str, CornerModel], params: SimulatedCar,
                  config: SimConfig) -> Dict[str, np.ndarray]:
    """Truth on the integration grid: vehicle states, per-wheel tyre quantities, the true wheel steer
    angles, slip angles and tie-rod forces (before any sensor), arm angles."""
    vehicle_config = config.vehicle
    out: Dict[str, np.ndarray] = {k: rec[k] for k in ("t", "x", "y", "yaw", "vx", "vy", "yaw_rate", "ax", "ay", "delta")}
    out["speed"] = np.hypot(rec["vx"], rec["vy"])
    # The steering-wheel angle sensor sees the true ratio; the estimator divides by the configured one.
    true_ratio = params.steering_ratio * (1.0 + config.chassis.steering_ratio_error_fraction)
    out["steering_wheel_angle"] = rec["delta"] * true_ratio
    out["steering_wheel_speed"] = np.gradient(out["steering_wheel_angle"], rec["t"])
    ty = tyre.evaluate_wheels(rec["alpha"], rec["fz"], rec["surface_mu"])
    for i, w in enumerate(WHEELS):
        sl = slice(i, None, 4)
        out[f"surface_mu_{w}"] = rec["surface_mu"][:, i]
        out[f"mu_{w}"] = ty.mu[sl]
        out[f"fz_{w}"] = rec["fz"][:, i]
        out[f"fy_{w}"] = ty.fy[sl]
        out[f"fx_{w}"] = rec["fx"][:, i]
        out[f"mz_{w}"] = ty.mz[sl]
        out[f"alpha_{w}"] = rec["alpha"][:, i]                      # effective (relaxed) slip angle
        out[f"alpha_kinematic_{w}"] = rec["alpha_kinematic"][:, i]  # from the wheel's velocity
        out[f"wheel_steer_angle_{w}"] = rec["steer"][:, i]
        out[f"trail_{w}"] = ty.apparent_trail[sl]
        out[f"utilisation_{w}"] = ty.utilisation[sl]
        out[f"adhesion_fraction_{w}"] = ty.adhesion_fraction[sl]
        out[f"mu_used_{w}"] = np.abs(ty.fy[sl]) / rec["fz"][:, i]
        out[f"mu_available_{w}"] = out[f"mu_{w}"] - out[f"mu_used_{w}"]
    # Free-rolling wheel speeds from the wheel-plane velocity of each wheel.
    for i, (w, (xw, yw)) in enumerate(zip(WHEELS, params.wheel_positions())):
        steer = rec["steer"][:, i]
        u = rec["vx"] - rec["yaw_rate"] * yw
        v = rec["vy"] + rec["yaw_rate"] * xw
        out[f"wheel_speed_{w}"] = (u * np.cos(steer) + v * np.sin(steer)) / params.rolling_radius
    # Optical sensor at p_s from the CG: v_p = v_CG + r z x p (docs/method.md 2, used forwards).
    xs, ys = vehicle_config["sensors"]["optical_velocity"]["position_from_cg_m"]
    out["vx_sensor"] = rec["vx"] - rec["yaw_rate"] * ys
    out["vy_sensor"] = rec["vy"] + rec["yaw_rate"] * xs
    out["optical_speed"] = np.hypot(out["vx_sensor"], out["vy_sensor"])
    out["optical_angle"] = np.arctan2(out["vy_sensor"], out["vx_sensor"])
    load_moment = 1.0 if config.chassis.wheel_load_moment else 0.0
    for w, side in (("fl", "left"), ("fr", "right")):
        phi = arm_angle_from_wheel_load(vehicle_config, out[f"fz_{w}"])
        m = corners[side].moments(phi, out[f"wheel_steer_angle_{w}"], out[f"fx_{w}"], out[f"fy_{w}"],
                                  load_moment * out[f"fz_{w}"], out[f"mz_{w}"])
        out[f"arm_angle_{w}"] = phi
        out[f"tie_rod_force_{w}"] = m["tie_rod_force"]        # true force, before the sensor chain
        out[f"total_moment_{w}"] = m["total"]
        out[f"caster_moment_{w}"] = m["lateral"]
        out[f"vertical_moment_{w}"] = m["vertical"]           # the wheel load's ("jacking") moment
        out[f"tie_rod_lever_arm_{w}"] = m["lever_arm"]
    return out


def reset_tyre_forces(config: SimConfig, tyre, params: SimulatedCar, mu: float):
    """The front tyres at the piezo chain's reset: driving straight at the static load on friction
    ``mu``, the wheels at their toe (slip angle = wheel steer angle), compliance settled. Returns
    (static load [N], steer [rad], Fy [N], Mz [N m]), the last three per wheel (fl, fr, rl, rr)."""
    fz_static = params.mass * GRAVITY * params.cg_to_rear / (2 * params.wheelbase)
    fz = np.array([fz_static, fz_static, 1.0, 1.0])
    steer_model = WheelSteer(config.chassis.toe_in_rad, config.chassis.compliance_steer_rad_per_n)
    fy = np.zeros(4)
    for _ in range(60):  # the fixed point of steer <- compliance(Fy(steer)): contracting by c dFy/dalpha (0.2)
        steer = steer_model.angles(0.0, fy)
        fy_next, mz = tyre.forces(steer, fz, np.full(4, mu))
        converged = np.max(np.abs(fy_next - fy)) <= 1e-9 * max(1.0, float(np.max(np.abs(fy_next))))
        fy = fy_next
        if converged:
            break
    steer = steer_model.angles(0.0, fy)
    fy, mz = tyre.forces(steer, fz, np.full(4, mu))
    return fz_static, steer, fy, mz


def reset_baseline(config: SimConfig, tyre, corners: Dict[str, CornerModel], params: SimulatedCar,
                   mu: float) -> Tuple[float, float]:
    """True tie-rod force of each side at the piezo chain's reset (``reset_tyre_forces``)."""
    fz_static, steer, fy, mz = reset_tyre_forces(config, tyre, params, mu)
    phi = arm_angle_from_wheel_load(config.vehicle, np.array([fz_static]))
    load_moment = 1.0 if config.chassis.wheel_load_moment else 0.0
    fx = -config.resistance.rolling_resistance_coefficient * fz_static
    out = []
    for i, side in enumerate(("left", "right")):
        m = corners[side].moments(phi, steer[i:i + 1], fx, fy[i], load_moment * fz_static, mz[i])
        out.append(float(m["tie_rod_force"][0]))
    return out[0], out[1]


def simulate(scenario: Union[str, Scenario], config: Optional[SimConfig] = None, *,
             duration_s: Optional[float] = None, seed: Optional[int] = None, tyre_model: Optional[str] = None,
             channel_transforms: Optional[Dict[str, Sequence[sn.Transform]]] = None,
             frame_transforms: Optional[Dict[str, Sequence[sn.FrameTransform]]] = None,
             progress: Optional[Callable[[float], None]] = None,
             truth_tyre_file: Optional[Union[str, pathlib.Path]] = None,
             tie_rod_chain: Optional[str] = None,
             wheel_load_moment: Optional[bool] = None, frames: bool = True,
             record: Optional[Dict[str, np.ndarray]] = None, gnss=None) -> SimResult:
    """Simulate one drive. ``channel_transforms`` / ``frame_transforms`` append extra transforms
    (faults) to a channel (by column) or a bus (by name) after the configured ones.

    Overrides of the configuration: ``tyre_model`` ("magic_formula"/"brush"), ``truth_tyre_file``
    (a .tir as the Magic Formula truth, its own scaling), ``tie_rod_chain`` ("piezo" /
    "strain_gauge"), ``wheel_load_moment`` (the wheel load's moment about the steering axis in
    the truth). ``gnss`` (a ``tyrefric.sim.gnss.GnssConfig``) adds a position receiver on the
    vehicle bus.

    ``frames=False`` skips encoding the CAN payloads (the sensor DataFrame, which holds the values
    the frames would carry, is the same; no candump log can be written): for large matrices.
    ``record`` reuses the vehicle motion of an earlier ``SimResult.record`` of the same drive,
    configuration and duration (only the sensor noise then depends on ``seed``)."""
    if isinstance(scenario, str):
        if scenario not in SCENARIOS:
            raise ValueError(f"unknown scenario {scenario!r}; expected one of {sorted(SCENARIOS)}")
        scenario = SCENARIOS[scenario]
    config = config or load_sim_config()
    if truth_tyre_file is not None:
        config = config.with_truth_tyre(truth_tyre_file)
    if tyre_model is not None:
        config = dataclasses.replace(config, truth_tyre=dataclasses.replace(config.truth_tyre, model=tyre_model))
    if tie_rod_chain is not None:
        if tie_rod_chain not in ("piezo", "strain_gauge"):
            raise ValueError(f"tie_rod_chain = {tie_rod_chain!r}: expected 'piezo' or 'strain_gauge'")
        sensors = dict(config.sensors)
        sensors["tie_rod"] = {**sensors["tie_rod"], "chain": tie_rod_chain}
        config = dataclasses.replace(config, sensors=sensors)
    if wheel_load_moment is not None:
        config = dataclasses.replace(config, chassis=dataclasses.replace(config.chassis,
                                                                         wheel_load_moment=bool(wheel_load_moment)))
    duration = float(duration_s if duration_s is not None else scenario.duration_s)
    rng = np.random.default_rng(scenario.seed if seed is None else seed)
    params = SimulatedCar.from_config(config.vehicle)
    tyre = make_truth_tyre(config, config.vehicle)
    corners = corners_from_config(load_config(config.vehicle_config_path))
    wheel_steer = WheelSteer(config.chassis.toe_in_rad, config.chassis.compliance_steer_rad_per_n)

    if record is not None:
        expected = int(round(duration / config.step_s)) + 1
        if record["t"].size != expected:
            raise ValueError(f"simulate(record=...): the record has {record['t'].size} steps, this drive needs {expected}")
        rec = record
    else:
        rec = simulate_vehicle(params, config.resistance, config.driver, tyre, scenario.surface, scenario.path,
                               scenario.speed_kmh / 3.6, duration, config.step_s, config.preroll_s,
                               ramp=scenario.ramp, progress=progress, wheel_steer=wheel_steer,
                               relaxation_length=tyre.relaxation_length if tyre.relaxation_length(np.ones(4)) is not None
                               else None)
    truth = truth_signals(rec, tyre, corners, params, config)
    baseline = reset_baseline(config, tyre, corners, params, scenario.surface.default_mu)
    channels = build_channels(config, baseline)
    reset = next((tr for tr in channels["tie_rod_force_fl"].physical if isinstance(tr, sn.ChargeAmplifierReset)), None)
    truth["amplifier_operate"] = (np.ones_like(truth["t"]) if reset is None
                                  else np.where(reset.in_reset(truth["t"]), 0.0, 1.0))
    for column, extra in (channel_transforms or {}).items():
        if column not in channels:
            raise ValueError(f"channel_transforms: unknown channel {column!r}; expected one of {sorted(channels)}")
        channels[column].physical.extend(extra)

    frames_wanted = bool(frames)
    plans = bus_plans(config)
    if gnss is not None:
        from tyrefric.sim.gnss import add_gnss

        plans.append(add_gnss(gnss, config.buses["vehicle"].interface, channels, truth))
    names = [p.name for p in plans]
    for bus in (frame_transforms or {}):
        if bus not in names:
            raise ValueError(f"frame_transforms: unknown bus {bus!r}; expected one of {names}")
    frames: Dict[str, Tuple[str, List[busmod.MessageStream]]] = {}
    for plan in plans:
        plan.frame_transforms.extend((frame_transforms or {}).get(plan.name, ()))
        frames[plan.name] = (plan.interface, busmod.build_bus(plan, channels, truth["t"], truth, duration, rng,
                                                              encode=frames_wanted))

    # Output grid: from the first instant every channel has been received.
    received: Dict[str, Tuple[np.ndarray, np.ndarray]] = {}
    for _, streams in frames.values():
        for st in streams:
            for column, values in st.values.items():
                received[column] = (st.times_ns, values)
    period_ns = int(round(1e9 / config.output_rate_hz))
    first = max(int(v[0][0]) for k, v in received.items() if k in SENSOR_COLUMNS and v[0].size)
    first = -(-first // period_ns) * period_ns
    grid_ns = np.arange(first, int(round(duration * 1e9)) + 1, period_ns, dtype=np.int64)
    t = grid_ns / 1e9
    sensors = {"t": t}
    for column in SENSOR_COLUMNS[1:]:
        times, values = received[column]
        sensors[column] = sn.zero_order_hold(grid_ns, times, values)
    sensor_df = pd.DataFrame(sensors, columns=list(SENSOR_COLUMNS))
    truth_df = pd.DataFrame({k: np.interp(t, truth["t"], v) if k != "t" else t for k, v in truth.items()})
    # A surface μ is a step: hold, do not interpolate across a lane edge. Where an output sample
    # falls between the two integration steps that straddle the edge, every quantity of that
    # wheel (its μ, forces, utilisation) is held too, so the truth is the state of the surface
    # the sample says it is on, not a mixture of two surfaces that no tyre ever had.
    left = np.clip(np.searchsorted(truth["t"], t, side="right") - 1, 0, None)
    right = np.minimum(left + 1, truth["t"].size - 1)
    for w in WHEELS:
        surface = truth[f"surface_mu_{w}"]
        truth_df[f"surface_mu_{w}"] = surface[left]
        straddles = surface[left] != surface[right]
        if straddles.any():
            for k in truth:
                if k.endswith(f"_{w}"):
                    truth_df.loc[straddles, k] = truth[k][left[straddles]]
    return SimResult(scenario=scenario, truth=truth_df, sensors=sensor_df, buses=frames, config=config, record=rec,
                     frames_encoded=frames_wanted, tie_rod_reset_force=baseline)
