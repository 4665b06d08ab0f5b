"""[tyre.characteristic] kind = "table" through the estimator (issue 8): the bundled calibrated
config is what the calibration command produces, loads through the one C++ loader, and in a
steady-state closed loop with the Magic Formula truth tyre (forward MF, the estimator's corner
geometry run backwards) the calibrated inversion recovers mu where the thesis' brush does not."""

from __future__ import annotations

import logging
import math
import pathlib

import numpy as np
import pandas as pd
import pytest

import tyrefric
from tyrefric import geometry, vehicle
from tyrefric import magic_formula as mf
from tyrefric.cli import main as cli_main
from tyrefric.config import read_document

log = logging.getLogger(__name__)

DATA = pathlib.Path(tyrefric.__file__).resolve().parent / "data"
CALIBRATED = DATA / "golf_mk5_variant_calibrated.toml"
# The simulator's truth tyre: the bundled property file with the aligning moment halved
# (sim_golf_mk5.toml [truth_tyre] trail_scaling, residual_torque_scaling).
TRUTH_SCALING = {"LTR": 0.5, "LRES": 0.5}
REGENERATE = ["calibrate", "characteristic", str(mf.DEFAULT_PROPERTY_FILE), "--config",
              str(DATA / "golf_mk5_variant.toml"), "--loads", "1900,3000,4000,5000,6000,7000",
              "--tir-scaling", "LTR=0.5,LRES=0.5", "--min-slope", "0.005"]


def _toml(path):
    import tomllib

    with open(path, "rb") as f:
        return tomllib.load(f)


def _thesis_split(path):
    import tomllib

    with open(path, "rb") as f:
        doc = tomllib.load(f)
    doc["estimator"]["lateral_force_split"] = "load"
    doc["estimator"]["model_error"] = {"lateral_force_relative": 0.0, "trail_relative": 0.0}
    # Exact frames (the reset state is the calibrated one): no reset spread, a clean chain's
    # sigma_Mz, so that samples at u 0.6 keep a bounded upper end (docs/method.md 6).
    doc["estimator"].pop("vertical_load_reset_moment_std_nm", None)
    doc["estimator"]["input_std"]["aligning_moment_nm"] = 0.5
    return tyrefric.config_from_mapping(doc, str(path))


def _straight_ahead(config, toes, scalings=(0.3, 0.6, 1.0)):
    """The bundled truth tyre's (left) straight-ahead forces at the reset load, per (toe-in,
    friction scaling), independently of the calibration code: the Magic Formula at the slip angle
    alpha0 = -toe - c_s Fy(alpha0) its toe-in and compliance steer hold it at (solved by
    bracketing); and c, the caster moment per newton of Fy at the reset pose, so that the reset
    moment is M = c Fy0 + Mz0 (docs/method.md 3)."""
    from scipy.optimize import brentq

    compliance = config.to_dict()["steering"]["compliance_steer"]
    reset_load = config.to_dict()["estimator"]["vertical_load_reset_load"]
    tyre = mf.load(mf.DEFAULT_PROPERTY_FILE, TRUTH_SCALING).mounted_on("left")
    pose = geometry.corner_moments(config, "left", 0.0, 1000.0, reset_load, 0.0,
                                   vehicle.arm_angle_from_wheel_load(config, reset_load))
    c = float(pose["mz_caster"]) / (float(pose["mz_pneumatic"]) / float(pose["mz_tyre"])) / 1000.0
    forces = {}
    for toe in toes:
        for scaling in scalings:
            def steer_residual(a, scaling=scaling, toe=toe):
                return a + toe + compliance * float(tyre.evaluate(np.array([a]), reset_load, scaling).fy[0])

            alpha0 = brentq(steer_residual, -5.0 * abs(toe) - 0.01, 5.0 * abs(toe) + 0.01, xtol=1e-12)
            if toe > 0.0:
                assert -toe < alpha0 < -0.5 * toe  # compliance gives back part of the toe's slip
            r = tyre.evaluate(np.array([alpha0]), reset_load, scaling)
            forces[(toe, scaling)] = (float(r.fy[0]), float(r.mz[0]))
    return c, forces


