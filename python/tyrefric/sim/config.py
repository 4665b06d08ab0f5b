"""Simulation configuration (``sim_golf_mk5.toml``): truth tyre, resistance, driver, sensors, buses.

The car itself (mass, inertia, geometry, steering ratio, wheel-load table, sensor mount
positions) comes from the estimator configuration that the simulation file names, so the
simulator and the estimator always see the same car. Every key is validated here; a bad
value raises ``ValueError`` naming the key path, the value and the expectation.
"""

from __future__ import annotations

import dataclasses
import math
import pathlib
from dataclasses import dataclass, field
from typing import Any, Dict, Mapping, Tuple, Union

try:  # Python >= 3.11
    import tomllib as _toml
except ModuleNotFoundError:  # pragma: no cover - exercised on 3.9/3.10 only
    import tomli as _toml  # type: ignore[no-redef]

DATA_DIR = pathlib.Path(__file__).resolve().parents[1] / "data"
DEFAULT_SIM_CONFIG = DATA_DIR / "sim_golf_mk5.toml"

PathLike = Union[str, pathlib.Path]


class _Table:
    """Reads one TOML table, remembering the key path for messages and rejecting unknown keys."""

    def __init__(self, data: Mapping[str, Any], path: str):
        if not isinstance(data, Mapping):
            raise ValueError(f"{path}: expected a table, got {type(data).__name__}")
        self.data = dict(data)
        self.path = path
        self.used: set = set()

    def _key(self, key: str) -> str:
        return f"{self.path}.{key}" if self.path else key

    def table(self, key: str) -> "_Table":
        self.used.add(key)
        if key not in self.data:
            raise ValueError(f"{self._key(key)}: missing table")
        return _Table(self.data[key], self._key(key))

    def has(self, key: str) -> bool:
        return key in self.data

    def number(self, key: str, *, minimum: float = -math.inf, maximum: float = math.inf,
               strict_minimum: bool = False, default: Any = None) -> float:
        self.used.add(key)
        if key not in self.data:
            if default is None:
                raise ValueError(f"{self._key(key)}: missing (expected a number)")
            return float(default)
        value = self.data[key]
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise ValueError(f"{self._key(key)} = {value!r}: expected a finite number")
        if value < minimum or (strict_minimum and value <= minimum) or value > maximum:
            low = ">" if strict_minimum else ">="
            raise ValueError(f"{self._key(key)} = {value!r}: expected {low} {minimum} and <= {maximum}")
        return float(value)

    def string(self, key: str, *, choices: Tuple[str, ...] = (), default: Any = None) -> str:
        self.used.add(key)
        if key not in self.data:
            if default is None:
                raise ValueError(f"{self._key(key)}: missing (expected a string)")
            return str(default)
        value = self.data[key]
        if not isinstance(value, str) or (choices and value not in choices):
            expected = f"one of {list(choices)}" if choices else "a string"
            raise ValueError(f"{self._key(key)} = {value!r}: expected {expected}")
        return value

    def boolean(self, key: str, *, default: Any = None) -> bool:
        self.used.add(key)
        if key not in self.data:
            if default is None:
                raise ValueError(f"{self._key(key)}: missing (expected true or false)")
            return bool(default)
        value = self.data[key]
        if not isinstance(value, bool):
            raise ValueError(f"{self._key(key)} = {value!r}: expected true or false")
        return value

    def numbers(self, key: str, default: Any = None) -> Tuple[float, ...]:
        self.used.add(key)
        if key not in self.data:
            if default is None:
                raise ValueError(f"{self._key(key)}: missing (expected a list of numbers)")
            return tuple(default)
        value = self.data[key]
        if not isinstance(value, list) or not all(
                isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in value):
            raise ValueError(f"{self._key(key)} = {value!r}: expected a list of finite numbers")
        return tuple(float(v) for v in value)

    def finish(self) -> None:
        unknown = sorted(set(self.data) - self.used)
        if unknown:
            raise ValueError(f"{self.path or '<root>'}: unknown keys {unknown}")


