"""Vehicle quantities of a configured car (docs/method.md 2); scalars and arrays broadcast."""

from __future__ import annotations

from tyrefric import _core
from tyrefric._arrays import broadcast_named, reshape_all

_veh = _core.vehicle


def _single(value, shape):
    return reshape_all({"v": value}, shape)["v"]


def steering_angle(config, steering_wheel_angle) -> dict:
    """Road-wheel angle delta [rad] and an out-of-range mark (table clamped / non-finite)."""
    shape, x = broadcast_named(steering_wheel_angle=steering_wheel_angle)
    return reshape_all(_veh.steering_angle_batch(config, x["steering_wheel_angle"]), shape)


def steering_wheel_angle(config, wheel_angle):
    """Inverse of steering_angle [rad]."""
    shape, x = broadcast_named(wheel_angle=wheel_angle)
    return _single(_veh.steering_wheel_angle_batch(config, x["wheel_angle"]), shape)


def cg_velocity(config, vx_sensor, vy_sensor, yaw_rate) -> dict:
    """CG velocity from the optical sensor: vx = vx_s + r y_s, vy = vy_s - r x_s."""
    shape, x = broadcast_named(vx_sensor=vx_sensor, vy_sensor=vy_sensor, yaw_rate=yaw_rate)
    return reshape_all(_veh.cg_velocity_batch(config, x["vx_sensor"], x["vy_sensor"], x["yaw_rate"]), shape)


def sensor_velocity(config, vx, vy, yaw_rate) -> dict:
    """What the optical sensor reads for a CG velocity (inverse of cg_velocity)."""
    shape, x = broadcast_named(vx=vx, vy=vy, yaw_rate=yaw_rate)
    return reshape_all(_veh.sensor_velocity_batch(config, x["vx"], x["vy"], x["yaw_rate"]), shape)


def axle_lateral_forces(config, ay, yaw_acceleration, steering_angle) -> dict:
    """Bicycle-model Fy_F, Fy_R [N] (thesis 6.1-6.5)."""
    shape, x = broadcast_named(ay=ay, yaw_acceleration=yaw_acceleration, steering_angle=steering_angle)
    return reshape_all(_veh.axle_lateral_forces_batch(config, x["ay"], x["yaw_acceleration"], x["steering_angle"]),
                       shape)


def slip_angles(config, vx, vy, yaw_rate, steering_angle) -> dict:
    """beta, alpha_F, alpha_R [rad] (thesis 6.7, small angles)."""
    shape, x = broadcast_named(vx=vx, vy=vy, yaw_rate=yaw_rate, steering_angle=steering_angle)
    return reshape_all(_veh.slip_angles_batch(config, x["vx"], x["vy"], x["yaw_rate"], x["steering_angle"]), shape)


def split_by_load(fy_front, fz_fl, fz_fr) -> dict:
    """Front-axle force split to the wheels in proportion to load (thesis 6.6)."""
    shape, x = broadcast_named(fy_front=fy_front, fz_fl=fz_fl, fz_fr=fz_fr)
    return reshape_all(_veh.split_by_load_batch(x["fy_front"], x["fz_fl"], x["fz_fr"]), shape)


def wheel_load(config, arm_angle) -> dict:
    """Wheel load [N] from the arm-angle table, with an out-of-range mark."""
    shape, x = broadcast_named(arm_angle=arm_angle)
    return reshape_all(_veh.wheel_load_batch(config, x["arm_angle"]), shape)


def arm_angle_from_wheel_load(config, fz):
    """Inverse of the arm-angle table: the arm angle [rad] giving load fz [N] (for simulation)."""
    shape, x = broadcast_named(fz=fz)
    return _single(_veh.arm_angle_from_wheel_load_batch(config, x["fz"]), shape)


def load_transfer_wheel_loads(config, ay) -> dict:
    """Model-based front wheel loads [N]: static split plus lateral transfer."""
    shape, x = broadcast_named(ay=ay)
    return reshape_all(_veh.load_transfer_wheel_loads_batch(config, x["ay"]), shape)


def yaw_acceleration(config, t, yaw_rate):
    """The estimator's causal yaw-acceleration filter run over a record [rad/s^2]."""
    shape, x = broadcast_named(t=t, yaw_rate=yaw_rate)
    return _single(_veh.yaw_acceleration_batch(config, x["t"], x["yaw_rate"]), shape)


def half_contact_length(config, fz) -> dict:
    """Half contact length a(Fz) [m] the inversion uses (footprint or 3 t0), with an extrapolation mark."""
    shape, x = broadcast_named(fz=fz)
    return reshape_all(_veh.half_contact_length_batch(config, x["fz"]), shape)
