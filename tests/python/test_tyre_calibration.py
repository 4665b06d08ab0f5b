"""The trail and characteristic calibration workflows: known answers, CLI, config copy, errors."""

from __future__ import annotations

import argparse
import sys

import numpy as np
import pandas as pd
import pytest

from tyrefric import brush
from tyrefric import magic_formula as mf
from tyrefric.calibration import characteristic as char_workflow
from tyrefric.calibration import trail as trail_workflow
from tyrefric.calibration._tyre_bench import TyreBenchError, read_sweeps

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

CONFIG = mf.DEFAULT_PROPERTY_FILE.parent / "golf_mk5_variant.toml"


def _run(register, argv):
    parser = argparse.ArgumentParser(prog="tyrefric calibrate")
    sub = parser.add_subparsers(dest="workflow", required=True)
    register(sub)
    args = parser.parse_args(argv)
    return args.func(args)


def _brush_bench(path, half_lengths):
    """Bench sweeps of the brush model (mu 1, C_alpha 60 kN/rad): t0 = a/3 exactly."""
    rows = []
    alpha_deg = np.unique(np.concatenate([np.linspace(-8.0, 8.0, 161), np.linspace(-0.05, 0.05, 21)]))
    for fz, a in half_lengths.items():
        f = brush.forward(1.0, fz, a, np.radians(alpha_deg), 60000.0)
        rows.append(pd.DataFrame({"fz_n": fz, "slip_angle_deg": alpha_deg, "fy_n": f.fy, "mz_nm": f.mz}))
    pd.concat(rows).to_csv(path, index=False)


def test_trail_from_brush_bench_data_recovers_a(tmp_path):
    bench = tmp_path / "bench.csv"
    truth = {2000.0: 0.045, 4000.0: 0.060, 6000.0: 0.075}
    _brush_bench(bench, truth)
    # The brush's trail is a/3 (1 - O(1 - lambda)); over |alpha| <= 0.02 deg, theta = C/(3 mu Fz) <= 10
    # gives 1 - lambda <= 0.0035 and a least-squares slope within 1 % of a/3.
    result = trail_workflow.calibrate(read_sweeps(bench), linear_range_deg=0.02)
    np.testing.assert_allclose(result.effective_half_length_m, list(truth.values()), rtol=0.01)
    np.testing.assert_allclose(result.cornering_stiffness_n_per_rad, 60000.0, rtol=0.01)


def test_trail_from_the_bundled_noisy_brush_record():
    import json

    bench = mf.DEFAULT_PROPERTY_FILE.parent / "bench"
    truth = json.loads((bench / "tyre_truths.json").read_text())["tyre_brush_sweeps.csv"]
    linear_range_deg = 0.1
    result = trail_workflow.calibrate_source(bench / "tyre_brush_sweeps.csv", linear_range_deg=linear_range_deg)
    for fz, a_eff, t_std in zip(result.fz_n, result.effective_half_length_m, result.trail_std_m):
        a = truth["half_length_m"][f"{fz:.0f}"]
        # The least-squares slope over |alpha| <= 0.1 deg lies between the brush's trail at
        # zero slip (a/3) and at the range's edge (lambda = 1 - theta tan 0.1 deg), give or
        # take the noise: 3 standard errors of t0, times 3 for a_eff.
        theta = truth["cornering_stiffness_n_per_rad"] / (3.0 * truth["mu"] * fz)
        lam = 1.0 - theta * np.tan(np.radians(linear_range_deg))
        a_edge = 3.0 * a * lam ** 3 / (1.0 + lam + lam ** 2)
        assert a_edge - 9.0 * t_std <= a_eff <= a + 9.0 * t_std, (fz, a_eff, a, a_edge, t_std)
        assert 9.0 * t_std < 0.05 * a  # the bound is tight enough to mean something