@dataclass(frozen=True)
class ResistanceConfig:
    rolling_resistance_coefficient: float  # [-]
    drag_area_m2: float                    # c_d * A [m^2]
    air_density_kg_m3: float               # [kg/m^3]


@dataclass(frozen=True)
class TruthTyreConfig:
    model: str                              # "magic_formula" or "brush"
    property_file: pathlib.Path             # .tir for the Magic Formula
    brush_cornering_stiffness_n_per_rad: float
    brush_reference_load_n: float
    trail_scaling: float = 1.0              # MF LTR [-]
    residual_torque_scaling: float = 1.0    # MF LRES [-]
    # Mount the file's tyre on its TYRESIDE and its mirror image on the other side (as MF tools do);
    # False: the same coefficients on both sides.
    mirror_other_side: bool = True
    # First-order slip-angle lag (Pacejka 2006 ch. 7): "property_file" (PTY1/PTY2 of a MF 5.2 file,
    # else relaxation_length_m), "fixed" (relaxation_length_m) or "off".
    relaxation: str = "off"
    relaxation_length_m: float = 0.45


@dataclass(frozen=True)
class ChassisConfig:
    """Where the true car differs from the configured one (what the estimator is told). Every
    entry's "off" value is the default, so a configuration without [chassis] is the ideal car."""

    toe_in_rad: Tuple[float, float] = (0.0, 0.0)   # static toe-in per front wheel (fl, fr) [rad]
    compliance_steer_rad_per_n: float = 0.0        # steer change per unit lateral force, out of the turn [rad/N]
    steering_ratio_error_fraction: float = 0.0     # true ratio = configured * (1 + this) [-]
    wheel_load_moment: bool = False                # the wheel load's moment about the steering axis in the truth


@dataclass(frozen=True)
class DriverConfig:
    yaw_rate_gain: float                    # [rad / (rad/s)]
    yaw_rate_integral_gain: float           # [1/s]
    path_gain: float                        # [1/m^2]
    heading_gain: float                     # [1/m per rad]
    steering_rate_limit: float              # [rad/s] at the road wheel


@dataclass(frozen=True)
class BusConfig:
    name: str
    dbc: str                                # file name under tyrefric/data/dbc
    interface: str                          # interface name in the candump log
    latency_s: float                        # measurement -> frame on the bus [s]


@dataclass(frozen=True)
class SimConfig:
    source: pathlib.Path
    vehicle_config_path: pathlib.Path
    vehicle: Dict[str, Any]                 # the estimator config's parsed TOML
    step_s: float
    preroll_s: float
    output_rate_hz: float
    resistance: ResistanceConfig
    truth_tyre: TruthTyreConfig
    driver: DriverConfig
    sensors: Dict[str, Dict[str, Any]]      # per sensor: validated numbers (SI)
    buses: Dict[str, BusConfig] = field(default_factory=dict)
    chassis: ChassisConfig = field(default_factory=ChassisConfig)

    def ideal_car(self, wheel_load_moment: bool = True) -> "SimConfig":
        """This configuration without the true car's deviations: no toe, compliance steer or
        steering-ratio error, no tyre relaxation, no sensor biases (noise, drift, the piezo reset,
        quantisation and the buses stay). ``wheel_load_moment`` keeps the physical jacking moment."""
        sensors = {name: {k: (0.0 if k.startswith("bias") else v) for k, v in values.items()}
                   for name, values in self.sensors.items()}
        return dataclasses.replace(self, chassis=ChassisConfig(wheel_load_moment=wheel_load_moment), sensors=sensors,
                                   truth_tyre=dataclasses.replace(self.truth_tyre, relaxation="off"))

    def with_truth_tyre(self, property_file, *, trail_scaling: float = 1.0,
                        residual_torque_scaling: float = 1.0) -> "SimConfig":
        """This configuration with the Magic Formula truth tyre from ``property_file`` (a .tir
        path), its scaling coefficients as the file has them unless given."""
        path = pathlib.Path(property_file)
        if not path.is_file():
            raise ValueError(f"truth_tyre.property_file = {str(path)!r}: file not found")
        tyre = dataclasses.replace(self.truth_tyre, model="magic_formula", property_file=path,
                                   trail_scaling=trail_scaling, residual_torque_scaling=residual_torque_scaling)
        return dataclasses.replace(self, truth_tyre=tyre)


