"""A calibrated table's trail error in use (tyrefric calibrate characteristic --trail-error,
docs/method.md 6 "Model error"): a tyre whose trail has become shorter than its calibration's is
read as a lower mu, and only sigma can cover that. Judged against a Magic Formula truth tyre that
is not ours, driven with the table calibrated on its unworn file."""

from __future__ import annotations

import pathlib

import tyrefric
from tyrefric import accuracy, evaluation
from tyrefric.calibration.characteristic import TRAIL_ERROR_IN_USE
from tyrefric.config import read_document
from tyrefric.sim.run import simulate

TYRE = pathlib.Path(__file__).resolve().parents[2] / "tests" / "data" / "tyres" / "pacejka2006_205_60R15_ltr05.tir"


def test_a_shorter_trail_than_calibrated_is_not_read_confidently_low_with_the_trail_error_in_use(tmp_path):
    reversed_ = next(t for t in accuracy.truth_tyres([TYRE], tmp_path / "tyres") if t.wear == "worn_reversed")
    document = read_document(accuracy.estimator_configs(TYRE, tmp_path / "configs")["calibrated"])
    assert document["estimator"]["model_error"]["trail_relative"] == TRAIL_ERROR_IN_USE
    # The outer wheel on the mu 0.6 circle (seed 1): measured 149 of 968 valid samples more than
    # 0.15 off with 5 % (the estimate about 0.16 low), none valid with 15 %, with the samples
    # without a value dropped (docs/method.md 6, "Model error").
    sim = simulate("circle_mu06_ccw", accuracy.sim_config_for(reversed_.property_file), seed=1, frames=False)

    def wrong_and_valid(trail_error, linearise=False):
        doc = dict(document)
        doc["estimator"] = dict(document["estimator"])
        doc["estimator"]["model_error"] = dict(document["estimator"]["model_error"], trail_relative=trail_error)
        doc["estimator"]["fusion"] = dict(document["estimator"]["fusion"], linearise_lower_bounds=linearise)
        results = tyrefric.Estimator(tyrefric.config_from_mapping(doc)).run(sim.sensors)
        s = accuracy.score(results, sim.truth, "fr")
        t = results["t"].to_numpy()
        low = results["mu_potential_fr"].to_numpy() < evaluation.truth_at(sim.truth, t, "mu", "fr")
        return s["wrong_samples"], s["valid_samples"], bool(low[evaluation.valid_mask(results, "fr")].all())

    # The trail error alone, with the samples without a value dropped (docs/method.md 6, "Lower
    # bounds as measurements", off):
    wrong, valid, all_low = wrong_and_valid(0.05)
    assert wrong > 50 and valid > 500 and all_low  # confidently low, never high: the unguarded side
    wrong, valid, _ = wrong_and_valid(0.15)
    assert wrong == 0
    # As the calibration writes it, those samples read against the estimate (the fusion no longer
    # averages their low tail): none at the smaller trail error in use either.
    assert document["estimator"]["fusion"]["linearise_lower_bounds"] is True
    assert TRAIL_ERROR_IN_USE < 0.15
    wrong, valid, _ = wrong_and_valid(TRAIL_ERROR_IN_USE, linearise=True)
    assert wrong == 0 and valid > 100