def test_bundled_calibrated_config_equals_a_fresh_regeneration(tmp_path, capsys):
    out = tmp_path / "calibrated.toml"
    assert cli_main(REGENERATE + ["-o", str(out)]) == 0
    capsys.readouterr()
    fresh, bundled = _toml(out), _toml(CALIBRATED)
    assert fresh == bundled  # the command in docs/characteristic.md regenerates the file
    # ... and it is the default car with only the characteristic and the tyre's own cornering
    # stiffness (for the slip-angle split) replaced.
    default = _toml(DATA / "golf_mk5_variant.toml")
    assert default["tyre"]["characteristic"] == {"kind": "brush"}
    assert fresh["tyre"]["cornering_stiffness"]["fz_n"] != default["tyre"]["cornering_stiffness"]["fz_n"]
    del default["tyre"]["characteristic"], fresh["tyre"]["characteristic"]
    del default["tyre"]["cornering_stiffness"], fresh["tyre"]["cornering_stiffness"]
    # ... and, for the piezo chain, the tyre's straight-ahead forces at the reset load (what the
    # chain's zero removes besides the wheel-load moment): the Magic Formula at the left wheel's
    # straight-ahead slip angle, where its toe-in and compliance steer hold it
    # (alpha0 = -toe - c_s Fy(alpha0), solved here by bracketing), on a surface of unknown friction
    # (docs/method.md 3): the midpoint of the extreme reset moments M = c Fy0 + Mz0 over the
    # characteristic's friction scalings, sigma = half-range / sqrt(3).
    config = tyrefric.load_config(DATA / "golf_mk5_variant.toml")
    steering = config.to_dict()["steering"]
    assert steering["toe_in"] > 0.0 and steering["compliance_steer"] > 0.0  # the bundled car has both
    c, forces = _straight_ahead(config, (steering["toe_in"],))
    forces = {scaling: f for (_, scaling), f in forces.items()}
    moment = {k: c * fy0 + mz0 for k, (fy0, mz0) in forces.items()}
    lo, hi = min(moment, key=moment.get), max(moment, key=moment.get)
    est = fresh["estimator"]
    assert est.pop("vertical_load_reset_lateral_force_n") == pytest.approx(
        0.5 * (forces[lo][0] + forces[hi][0]), abs=2e-3)
    assert est.pop("vertical_load_reset_aligning_moment_nm") == pytest.approx(
        0.5 * (forces[lo][1] + forces[hi][1]), abs=2e-4)
    assert est.pop("vertical_load_reset_moment_std_nm") == pytest.approx(
        (moment[hi] - moment[lo]) / (2.0 * np.sqrt(3.0)), abs=2e-4)
    assert abs(forces[1.0][1]) > 1.0  # the residual torque the reset removes is real
    assert moment[hi] - moment[lo] > 1.0  # ... and it changes with the friction level
    # The table's trail error in use replaces the base config's (calibrate characteristic --trail-error).
    from tyrefric.calibration.characteristic import TRAIL_ERROR_IN_USE

    assert est["model_error"].pop("trail_relative") == TRAIL_ERROR_IN_USE
    default["estimator"]["model_error"].pop("trail_relative")
    # ... and reads the samples it cannot invert against the estimate (docs/method.md 6, "Lower
    # bounds as measurements"), which the brush default does not.
    assert est["fusion"].pop("linearise_lower_bounds") is True
    assert default["estimator"]["fusion"].pop("linearise_lower_bounds") is False
    assert fresh == default


def test_a_toe_tolerance_widens_the_reset_state_over_the_alignment_spec(tmp_path, capsys):
    """calibrate characteristic --toe-tolerance-deg: a car whose toe is known only to its alignment
    spec (docs/method.md 8) gets the reset state over the nominal toe-in and both ends of the
    tolerance, each at every friction scaling: the midpoint of the extreme reset moments, sigma =
    half-range / sqrt(3), against the Magic Formula directly (_straight_ahead)."""
    config = tyrefric.load_config(DATA / "golf_mk5_variant.toml")
    toe = config.to_dict()["steering"]["toe_in"]
    out = tmp_path / "tolerant.toml"
    assert cli_main(REGENERATE + ["--toe-tolerance-deg", repr(math.degrees(toe)), "-o", str(out)]) == 0
    assert "toe-in within +-5.0'" in capsys.readouterr().out
    c, forces = _straight_ahead(config, (0.0, toe, 2.0 * toe))
    moment = {k: c * fy0 + mz0 for k, (fy0, mz0) in forces.items()}
    lo, hi = min(moment, key=moment.get), max(moment, key=moment.get)
    assert {lo[0], hi[0]} == {0.0, 2.0 * toe}  # the extremes are at the tolerance's ends
    est = _toml(out)["estimator"]
    assert est["vertical_load_reset_lateral_force_n"] == pytest.approx(0.5 * (forces[lo][0] + forces[hi][0]), abs=2e-3)
    assert est["vertical_load_reset_aligning_moment_nm"] == pytest.approx(
        0.5 * (forces[lo][1] + forces[hi][1]), abs=2e-4)
    assert est["vertical_load_reset_moment_std_nm"] == pytest.approx(
        (moment[hi] - moment[lo]) / (2.0 * np.sqrt(3.0)), abs=2e-4)
    # The toe moves the reset moment by about as much as the friction level: the sigma doubles.
    nominal = _toml(CALIBRATED)["estimator"]["vertical_load_reset_moment_std_nm"]
    assert est["vertical_load_reset_moment_std_nm"] > 1.8 * nominal
    # Nothing else of the calibration changes.
    bundled = _toml(CALIBRATED)
    tolerant = _toml(out)
    for key in ("vertical_load_reset_lateral_force_n", "vertical_load_reset_aligning_moment_nm",
                "vertical_load_reset_moment_std_nm"):
        del bundled["estimator"][key], tolerant["estimator"][key]
    assert tolerant == bundled



