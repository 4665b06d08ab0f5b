"""The simulator's truth chain (issue 18): its own steering-axis moment balance, the tie-rod
sensor chains, the true car's deviations from the configured one, and the mirrored tyres."""

from __future__ import annotations

import dataclasses
import pathlib

import numpy as np
import pytest

import tyrefric
from tyrefric import geometry
from tyrefric import magic_formula as mf
from tyrefric.calibration import characteristic as char_workflow
from tyrefric.calibration._tyre_bench import sweeps_from_tir
from tyrefric.config import config_from_mapping, read_document
from tyrefric.sim import corner, simulate
from tyrefric.sim.config import load_sim_config
from tyrefric.sim.truth_tyre import MagicFormulaTruthTyre, worn_property_text

ROOT = pathlib.Path(__file__).resolve().parents[2]
SEDAN = ROOT / "tests" / "data" / "tyres" / "Sedan_Pac02Tire.tir"
SIM = pathlib.Path(tyrefric.__file__).resolve().parent / "sim"


def test_the_simulator_does_not_use_the_estimator_geometry():
    """Issue 18: sensor values must not come from the model the estimator inverts."""
    for path in SIM.glob("*.py"):
        text = path.read_text()
        for name in ("CornerKinematics", "tyrefric.geometry", "_core.geometry", "geometry.tie_rod_force",
                     "from tyrefric import geometry"):
            assert name not in text, f"{path.name} uses {name}"


@pytest.fixture(scope="module")
def absolute_config():
    """The reference car with the estimator's absolute wheel-load moment (to compare like with like)."""
    doc = read_document()
    doc["estimator"]["vertical_load_moment"] = "absolute"
    return config_from_mapping(doc)


POSES = [(0.0, 0.0), (0.0, 0.08), (0.07, -0.05), (0.3, 0.0), (-0.3, 0.05)]


@pytest.mark.parametrize("side", ["left", "right"])
def test_truth_geometry_against_the_estimator_geometry(absolute_config, side):
    """Same hard points, two implementations (numpy Rodrigues here, Eigen AngleAxis/quaternions in
    C++). They used to differ on purpose: the estimator carried the design contact point rigidly
    with the upright (at 0.3 rad steer 17-21 mm from the lowest point of the wheel, and below the
    ground) and applied Fy along the body's y. Both now put the ground forces at the lowest point
    of the steered, jounced wheel, Fy along the wheel's lateral direction, so at every pose they
    agree to rounding. What the estimator still cannot know is in the truth only: Fx (rolling
    resistance, drive), checked below to be what separates them."""
    truth = corner.corners_from_config(absolute_config)[side]
    fy, fz, mz = 3000.0, 5000.0, 40.0
    for steer, arm in POSES:
        m = truth.moments(arm, steer, 0.0, fy, fz, mz)
        force = float(geometry.tie_rod_force(absolute_config, side, fy, mz, fz, steer, arm))
        est = geometry.corner_moments(absolute_config, side, force, fy, fz, steer, arm)
        lever = geometry.tie_rod_pose(absolute_config, side, arm, steer)["lever_arm"]
        c = np.asarray(geometry.contact_point(absolute_config, side, arm, steer))
        assert m["lever_arm"][0] == pytest.approx(lever, abs=1e-12)
        assert np.linalg.norm(m["contact_point"][0] - c) < 1e-12
        assert m["lateral"][0] == pytest.approx(float(est["mz_caster"]), rel=1e-12, abs=1e-9)
        assert m["vertical"][0] == pytest.approx(float(est["mz_vertical"]), rel=1e-12, abs=1e-9)
        assert m["tie_rod_force"][0] == pytest.approx(force, rel=1e-12)
        # Rolling resistance (Fx = -0.012 Fz at the contact point) is a truth-only moment: a few N m.
        with_fx = truth.moments(arm, steer, -0.012 * fz, fy, fz, mz)
        assert 0.1 < abs(with_fx["total"][0] - m["total"][0]) < 10.0


@pytest.mark.parametrize("side", ["left", "right"])
def test_wheel_load_moment_is_the_virtual_work_of_lifting_the_wheel(side):
    """Independent check of e . ((P - A2) x Fz e_z): turning the wheel by d(steer) about the axis moves
    its lowest point up by dz, so the load's moment is Fz dz/d(steer) (envelope theorem: the lowest
    point of the turning wheel moves like the material point there)."""
    c = corner.corners_from_config(tyrefric.load_config())[side]
    fz, h = 4500.0, 1e-6
    for steer, arm in POSES:
        up = c.wheel(arm, steer + h)["contact"][0][2]
        down = c.wheel(arm, steer - h)["contact"][0][2]
        m = c.moments(arm, steer, 0.0, 0.0, fz, 0.0)
        assert m["vertical"][0] == pytest.approx(fz * (up - down) / (2 * h), rel=1e-5, abs=1e-6)


