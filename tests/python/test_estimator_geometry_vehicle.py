"""Geometry and vehicle functions from Python against the hand calculations of docs/method.md 2-3."""

from __future__ import annotations

import math

import numpy as np
import pytest

import tyrefric
from tyrefric import geometry, vehicle


@pytest.fixture(scope="module")
def config():
    return tyrefric.load_config()


def test_caster_and_kingpin_of_the_default_hard_points(config):
    # B1 - A2 = (-0.085, -0.145, 0.630): caster atan(0.085/0.63), kingpin atan(0.145/0.63).
    for side in ("left", "right"):
        axis = geometry.steering_axis(config, side, 0.0)
        assert math.degrees(axis["caster"]) == pytest.approx(math.degrees(math.atan(0.085 / 0.63)), abs=1e-9)
        assert math.degrees(axis["kingpin"]) == pytest.approx(math.degrees(math.atan(0.145 / 0.63)), abs=1e-9)
        assert round(math.degrees(axis["caster"]), 1) == 7.7
        assert round(math.degrees(axis["kingpin"]), 1) == 13.0


def test_tie_rod_lever_by_hand_and_force_round_trip(config):
    # Hand calculation in tests/cpp/geometry/test_steering_geometry.cpp: 0.135575 m, negative on the
    # left (a tension supports a clockwise aligning moment there).
    assert geometry.tie_rod_pose(config, "fl", 0.0, 0.0)["lever_arm"] == pytest.approx(-0.135575, abs=1e-5)
    assert geometry.tie_rod_pose(config, "fr", 0.0, 0.0)["lever_arm"] == pytest.approx(0.135575, abs=1e-5)
    fy, mz, fz = np.array([1500.0, -800.0]), np.array([-40.0, 20.0]), np.array([4000.0, 5000.0])
    steer, arm = np.array([0.05, -0.1]), np.array([0.02, -0.03])
    for side in ("fl", "fr"):
        force = geometry.tie_rod_force(config, side, fy, mz, fz, steer, arm)
        back = geometry.corner_moments(config, side, force, fy, fz, steer, arm)
        np.testing.assert_allclose(back["mz_tyre"], mz, rtol=1e-12, atol=1e-9)
        assert back["valid"].all()


def test_caster_moment_of_a_lateral_force(config):
    c = geometry.contact_point(config, "left", 0.0, 0.0)
    m = geometry.moment_about_axis(config, "left", 0.0, c, [0.0, 1000.0, 0.0])
    assert m == pytest.approx(-1000.0 * 0.01905 / math.sqrt(0.42515), rel=1e-12)


def test_vehicle_quantities_by_hand(config):
    # Sensor at (0, -0.85): vx = 20 + 0.5*(-0.85) = 19.575, vy = 0.1.
    v = vehicle.cg_velocity(config, 20.0, 0.1, 0.5)
    assert v["vx"] == pytest.approx(19.575) and v["vy"] == pytest.approx(0.1)
    f = vehicle.axle_lateral_forces(config, 5.0, 0.2, 0.05)
    assert f["fy_front"] * math.cos(0.05) + f["fy_rear"] == pytest.approx(1590.0 * 5.0)
    assert 1.09 * f["fy_front"] * math.cos(0.05) - 1.48 * f["fy_rear"] == pytest.approx(3156.6 * 0.2)
    s = vehicle.slip_angles(config, 20.0, 0.2, 0.3, 0.04)
    assert s["slip_angle_front"] == pytest.approx(0.01365) and s["slip_angle_rear"] == pytest.approx(0.0122)
    assert vehicle.steering_angle(config, 1.496)["wheel_angle"] == pytest.approx(0.1)
    load = vehicle.wheel_load(config, math.radians(4.0))
    assert load["fz"] == pytest.approx(514.0 * 9.80665) and not load["out_of_range"]
    assert vehicle.arm_angle_from_wheel_load(config, 514.0 * 9.80665) == pytest.approx(math.radians(4.0))
    assert vehicle.half_contact_length(config, 4021.0)["half_length"] == pytest.approx(0.06330)
    t = np.arange(2001) * 1e-3
    assert vehicle.yaw_acceleration(config, t, 0.4 * t)[-1] == pytest.approx(0.4, rel=1e-9)