# Sensor keys and their allowed ranges (all SI); values are documented in the TOML.
_SENSOR_KEYS: Dict[str, Dict[str, Tuple[float, float]]] = {
    "steering_wheel_angle": {"noise_std_rad": (0, 0.1), "bias_rad": (-0.5, 0.5)},
    "ay": {"noise_std_m_s2": (0, 5), "bias_m_s2": (-5, 5)},
    "yaw_rate": {"noise_std_rad_s": (0, 0.5), "bias_rad_s": (-0.5, 0.5)},
    "wheel_speed": {"noise_std_rad_s": (0, 5)},
    "optical_velocity": {"noise_std_m_s": (0, 2), "bias_m_s": (-2, 2)},
    "tie_rod": {"noise_std_n": (0, 1000), "drift_n_per_s": (-1000, 1000), "bias_n": (-5000, 5000),
                "drift_random_walk_n_per_sqrt_s": (0, 1000), "clip_v": (0.1, 100), "reset_duration_s": (0, 10)},
    "arm_angle": {"noise_std_rad": (0, 0.1), "adc_bits": (4, 24), "adc_full_scale_v": (0.1, 100),
                  "bias_rad": (-0.2, 0.2)},
}
_BUS_NAMES = ("vehicle", "optical", "tie_rod", "arm_angle")
# Sensor keys that may be absent (then 0: no bias).
_OPTIONAL_SENSOR_KEYS = {("tie_rod", "bias_n"), ("arm_angle", "bias_rad")}


def _read_vehicle_config(path: pathlib.Path) -> Dict[str, Any]:
    with open(path, "rb") as handle:
        return _toml.load(handle)


