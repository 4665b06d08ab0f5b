"""The accuracy scorecard (tyrefric accuracy, docs/accuracy.md): its metrics, its worn tyres, and
that the checked-in numbers are what a rerun gives."""

from __future__ import annotations

import math
import pathlib

import numpy as np
import pandas as pd
import pytest

from tyrefric import accuracy
from tyrefric.estimator import Flag

ROOT = pathlib.Path(__file__).resolve().parents[2]
TYRES = ROOT / "tests" / "data" / "tyres"
SEDAN = TYRES / "Sedan_Pac02Tire.tir"
CHECKED_IN = ROOT / "docs" / "accuracy.csv"


def _frames(err, util, valid, std=0.05, dt=0.01, mu=0.5):
    n = len(err)
    t = np.arange(n) * dt
    invalid = int(Flag.estimate_invalid)
    results = pd.DataFrame({"t": t})
    truth = pd.DataFrame({"t": t})
    for w in ("fl", "fr"):
        results[f"mu_potential_{w}"] = mu + np.asarray(err, dtype=float)
        results[f"mu_potential_std_{w}"] = std
        results[f"flags_{w}"] = np.where(np.asarray(valid), 0, invalid)
        results[f"mu_potential_lower_{w}"] = 0.0
        truth[f"mu_{w}"] = mu
        truth[f"surface_mu_{w}"] = mu
        truth[f"utilisation_{w}"] = np.asarray(util, dtype=float)
    return results, truth


def test_score_counts_only_settled_excited_samples_and_the_estimators_own_validity():
    n = 1000  # 10 s at 100 Hz; the first 2 s are not scored
    err = np.zeros(n)
    util = np.full(n, 0.5)
    valid = np.ones(n, dtype=bool)
    err[100] = 0.9            # during the settling time: not scored
    util[300:400] = 0.1       # not excited: not scored ...
    err[300:400] = 0.5        # ... but seen by worst_valid_error_any_u
    valid[500:600] = False    # the estimator says unknown: not an error
    err[500:600] = 0.7
    err[700:710] = 0.2        # ten confidently wrong samples
    err[800:900] = 0.06       # within 2 sigma = 0.1
    results, truth = _frames(err, util, valid)
    s = accuracy.score(results, truth, "fl")
    scored = n - 200 - 100    # after 2 s, u >= 0.3
    assert s["samples"] == scored
    assert s["valid_samples"] == scored - 100
    assert s["coverage"] == pytest.approx((scored - 100) / scored)
    assert s["max_abs_error"] == pytest.approx(0.2)
    assert s["wrong_samples"] == 10
    assert s["confidently_wrong"] == pytest.approx(10 / (scored - 100))
    assert s["within_2sigma"] == pytest.approx(1.0 - 10 / (scored - 100))
    assert s["max_abs_error_any_u"] == pytest.approx(0.5)
    # At any u after 2 s: 800 samples less the 100 unknown; confidently wrong are the 100 at u 0.1
    # (0.5 off) and the ten at 0.2.
    assert s["valid_samples_any_u"] == 800 - 100
    assert s["wrong_samples_any_u"] == 100 + 10
    # Pooled over the rows by their valid samples: with a second wheel that is right everywhere
    # (800 valid samples after 2 s), 110 of 1500.
    right, right_truth = _frames(np.zeros(n), util, np.ones(n, dtype=bool))
    rows = pd.DataFrame([{**s, "config": "c", "wear": accuracy.AS_CALIBRATED},
                         {**accuracy.score(right, right_truth, "fl"), "config": "c", "wear": accuracy.AS_CALIBRATED}])
    line = accuracy.summarise(rows, ["config", "wear"]).iloc[0]
    assert line["confidently_wrong_any_u"] == pytest.approx(110 / 1500)
    assert line["confidently_wrong"] == pytest.approx(10 / (2 * scored - 100))


