"""Closed loop: simulated thesis drives (MF truth) through the estimator.

The truth tyre is a Magic Formula tyre, the estimator inverts the thesis' stiff-carcass
parabolic brush. Issue 8 predicts that this inversion is biased on such a tyre even with
perfect inputs (its apparent trail falls with utilisation on a different curve), so the
tolerances below are the bias this project measured for the brush inversion with
a_eff = 3 t0 (the demo's "brush_effective_trail" configuration), not the accuracy a
calibrated characteristic would reach. They still fail if the chain breaks: a sign error,
a lost wheel, a wrong unit or a swapped side moves the estimate far outside them.
"""

from __future__ import annotations

import pathlib

import numpy as np
import pytest

from tyrefric import evaluation
from tyrefric.estimator import Flag
from tyrefric.sim.config import load_sim_config
from tyrefric.sim.demo import estimator_configs, run_estimator
from tyrefric.sim.run import simulate

DURATIONS = {"steady_high_mu": 4.0, "steady_low_mu": 4.0, "mu_split": 4.0, "ramp_high_to_low": 9.5}


def _calibrated_for_the_ideal_car(config, out_dir):
    """The user's calibration workflow (the demo's: the table with its force curve, the cornering
    stiffness and the piezo reset state) with the estimator told the car it drives: no toe-in or
    compliance steer."""
    from tyrefric import config as tc
    from tyrefric.sim.demo import calibrated_config

    document = tc.read_document(config.vehicle_config_path)
    document["steering"]["toe_in_rad"] = 0.0
    document["steering"]["compliance_steer_rad_per_n"] = 0.0
    base = out_dir / "ideal_car.toml"
    base.write_text(tc.to_toml(document))
    return calibrated_config(config, base, out_dir / "ideal_car_calibrated.toml")


@pytest.fixture(scope="module")
def closed_loop(tmp_path_factory):
    """MF truth; the demo's estimator configurations (thesis footprint a, a_eff = 3 t0, calibrated table).
    The ideal car (no toe, compliance, ratio error, relaxation or biases; the wheel-load moment,
    mirrored tyres and the piezo chain stay): these tests check the chain, not the car's realism."""
    config = load_sim_config().ideal_car()
    out_dir = tmp_path_factory.mktemp("cfg")
    configs = estimator_configs(config, out_dir)
    configs["calibrated_table"] = _calibrated_for_the_ideal_car(config, out_dir)
    out = {}
    for name, duration in DURATIONS.items():
        sim = simulate(name, config, duration_s=duration)
        out[name] = (sim, {label: run_estimator(sim.sensors, path) for label, path in configs.items()})
    out["_configs"] = configs
    return out


@pytest.fixture(scope="module")
def brush_truth(tmp_path_factory):
    """The estimator's own tyre model as the truth: what is left is the method's other errors.
    Each drive runs through the default estimator and through the thesis route (Fy per wheel by
    load, thesis 6.6, no model error in sigma; as thesis_route() in tests/cpp/estimator)."""
    from tyrefric import config as tc

    config = load_sim_config().ideal_car()
    document = tc.read_document(config.vehicle_config_path)
    document["estimator"]["lateral_force_split"] = "load"
    document["estimator"]["model_error"] = {"lateral_force_relative": 0.0, "trail_relative": 0.0}
    # The thesis has no upper-end rule; with sigma from the noise alone the route keeps the one
    # sigma it was measured with (the bundled 1.75 leaves its inner wheel at u 0.45 unknown).
    document["estimator"]["upper_bound_sigmas"] = 1.0
    thesis = tmp_path_factory.mktemp("thesis") / "thesis_route.toml"
    thesis.write_text(tc.to_toml(document))
    out = {}
    for name in ("steady_high_mu", "steady_low_mu"):
        sim = simulate(name, config, duration_s=4.0, tyre_model="brush")
        out[name] = (sim, run_estimator(sim.sensors, config.vehicle_config_path))
        out[(name, "thesis")] = (sim, run_estimator(sim.sensors, thesis))
    return out