@pytest.fixture(scope="module")
def drives():
    """One short drive with the bundled (realistic) chain and its variants."""
    config = load_sim_config()
    ideal = dataclasses.replace(
        config, chassis=type(config.chassis)(),
        truth_tyre=dataclasses.replace(config.truth_tyre, relaxation="off"))
    return {
        "piezo": simulate("steady_low_mu", config, duration_s=1.0),
        "strain": simulate("steady_low_mu", config, duration_s=1.0, tie_rod_chain="strain_gauge"),
        "ideal": simulate("steady_low_mu", ideal, duration_s=1.0),
    }


def test_truth_columns_and_the_true_car(drives):
    sim = drives["piezo"]
    t, ch = sim.truth, sim.config.chassis
    # Toe and compliance steer: the true wheel angle is not delta (left toe-in steers right).
    steer_fl = t["delta"] - ch.toe_in_rad[0] - ch.compliance_steer_rad_per_n * t["fy_fl"]
    np.testing.assert_allclose(t["wheel_steer_angle_fl"], steer_fl, atol=2e-5)  # Fy one step (1 ms) old
    assert (t["wheel_steer_angle_fr"] - t["delta"]).abs().max() > 1e-3
    # The steering-wheel angle follows the true ratio, 3 % off the configured one.
    ratio = sim.config.vehicle["steering"]["ratio"] * (1 + ch.steering_ratio_error_fraction)
    np.testing.assert_allclose(t["steering_wheel_angle"], t["delta"] * ratio)
    # Relaxation: the effective slip angle lags the kinematic one (the file has no PTY: 0.45 m).
    assert (t["alpha_fl"] - t["alpha_kinematic_fl"]).abs().max() > 1e-5
    ideal = drives["ideal"].truth
    np.testing.assert_allclose(ideal["alpha_fl"], ideal["alpha_kinematic_fl"])
    np.testing.assert_allclose(ideal["wheel_steer_angle_fl"], ideal["delta"])
    assert (ideal["vertical_moment_fl"] == 0).all() and (t["vertical_moment_fl"].abs() > 10).all()


def test_piezo_chain_is_relative_to_its_reset_and_the_strain_gauge_absolute(drives):
    piezo, strain = drives["piezo"], drives["strain"]
    cfg = piezo.config.sensors["tie_rod"]
    t = piezo.sensors["t"].to_numpy()
    truth = np.interp(t - 0.001, piezo.truth["t"], piezo.truth["tie_rod_force_fl"])
    noise = 5 * cfg["noise_std_n"] + 40.0  # drift and random walk over 2 s, quantisation
    assert np.abs(piezo.sensors["tie_rod_force_fl"] - (truth - piezo.tie_rod_reset_force[0])).max() < noise
    assert abs(piezo.tie_rod_reset_force[0]) > 100.0  # the reset removes a real static force
    assert np.abs(strain.sensors["tie_rod_force_fl"] - (truth + cfg["bias_n"])).max() < noise
    assert (strain.truth["amplifier_operate"] == 1.0).all()