def test_lower_bound_excess_and_left_right_shares_by_construction():
    n = 1000  # 10 s at 100 Hz; after 2 s: 800 samples
    t = np.arange(n) * 0.01
    results, truth = _frames(np.zeros(n), np.full(n, 0.5), np.ones(n, dtype=bool), mu=0.5)
    results["mu_potential_lower_fl"] = np.where(t < 1.0, 0.9, 0.45)  # above the truth only while settling
    results.loc[500, "mu_potential_lower_fl"] = 0.53                   # 0.03 above: the worst after 2 s
    # fl on asphalt 1.0 and fr on 0.5 from 6 s on (a split of 0.5): 400 split, 400 homogeneous samples.
    truth["surface_mu_fl"] = np.where(t < 6.0, 0.5, 1.0)
    lr, split = int(Flag.left_right_inconsistent), int(Flag.mu_split)
    flags = np.zeros(n, dtype=np.int64)
    flags[200:240] |= lr          # 40 of 400 homogeneous samples: 10 %
    flags[250:270] |= split       # a false mu-split on 20 homogeneous samples: 5 %
    flags[700:1000] |= split      # 300 of 400 split samples: 75 %
    results["flags_fl"] = flags
    s = accuracy.score(results, truth, "fl")
    assert s["lower_bound_excess"] == pytest.approx(0.03)
    assert (s["homogeneous_samples"], s["split_samples"]) == (400, 400)
    assert s["left_right_inconsistent_homogeneous"] == pytest.approx(0.10)
    assert s["mu_split_homogeneous"] == pytest.approx(0.05)
    assert s["mu_split_on_split"] == pytest.approx(0.75)
    rows = pd.DataFrame([{**s, "config": "c", "wear": accuracy.AS_CALIBRATED}, {**accuracy.score(results, truth, "fr"),
                                                                  "config": "c", "wear": accuracy.AS_CALIBRATED}])
    line = accuracy.summarise(rows, ["config", "wear"]).iloc[0]
    assert line["worst_lower_excess"] == pytest.approx(0.03)
    # fr carries no flags: pooled over both wheels' 800 homogeneous and 800 split samples.
    assert line["lr_inconsistent_homog"] == pytest.approx(40 / 800)
    assert line["mu_split_on_split"] == pytest.approx(300 / 800)


def test_follow_time_of_a_surface_change():
    n = 800
    t = np.arange(n) * 0.01
    results, truth = _frames(np.zeros(n), np.full(n, 0.5), np.ones(n, dtype=bool))
    for w in ("fl", "fr"):
        truth[f"surface_mu_{w}"] = np.where(t < 3.0, 0.4, 1.0)
        truth[f"mu_{w}"] = truth[f"surface_mu_{w}"]
        # The estimate ramps from 0.4 to 1.0 between 3 s and 4 s: within 0.1 from 3.8333 s on.
        results[f"mu_potential_{w}"] = np.clip(0.4 + 0.6 * (t - 3.0), 0.4, 1.0)
    s = accuracy.score(results, truth, "fl")
    assert s["follow_worst_s"] == pytest.approx(0.84, abs=0.011)
    # The step's own sample is 0.6 off (valid and right just before it); the informational column
    # leaves out the first STEP_GRACE_S = 50 ms after the change: 0.6 - 0.6 * 0.05 = 0.57 (to a sample).
    assert s["max_abs_error"] == pytest.approx(0.6)
    assert s["max_abs_error_off_step"] == pytest.approx(0.6 - 0.6 * accuracy.STEP_GRACE_S, abs=0.0061)