def _errors(sim, results):
    return {e.wheel: e for e in evaluation.evaluate(results, sim.truth)}


def test_brush_truth_low_mu_is_recovered_closely(brush_truth):
    """Same tyre model on both sides: on low mu (u 0.7-0.9, well conditioned) the residual error
    is noise, quantisation, the slip-angle split of the axle force (docs/method.md 2) and the
    geometry the estimator simplifies (issue 18). Measured (default estimator, truth 0.40): bias
    fl +0.009, fr +0.061, p95 0.029 / 0.088 (the load split of the thesis gave +0.024 / +0.049).
    The bounds are those plus about 0.02: 0.08 is a fifth of the truth, so a sign, side or unit
    error, which moves the estimate by more than the truth, fails."""
    for wheel, e in _errors(*brush_truth["steady_low_mu"]).items():
        assert e.coverage > 0.8
        assert abs(e.bias) < 0.08, f"{wheel}: bias {e.bias:+.3f}"
        assert e.p95_abs_error < 0.11


def test_brush_truth_high_mu_axle_mean_is_recovered(brush_truth):
    """At 0.6 g the load-proportional split of the front axle force (thesis eq. 6.6) gives the
    outer wheel too much force and the inner too little (brush Fy grows less than linearly with
    load), so the wheels err in opposite directions. Since issue 18 the truth's moments come from
    the simulator's own corner (Fy along the steered wheel, the wheel's real contact point), which
    the estimator's geometry simplifies: measured +0.60 / -0.32 (was +0.12 / -0.24 when the truth
    used the estimator's geometry); the mean, +0.14, which the split cannot bias to first order,
    is bounded at 0.25. This is the thesis route (load split, no model error): measured on it
    since the slip-angle split, fl +0.56 on 32 % coverage, fr -0.32, mean +0.12."""
    sim, results = brush_truth[("steady_high_mu", "thesis")]
    errors = _errors(sim, results)
    for wheel, e in errors.items():
        assert abs(e.bias) < 0.7, f"{wheel}: bias {e.bias:+.3f}"
    assert errors["fl"].bias > 0 > errors["fr"].bias  # clockwise: fl is the outer wheel
    assert abs(0.5 * (errors["fl"].bias + errors["fr"].bias)) < 0.25


def test_brush_truth_high_mu_default_declines_the_outer_wheel(brush_truth):
    """The default estimator on the same drive: the slip-angle split and the model error in sigma
    (each alone already; measured) keep the outer wheel fl, whose adhesion fraction sits near the
    top of the observable range, from being reported valid (its thesis-route estimate above is
    +0.56 too high, max_valid_std = 0.08); the inner wheel stays valid and reads low (measured -0.36, truth 1.00), the
    safe side for a lower friction bound. A broken validity check (fl valid) or a sign error (fr
    above the truth) fails."""
    errors = _errors(*brush_truth["steady_high_mu"])
    assert errors["fl"].coverage == 0.0
    assert errors["fr"].coverage > 0.9
    assert -0.46 < errors["fr"].bias < 0.0, f"fr: bias {errors['fr'].bias:+.3f}"


