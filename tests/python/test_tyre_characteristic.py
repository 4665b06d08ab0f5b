"""Magic Formula truth tyre -> calibrated characteristic -> inversion (issue 8), plus the
brush kind's parity with tyrefric.brush and the table's rejection of bad data."""

from __future__ import annotations

import logging

import numpy as np
import pytest

from tyrefric import brush
from tyrefric import characteristic as tc
from tyrefric import magic_formula as mf
from tyrefric.calibration import characteristic as char_workflow
from tyrefric.calibration import trail as trail_workflow

log = logging.getLogger(__name__)


@pytest.fixture(scope="module")
def tyre():
    return mf.load()


@pytest.fixture(scope="module")
def calibration():
    # Table from the bundled property file at FNOMIN x 0.5 ... 1.5 and scalings 0.3, 0.6, 1.0.
    return char_workflow.calibrate_source(mf.DEFAULT_PROPERTY_FILE)


def test_python_evaluate_matches_the_hand_calculation(tyre):
    # Hand calculation in tests/cpp/tyre/test_magic_formula.cpp: Fz = 4000 N, alpha = -2 deg.
    r = tyre.evaluate(np.radians(-2.0), 4000.0)
    assert r.fy == pytest.approx(-1505.52, abs=0.01)
    assert r.mz == pytest.approx(33.882, abs=0.001)
    assert r.mu == pytest.approx(0.990)
    assert bool(r.valid)
    assert tyre.coefficients["FITTYP"] == 61


def test_bad_property_file_names_the_key(tmp_path):
    path = tmp_path / "bad.tir"
    path.write_text("[MODEL]\nFITTYP = 61\n[VERTICAL]\nFNOMIN = 4000\n")
    with pytest.raises(ValueError, match=r"bad.tir: UNLOADED_RADIUS is missing"):
        mf.load(path)


def test_brush_characteristic_equals_brush_invert():
    alpha = np.radians(np.linspace(-10, 10, 81))
    f = brush.forward(0.8, 4000.0, 0.06, alpha, 60000.0)
    sigma = {"fy": 20.0, "mz": 1.0, "fz": 50.0, "a": 0.002}
    a = tc.brush().invert(f.fy, f.mz, 4000.0, 0.06, 0.0, sigma)
    b = brush.invert(f.fy, f.mz, 4000.0, 0.06, 0.0, sigma)
    for name in ("adhesion_fraction", "trail", "transition_point", "mu_potential_mz", "mu_potential_fy",
                 "mu_used", "mu_available", "mu_potential_std", "regime"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)


def _truth_samples(tyre, fz, scaling, sign):
    """Pre-peak samples of the MF on one Fy side: Fy, Mz, truth mu and truth u."""
    alpha = sign * np.radians(np.linspace(0.05, 20.0, 1200))
    r = tyre.evaluate(alpha, fz, scaling)
    peak = int(np.argmax(np.abs(r.fy)))
    fy, mz, mu = r.fy[: peak + 1], r.mz[: peak + 1], float(r.mu[0])
    keep = fy * sign > 0
    return fy[keep], mz[keep], mu, np.abs(fy[keep]) / (mu * fz)


