"""Validity where the tyre hardly slides (docs/method.md 6): a sample's upper end (`[estimator]
upper_bound_sigmas`: a sample is a value for the fusion only if its trail that many sigma_Mz
longer still gives a finite mu; otherwise it is a lower bound only) and the estimate's
(`model_upper_bound_sigmas`: read where the samples lie, their mean trail that many model-error
sigma_Mz longer must still give a finite mu, else the estimate is unknown). Measured against a
Magic Formula truth tyre that is not ours (Pacejka 2006's 205/60 R15, calibrated on its own
file), on the start of `change_high_to_low`: mu 0.95 at u 0.27, where the piezo chain's reset
state makes the outer wheel's Mz read about 5 N m short, so that the samples read low."""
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

TYRE = pathlib.Path(__file__).resolve().parents[2] / "tests" / "data" / "tyres" / "pacejka2006_205_60R15.tir"
LEVELS = {"upper_bound_sigmas": 1.75, "model_upper_bound_sigmas": 1.25}  # key: bundled (and built-in) value
LOWEST = {"upper_bound_sigmas": (0.1, r"0\.1"), "model_upper_bound_sigmas": (0.0, "0")}  # 0: the estimate's is off


@pytest.mark.parametrize("key", sorted(LEVELS))
@settings(max_examples=20, deadline=None)
@given(side=st.booleans(), excess=st.floats(1e-3, 1e6))
def test_an_out_of_range_level_is_named_with_its_value(key, side, excess):
    doc = read_document()
    lowest, text = LOWEST[key]
    doc["estimator"][key] = lowest - excess if side else 10.0 + excess
    with pytest.raises(tyrefric.ConfigError, match=rf"^estimator[.]{key}: expected a number in \[{text}, 10\], got "):
        tyrefric.config_from_mapping(doc)


@pytest.mark.parametrize("key", sorted(LEVELS))
def test_the_bundled_level_is_read_and_is_the_built_in_default(key):
    doc = read_document()
    assert doc["estimator"][key] == LEVELS[key]
    assert tyrefric.config_from_mapping(doc).to_dict()["estimator"][key] == LEVELS[key]
    # Removing it from the file changes nothing: the estimator's output is the same.
    sim = simulate("steady_low_mu", accuracy.sim_config_for(TYRE), seed=1, duration_s=3.0, frames=False)
    with_key = tyrefric.Estimator(tyrefric.config_from_mapping(doc)).run(sim.sensors)
    del doc["estimator"][key]
    without = tyrefric.Estimator(tyrefric.config_from_mapping(doc)).run(sim.sensors)
    assert with_key.equals(without)


@pytest.fixture(scope="module")
def calibrated(tmp_path_factory):
    return read_document(accuracy.estimator_configs(TYRE, tmp_path_factory.mktemp("low_excitation"))["calibrated"])


def _outer_wheel_on_high_mu(document, seed, **levels):
    sim = simulate("change_high_to_low", accuracy.sim_config_for(TYRE), seed=seed, frames=False)
    doc = dict(document)
    doc["estimator"] = dict(document["estimator"], **levels)
    results = tyrefric.Estimator(tyrefric.config_from_mapping(doc)).run(sim.sensors)
    t = results["t"].to_numpy()
    mu = evaluation.truth_at(sim.truth, t, "mu", "fr")
    valid = evaluation.valid_mask(results, "fr") & (t > 2.0)
    error = np.abs(results["mu_potential_fr"].to_numpy() - mu)
    on_high = valid & (mu > 0.9)
    return float(error[on_high].max()) if on_high.any() else 0.0, int(valid.sum())


def test_a_one_sigma_upper_end_is_confidently_wrong_where_the_bundled_one_is_not(calibrated):
    # One sigma: the samples whose Mz noise happened to be low read about 0.45 with a bounded upper
    # end and make a valid estimate (seed 1: 0.54 off, 196 valid samples more than 0.15 off) ...
    worst_one_sigma, _ = _outer_wheel_on_high_mu(calibrated, 1, upper_bound_sigmas=1.0)
    assert worst_one_sigma > 0.3
    # ... the bundled level leaves them lower bounds: nothing valid more than 0.15 off (measured:
    # nothing valid on mu 0.95 at all), and the wheel is still valid on the drive's mu 0.4 part
    # (measured 865 samples).
    worst, valid = _outer_wheel_on_high_mu(calibrated, 1)
    assert worst <= 0.15
    assert valid > 500


def test_an_estimate_bounded_only_by_its_samples_noise_is_unknown(calibrated):
    # Seed 3: the samples whose noise was low enough to be values read 0.40-0.44, the fused sigma
    # hovers at max_valid_std. Read where all samples lie, their mean trail is about 5 N m from no
    # sliding at all. Without the estimate's upper end (0: off) 66 valid samples are more than 0.15
    # off, 0.55 at worst ...
    worst_without, _ = _outer_wheel_on_high_mu(calibrated, 3, model_upper_bound_sigmas=0.0)
    assert worst_without > 0.3
    # ... with the bundled 1.25 none is valid on mu 0.95, and the mu 0.4 part still is (measured 852).
    worst, valid = _outer_wheel_on_high_mu(calibrated, 3)
    assert worst <= 0.15
    assert valid > 500