def test_a_bad_toe_tolerance_from_python_names_the_argument_not_the_cli_option():
    from tyrefric.calibration.characteristic import TyreBenchError, piezo_reset_state

    config = tyrefric.load_config(DATA / "golf_mk5_variant.toml")
    with pytest.raises(TyreBenchError, match=r"^piezo_reset_state: toe_tolerance \(in degrees\) 1\.14592: "
                                             r"expected 0 to 0\.5 deg"):
        piezo_reset_state(config, mf.DEFAULT_PROPERTY_FILE, toe_tolerance=0.02)

def test_load_config_reads_the_table_and_config_from_mapping_agrees():
    cfg = tyrefric.load_config(CALIBRATED)
    tyre = cfg.to_dict()["tyre"]
    assert tyre["characteristic"] == "table"
    table = tyre["characteristic_table"]
    assert "pacejka2006_205_60R15.tir" in table["provenance"] and "LTR = 0.5" in table["provenance"]
    assert len(table["curves"]) == 36
    assert table["required_load"] == pytest.approx([200 * 9.80665, 700 * 9.80665])
    assert tyrefric.load_config().to_dict()["tyre"]["characteristic_table"] is None
    # The parsed document written back (array of inline tables) goes through the same loader.
    again = tyrefric.config_from_mapping(read_document(CALIBRATED)).to_dict()["tyre"]["characteristic_table"]
    assert again["curves"][7]["apparent_trail"] == table["curves"][7]["apparent_trail"]
    doc = read_document(CALIBRATED)
    doc["tyre"]["characteristic"]["curve"][5]["fy_sign"] = 3
    with pytest.raises(tyrefric.ConfigError, match=r"^tyre\.characteristic\.curve\[5\]\.fy_sign: expected -1, 0 or 1, got 3$"):
        tyrefric.config_from_mapping(doc)
    doc = read_document(CALIBRATED)
    doc["sensors"]["wheel_load"]["valid_kg"] = [190.0, 650.0]
    with pytest.raises(tyrefric.ConfigError) as info:
        tyrefric.config_from_mapping(doc)
    assert str(info.value) == ("tyre.characteristic: loads 1900 ... 7000 N do not cover the required range "
                               "1863.26 ... 6374.32 N")
    assert info.value.key_path == "tyre.characteristic"


@pytest.fixture(scope="module")
def truth_tyre():
    return mf.load(mf.DEFAULT_PROPERTY_FILE, TRUTH_SCALING)


def mf_cornering(config, tyre, vx, radius, u_fl, u_fr, n=150, dt=0.01):
    """Steady cornering samples with the Magic Formula tyre at utilisations u_fl, u_fr; returns
    the frame and each wheel's truth mu = |PDY1 + PDY2 dfz| LMUY * scaling at its load.
    Vehicle as in test_estimator.cornering (steady circle, load-transfer loads, bicycle-model
    axle force split by load); the slip angle is found on the MF's Fy(alpha) up to its peak."""
    d = config.to_dict()
    p = d["vehicle"]
    r = vx / radius
    ay = vx * r
    delta = p["wheelbase"] / radius
    beta = -0.005 * np.sign(radius)
    loads = vehicle.load_transfer_wheel_loads(config, ay)
    fy_front = p["mass"] * ay * p["cg_to_rear_axle"] / (p["wheelbase"] * math.cos(delta))
    fz = np.array([loads["fz_fl"], loads["fz_fr"]])
    fy = fy_front * fz / fz.sum()
    mu = np.abs(fy) / fz / np.array([u_fl, u_fr])
    mz = np.zeros(2)
    alpha = np.sign(fy[0]) * np.radians(np.linspace(0.0, 15.0, 6001))
    for i in range(2):
        # The right tyre is the left one's mirror image (TYRESIDE), as on the car and in the simulator.
        mounted = tyre.mounted_on("left" if i == 0 else "right")
        scaling = mu[i] / float(tyre.friction_coefficient(fz[i], 1.0))
        sweep = mounted.evaluate(alpha, fz[i], scaling)
        peak = int(np.argmax(np.abs(sweep.fy)))
        assert abs(fy[i]) < abs(sweep.fy[peak]), "utilisation beyond the tyre's peak"
        mz[i] = np.interp(abs(fy[i]), np.abs(sweep.fy[:peak + 1]), sweep.mz[:peak + 1])
        assert float(tyre.friction_coefficient(fz[i], scaling)) == pytest.approx(mu[i], rel=1e-12)
    arm = vehicle.arm_angle_from_wheel_load(config, fz)
    force = [float(geometry.tie_rod_force(config, side, fy[i], mz[i], fz[i], delta, arm[i]))
             for i, side in enumerate(("fl", "fr"))]
    sensor = vehicle.sensor_velocity(config, vx, beta * vx, r)
    row = {
        "steering_wheel_angle": delta * d["steering"]["ratio"], "ay": ay, "yaw_rate": r,
        "vx_sensor": float(sensor["vx_sensor"]), "vy_sensor": float(sensor["vy_sensor"]),
        "tie_rod_force_fl": force[0], "tie_rod_force_fr": force[1],
        "arm_angle_fl": float(arm[0]), "arm_angle_fr": float(arm[1]),
    }
    frame = pd.DataFrame({k: np.full(n, v) for k, v in row.items()})
    frame.insert(0, "t", np.arange(n) * dt)
    return frame, mu, fz