@pytest.mark.parametrize("fz", [2500.0, 4000.0, 5500.0])
def test_calibrated_inversion_recovers_mu_within_two_percent(tyre, calibration, fz):
    table = calibration.characteristic()
    t0 = dict(zip(*[trail_workflow.calibrate_source(mf.DEFAULT_PROPERTY_FILE, [fz]).__dict__[k]
                    for k in ("fz_n", "trail_m")]))[fz]
    for scaling in (0.3, 0.6, 1.0):
        for sign in (1, -1):
            fy, mz, mu, u = _truth_samples(tyre, fz, scaling, sign)
            lo, hi = table.observable_utilisation(fz, mu, sign)
            if sign > 0:
                # The Fy > 0 side covers the whole required range.
                assert lo <= 0.45 and hi >= 0.95, (fz, scaling, lo, hi)
            # Test inside the observable range and 0.45 ... 0.95 (a little margin at the ends,
            # where the range itself is interpolated between loads and friction levels).
            sel = (u >= max(0.45, lo + 0.01)) & (u <= min(0.95, hi - 0.01))
            assert np.count_nonzero(sel) >= 10, (fz, scaling, sign, lo, hi)
            r = table.invert(fy[sel], mz[sel], fz)
            assert np.all(r.regime == brush.Regime.partial_sliding), (fz, scaling, sign)
            err = r.mu_potential_fy / mu - 1.0
            assert np.max(np.abs(err)) < 0.02, (fz, scaling, sign, float(np.max(np.abs(err))))
            # The thesis' brush inversion on the same data, with a = a_eff = 3 t0(Fz): reported only.
            b = brush.invert(fy[sel], mz[sel], fz, 3.0 * t0)
            observable = b.regime == brush.Regime.partial_sliding
            berr = np.where(observable, b.mu_potential_fy / mu - 1.0, np.nan)
            log.info("Fz %.0f N, scaling %.1f, Fy sign %+d, u %.2f...%.2f: calibrated max |error| %.2f %%; "
                     "brush (a_eff = %.1f mm) observable on %d/%d samples, error %s",
                     fz, scaling, sign, u[sel].min(), u[sel].max(), 100 * np.max(np.abs(err)), 3e3 * t0,
                     int(observable.sum()), observable.size,
                     "n/a" if not observable.any() else
                     f"{100 * np.nanmin(berr):+.1f} ... {100 * np.nanmax(berr):+.1f} %")


def test_calibration_reports_mu_dependence_and_asymmetry(calibration):
    # On this coefficient set the shifts (SVy, SHy, SHt, Mzr offset) do not scale with mu:
    # both the mu axis and the sign split matter and are kept.
    assert calibration.mu_axis_kept and calibration.mu_spread > 0.005
    assert calibration.sign_split_kept
    assert calibration.characteristic().max_mu_points == 3
    assert len(calibration.curves) == 5 * 3 * 2


def test_bad_tables_are_rejected_with_the_problem_named():
    u = np.linspace(0.1, 0.9, 10)
    rising = tc.Curve(3000.0, 1.0, 0, u, 0.01 + 0.001 * np.arange(10))
    with pytest.raises(ValueError, match=r"^tyre.characteristic: curve 0 \(Fz = 3000 N, mu = 1, fy_sign = 0\): "
                                         r"apparent trail is flat or non-monotonic"):
        tc.table([rising])
    few = tc.Curve(3000.0, 1.0, 0, u[:3], np.array([0.03, 0.02, 0.01]))
    with pytest.raises(ValueError, match="too few points: 3, expected at least 4"):
        tc.table([few])
    good = [tc.Curve(fz, 1.0, 0, u, 0.03 - 0.03 * u) for fz in (2000.0, 5000.0)]
    with pytest.raises(ValueError, match=r"loads 2000 \.\.\. 5000 N do not cover the required range 1500 \.\.\. 7000 N"):
        tc.table(good, name="tyre.characteristic", required_load_range=(1500.0, 7000.0))


from hypothesis import example, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402


@settings(max_examples=40, deadline=None)
@given(steps=st.lists(st.floats(0.001, 0.05), min_size=4, max_size=20),
       drops=st.lists(st.floats(0.0002, 0.01), min_size=20, max_size=20))
# Found by hypothesis: a short steep segment made the Newton solve for u stop on a small
# step instead of a small residual (mu came out 0.95 instead of 1).
@example(steps=[0.03125, 0.03125, 0.001, 0.03125, 0.03125, 0.03125],
         drops=[0.0078125, 0.005859375, 0.0032924567082898205, 0.009765625, 0.00390625, 0.00390625]
         + [0.0078125] * 14)