def test_right_tyre_is_the_mirror_image_and_the_characteristic_follows(tmp_path):
    """The Sedan file (TYRESIDE 'LEFT', asymmetric: PEY3 -10, PHY1, PVY1, QDZ6, QHZ1 != 0) on the
    simulated car: fr(alpha) = -fl(-alpha). A characteristic calibrated on the right tyre's own
    sweeps is the left one's with the Fy sign swapped, which is why one table (the left tyre's,
    read mirrored on the right wheel by the estimator) serves both sides."""
    tyre = MagicFormulaTruthTyre(SEDAN, mirror_other_side=True)
    alpha = np.radians(np.linspace(-10, 10, 81))
    fz, mu = np.full(alpha.shape, 4200.0), np.full(alpha.shape, 0.9)
    left, right = tyre.evaluate(alpha, fz, mu, "left"), tyre.evaluate(-alpha, fz, mu, "right")
    np.testing.assert_allclose(right.fy, -left.fy, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(right.mz, -left.mz, rtol=1e-12, atol=1e-9)
    assert np.max(np.abs(left.fy + tyre.evaluate(-alpha, fz, mu, "left").fy)) > 100.0  # asymmetric
    # Per-wheel evaluation of the vehicle: fl/rl left, fr/rr right.
    four = tyre.evaluate_wheels(np.tile(alpha[:, None], (1, 4)), np.full((81, 4), 4200.0), np.full((81, 4), 0.9))
    np.testing.assert_allclose(four.fy[1::4], tyre.evaluate(alpha, fz, mu, "right").fy)
    # The right tyre's own characteristic = the left one's with the sign swapped.
    right_text = tmp_path / "right.tir"
    right_text.write_text(SEDAN.read_text().replace("TYRESIDE                 = 'LEFT'",
                                                    "TYRESIDE                 = 'RIGHT'"))
    # A file measured on the right describes the right tyre; its left-mounted mirror is the Sedan file.
    sweeps_l = sweeps_from_tir(SEDAN, [4000.0], (0.8,))
    sweeps_r = sweeps_from_tir(right_text, [4000.0], (0.8,))
    np.testing.assert_allclose(sweeps_r[0].fy, -sweeps_l[0].fy[::-1], rtol=1e-9, atol=1e-6)
    mounted_right = mf.load(SEDAN).mounted_on("right")
    direct = mounted_right.evaluate(sweeps_l[0].slip_angle, 4000.0, 0.8)
    for sign in (1, -1):
        c_left = char_workflow.curve_from_sweep(sweeps_l[0], sweeps_l[0].mu, sign)
        sweep_right = dataclasses.replace(sweeps_l[0], fy=direct.fy, mz=direct.mz)
        c_right = char_workflow.curve_from_sweep(sweep_right, sweeps_l[0].mu, -sign)
        # Same curve (sampled on slightly different u grids: compare by interpolation).
        ul, tl = np.asarray(c_left.utilisation), np.asarray(c_left.apparent_trail)
        ur, tr = np.asarray(c_right.utilisation), np.asarray(c_right.apparent_trail)
        u = np.linspace(max(ul[0], ur[0]) + 0.1, min(ul[-1], ur[-1]), 30)
        np.testing.assert_allclose(np.interp(u, ur, tr), np.interp(u, ul, tl), atol=1e-4)  # 0.1 mm: resampling
        assert abs(ul[-1] - ur[-1]) < 0.01


def test_worn_variant_multiplies_the_files_own_scaling():
    text = SEDAN.read_text().replace("LTR                      = 1 ", "LTR                      = 0.5 ")
    worn = mf.MagicFormulaTyre.from_tir_text(worn_property_text(text)).coefficients
    assert worn["LKY"] == pytest.approx(0.88) and worn["LTR"] == pytest.approx(0.575)
    assert worn["LRES"] == pytest.approx(1.2)
    base = mf.MagicFormulaTyre.from_tir_text(text)
    a = np.radians(2.0)
    ratio = mf.MagicFormulaTyre.from_tir_text(worn_property_text(text)).evaluate(a, 4000.0).fy / base.evaluate(a, 4000.0).fy
    assert 0.85 < float(ratio) < 0.95  # cornering stiffness -12 % in the linear range


def test_with_truth_tyre_selects_a_property_file():
    config = load_sim_config().with_truth_tyre(SEDAN)
    assert config.truth_tyre.property_file == SEDAN and config.truth_tyre.trail_scaling == 1.0
    with pytest.raises(ValueError, match="file not found"):
        load_sim_config().with_truth_tyre(ROOT / "missing.tir")


def test_sedan_calibration_on_the_unmodified_file_loads(tmp_path, capsys):
    from tyrefric.cli import main

    out = tmp_path / "o.toml"
    assert main(["calibrate", "characteristic", str(SEDAN), "--config",
                 str(tyrefric.default_config_path()), "-o", str(out)]) == 0
    capsys.readouterr()
    assert tyrefric.load_config(out).to_dict()["tyre"]["characteristic"] == "table"
    # A grid that does not cover the wheel-load range fails before anything is written.
    bad = tmp_path / "bad.toml"
    assert main(["calibrate", "characteristic", str(SEDAN), "--config", str(tyrefric.default_config_path()),
                 "--loads", "3000,4000,5000", "-o", str(bad)]) != 0
    assert not bad.exists() and not list(tmp_path.glob(".bad.toml*"))
    # The estimator's loader's own words, through the shared validate-before-write of calibration/_io.py.
    assert "do not cover the required range" in capsys.readouterr().err
