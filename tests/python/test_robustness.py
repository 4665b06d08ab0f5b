"""Fault-injection drives (issue 7) on the steady corners, reduced to 5 s: for each fault
the estimator flags within a stated time, the fault adds at most a stated amount to the worst
error of the estimate it reports as valid, and the estimate recovers after the fault clears.

The bounds are the requirement, not a recording: flag within FLAG_WITHIN_S (the monitors'
configured persistence times plus one filter time: stuck 0.5 s, drift 0.1 s after a rate
filter of 0.2 s, stale 0.1 s), add at most MAX_EXCESS_ERROR to the fault-free run's worst valid
error (that run is biased by the brush inversion on the MF tyre, issue 8), recover within the
2.5 s window. docs/robustness.md has the measured numbers on all four drives."""

from __future__ import annotations

import math

import pytest

import tyrefric
from tyrefric import robustness as rb
from tyrefric.sim.config import load_sim_config

# The fault-free baseline must have valid estimates, or a fault could neither add a valid error
# nor newly raise estimate_invalid and the test would be vacuous. On steady_high_mu neither front
# wheel is valid any more (ideal car, MF truth: the inner wheel's adhesion is above the observable
# range, and the outer wheel's samples at u ~ 0.45 bound mu only from below, docs/method.md 6),
# so every fault runs on steady_low_mu, where the estimate is valid for about half of the window.
DRIVE = "steady_low_mu"
DRIVE_FOR: dict = {}
FLAG_WITHIN_S = {"tie_rod_frozen": 0.6, "tie_rod_drift": 0.5}  # others: 0.3
# tie_rod_frozen: 0.25-0.28 since issue 18's truth chain (the frozen value stays valid for the
# 0.5 s stuck time while the true moment, now with the wheel-load term, keeps changing); was <= 0.1.
# On steady_high_mu the frozen/drifting left channel added up to 0.35; on steady_low_mu (where
# they now run) the measured excess is 0.00-0.03, so they take the common 0.1 bound.
MAX_EXCESS_ERROR: dict = {}  # all: 0.1


@pytest.fixture(scope="module")
def setup():
    # The ideal car (no toe, ratio error, biases, relaxation): the injected fault is then the only
    # imperfection beyond noise and the piezo chain, which is what the bounds are stated for.
    config = load_sim_config().ideal_car()
    est = tyrefric.load_config(str(config.vehicle_config_path))
    return config, est, rb.run_drive(DRIVE, config, est)


@pytest.fixture(scope="module")
def fault_free_runs(setup):
    config, est, base = setup
    runs = {DRIVE: base}

    def get(drive):
        if drive not in runs:
            runs[drive] = rb.run_drive(drive, config, est)
        return runs[drive]
    return get


def _flagged_bounded_and_recovered(config, est, base, drive, fault, was_valid=True):
    """The bounds; ``was_valid``: the fault-free run has a valid estimate to lose on the fault's
    wheels during the fault, so the fault must make it "unknown"."""
    result = rb.compare(drive, rb.FAULTS[fault], base, rb.run_drive(drive, config, est, rb.FAULTS[fault]))
    within = FLAG_WITHIN_S.get(fault, 0.3)
    assert math.isfinite(result.time_to_flag_s) and result.time_to_flag_s <= within, result
    assert result.excess_error <= MAX_EXCESS_ERROR.get(fault, 0.1), result
    assert math.isfinite(result.recovery_s), result
    if was_valid:
        assert "estimate_invalid" in result.flags
    return result


@pytest.mark.parametrize("fault", sorted(rb.FAULTS))
def test_fault_is_flagged_bounded_and_recovers(setup, fault_free_runs, fault):
    config, est, _ = setup
    drive = DRIVE_FOR.get(fault, DRIVE)
    _flagged_bounded_and_recovered(config, est, fault_free_runs(drive), drive, fault)


@pytest.fixture(scope="module")
def calibrated_setup(setup):
    """The same car through the bundled calibrated table (the simulator's own truth tyre,
    docs/characteristic.md): the configuration a user tunes for accuracy must meet the same
    bounds, since its monitors and fusion are the same but its inversion is not."""
    config = setup[0]
    est = tyrefric.load_config(tyrefric.config.default_config_path().with_name("golf_mk5_variant_calibrated.toml"))
    return config, est, rb.run_drive(DRIVE, config, est)


def _valid_during_fault(base, drive, fault) -> int:
    """Samples of the fault-free run valid on the fault's wheels between its start and end."""
    _, results = base
    _, start, end = rb.DRIVES[drive]
    t = results["t"].to_numpy()
    during = (t >= start) & (t <= end)
    return sum(int((tyrefric.estimator.is_valid(results[f"flags_{w}"].to_numpy()) & during).sum())
               for w in rb.FAULTS[fault].wheels)