# Bias bounds with the MF truth, per wheel. Measured on this branch over the reduced drives
# (bias of the fused estimate, footprint / effective-trail configuration; seeds 4, 11, 12, 13
# agree within 0.04, so the bias is systematic, not noise):
#   high mu, outer fl: -0.03 / -0.13   inner fr: +0.47..0.55 / +0.66..0.72
#   low mu,        fl: +0.33 / +0.37         fr: +0.23 / +0.16
# Issue 18 (the truth's own corner geometry with the wheel-load moment, the right tyre mirrored,
# the ideal car) moved them to: high mu fl +0.37 / +0.10, fr +0.42 / +0.60; low mu fl +0.43 /
# +0.47, fr +0.07 / +0.05.
# Issue 8 explains the overestimates: the MF's apparent trail falls with utilisation on a
# different curve than the brush's t/a = l^3/(1+l+l^2). The inner wheel at high mu also gets too
# little force from the load-proportional split while its adhesion fraction sits at 0.85-0.95,
# where the inversion is ill-conditioned (METHOD.md 6). The bounds are these values plus 0.1: a
# regression guard that still catches a sign, unit or side error (each moves an estimate by more
# than the truth), not a claim of accuracy.
# The stricter default (slip-angle split, model error in sigma, max_valid_std 0.08 instead of 0.3,
# process noise 0.1) re-measured: high mu fl never valid (footprint) / 6 % valid at +0.38
# (effective trail), fr -0.18 / -0.16; low mu fl +0.15 / +0.15, fr +0.12 / +0.08. The bounds are
# these plus 0.1 as before. The high-mu outer wheel fl sits at the top of the observable range and
# is (nearly) never reported valid: asserted as such (coverage < 0.1) instead of a bias bound.
# With the physical corner model and the re-measured model error (Fy 6 %, trail 5 %): high mu fl
# never valid (footprint) / 10 % at +0.14 (effective trail, within its bound 0.48), fr -0.07 on
# 47 % / -0.01 on 10 %; the high-mu coverage floors are those less about a third.
# The per-sample sigma widened to the upper end of each sample's mu interval (docs/method.md 6)
# re-measured: fr 13 % at -0.07 (footprint), never valid (effective trail): the inner wheel at
# u 0.45 sits where the trail is nearly flat in u. None: no coverage required.
# A sample whose upper end is unbounded now bounds mu only from below (docs/method.md 6), the
# reset state's spread is in sigma_Mz and a fresh estimate needs 10 samples: high mu never valid
# with either brush (fr 0 %); low mu fl 48 % / 47 % valid at +0.08, fr 94 % / 99 % at +0.05 / +0.03.
# The split with the car's toe and compliance steer (docs/method.md 2) gives the low-mu inner
# wheel fl less force (it was overestimated by about 100 N), so a lower utilisation: 32 % / 32 %
# valid at +0.08. A sample's upper end at 1.75 sigma instead of 1 (docs/method.md 6) leaves more of
# them lower bounds: 18 % / 18 % valid at +0.07; the floors are those less about a fifth.
COVERAGE_FLOORS = {("steady_high_mu", "brush_footprint", "fr"): None,
                   ("steady_high_mu", "brush_effective_trail", "fr"): None,
                   ("steady_low_mu", "brush_footprint", "fl"): 0.14, ("steady_low_mu", "brush_effective_trail", "fl"): 0.14}
BIAS_BOUNDS = {
    ("steady_high_mu", "brush_footprint"): {"fl": None, "fr": 0.29},
    ("steady_high_mu", "brush_effective_trail"): {"fl": None, "fr": 0.26},
    ("steady_low_mu", "brush_footprint"): {"fl": 0.26, "fr": 0.22},
    ("steady_low_mu", "brush_effective_trail"): {"fl": 0.26, "fr": 0.18},
}


@pytest.mark.parametrize("name, label", sorted(BIAS_BOUNDS))
def test_fused_potential_follows_mf_truth_within_the_brush_bias(closed_loop, name, label):
    sim, results = closed_loop[name]
    for wheel, e in _errors(sim, results[label]).items():
        bound = BIAS_BOUNDS[(name, label)][wheel]
        if (name, wheel) == ("steady_high_mu", "fl"):
            limit = 0.1 if bound is None else 0.15  # with a bound, the valid samples are also checked
            assert e.coverage < limit, f"{name} {wheel}: the outer wheel valid {e.coverage:.0%} of the drive"
        else:
            floor = COVERAGE_FLOORS.get((name, label, wheel), 0.5)
            if floor is None and e.coverage == 0.0:
                continue
            assert floor is None or e.coverage > floor, f"{name} {wheel}: fused estimate valid only {e.coverage:.0%}"
        if bound is None:
            continue
        assert abs(e.bias) < bound, f"{name} {label} {wheel}: bias {e.bias:+.3f} (truth {e.mu_true_mean:.2f})"
        # issue 8: the brush inversion overestimates on this tyre at low mu; at high mu the valid
        # inner wheel now reads low (the stricter validity keeps only its well-conditioned samples)
        if name == "steady_low_mu":
            assert e.bias > 0.0, f"{name} {label} {wheel}: bias {e.bias:+.3f}"
        elif wheel == "fr":
            assert e.bias < 0.0, f"{name} {label} {wheel}: bias {e.bias:+.3f}"


