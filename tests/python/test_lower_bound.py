"""The published lower bound mu_potential_lower (docs/method.md 6, "Bounds") against a Magic Formula
truth tyre that is not ours (Pacejka 2006's 205/60 R15), on the drive where it is hardest: the
ramp from the asphalt lane into the concrete one, where each front wheel's force drops at once
while the bicycle model's axle force and the split follow late. Issue 12: never more than 0.02
above the truth."""
from __future__ import annotations

import pathlib

import pytest

import tyrefric
from tyrefric import accuracy
from tyrefric.config import read_document
from tyrefric.sim.run import simulate

TYRE = pathlib.Path(__file__).resolve().parents[2] / "tests" / "data" / "tyres" / "pacejka2006_205_60R15.tir"


@pytest.fixture(scope="module")
def ramp():
    return simulate("ramp_high_to_low", accuracy.sim_config_for(TYRE), seed=1, frames=False)


def _worst_excess(sim, k) -> float:
    doc = read_document()
    if k is not None:
        doc["estimator"]["lower_bound_sigmas"] = k
    results = tyrefric.Estimator(tyrefric.config_from_mapping(doc)).run(sim.sensors)
    return max(accuracy.score(results, sim.truth, w)["lower_bound_excess"] for w in ("fl", "fr"))


def test_the_bundled_bound_stays_below_the_truth_where_a_two_sigma_one_does_not(ramp):
    assert read_document()["estimator"]["lower_bound_sigmas"] == 5.0
    assert _worst_excess(ramp, 2.0) > 0.05  # the split's typical sigma is not enough at the step
    assert _worst_excess(ramp, None) <= 0.02