def test_follow_time_counts_from_the_tyres_excitation_and_an_unprobed_change_has_none():
    """Issue 12: a change is followed within 0.5 s "once the tyre is excited again". The clock
    starts at the first sample after the change with u >= MIN_UTILISATION; a change whose tyre
    stays below it until the record ends is "unexcited": no follow time and not in the share."""
    n = 800
    t = np.arange(n) * 0.01
    util = np.where((t >= 3.0) & (t < 5.0), 0.2, 0.5)  # the change at 3 s, excited again from 5 s
    results, truth = _frames(np.zeros(n), util, np.ones(n, dtype=bool))
    for w in ("fl", "fr"):
        truth[f"surface_mu_{w}"] = np.where(t < 3.0, 0.4, 1.0)
        truth[f"mu_{w}"] = truth[f"surface_mu_{w}"]
        # A ramp from 0.4 at 4.4 s: within 0.1 of the new mu from 4.4 + 0.5 / 0.6 = 5.2333 s,
        # the sample at 5.24 s.
        results[f"mu_potential_{w}"] = np.clip(0.4 + 0.6 * (t - 4.4), 0.4, 1.0)
    s = accuracy.score(results, truth, "fl")
    assert s["follow_s"] == "0.24"  # from the change itself it would be 2.24
    assert (s["changes_excited"], s["changes_followed"]) == (1, 1)
    # The ramp 0.3 s later: followed from 5.54 s, 0.54 s after the excitation, beyond the 0.5 s goal.
    results["mu_potential_fl"] = np.clip(0.4 + 0.6 * (t - 4.7), 0.4, 1.0)
    s = accuracy.score(results, truth, "fl")
    assert s["follow_worst_s"] == pytest.approx(0.54, abs=0.006)
    assert (s["changes_excited"], s["changes_followed"]) == (1, 0)
    # Never excited after the change: nothing to follow.
    truth["utilisation_fl"] = np.where(t >= 3.0, 0.2, 0.5)
    s = accuracy.score(results, truth, "fl")
    assert s["follow_s"] == "unexcited"
    assert math.isnan(s["follow_worst_s"]) and s["changes_excited"] == 0
    # Pooled with fr (excited from 5 s, its ramp from 4.4 s): fl's change counts nowhere.
    rows = pd.DataFrame([{**s, "config": "c", "wear": accuracy.AS_CALIBRATED},
                         {**accuracy.score(results, truth, "fr"), "config": "c", "wear": accuracy.AS_CALIBRATED}])
    line = accuracy.summarise(rows, ["config", "wear"]).iloc[0]
    assert line["worst_follow_s"] == pytest.approx(0.24, abs=0.006) and line["followed_share"] == 1.0


def test_an_unfollowed_change_is_unknown_only_if_nothing_was_printed():
    """A change never followed is "unknown" (an honest answer) when the estimate stays invalid
    from the tyre's excitation on, and "never" (valid but wrong) as soon as one sample is valid."""
    n = 800
    t = np.arange(n) * 0.01
    valid = t < 3.0  # valid on the old surface only
    results, truth = _frames(np.zeros(n), np.full(n, 0.5), valid, mu=0.4)
    for w in ("fl", "fr"):
        truth[f"surface_mu_{w}"] = np.where(t < 3.0, 0.4, 1.0)
        truth[f"mu_{w}"] = truth[f"surface_mu_{w}"]
    s = accuracy.score(results, truth, "fl")
    assert s["follow_s"] == "unknown" and (s["changes_excited"], s["changes_unknown"]) == (1, 1)
    # One valid sample of the stale 0.4 after the change: printed and wrong, so "never".
    flags = results["flags_fl"].to_numpy().copy()
    flags[600] &= ~int(Flag.estimate_invalid)
    results["flags_fl"] = flags
    s = accuracy.score(results, truth, "fl")
    assert s["follow_s"] == "never" and (s["changes_excited"], s["changes_unknown"]) == (1, 0)
    rows = pd.DataFrame([{**s, "config": "c", "wear": accuracy.AS_CALIBRATED},
                         {**accuracy.score(results, truth, "fr"), "config": "c", "wear": accuracy.AS_CALIBRATED}])
    line = accuracy.summarise(rows, ["config", "wear"]).iloc[0]
    assert (line["followed_share"], line["unknown_share"]) == (0.0, 0.5)