def test_mu_split_separates_left_and_right(closed_loop):
    """Left on asphalt (truth about 1.0) is near full adhesion and unobservable (thesis: its
    adhesion region near 100 %): since max_valid_std = 0.08 the estimator never reports it valid
    (measured 0 %), where it reported 3-10 % before. The right wheel on the low-mu lane (truth
    0.38) is valid most of the drive (measured 90 %) at a level well below the asphalt's (measured
    median 0.55, the brush overestimate of issue 8)."""
    sim, all_results = closed_loop["mu_split"]
    results = all_results["brush_footprint"]
    valid = {w: evaluation.valid_mask(results, w) for w in ("fl", "fr")}
    assert valid["fl"].mean() < 0.03, f"fl: the asphalt wheel valid {valid['fl'].mean():.0%}"
    assert valid["fr"].mean() > 0.5, f"fr: valid only {valid['fr'].mean():.0%}"
    level = float(np.median(results["mu_potential_fr"].to_numpy()[valid["fr"]]))
    # truth: about 1.0 left, 0.4 right; require the right below the mid-point
    assert level < 0.7


def test_ramp_follows_both_transitions_in_the_right_order(closed_loop):
    sim, all_results = closed_loop["ramp_high_to_low"]
    results = all_results["brush_footprint"]
    t = results["t"].to_numpy()
    crossing = {w: evaluation.surface_changes(sim.truth, w)[0] for w in ("fl", "fr")}
    assert crossing["fl"] < crossing["fr"]
    drop = {}
    for w in ("fl", "fr"):
        est = results[f"mu_potential_{w}"].to_numpy()
        before = est[(t > crossing[w] - 1.0) & (t < crossing[w])]
        # above the 0.7 whose crossing is timed below (measured fl 0.74, fr 2.2 (invalid, the
        # inner wheel on high mu); 0.75 before the stricter default)
        assert np.median(before) > 0.7, f"{w}: estimate {np.median(before):.2f} before the low-mu lane"
        below = np.flatnonzero((t > crossing[w]) & (est < 0.7))
        assert below.size, f"{w}: the estimate never falls below 0.7 after entering the low-mu lane"
        drop[w] = t[below[0]]
        assert drop[w] - crossing[w] < 1.0
        after = est[(t > crossing[w] + 0.5) & (t < crossing[w] + 1.5)]
        assert np.median(after) == pytest.approx(0.45, abs=0.15)
    assert drop["fl"] < drop["fr"]



def test_a_moment_jump_is_named_only_at_the_lane_edges(closed_loop):
    """docs/method.md 6, "A surface step": a tyre moment that leaves its last five samples' mean by
    more than 3 sigma (bundled moment_jump_sigmas) makes that sample unknown and says so with
    moment_jump. On the ramp the lane edge moves Mz by tens of N m at once: the flag must come within
    50 ms of each wheel's own crossing (measured 0-20 ms, 2-4 samples). Elsewhere it may come only
    while the car settles after a crossing (either wheel's: the other wheel's step changes the car's
    ay and yaw, so this wheel's forces; measured up to 0.33 s after it, calibrated table), never on
    a steady drive after its first 0.5 s (the bus and the filters starting up: measured one flag at
    0.155 s, steady_low_mu), and always with estimate_invalid (it is the reason, not a fault)."""
    for drive in DURATIONS:
        sim, all_results = closed_loop[drive]
        edges = sorted(c for w in ("fl", "fr") for c in evaluation.surface_changes(sim.truth, w))
        for label, results in all_results.items():
            t = results["t"].to_numpy()
            settling = t < 0.5
            for c in edges:
                settling |= (t >= c - 1e-9) & (t <= c + 0.5)
            for w in ("fl", "fr"):
                flags = results[f"flags_{w}"].to_numpy()
                jump = (flags & np.uint32(Flag.moment_jump)) != 0
                assert ((flags[jump] & np.uint32(Flag.estimate_invalid)) != 0).all(), f"{drive} {label} {w}"
                assert not (jump & ~settling).any(), \
                    f"{drive} {label} {w}: moment_jump away from a surface change at t = {t[jump & ~settling][:5]}"
                if drive == "ramp_high_to_low":
                    for c in evaluation.surface_changes(sim.truth, w):
                        assert jump[(t >= c - 1e-9) & (t <= c + 0.05)].any(), f"{label} {w}: no moment_jump at {c:.2f} s"