@pytest.mark.parametrize("fault", sorted(rb.FAULTS))
def test_the_calibrated_table_is_flagged_bounded_and_recovers_too(calibrated_setup, fault):
    """With the table the inner (left) wheel is "unknown" on this drive with or without a fault
    (docs/method.md 8), so the left tie-rod faults have nothing to make unknown there; they must
    still be flagged in time, add no valid error and recover."""
    config, est, base = calibrated_setup
    valid = _valid_during_fault(base, DRIVE, fault)
    _flagged_bounded_and_recovered(config, est, base, DRIVE, fault, was_valid=valid > 0)


def test_the_calibrated_baseline_has_estimates_for_the_faults_to_lose(calibrated_setup):
    """Not vacuous: most faults (those on both wheels, or the right) hit a valid estimate."""
    _, _, base = calibrated_setup
    hit = [f for f in rb.FAULTS if _valid_during_fault(base, DRIVE, f) > 50]
    assert len(hit) >= 6, hit


def test_the_robustness_command_runs_a_given_configuration(tmp_path, capsys):
    """tyrefric robustness --config: the table of that configuration, its command and name in the
    report (docs/robustness_calibrated.md is made so)."""
    from tyrefric.cli import main

    calibrated = tyrefric.config.default_config_path().with_name("golf_mk5_variant_calibrated.toml")
    out = tmp_path / "r.md"
    assert main(["robustness", "--config", str(calibrated), "--drives", DRIVE, "--faults", "nan_burst",
                 "-o", str(out)]) == 0
    capsys.readouterr()
    text = out.read_text(encoding="utf-8")
    assert f"`tyrefric robustness --config {calibrated} --drives {DRIVE} --faults nan_burst -o {out}`" in text
    assert f"with the configuration `{calibrated}`" in text
    assert "| steady_low_mu | NaN on the right tie-rod force and ay after decoding |" in text


def test_fault_free_run_has_no_fault_flags(setup):
    _, _, (sim, results) = setup
    for w in ("fl", "fr"):
        flags = results[f"flags_{w}"].to_numpy().astype(int)
        assert not (flags & int(tyrefric.estimator.FAULT_FLAGS)).any(), tyrefric.decode_flags(int(flags.max()))


def test_report_lists_every_fault():
    fake = [rb.FaultResult(DRIVE, f.name, f.description, 1.5, 2.5, 0.1, 0.2, 0.2, math.nan, ["estimate_invalid"])
            for f in rb.FAULTS.values()]
    text = rb.report(fake)
    for f in rb.FAULTS.values():
        assert f"`{f.name}`" in text and f.description in text
    assert "| never |" in text


def test_reading_notes_quote_the_table_they_follow():
    """The notes under the table are computed from its rows: a rerun with other numbers cannot
    leave them saying what the table no longer shows."""
    rows = [rb.FaultResult("a", "tie_rod_drift", "d", 1.5, 2.5, 0.2, 0.30, 0.12, 0.5, ["tie_rod_offset_drift"]),
            rb.FaultResult("b", "nan_burst", "n", 1.5, 2.5, 0.0, 0.05, 0.07, math.nan, ["input_out_of_range"]),
            rb.FaultResult("c", "yaw_rate_bias", "y", 1.5, 2.5, math.nan, 0.0, 0.0, 0.3, [])]
    text = rb.reading_notes(rows)
    assert "reach 0.12 (a)" in text
    assert "largest such difference is +0.18 (tie_rod_drift on a)" in text
    assert "on c for some faults" in text
    assert "Not flagged: yaw_rate_bias on c." in text
    assert '("never"): nan_burst on b.' in text
    assert "raises `kinematics_inconsistent`" in text and "on 0 of 1 drives; not on c." in text
    caught = rows[:2] + [rb.FaultResult("c", "yaw_rate_bias", "y", 1.5, 2.5, 0.4, 0.0, 0.0, 0.3,
                                        ["kinematics_inconsistent"])]
    assert "on 1 of 1 drives." in rb.reading_notes(caught)
    calm = [rb.FaultResult("a", "nan_burst", "n", 1.5, 2.5, 0.0, 0.05, 0.07, 0.2, ["input_out_of_range"])]
    text = rb.reading_notes(calm)
    assert "No fault raises the worst valid error" in text and "Every fault is flagged." in text
    assert "Every run recovers within 2.5 s" in text
    assert "yaw-rate" not in text  # no such fault in the rows: nothing to say about it