def test_trail_cli_from_tir_writes_config_and_plot(tmp_path):
    out, png = tmp_path / "out.toml", tmp_path / "trail.png"
    assert _run(trail_workflow.register, ["trail", str(mf.DEFAULT_PROPERTY_FILE), "--config", str(CONFIG),
                                          "-o", str(out), "--plot", str(png), "--loads", "3000,4000,5000",
                                          "--use"]) == 0
    config = tomllib.loads(out.read_text())
    assert config["tyre"]["half_length_source"] == "effective_trail"
    assert config["tyre"]["zero_slip_trail"]["fz_n"] == [3000.0, 4000.0, 5000.0]
    # At FNOMIN the trail part's Dt = Fz R0/Fz0 QDZ1 = 31.3 mm; the shifts and the slope of
    # Mzr make the measured ratio a little smaller (hand: t(alpha = 0) = 31.3 mm * cos terms ~ 1).
    t0 = config["tyre"]["zero_slip_trail"]["trail_m"][1]
    assert 0.029 < t0 < 0.0313
    assert png.stat().st_size > 10000
    with pytest.raises(ValueError, match="exists; refusing to overwrite"):
        _run(trail_workflow.register, ["trail", str(mf.DEFAULT_PROPERTY_FILE), "--config", str(CONFIG),
                                       "-o", str(out)])


def test_characteristic_cli_writes_a_table_that_loads(tmp_path):
    out, png = tmp_path / "out.toml", tmp_path / "char.png"
    assert _run(char_workflow.register, ["characteristic", str(mf.DEFAULT_PROPERTY_FILE), "--config", str(CONFIG),
                                         "-o", str(out), "--plot", str(png), "--loads", "1900,7000",
                                         "--points", "31"]) == 0
    section = tomllib.loads(out.read_text())["tyre"]["characteristic"]
    assert section["kind"] == "table"
    assert "pacejka2006_205_60R15.tir" in section["provenance"]
    assert len(section["curve"]) == 2 * 3 * 2
    assert all(len(c["utilisation"]) == 31 for c in section["curve"])
    # The written table, as the estimator's loader reads it (the loads cover sensors.wheel_load.valid_kg).
    loaded = char_workflow.from_config(out)
    direct = char_workflow.calibrate_source(mf.DEFAULT_PROPERTY_FILE, [1900.0, 7000.0], points=31).characteristic()
    tyre = mf.load()
    r = tyre.evaluate(np.radians([1.0, 2.0, -2.0]), 4000.0, 0.6)
    a, b = loaded.invert(r.fy, r.mz, 4000.0), direct.invert(r.fy, r.mz, 4000.0)
    np.testing.assert_allclose(a.mu_potential_fy, b.mu_potential_fy, rtol=1e-6)
    assert png.stat().st_size > 10000
    # The rest of the config survives untouched.
    assert tomllib.loads(out.read_text())["vehicle"] == tomllib.loads(CONFIG.read_text())["vehicle"]