# --- Calibrated characteristic (issue 8): the demo's third configuration ---------------------
#
# The calibrated table is the truth tyre's own T(u; Fz, mu), so with the truth forces it
# recovers mu within the table's interpolation error (first test, 2 %). Through the estimator
# the inputs are the estimator's: Fz is within 0.1 %, but Fy per wheel comes from the bicycle
# model split by load (thesis eq. 6.6, METHOD.md 8), which is 8-16 % off on the wheel whose
# friction or load differs from the axle mean (measured: mu_split asphalt fl 1073 vs 1244 N,
# steady_high_mu inner fr 1399 vs 1661 N), and that error enters Mz through M_caster (15-70 %).
# The table accepts those wheels (their trail is above the brush's a/3, so the brush mostly flags
# them) and maps the error, at low utilisation where T is flat, into mu. Hence two kinds of bound
# (bias of the fused estimate over its valid samples; measured on the reduced drives below):
#  - wheels with consistent inputs (low mu, u 0.7-0.95): |bias| <= 0.10 (measured -0.03...+0.07;
#    the brush configurations err by +0.12...+0.36 on the same wheels), asserted also to beat both
#    brush configurations;
#  - wheels biased by the force split: the measured bias + 0.1, a regression guard only
#    (steady_high_mu fl -0.18, fr -0.05 on 6 % coverage; mu_split fl +0.90; ramp fl +1.04,
#    fr -0.15, which also carries the follow delay over the two surface changes).
# Issue 18 (truth geometry of the simulator's own, wheel-load moment, mirrored right tyre; the
# ideal car) measured: high mu fl +0.07, fr +0.33; low mu fl +0.26, fr +0.05; mu_split fl +0.88,
# fr +0.08; ramp fl -0.09, fr -0.08. The low-mu inner wheel fl left the "consistent" group, and the
# calibrated table no longer beats the a_eff brush on the remaining ones (low mu fr +0.05 against
# +0.07 / +0.05, mu_split fr +0.08 against +0.11 / +0.08): the geometry the estimator simplifies
# now dominates the tyre-model error there, so only |bias| <= 0.10 was asserted for them.
# The stricter default (slip-angle split, model error in sigma, max_valid_std 0.08) re-measured:
# high mu fl never valid, fr -0.36; low mu fl -0.01, fr +0.06; mu_split fl never valid (asphalt,
# unobservable), fr +0.11; ramp fl -0.29, fr +0.06 (valid only on the low-mu lane, after 7.7 s of
# 9.5 s). With the slip-angle split the table beats both brush configurations again on the
# consistent wheels (low mu fr +0.06 against +0.12 / +0.08, mu_split fr +0.11 against +0.18 /
# +0.13), which is asserted; their bound is 0.15 (mu_split fr measured +0.11). Other bounds:
# the measured bias + 0.1. None: the wheel is (correctly) never valid, asserted by coverage.
# The estimator's corner model made physical (forces at the lowest point of the steered wheel, Fy
# along the wheel, the piezo zero added back as a force; docs/method.md 3) with the model error
# re-measured (Fy 6 %, trail 5 %): high mu fl never valid, fr -0.30 on 22 %; mu_split fl 1 % (was
# 6 % at -0.54 with the 3 % model error), fr +0.07 on 88 %; ramp fl -0.11 on 41 %, fr +0.05 on
# 18 %. The coverage floors below are those values less about a third; the bounds are unchanged.
CALIBRATED_BOUNDS = {
    ("steady_high_mu", "fl"): None, ("steady_high_mu", "fr"): 0.47,
    ("steady_low_mu", "fl"): 0.11, ("steady_low_mu", "fr"): 0.15,
    ("mu_split", "fl"): None, ("mu_split", "fr"): 0.15,
    ("ramp_high_to_low", "fl"): 0.39, ("ramp_high_to_low", "fr"): 0.16,
}
# minimum coverage (default 0.5); None: never valid (coverage < 0.03)
# With the upper-end sigma (docs/method.md 6): ramp fl 25 % at -0.05, fr 18 % at +0.03; high mu
# fr 7 % at -0.31; mu_split fr 87 % at +0.07; low mu fl 66 % at -0.02, fr 97 % at +0.02.
# With lower-bound-only samples, the reset spread and min_updates: ramp fl never valid, fr 18 % at
# +0.03; high mu fr never valid; low mu fl 54 % at -0.02, fr 99 % at +0.02; mu_split fr 99 % at +0.06.
# With toe and compliance steer in the split: low mu fl 40 % at -0.02 (the inner wheel's force
# no longer overestimated).
# With the table calibrated by the user's workflow for the car driven (its force curve in the
# split, the reset state, toe and compliance 0 told; _calibrated_for_the_ideal_car): high mu both
# wheels never valid; low mu fl 32 % at +0.02, fr 96 % at -0.01; mu_split fr 96 % at +0.02; ramp fl
# 10 % at +0.05, fr 12 % at -0.01. (With the demo's table alone, which keeps the bundled car's toe
# and no reset state, the high-mu outer wheel read 0.34 low on 17 % of the drive once the force
# curve tightened its sigma: the configuration, not the car, was wrong.)
# With the table's trail error in use at 15 % instead of 5 % (calibrate characteristic
# --trail-error, docs/method.md 6; 10 % now, with its samples without a value linearised): low mu fl 14 %.
CALIBRATED_COVERAGE = {("steady_high_mu", "fl"): None, ("mu_split", "fl"): None,
                       ("ramp_high_to_low", "fr"): 0.08, ("ramp_high_to_low", "fl"): 0.07,
                       ("steady_high_mu", "fr"): None, ("steady_low_mu", "fl"): 0.1}
