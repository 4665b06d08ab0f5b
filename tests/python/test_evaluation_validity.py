"""One definition of "valid" (estimate_invalid clear) and one time base for replay and truth."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from tyrefric import evaluation
from tyrefric.estimator import Flag


def _results(flags_fl, flags_fr=None, *, t=None, mu=1.0, age=0.0):
    n = len(flags_fl)
    t = np.arange(n) * 0.005 if t is None else t
    frame = {"t": t}
    for w, flags in (("fl", flags_fl), ("fr", flags_fl if flags_fr is None else flags_fr)):
        frame[f"flags_{w}"] = np.asarray(flags, dtype=np.int64)
        frame[f"mu_potential_{w}"] = np.full(n, mu)
        frame[f"mu_used_{w}"] = np.full(n, 0.5)
        frame[f"mu_available_{w}"] = np.full(n, mu - 0.5)
        frame[f"time_since_update_{w}"] = np.full(n, age)
    return pd.DataFrame(frame)


def _truth(n, mu=0.6, dt=0.005):
    t = np.arange(n) * dt
    frame = {"t": t}
    for w in ("fl", "fr"):
        frame[f"mu_{w}"] = np.full(n, mu)
        frame[f"surface_mu_{w}"] = np.full(n, mu)
        frame[f"mu_used_{w}"] = np.full(n, 0.5)
        frame[f"utilisation_{w}"] = np.full(n, 0.5 / mu)
    return pd.DataFrame(frame)


def test_valid_is_exactly_estimate_invalid_clear():
    invalid = int(Flag.estimate_invalid)
    other = int(Flag.insufficient_excitation | Flag.trail_above_adhesion_limit)
    flags = [0, invalid, other, other | invalid, int(Flag.measurement_accepted)]
    # A fresh update (age 0) does not make an invalid sample valid, an old one does not make a valid one invalid.
    results = _results(flags, age=0.0)
    assert evaluation.valid_mask(results, "fl").tolist() == [True, False, True, False, True]
    results = _results(flags, age=99.0)
    assert evaluation.valid_mask(results, "fl").tolist() == [True, False, True, False, True]


def test_coverage_and_errors_come_from_the_estimators_own_bit():
    n = 400
    invalid = int(Flag.estimate_invalid)
    # Half the samples are invalid and 0.4 off; the valid half is 0.1 off.
    flags = np.where(np.arange(n) < n // 2, invalid, 0)
    results = _results(flags, mu=0.7)
    results.loc[: n // 2 - 1, ["mu_potential_fl", "mu_potential_fr"]] = 1.0
    (fl, _) = evaluation.evaluate(results, _truth(n, 0.6))
    assert fl.coverage == pytest.approx(0.5)
    assert fl.bias == pytest.approx(0.1)


def test_missing_flag_column_is_an_error_not_a_fallback():
    results = _results([0, 0, 0]).drop(columns=["flags_fl"])
    with pytest.raises(ValueError, match="flags_fl"):
        evaluation.valid_mask(results, "fl")


def test_time_ranges_that_do_not_overlap_are_refused():
    n = 200
    results = _results(np.zeros(n), t=1.6e9 + np.arange(n) * 0.005)
    with pytest.raises(ValueError, match="time ranges do not overlap"):
        evaluation.evaluate(results, _truth(n))


def test_evaluate_cli_refuses_absolute_time_against_a_truth_from_zero(tmp_path):
    n = 200
    _results(np.zeros(n), t=1.6e9 + np.arange(n) * 0.005).to_csv(tmp_path / "results.csv", index=False)
    _truth(n).to_csv(tmp_path / "truth.csv", index=False)
    proc = subprocess.run([sys.executable, "-m", "tyrefric", "evaluate", str(tmp_path / "results.csv"),
                           str(tmp_path / "truth.csv")], capture_output=True, text=True)
    assert proc.returncode != 0
    assert "time ranges do not overlap" in proc.stderr
    assert "Traceback" not in proc.stderr


def test_replay_then_evaluate_matches_the_demo_path(tmp_path):
    """`tyrefric replay` -> CSV -> `tyrefric evaluate` gives the numbers the demo computes from
    tyrefric.replay() in memory, because replay's t is the time since the log's first frame."""
    from tyrefric import config as cfgmod
    from tyrefric.pipeline import replay
    from tyrefric.sim.run import simulate

    sim = simulate("steady_low_mu", duration_s=3.0)
    paths = sim.write(tmp_path / "drive")
    cfg = str(cfgmod.default_config_path())
    in_memory = replay(str(paths["can"]), cfg)
    assert in_memory["t"].iloc[0] >= 0.0 and in_memory["t"].iloc[-1] <= 3.0 + 1e-9
    assert np.allclose(in_memory["t_absolute"] - in_memory["t"], 1_600_000_000.0)
    demo_numbers = evaluation.format_table(evaluation.as_frame(evaluation.evaluate(in_memory, sim.truth)))

    out = tmp_path / "results.csv"
    subprocess.run([sys.executable, "-m", "tyrefric", "replay", str(paths["can"]), "--config", cfg, "-o", str(out)],
                   check=True, capture_output=True)
    proc = subprocess.run([sys.executable, "-m", "tyrefric", "evaluate", str(out), str(paths["truth"])],
                          check=True, capture_output=True, text=True)
    assert proc.stdout.strip() == demo_numbers.strip()


def test_an_unfollowed_change_prints_unknown_if_nothing_was_valid_after_it_and_never_otherwise():
    """The demo's and `tyrefric evaluate`'s follow column tells an honest "unknown" (nothing valid
    after the change) from an estimate that was valid and not right ("never")."""
    n = 800
    truth = _truth(n)
    t = truth["t"].to_numpy()
    for w in ("fl", "fr"):
        truth[f"surface_mu_{w}"] = np.where(t < 2.0, 0.6, 1.0)
        truth[f"mu_{w}"] = truth[f"surface_mu_{w}"]
    invalid = int(Flag.estimate_invalid)
    flags_fl = np.where(t < 2.0, 0, invalid)                      # nothing valid after the change
    flags_fr = np.where((t < 2.0) | (np.abs(t - 3.0) < 1e-9), 0, invalid)  # one stale 0.6 valid at 3 s
    results = _results(flags_fl, flags_fr, t=t, mu=0.6)
    fl, fr = evaluation.evaluate(results, truth)
    assert (fl.changes_unknown, fr.changes_unknown) == ([True], [False])
    assert np.isnan(fl.detection_delays_s[0]) and np.isnan(fr.detection_delays_s[0])
    assert evaluation.as_frame([fl, fr])["detection_delays_s"].tolist() == ["unknown", "never"]
    assert evaluation.follow_label(None, False) == "unexcited" and evaluation.follow_label(0.25, False) == "0.250"


def test_the_lower_bound_is_judged_on_every_sample_valid_or_not():
    """mu_potential_lower is what the estimator says where its estimate is unknown: its mean and
    its worst excess over the truth count every sample; without the column there is nothing."""
    n = 400
    truth = _truth(n, mu=0.6)
    invalid = int(Flag.estimate_invalid)
    results = _results(np.full(n, invalid), t=truth["t"].to_numpy())
    (e,) = evaluation.evaluate(results, truth, wheels=("fl",))
    assert np.isnan(e.mu_lower_mean) and np.isnan(e.mu_lower_worst_excess)
    results["mu_potential_lower_fl"] = np.where(np.arange(n) < 100, 0.2, 0.4)
    results.loc[300, "mu_potential_lower_fl"] = 0.65  # one sample above the truth
    (e,) = evaluation.evaluate(results, truth, wheels=("fl",))
    assert e.coverage == 0.0
    assert e.mu_lower_mean == pytest.approx((100 * 0.2 + 299 * 0.4 + 0.65) / n)
    assert e.mu_lower_worst_excess == pytest.approx(0.05)