def test_the_calibrated_force_curve_is_the_magic_formulas_up_to_its_peak(tmp_path):
    """The table's Fy(alpha; Fz, mu) (the slip-angle split's force law, docs/characteristic.md),
    written by the CLI and read back by the estimator's loader, against the property file itself at
    slip angles, loads and friction levels off the table's grid: within 2 % of mu Fz up to the
    force peak (where the table ends), at friction levels between its curves and beyond them."""
    out = tmp_path / "out.toml"
    assert _run(char_workflow.register, ["characteristic", str(mf.DEFAULT_PROPERTY_FILE), "--config", str(CONFIG),
                                         "-o", str(out), "--loads", "1900,3000,4000,5000,6000,7000"]) == 0
    curves = tomllib.loads(out.read_text())["tyre"]["characteristic"]["curve"]
    assert all(len(c["slip_angle_rad"]) == len(c["utilisation"]) for c in curves)
    table = char_workflow.from_config(out)
    assert table.has_force_curve
    tyre = mf.load()
    compared = 0
    for side in ("left", "right"):
        mounted = tyre.mounted_on(side)
        for fz in (2500.0, 4490.0, 6500.0):
            for scaling in (0.35, 0.5, 0.8, 1.0, 1.15):
                mu = float(mounted.friction_coefficient(fz, scaling))
                grid = np.radians(np.linspace(0.05, 15.0, 600))
                peak = grid[int(np.argmax(np.abs(mounted.evaluate(grid, fz, scaling).fy)))]
                for sign in (1.0, -1.0):
                    alpha = sign * np.radians(np.array([0.13, 0.4, 0.7, 1.1, 1.7, 2.3, 3.1, 4.4, 6.0]))
                    alpha = alpha[np.abs(alpha) <= peak]
                    expected = mounted.evaluate(alpha, fz, scaling).fy
                    # The table is the left tyre's; the right one reads it mirrored, as the estimator does.
                    got = table.lateral_force(alpha, fz, mu) if side == "left" else -table.lateral_force(-alpha, fz, mu)
                    assert np.all(np.sign(got) == sign)
                    np.testing.assert_allclose(got, expected, atol=0.02 * mu * fz,
                                               err_msg=f"{side} Fz {fz} scaling {scaling}")
                    compared += alpha.size
    assert compared > 300
    assert not char_workflow.from_config(CONFIG).has_force_curve  # the brush default has none


def test_characteristic_from_the_bundled_mf_record():
    bench = mf.DEFAULT_PROPERTY_FILE.parent / "bench"
    result = char_workflow.calibrate_source(bench / "tyre_mf_sweeps.csv")
    assert result.sign_split_kept and not result.mu_axis_kept
    tyre = mf.load()
    r = tyre.evaluate(np.radians([1.5, 3.0, -3.5]), 4000.0, 1.0)
    inv = result.characteristic().invert(r.fy, r.mz, 4000.0)
    assert np.all(inv.regime == brush.Regime.partial_sliding)
    np.testing.assert_allclose(inv.mu_potential_fy, r.mu, rtol=0.02)


def test_characteristic_from_bench_csv_with_known_mu(tmp_path):
    tyre = mf.load()
    alpha_deg = np.arange(-15.0, 15.01, 0.1)
    rows = []
    for fz in (3000.0, 5000.0):
        r = tyre.evaluate(np.radians(alpha_deg), fz, 1.0)
        rows.append(pd.DataFrame({"fz_n": fz, "slip_angle_deg": alpha_deg, "fy_n": r.fy, "mz_nm": r.mz,
                                  "mu": float(r.mu[0])}))
    bench = tmp_path / "bench.csv"
    pd.concat(rows).to_csv(bench, index=False)
    result = char_workflow.calibrate_source(bench)
    assert not result.mu_axis_kept  # one friction level: no mu axis to keep
    table = result.characteristic()
    r = tyre.evaluate(np.radians([2.0, 3.0]), 4000.0, 1.0)
    inv = table.invert(r.fy, r.mz, 4000.0)
    np.testing.assert_allclose(inv.mu_potential_fy, r.mu, rtol=0.02)


def test_bench_errors_name_file_column_and_row(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("fz_n,slip_angle_deg,fy_n\n4000,1,100\n")
    with pytest.raises(TyreBenchError, match=r"bad.csv, column 'mz_nm': missing column"):
        read_sweeps(bad)
    bad.write_text("fz_n,slip_angle_deg,fy_n,mz_nm\n" + "".join(f"4000,{a},100,-3\n" for a in range(5))
                   + "4000,9,,-3\n")
    with pytest.raises(TyreBenchError, match=r"bad.csv, column 'fy_n', row 6: not a finite number"):
        read_sweeps(bad)
    bad.write_text("fz_n,slip_angle_deg,fy_n,mz_nm\n4000,1,100,-3\n4000,2,200,-5\n")
    with pytest.raises(TyreBenchError, match=r"bad.csv, column 'fz_n', row 1: too short"):
        read_sweeps(bad)