CONSISTENT_INPUTS = {("steady_low_mu", "fr"), ("mu_split", "fr")}


@pytest.mark.parametrize("name", sorted(DURATIONS))
def test_calibrated_table_inverts_the_truth_forces_within_two_percent(closed_loop, name):
    import tyrefric
    from tyrefric import characteristic as tc

    sim, _ = closed_loop[name]
    cfg = tyrefric.load_config(str(_calibrated_path(closed_loop)))
    curves = [tc.Curve(c["load"], c["mu"], c["fy_sign"], np.asarray(c["utilisation"]), np.asarray(c["apparent_trail"]))
              for c in cfg.to_dict()["tyre"]["characteristic_table"]["curves"]]
    table = tc.table(curves, name="tyre.characteristic", min_slope=cfg.to_dict()["tyre"]["characteristic_table"]["min_slope"])
    truth = sim.truth
    checked = 0
    for w in ("fl", "fr"):
        fy, mz, fz, mu, u = (truth[f"{c}_{w}"].to_numpy() for c in ("fy", "mz", "fz", "mu", "utilisation"))
        if w == "fr":  # the table is the left tyre's; the right one is its mirror image (docs/characteristic.md)
            fy, mz = -fy, -mz
        r = table.invert(fy, mz, fz, 0.0)
        lo_hi = np.array([table.observable_utilisation(f, m, int(np.sign(y)) or 1) for f, m, y in zip(fz, mu, fy)])
        use = (u > np.maximum(0.5, lo_hi[:, 0] + 0.02)) & (u < np.minimum(0.95, lo_hi[:, 1] - 0.02))
        use &= (fz > 1961.33) & (fz < 6864.66)
        if use.any():
            np.testing.assert_allclose(r.mu_potential_fy[use], mu[use], rtol=0.02, err_msg=f"{name} {w}")
            checked += int(use.sum())
    if name != "steady_high_mu":  # at high mu both wheels stay below u = 0.5 (nothing to check)
        assert checked > 100