def test_table_interpolation_is_monotonic_and_inverts_its_own_points(steps, drops):
    # Any strictly decreasing data: the interpolant stays decreasing between the points (so
    # the inversion has one answer) and passes through them.
    u = 0.05 + np.cumsum(steps)
    u = u[u < 1.2]
    if u.size < 4:
        return
    t = 0.05 - np.cumsum(drops[: u.size])
    curve = tc.Curve(4000.0, 1.0, 0, u, t)
    table = tc.table([curve], min_slope=0.0)
    fine = np.linspace(u[0], u[-1], 500)
    values = table.apparent_trail(fine, 4000.0, 1.0)
    assert np.all(np.diff(values) <= 1e-15)
    np.testing.assert_allclose(table.apparent_trail(u, 4000.0, 1.0), t, atol=1e-12)
    # Invert the data points: t = -Mz/Fy with Fy = u mu Fz gives back u, i.e. mu = 1.
    inner = slice(1, -1)
    fy = u[inner] * 4000.0
    r = table.invert(fy, -t[inner] * fy, 4000.0, adhesion_max=1.0, adhesion_min=0.0)
    ok = r.regime == brush.Regime.partial_sliding
    np.testing.assert_allclose(r.mu_potential_fy[ok], 1.0, rtol=1e-8)
    assert ok.sum() >= 1 or u.size < 3


def _brush_curve(load, mu, a, n, equal):
    """The brush's T(u) = a lambda^3 / (1 + lambda + lambda^2), u = 1 - lambda^3 (docs/method.md 5), at
    n points equally spaced in u or in lambda."""
    if equal:
        u = np.linspace(0.02, 0.98, n)
        lam = np.cbrt(1.0 - u)
    else:
        lam = np.linspace(0.98, 0.03, n)
        u = 1.0 - lam ** 3
    return tc.Curve(load, mu, 0, u, a * lam ** 3 / (1.0 + lam + lam * lam))


@settings(max_examples=60, deadline=None)
@given(a=st.lists(st.floats(0.03, 0.08), min_size=6, max_size=6),
       equal=st.booleans(), n=st.integers(8, 60),
       fz=st.floats(2200.0, 5800.0), fy=st.floats(-4000.0, 4000.0), trail=st.floats(0.001, 0.06))
def test_the_table_solve_is_the_root_of_its_own_blend(a, equal, n, fz, fy, trail):
    # Two loads x three friction levels with unrelated footprints, so mu moves the blend and the
    # sample's friction may cross a level: a partial-sliding answer is the blend's own root,
    # T(u; Fz, mu) = t_app with mu = |Fy|/(u Fz) (docs/characteristic.md). mu = |Fy|/(u Fz) holds to
    # round-off on either path; T = t_app to round-off where the joint Newton solved it (measured
    # 1e-13 on these tables) and to the fixed point's 1e-6 of mu where it decided instead: a trail
    # that falls with mu as fast as it falls with u makes h(u) non-monotonic (found by hypothesis:
    # footprints 0.0625 / 0.047 at mu 0.3 / 0.6, 1e-9 off).
    curves = [_brush_curve(load, mu, a[3 * i + j], n, equal)
              for i, load in enumerate((2000.0, 6000.0)) for j, mu in enumerate((0.3, 0.6, 1.0))]
    table = tc.table(curves, min_slope=0.0)
    if abs(fy) < 50.0:
        return
    r = table.invert(fy, -trail * fy, fz)
    if r.regime != brush.Regime.partial_sliding:
        return
    lam = float(r.adhesion_fraction)
    u = 1.0 - lam ** 3
    mu = float(r.mu_potential_fy)
    assert mu == pytest.approx(abs(fy) / (u * fz), rel=1e-12)
    assert float(table.apparent_trail(u, fz, mu, 1 if fy > 0 else -1)) == pytest.approx(trail, rel=1e-6)
