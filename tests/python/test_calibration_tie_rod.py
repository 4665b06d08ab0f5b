"""Tie-rod chain calibration (docs/method.md 7.1) against the generator's known sensitivity.

Tolerances come from closed forms of the estimators' noise, evaluated with the generator's
noise levels (not from the code's own confidence output):
- least squares: std(s) = sqrt(sigma_q^2 + s^2 sigma_F^2) / (A sqrt(N/2))  (a sinusoid of
  amplitude A has mean square A^2/2; the force noise enters as an equivalent charge noise);
- Hann-window amplitude ratio: each amplitude has std sigma sqrt(6/N) (sum w = N/2,
  sum w^2 = 3N/8), relative errors adding in quadrature.
We accept 4.5 standard deviations (a false failure about once in 10^5 runs, and the bundled
records are fixed anyway), plus the ADC quantisation where the record is in volts.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pandas as pd
import pytest

from _calibration_support import BENCH_DIR, truths
from tyrefric.calibration import read_record, tie_rod


def _ls_std(t: dict, n: int) -> float:
    s = t["sensitivity_pc_per_n"]
    return math.hypot(t["charge_noise_pc"], s * t["force_noise_n"]) / (t["force_amplitude_n"] * math.sqrt(n / 2))


def _fft_std(t: dict, n: int) -> float:
    s = t["sensitivity_pc_per_n"]
    a = t["force_amplitude_n"]
    k = math.sqrt(6.0 / n)
    return s * math.hypot(k * t["charge_noise_pc"] / (s * a), k * t["force_noise_n"] / a)


def test_drift_and_noise_record_recovers_sensitivity_both_ways():
    truth = truths()["tie_rod_drift_noise.csv"]
    result = tie_rod.calibrate(read_record(BENCH_DIR / "tie_rod_drift_noise.csv"))
    n = int(round(truth["duration_s"] * truth["sample_rate_hz"]))
    fit = result.primary
    assert fit.sensitivity_ls_pc_per_n == pytest.approx(truth["sensitivity_pc_per_n"], abs=4.5 * _ls_std(truth, n))
    assert fit.sensitivity_fft_pc_per_n == pytest.approx(truth["sensitivity_pc_per_n"], abs=4.5 * _fft_std(truth, n))
    # The config gets the thesis' (spectral) estimate by default.
    assert result.parameters[tie_rod.SENSITIVITY_KEY] == fit.sensitivity_fft_pc_per_n
    # Drift: std = sigma_q / sqrt(N var(t)), var(t) = T^2/12 for uniform sampling.
    drift_std = truth["charge_noise_pc"] / math.sqrt(n * truth["duration_s"] ** 2 / 12)
    assert fit.drift_pc_per_s == pytest.approx(truth["drift_pc_per_s"], abs=4.5 * drift_std)
    assert fit.excitation_hz == pytest.approx(truth["excitation_hz"], abs=1e-3)
    assert fit.cycles == pytest.approx(truth["excitation_hz"] * truth["duration_s"], abs=0.01)
    # Residuals are the charge noise plus the force noise seen through s (pC), and the reported
    # 95 % intervals are of the closed-form size.
    expected_residual = math.hypot(truth["charge_noise_pc"], truth["sensitivity_pc_per_n"] * truth["force_noise_n"])
    assert np.std(result.residuals) == pytest.approx(expected_residual, rel=0.1)
    assert result.confidence["sensitivity_least_squares_ci95_pc_per_n"] == pytest.approx(
        1.96 * _ls_std(truth, n), rel=0.2)
    assert result.confidence["sensitivity_fft_ci95_pc_per_n"] == pytest.approx(1.96 * _fft_std(truth, n), rel=0.2)
    assert result.warnings == []


def test_least_squares_method_goes_into_config_when_asked():
    result = tie_rod.calibrate(read_record(BENCH_DIR / "tie_rod_drift_noise.csv"), method="least_squares")
    assert result.parameters[tie_rod.SENSITIVITY_KEY] == result.primary.sensitivity_ls_pc_per_n


def test_multifrequency_record_in_volts_checks_every_frequency():
    truth = truths()["tie_rod_multifrequency.csv"]
    result = tie_rod.calibrate(read_record(BENCH_DIR / "tie_rod_multifrequency.csv"),
                              amplifier_scale_pc_per_v=truth["amplifier_scale_pc_per_v"], amplifier_output_range_v=10.0)
    n = int(truth["segment_duration_s"] * truth["sample_rate_hz"])
    # Quantisation adds LSB/sqrt(12) of charge noise.
    lsb_pc = 2 * truth["adc_range_v"] / 2 ** truth["adc_bits"] * truth["amplifier_scale_pc_per_v"]
    noisy = dict(truth, charge_noise_pc=math.hypot(truth["charge_noise_pc"], lsb_pc / math.sqrt(12)))
    assert [s.excitation_hz for s in result.segments] == pytest.approx(truth["frequencies_hz"], abs=2e-3)
    for segment in result.segments:
        assert segment.sensitivity_fft_pc_per_n == pytest.approx(truth["sensitivity_pc_per_n"],
                                                                 abs=4.5 * _fft_std(noisy, n))
        assert segment.sensitivity_ls_pc_per_n == pytest.approx(truth["sensitivity_pc_per_n"], abs=4.5 * _ls_std(noisy, n))
    assert result.warnings == []


def test_volts_without_amplifier_scale_is_an_error():
    with pytest.raises(ValueError, match=r"tie_rod_multifrequency\.csv: column 'chain_output_v' is in volts"):
        tie_rod.calibrate(read_record(BENCH_DIR / "tie_rod_multifrequency.csv"))


def _synthetic(duration_s=10.0, fs=200.0, f=0.5, s=3.9, clip_pc=None, seed=5):
    rng = np.random.default_rng(seed)
    t = np.arange(int(duration_s * fs)) / fs
    force = 5000.0 * np.sin(2 * np.pi * f * t + 0.2)
    charge = s * force + rng.normal(0.0, 20.0, t.size)
    if clip_pc is not None:
        charge = np.clip(charge, -clip_pc, clip_pc)
    return pd.DataFrame({"t_s": t, "reference_force_n": force, "chain_charge_pc": charge})


def test_clipping_is_detected_and_least_squares_skips_it():
    # 3.9 pC/N x 5000 N = 19500 pC peak; the rail at 16000 pC clips the tops.
    result = tie_rod.calibrate(_synthetic(clip_pc=16000.0))
    assert any("look clipped" in w for w in result.warnings)
    assert any("differ by" in w for w in result.warnings)  # the clipped spectrum reads low
    assert result.primary.sensitivity_fft_pc_per_n < 3.85
    assert result.primary.sensitivity_ls_pc_per_n == pytest.approx(3.9, abs=1e-3)
    assert result.primary.clipped_samples > 0


def test_amplifier_range_sets_the_clipping_limit():
    # 19500 pC against 10 V x 1900 pC/V = 19000 pC: the tops sit on the amplifier's rail.
    frame = _synthetic(clip_pc=19000.0)
    frame["chain_output_v"] = frame.pop("chain_charge_pc") / 1900.0
    result = tie_rod.calibrate(frame, amplifier_scale_pc_per_v=1900.0, amplifier_output_range_v=10.0)
    assert any("look clipped" in w for w in result.warnings)


def test_too_few_cycles_warns():
    result = tie_rod.calibrate(_synthetic(duration_s=4.0), min_cycles=3.0)
    assert any(re.search(r"only 2\.0\d cycles", w) for w in result.warnings)
    assert not any("cycles" in w for w in tie_rod.calibrate(_synthetic(duration_s=8.0), min_cycles=3.0).warnings)


def test_frequency_dependent_chain_warns():
    low = _synthetic(f=0.5, s=3.9)
    high = _synthetic(f=2.0, s=3.7, seed=6)
    high["t_s"] += 10.0
    frame = pd.concat([low.assign(segment=0), high.assign(segment=1)], ignore_index=True)
    result = tie_rod.calibrate(frame)
    assert result.parameters[tie_rod.SENSITIVITY_KEY] == pytest.approx(3.9, abs=2e-3)
    assert any("segment 1 at 2 Hz" in w and "frequency-dependent" in w for w in result.warnings)


def test_uneven_sampling_names_the_row():
    frame = _synthetic()
    frame.loc[100:, "t_s"] += 0.002  # a 2 ms hiccup before data row 101
    with pytest.raises(ValueError, match=r"column 't_s', row 101: sampling is not uniform"):
        tie_rod.calibrate(frame)


def _two_tone(s_low, s_high, seed=7):
    rng = np.random.default_rng(seed)
    t = np.arange(2000) / 200.0
    low = 5000.0 * np.sin(2 * np.pi * 0.5 * t)
    high = 2000.0 * np.sin(2 * np.pi * 2.0 * t + 1.0)
    charge = s_low * low + s_high * high + rng.normal(0.0, 20.0, t.size)
    return pd.DataFrame({"t_s": t, "reference_force_n": low + high, "chain_charge_pc": charge})


def test_multisine_components_are_checked():
    flat = tie_rod.calibrate(_two_tone(3.9, 3.9))
    # Noise on the 2000 N tone's ratio: 20 pC x sqrt(6/2000) / (3.9 x 2000 N) = 1.4e-4 relative.
    [(frequency, sensitivity)] = flat.primary.spectral_checks
    assert frequency == pytest.approx(2.0, abs=1e-3)
    assert sensitivity == pytest.approx(3.9, rel=1e-3)
    assert flat.warnings == []
    sloped = tie_rod.calibrate(_two_tone(3.9, 3.7))
    assert sloped.parameters[tie_rod.SENSITIVITY_KEY] == pytest.approx(3.9, rel=1e-3)
    assert any(w.startswith("record: the 2 Hz component gives 3.7") and "frequency-dependent" in w
               for w in sloped.warnings)


def test_runs_in_one_record_without_segments_are_still_checked():
    truth = truths()["tie_rod_multifrequency.csv"]
    frame = pd.read_csv(BENCH_DIR / "tie_rod_multifrequency.csv").drop(columns=["segment"])
    result = tie_rod.calibrate(frame, amplifier_scale_pc_per_v=truth["amplifier_scale_pc_per_v"])
    found = sorted([result.primary.excitation_hz] + [f for f, _ in result.primary.spectral_checks])
    # Each run is a 10 s gated tone: its peak in the 30 s Hann spectrum sits within 1/30 Hz.
    assert found == pytest.approx(truth["frequencies_hz"], abs=1.0 / 30.0)
    # A run under the window's flank (the first and last third) keeps only a small part of its
    # amplitude and takes leakage from the other runs; we ask that the checks stay well inside
    # the workflow's 1 % warning tolerance: 0.25 %.
    assert [s for _, s in result.primary.spectral_checks] == pytest.approx([truth["sensitivity_pc_per_n"]] * 2,
                                                                           rel=2.5e-3)
    assert result.warnings == []