def _calibrated_path(closed_loop):
    return closed_loop["_configs"]["calibrated_table"]


@pytest.mark.parametrize("name", sorted(DURATIONS))
def test_calibrated_fused_potential_within_the_stated_tolerance_per_drive(closed_loop, name):
    sim, results = closed_loop[name]
    errors = _errors(sim, results["calibrated_table"])
    for wheel, e in errors.items():
        bound = CALIBRATED_BOUNDS[(name, wheel)]
        coverage = CALIBRATED_COVERAGE.get((name, wheel), 0.5)
        if coverage is None:
            assert e.coverage < 0.03, f"{name} {wheel}: valid {e.coverage:.0%}"
            continue
        assert e.coverage > coverage, f"{name} {wheel}: valid {e.coverage:.0%}"
        assert abs(e.bias) < bound, f"{name} {wheel}: bias {e.bias:+.3f} (truth {e.mu_true_mean:.2f})"
        if (name, wheel) in CONSISTENT_INPUTS:
            # On these well-conditioned wheels the table is now as good as the a_eff brush (+0.068
            # against +0.067, +0.023 against +0.022) and better than the footprint brush: no worse
            # than either by more than 0.01.
            for label in ("brush_footprint", "brush_effective_trail"):
                brush = _errors(sim, results[label])[wheel]
                assert abs(e.bias) < abs(brush.bias) + 0.01, \
                    f"{name} {wheel}: calibrated {e.bias:+.3f}, {label} {brush.bias:+.3f}"


def test_the_tables_force_curve_shares_the_axle_force_closer_than_the_brush_law(tmp_path):
    """On the mu 1.0 circle the split's mu (the wheel's valid estimate, else the prior 1.0) is
    right, so what differs is the force law's shape. The calibrated table's own force curve
    (slip_angle_rad) shares the bicycle model's axle force closer to the truth's per-wheel Fy
    than the brush law with C(Fz) on the same table without slip angles (docs/method.md 2).
    Measured (seed 1, the realistic car, 205/60 R15, 6 s): RMS 33 / 43 N against 74 / 78 N."""
    import tomlkit

    import tyrefric
    from tyrefric import accuracy

    tyre = pathlib.Path(__file__).resolve().parents[2] / "tests" / "data" / "tyres" / "pacejka2006_205_60R15.tir"
    with_curve = accuracy.estimator_configs(tyre, tmp_path)["calibrated"]
    document = tomlkit.parse(with_curve.read_text(encoding="utf-8"))
    for curve in document["tyre"]["characteristic"]["curve"]:
        del curve["slip_angle_rad"]
    brush_law = tmp_path / "without_slip_angles.toml"
    brush_law.write_text(tomlkit.dumps(document), encoding="utf-8")
    sim = simulate("circle_mu10_ccw", accuracy.sim_config_for(tyre), seed=1, frames=False, duration_s=6.0)
    rms = {}
    for label, path in (("force_curve", with_curve), ("brush_law", brush_law)):
        results = tyrefric.Estimator(tyrefric.load_config(path)).run(sim.sensors)
        t = results["t"].to_numpy()
        after = t >= 2.0
        rms[label] = [float(np.sqrt(np.mean((results[f"fy_{w}"].to_numpy()[after]
                                              - evaluation.truth_at(sim.truth, t, "fy", w)[after]) ** 2)))
                      for w in evaluation.WHEELS]
    for w, (curve, law) in enumerate(zip(rms["force_curve"], rms["brush_law"])):
        assert curve < 0.7 * law, (evaluation.WHEELS[w], rms)
