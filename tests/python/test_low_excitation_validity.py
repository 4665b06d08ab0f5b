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
    # At the trail error the two upper ends were set with (5 %), where each one matters: with
    # 15 % (calibrate's default while such samples were dropped, docs/method.md 6) this stretch is
    # unknown with either one off.
    doc = read_document(accuracy.estimator_configs(TYRE, tmp_path_factory.mktemp("low_excitation"))["calibrated"])
    doc["estimator"]["model_error"]["trail_relative"] = 0.05
    # ... and with the samples without a value dropped, as they were measured: read against the
    # estimate (docs/method.md 6, "Lower bounds as measurements") they keep the fusion off the low
    # tail that made the weaker levels wrong here.
    doc["estimator"]["fusion"]["linearise_lower_bounds"] = False
    return doc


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


# Each upper end on its own is not enough:
# - seed 1, the sample's at one sigma: the samples whose Mz noise happened to be low read about
#   0.45 with a bounded upper end and make a valid estimate (0.54 off; 196 valid samples more than
#   0.15 off before the estimate's upper end, 11 with it);
# - seed 3, the estimate's off: the samples that are values read 0.40-0.44 while the fused sigma
#   hovers at max_valid_std; read where all samples lie, their mean trail is about 5 N m from no
#   sliding at all (66 valid samples more than 0.15 off, 0.55 at worst).
# With both bundled levels nothing valid is more than 0.15 off on mu 0.95 (measured: nothing
# valid there at all), and the wheel is still valid on the drive's mu 0.4 part (865 / 852 samples).
@pytest.mark.parametrize("seed, weaker", [(1, {"upper_bound_sigmas": 1.0}), (3, {"model_upper_bound_sigmas": 0.0})],
                         ids=["sample_one_sigma", "estimate_off"])
def test_a_weaker_upper_end_is_confidently_wrong_where_the_bundled_ones_are_not(calibrated, seed, weaker):
    worst_weaker, _ = _outer_wheel_on_high_mu(calibrated, seed, **weaker)
    assert worst_weaker > 0.3
    worst, valid = _outer_wheel_on_high_mu(calibrated, seed)
    assert worst <= 0.15
    assert valid > 500
    # The calibration's own setting, those samples read against the estimate: right with the
    # weaker level too.
    fusion = dict(calibrated["estimator"]["fusion"], linearise_lower_bounds=True)
    linearised = dict(calibrated, estimator=dict(calibrated["estimator"], fusion=fusion))
    for levels in ({}, weaker):
        worst, valid = _outer_wheel_on_high_mu(linearised, seed, **levels)
        assert worst <= 0.15
        assert valid > 500