def load_sim_config(path: PathLike = DEFAULT_SIM_CONFIG) -> SimConfig:
    """Read and validate a simulation configuration (and the estimator config it names)."""
    path = pathlib.Path(path)
    with open(path, "rb") as handle:
        raw = _toml.load(handle)
    root = _Table(raw, "")
    version = root.number("schema_version", minimum=1, maximum=1)
    del version
    vehicle_name = root.string("vehicle_config")
    vehicle_path = pathlib.Path(vehicle_name)
    if not vehicle_path.is_absolute():
        vehicle_path = (path.parent / vehicle_path)
        if not vehicle_path.exists():
            vehicle_path = DATA_DIR / vehicle_name
    if not vehicle_path.exists():
        raise ValueError(f"vehicle_config = {vehicle_name!r}: file not found next to {path} or in {DATA_DIR}")

    integ = root.table("integration")
    step_s = integ.number("step_s", minimum=1e-4, maximum=0.01)
    preroll_s = integ.number("preroll_s", minimum=0.0, maximum=60.0)
    output_rate_hz = integ.number("output_rate_hz", minimum=10.0, maximum=10000.0)
    integ.finish()

    res = root.table("resistance")
    resistance = ResistanceConfig(
        rolling_resistance_coefficient=res.number("rolling_resistance_coefficient", minimum=0.0, maximum=0.1),
        drag_area_m2=res.number("drag_area_m2", minimum=0.0, maximum=5.0),
        air_density_kg_m3=res.number("air_density_kg_m3", minimum=0.0, maximum=2.0),
    )
    res.finish()

    tyre = root.table("truth_tyre")
    model = tyre.string("model", choices=("magic_formula", "brush"))
    tir = pathlib.Path(tyre.string("property_file"))
    if not tir.is_absolute():
        tir = (path.parent / tir) if (path.parent / tir).exists() else DATA_DIR / tir
    truth_tyre = TruthTyreConfig(
        model=model,
        property_file=tir,
        brush_cornering_stiffness_n_per_rad=tyre.number(
            "brush_cornering_stiffness_n_per_rad", minimum=0.0, maximum=1e6, strict_minimum=True),
        brush_reference_load_n=tyre.number("brush_reference_load_n", minimum=0.0, maximum=3e4, strict_minimum=True),
        trail_scaling=tyre.number("trail_scaling", minimum=0.0, maximum=5.0, strict_minimum=True),
        residual_torque_scaling=tyre.number("residual_torque_scaling", minimum=0.0, maximum=5.0),
        mirror_other_side=tyre.boolean("mirror_other_side", default=True),
        relaxation=tyre.string("relaxation", choices=("property_file", "fixed", "off"), default="off"),
        relaxation_length_m=tyre.number("relaxation_length_m", minimum=0.01, maximum=5.0, default=0.45),
    )
    tyre.finish()

    drv = root.table("driver")
    driver = DriverConfig(
        yaw_rate_gain=drv.number("yaw_rate_gain_rad_per_rad_s", minimum=0.0, maximum=10.0),
        yaw_rate_integral_gain=drv.number("yaw_rate_integral_gain_per_s", minimum=0.0, maximum=100.0),
        path_gain=drv.number("path_gain_per_m", minimum=0.0, maximum=10.0),
        heading_gain=drv.number("heading_gain", minimum=0.0, maximum=10.0),
        steering_rate_limit=drv.number("steering_rate_limit_rad_s", minimum=0.0, maximum=20.0, strict_minimum=True),
    )
    drv.finish()

    sens = root.table("sensors")
    sensors: Dict[str, Dict[str, Any]] = {}
    for name, keys in _SENSOR_KEYS.items():
        table = sens.table(name)
        values: Dict[str, Any] = {
            k: table.number(k, minimum=lo, maximum=hi, default=0.0 if (name, k) in _OPTIONAL_SENSOR_KEYS else None)
            for k, (lo, hi) in keys.items()}
        if name == "tie_rod":
            values["chain"] = table.string("chain", choices=("piezo", "strain_gauge"), default="piezo")
            values["reset_times_s"] = table.numbers("reset_times_s")
            if not values["reset_times_s"]:
                raise ValueError("sensors.tie_rod.reset_times_s: expected at least one reset time (the run starts with a reset)")
            if list(values["reset_times_s"]) != sorted(values["reset_times_s"]):
                raise ValueError(f"sensors.tie_rod.reset_times_s = {list(values['reset_times_s'])}: expected increasing times")
        if name == "arm_angle" and values["adc_bits"] != int(values["adc_bits"]):
            raise ValueError(f"sensors.arm_angle.adc_bits = {values['adc_bits']}: expected an integer")
        table.finish()
        sensors[name] = values
    sens.finish()

    chassis = ChassisConfig()
    if root.has("chassis"):
        ch = root.table("chassis")
        chassis = ChassisConfig(
            toe_in_rad=(ch.number("toe_in_fl_rad", minimum=-0.05, maximum=0.05, default=0.0),
                        ch.number("toe_in_fr_rad", minimum=-0.05, maximum=0.05, default=0.0)),
            compliance_steer_rad_per_n=ch.number("compliance_steer_rad_per_n", minimum=0.0, maximum=1e-4, default=0.0),
            steering_ratio_error_fraction=ch.number("steering_ratio_error_fraction", minimum=-0.3, maximum=0.3,
                                                    default=0.0),
            wheel_load_moment=ch.boolean("wheel_load_moment", default=False),
        )
        ch.finish()

    bus_table = root.table("buses")
    buses = {}
    for name in _BUS_NAMES:
        table = bus_table.table(name)
        buses[name] = BusConfig(
            name=name,
            dbc=table.string("dbc"),
            interface=table.string("interface"),
            latency_s=table.number("latency_s", minimum=0.0, maximum=1.0),
        )
        table.finish()
    bus_table.finish()
    root.finish()

    return SimConfig(
        source=path, vehicle_config_path=vehicle_path, vehicle=_read_vehicle_config(vehicle_path),
        step_s=step_s, preroll_s=preroll_s, output_rate_hz=output_rate_hz,
        resistance=resistance, truth_tyre=truth_tyre, driver=driver, sensors=sensors, buses=buses,
        chassis=chassis,
    )
