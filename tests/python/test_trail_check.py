"""The fusion's trail-residual check (docs/method.md 6, "Trail residual"), through the Python API.

The behaviour test drives the scorecard's own worst case of the default configuration: a step
from mu 0.4 to 1.0 under a Magic Formula truth tyre that is not ours (205/60 R15 with its trail
halved), where the held low estimate used to stay valid for two samples, 0.67 off.
"""
from __future__ import annotations

import pathlib

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import tyrefric
from tyrefric import accuracy, evaluation
from tyrefric.config import read_document
from tyrefric.sim.run import simulate

KEY = "estimator.fusion.trail_contradiction_sigma"
TYRES = pathlib.Path(__file__).resolve().parents[2] / "tests" / "data" / "tyres"


@settings(max_examples=20, deadline=None)
@given(st.one_of(st.floats(max_value=-1e-9, allow_nan=False), st.floats(min_value=100.001, allow_infinity=False)))
def test_an_out_of_range_contradiction_level_is_named_with_its_value(value):
    doc = read_document()
    doc["estimator"]["fusion"]["trail_contradiction_sigma"] = value
    expected = r"expected a number in \[0, 100\]|expected a finite number"  # -inf is not finite
    with pytest.raises(tyrefric.ConfigError, match=rf"^{KEY.replace('.', r'[.]')}: ({expected}), got "):
        tyrefric.config_from_mapping(doc)


def test_the_bundled_level_is_read_and_zero_turns_the_check_off():
    doc = read_document()
    assert doc["estimator"]["fusion"]["trail_contradiction_sigma"] == 2.0
    assert tyrefric.config_from_mapping(doc).to_dict()["estimator"]["fusion"]["trail_contradiction_sigma"] == 2.0
    del doc["estimator"]["fusion"]["trail_contradiction_sigma"]
    assert tyrefric.config_from_mapping(doc).to_dict()["estimator"]["fusion"]["trail_contradiction_sigma"] == 0.0


def _worst_valid_error_after_the_step(contradiction: float) -> float:
    tyre = TYRES / "pacejka2006_205_60R15_ltr05.tir"
    sim = simulate("change_low_to_high", accuracy.sim_config_for(tyre), seed=1, frames=False)
    doc = read_document()
    doc["estimator"]["fusion"]["trail_contradiction_sigma"] = contradiction
    # The check on its own: with a sample's upper end at one sigma, as when the check was built
    # (the bundled 1.75 already keeps the held value from surviving here, test_upper_bound.py).
    doc["estimator"]["upper_bound_sigmas"] = 1.0
    # ... and without the estimate's upper end (at 1.25 it also makes the held value unknown).
    doc["estimator"]["model_upper_bound_sigmas"] = 0.0
    # An estimator blind to the car's toe and compliance steer (their split error lowers the low
    # estimate before the step, so that it is held valid into the new surface without the check).
    doc["steering"]["toe_in_rad"] = 0.0
    doc["steering"]["compliance_steer_rad_per_n"] = 0.0
    results = tyrefric.Estimator(tyrefric.config_from_mapping(doc)).run(sim.sensors)
    t = results["t"].to_numpy()
    mu = evaluation.truth_at(sim.truth, t, "mu", "fl")
    after = (t > 3.0) & (mu > 0.9)  # from the change on: the new surface
    valid = evaluation.valid_mask(results, "fl") & after
    assert after.any()
    error = np.abs(results["mu_potential_fl"].to_numpy() - mu)
    return float(error[valid].max()) if valid.any() else 0.0


def test_a_step_to_high_friction_does_not_leave_the_low_estimate_valid():
    # With the check off the held 0.35 stays valid into the new surface (the bound can fail) ...
    assert _worst_valid_error_after_the_step(0.0) > 0.5
    # ... with it, the samples whose trails are far longer than predicted make it unknown.
    assert _worst_valid_error_after_the_step(2.0) < 0.25


def test_a_contradicted_hold_stays_unknown_until_a_sample_sets_a_level(tmp_path):
    # The same step with the truth tyre's own calibration and the bundled upper end: after the
    # change the samples are mostly full adhesion (no value), and those whose trail contradicts
    # the held 0.34 used to make only themselves unknown, so the held value was valid between
    # them until its sigma had grown (measured: 23 valid samples up to 0.62 off on the outer wheel
    # fr, 0.1-0.3 s after the change). The contradiction now holds until a sample is taken.
    # At the trail error the rule was set with (5 %): with 15 % (calibrate's default then, docs/method.md 6)
    # the mu 0.4 part below is mostly unknown too, and the hold would go untested.
    tyre = TYRES / "pacejka2006_205_60R15_ltr05.tir"
    doc = read_document(accuracy.estimator_configs(tyre, tmp_path)["calibrated"])
    doc["estimator"]["model_error"]["trail_relative"] = 0.05
    config = tyrefric.config_from_mapping(doc)
    sim = simulate("change_low_to_high", accuracy.sim_config_for(tyre), seed=1, frames=False)
    results = tyrefric.Estimator(config).run(sim.sensors)
    t = results["t"].to_numpy()
    mu = evaluation.truth_at(sim.truth, t, "mu", "fr")
    changed = t[np.argmax(mu > 0.9)]
    after = t > changed + accuracy.STEP_GRACE_S
    valid = evaluation.valid_mask(results, "fr") & after
    error = np.abs(results["mu_potential_fr"].to_numpy() - mu)
    assert (mu[after] > 0.9).all()
    assert valid.sum() == 0 or error[valid].max() <= 0.15
    # Not by being unknown throughout: on the mu 0.4 part before the change it is valid on about
    # a quarter of the samples after 2 s (measured 0.24; 0.51 without the estimate's upper end,
    # whose model sigma there, mostly the reset state's, reaches no sliding: docs/method.md 6).
    before = (t > 2.0) & (t < changed)
    assert evaluation.valid_mask(results, "fr")[before].mean() > 0.15