# u inside the table's observable range at these loads (docs/characteristic.md): Fy > 0 of the
# left-mounted tyre 0.45 ... 0.95, Fy < 0 starts later and ends earlier. The right tyre is the
# mirror image, so in either turn one front wheel works on each branch: only u on both.
CASES = [(radius, u) for radius in (40.0, -40.0) for u in (0.6, 0.7, 0.8, 0.85)]


@pytest.mark.parametrize("radius,u", CASES)
def test_closed_loop_with_the_mf_truth_calibrated_within_two_percent_brush_reported(truth_tyre, radius, u):
    # The frames below share the axle force by wheel load (thesis 6.6) and are exact: the estimators
    # run that same split without model error, so the table's own inversion is what is measured.
    calibrated = tyrefric.Estimator(_thesis_split(CALIBRATED))
    thesis = tyrefric.Estimator(_thesis_split(DATA / "golf_mk5_variant.toml"))
    frame, mu, fz = mf_cornering(calibrated.config, truth_tyre, 12.0, radius, u, u)
    cal = calibrated.run(frame).iloc[-1]
    bru = thesis.run(frame).iloc[-1]
    blocking = int(tyrefric.estimator.BLOCKING_FLAGS)
    for i, w in enumerate(("fl", "fr")):
        # 2 %: the table's own interpolation error over loads and friction levels (at most
        # 1.6 % in docs/characteristic.md); the geometry round trip is exact and the fusion
        # converges to the per-sample value in steady state.
        assert int(cal[f"flags_{w}"]) & blocking == 0, (w, tyrefric.estimator.decode_flags(int(cal[f"flags_{w}"])))
        assert cal[f"mu_potential_{w}"] == pytest.approx(mu[i], rel=0.02), (w, fz[i])
        brush_ok = int(bru[f"flags_{w}"]) & blocking == 0
        log.info("R %+.0f m, u %.2f, %s: Fz %.0f N, truth mu %.3f, calibrated %+.2f %%, brush %s", radius, u, w,
                 fz[i], mu[i], 100 * (cal[f"mu_potential_{w}"] / mu[i] - 1),
                 f"{100 * (bru[f'mu_potential_{w}'] / mu[i] - 1):+.1f} %" if brush_ok else "not observable")


def test_scaling_override_halves_the_aligning_moment_and_bad_names_are_rejected(truth_tyre, tmp_path, capsys):
    # Mz = -t Fy + Mzr with t proportional to LTR and Mzr to LRES: both 0.5 halve Mz, Fy unchanged.
    published = mf.load()
    alpha = np.radians([-6.0, -2.0, 1.0, 4.0])
    a, b = published.evaluate(alpha, 4500.0, 0.8), truth_tyre.evaluate(alpha, 4500.0, 0.8)
    np.testing.assert_allclose(b.fy, a.fy, rtol=1e-13)
    np.testing.assert_allclose(b.mz, 0.5 * a.mz, rtol=1e-12)
    with pytest.raises(ValueError, match="scaling coefficient 'ltr'"):
        mf.load(mf.DEFAULT_PROPERTY_FILE, {"ltr": 0.5})
    assert cli_main(REGENERATE + ["--tir-scaling", "LTR:0.5", "-o", str(tmp_path / "unused.toml")]) != 0
    assert "--tir-scaling 'LTR:0.5': expected NAME=VALUE" in capsys.readouterr().err
    assert not (tmp_path / "unused.toml").exists()
