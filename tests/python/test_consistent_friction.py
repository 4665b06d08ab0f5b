"""evaluation.consistent_friction: the friction levels a known truth tyre cannot exclude for one
measured (Fy, Mz), checked against the brush's closed form and the Magic Formula tyre itself."""

from __future__ import annotations

import pathlib

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tyrefric import evaluation
from tyrefric.sim.truth_tyre import BrushTruthTyre, MagicFormulaTruthTyre

TYRES = pathlib.Path(__file__).resolve().parents[1] / "data" / "tyres"
# Parabolic brush, a 50 mm at 2 kN to 90 mm at 8 kN, C_alpha 70 kN/rad at 4 kN (docs/method.md 5).
BRUSH = BrushTruthTyre([2000.0, 8000.0], [0.05, 0.09], 70000.0, 4000.0)
MF = MagicFormulaTruthTyre(TYRES / "pacejka2006_205_60R15.tir")


def _forces(tyre, alpha_deg, fz, mu, side="left"):
    out = tyre.evaluate(np.radians([alpha_deg]), np.array([fz]), np.array([mu]), side)
    return float(out.fy[0]), float(out.mz[0]), float(out.mu[0])


@pytest.mark.parametrize("side", ["left", "right"])
@pytest.mark.parametrize("alpha_deg, surface", [(1.0, 0.4), (3.0, 0.9), (-2.0, 0.6), (6.0, 0.3)])
def test_the_truth_is_inside_its_own_interval(side, alpha_deg, surface):
    fy, mz, mu = _forces(MF, alpha_deg, 4200.0, surface, side)
    interval = evaluation.consistent_friction(MF, side, fy, mz, 4200.0, 10.0, 0.5)
    assert interval.lo <= mu + 1e-9 and mu - 1e-9 <= interval.hi, (interval, mu)


def test_in_the_brush_linear_range_the_forces_bound_mu_from_below_only():
    # Far from sliding the brush's Fy = C alpha and Mz = -C alpha a/3 hardly depend on mu
    # (docs/method.md 5): every level above the one that can just carry Fy fits.
    fy, mz, _ = _forces(BRUSH, 0.3, 4000.0, 1.0)
    interval = evaluation.consistent_friction(BRUSH, "left", fy, mz, 4000.0, 20.0, 1.0)
    assert interval.unbounded and interval.hi >= 1.79
    assert abs(fy) / 4000.0 <= interval.lo < 0.5


def test_near_sliding_the_interval_is_narrow_and_above_what_the_force_needs():
    fz, mu = 4000.0, 0.6
    fy, mz, _ = _forces(BRUSH, 4.0, fz, mu)  # u = |Fy| / (mu Fz) close to 1
    assert abs(fy) / (mu * fz) > 0.9
    hfy = 20.0
    interval = evaluation.consistent_friction(BRUSH, "left", fy, mz, fz, hfy, 1.0)
    # A brush with friction mu carries at most mu Fz: closed-form lower end (less one level step).
    assert interval.lo >= (abs(fy) - hfy) / fz - 0.01
    assert interval.lo - 1e-9 <= mu <= interval.hi + 1e-9
    assert not interval.unbounded and interval.width < 0.15


def test_no_level_fits_a_force_beyond_every_level():
    interval = evaluation.consistent_friction(BRUSH, "left", 9000.0, 0.0, 4000.0, 10.0, 0.5)
    assert np.isnan(interval.lo) and np.isnan(interval.width) and not interval.unbounded


def test_bad_half_widths_are_refused():
    with pytest.raises(ValueError, match="half-widths must be > 0"):
        evaluation.consistent_friction(BRUSH, "left", 100.0, 1.0, 4000.0, 0.0, 1.0)


@settings(max_examples=25, deadline=None)
@given(alpha=st.floats(0.2, 8.0), surface=st.floats(0.2, 1.2), grow=st.floats(1.0, 4.0))
def test_a_wider_ellipse_never_narrows_the_interval(alpha, surface, grow):
    fy, mz, _ = _forces(MF, alpha, 3500.0, surface)
    narrow = evaluation.consistent_friction(MF, "left", fy, mz, 3500.0, 15.0, 0.8)
    wide = evaluation.consistent_friction(MF, "left", fy, mz, 3500.0, 15.0 * grow, 0.8 * grow)
    assert wide.lo <= narrow.lo and wide.hi >= narrow.hi