def test_worn_tyres_multiply_the_files_own_scaling_factors_both_ways(tmp_path):
    from tyrefric.magic_formula import MagicFormulaTyre

    (tyre, worn, reversed_) = accuracy.truth_tyres([SEDAN], tmp_path)
    assert not tyre.worn and worn.worn and reversed_.worn
    assert (worn.wear, reversed_.wear) == ("worn", "worn_reversed")
    assert worn.calibration_file == reversed_.calibration_file == SEDAN
    base = MagicFormulaTyre.from_tir(SEDAN).coefficients
    w = MagicFormulaTyre.from_tir(worn.property_file).coefficients
    r = MagicFormulaTyre.from_tir(reversed_.property_file).coefficients
    for key, factor in accuracy.WEAR_SCALING.items():
        assert w[key] == pytest.approx(base[key] * factor, rel=1e-12), key
        # The same mismatch the other way: the inverted factor (to the 4 digits it is written with).
        assert r[key] == pytest.approx(base[key] / factor, rel=1e-4), key
    assert base["LKY"] == pytest.approx(1.0)  # so the worn file's cornering stiffness is 12 % lower
    assert r["LTR"] < base["LTR"] < w["LTR"]   # and the reversed one's trail shorter than calibrated


def test_the_checked_in_scorecard_is_what_a_rerun_gives(tmp_path):
    """A reduced matrix (the Sedan PAC2002 tyre and its two worn variants, three drives, seed 1, every
    configuration) rerun here must give exactly the rows of docs/accuracy.csv: the report is
    regenerated whenever the estimator, the simulator or the metrics change."""
    card = accuracy.run([SEDAN], tmp_path, drives=accuracy.REDUCED_DRIVES, seeds=(1,), workers=2)
    checked = pd.read_csv(CHECKED_IN)
    key = ["tyre", "drive", "seed", "config", "wheel"]
    merged = card.rows.merge(checked, on=key, suffixes=("", "_doc"), how="left", validate="one_to_one")
    assert len(merged) == len(card.rows) == 3 * len(accuracy.REDUCED_DRIVES) * len(accuracy.CONFIGS) * 2
    for column in ("coverage", "median_abs_error", "p95_abs_error", "max_abs_error", "confidently_wrong",
                   "within_2sigma", "valid_samples", "follow_worst_s", "changes_excited", "wrong_samples_any_u"):
        now = merged[column].to_numpy(dtype=float)
        doc = merged[f"{column}_doc"].to_numpy(dtype=float)
        same = (np.isnan(now) & np.isnan(doc)) | np.isclose(now, doc, rtol=1e-5, atol=1e-6)
        assert same.all(), f"{column}: rerun {now[~same]} vs docs/accuracy.csv {doc[~same]} -- rerun tyrefric accuracy"
    # The scorecard tells a good estimator from a bad one: on these drives the brush with a_eff = 3 t0
    # is valid more often than the calibrated characteristic, but its sigma does not cover its error
    # (within 2 sigma 0.63 against 1.00), its median error is 1.5 times as large (0.067 against
    # 0.045), and on the worn tyre it is confidently wrong on a share that the calibrated
    # characteristic (0) is not. (Its worst valid error was more than twice as large, 0.49 against
    # 0.14, until the split used the table's force curve: since, the calibrated estimate is valid on
    # the one sample at the surface step of change_low_to_high, 0.56 off, docs/method.md 8.)
    summary = card.summary().set_index(["config", "wear"])
    brush, calibrated = (summary.loc[("brush_effective_trail", accuracy.AS_CALIBRATED)],
                         summary.loc[("calibrated", accuracy.AS_CALIBRATED)])
    assert brush["within_2sigma"] < 0.8 < 0.9 < calibrated["within_2sigma"]
    assert brush["median_of_medians"] > 1.4 * calibrated["median_of_medians"]
    worn_brush, worn_calibrated = summary.loc[("brush_effective_trail", "worn")], summary.loc[("calibrated", "worn")]
    assert worn_brush["confidently_wrong"] > 0.1 > 10 * worn_calibrated["confidently_wrong"]
    assert not math.isnan(summary.loc[("calibrated", accuracy.AS_CALIBRATED), "coverage"])
