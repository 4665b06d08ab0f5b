"""Tie-rod force chain sensitivity (docs/method.md 7.1, thesis 4.4.2 eq. 4.21).

The preloaded load washer, charge amplifier and ADC are calibrated as one chain against a
reference load cell in series under sinusoidal excitation (thesis: about 5000 N, 0.5 Hz,
10 s). Two estimates of the chain sensitivity [pC/N]:

- the thesis' method: ratio of the amplitudes of the excitation-frequency component of the
  two signals' spectra. "Proper" here means a Hann window with its coherent gain divided
  out, and the amplitude evaluated at the exact (interpolated) excitation frequency rather
  than at the nearest FFT bin, so a record that does not hold a whole number of cycles
  loses nothing to scalloping and little to leakage (Hann sidelobes fall as 1/f^3);
- beyond the thesis: least squares q = s*F + c0 + c1*(t - t_mid), which absorbs the charge
  amplifier's offset and linear drift and gives s a standard error from the residuals.

Records hold ``t_s``, ``reference_force_n`` and ``chain_charge_pc`` (or ``chain_output_v``,
converted with the amplifier scale [pC/V]); an optional integer ``segment`` column splits a
record into runs at different excitation frequencies: the first segment calibrates, the
others check (the thesis repeated the test at other frequencies). Without segments, other
strong peaks of the force spectrum (a multi-sine, or several runs in one record) are
checked the same way at their own frequencies.

It is not the real-time conversion (that is counts -> volts -> newtons in the estimator).
"""

from __future__ import annotations

import argparse
import dataclasses
from typing import List, Optional, Tuple, Union

import numpy as np
import pandas as pd

from tyrefric.calibration._io import (
    CalibrationResult,
    Record,
    add_common_arguments,
    as_record,
    finish_command,
    new_figure,
    read_record,
    validated_config,
)

NAME = "tie-rod"
ALIASES = ("tierod",)  # the earlier spelling, still accepted on the command line
SENSITIVITY_KEY = ("sensors", "tie_rod", "load_washer_sensitivity_pc_per_n")
SCALE_KEY = ("sensors", "tie_rod", "amplifier_scale_pc_per_v")
RANGE_KEY = ("sensors", "tie_rod", "amplifier_output_range_v")

# 95 % two-sided normal quantile: the records hold hundreds of samples, so the Student t
# quantile equals it to three digits.
Z95 = 1.959964

# Hann window: sum(w) = N/2, sum(w^2) = 3N/8, so the variance of a windowed amplitude estimate
# of white noise sigma is sigma^2 * 4 sum(w^2) / sum(w)^2 = 6 sigma^2 / N.
HANN_AMPLITUDE_VARIANCE_FACTOR = 6.0


@dataclasses.dataclass
class SegmentFit:
    """One excitation run: both estimates at its frequency."""

    segment: int
    excitation_hz: float
    cycles: float
    sensitivity_fft_pc_per_n: float
    sensitivity_fft_std_pc_per_n: float
    sensitivity_ls_pc_per_n: float
    sensitivity_ls_std_pc_per_n: float
    offset_pc: float
    drift_pc_per_s: float
    force_amplitude_n: float
    clipped_samples: int
    # Other excitation components in the same run: (frequency [Hz], spectral sensitivity [pC/N]).
    spectral_checks: List[Tuple[float, float]] = dataclasses.field(default_factory=list)


@dataclasses.dataclass
class TieRodCalibration(CalibrationResult):
    method: str  # which estimate went into the config: "fft" or "least_squares"
    segments: List[SegmentFit]
    t_s: np.ndarray  # primary segment, for the plot
    reference_force_n: np.ndarray
    chain_charge_pc: np.ndarray
    fitted_charge_pc: np.ndarray

    @property
    def primary(self) -> SegmentFit:
        return self.segments[0]


def _windowed_amplitude(x: np.ndarray, t: np.ndarray, frequency_hz: float, window: np.ndarray) -> complex:
    """Complex amplitude of the component at ``frequency_hz``: the windowed DTFT at that exact
    frequency divided by the window's coherent gain (sum(w)/2 for a real sinusoid)."""
    phasor = np.exp(-2j * np.pi * frequency_hz * (t - t[0]))
    return complex(2.0 * np.sum(window * x * phasor) / np.sum(window))


def _spectral_peaks(force: np.ndarray, t: np.ndarray, window: np.ndarray, record: Record,
                    relative_threshold: float) -> List[float]:
    """Frequencies of the reference force's spectral peaks, largest first: the largest, and
    any other local maximum of at least ``relative_threshold`` of it lying four or more
    frequency bins (1/T) from every larger one (the Hann sidelobes stay below 3 % there).
    Coarse peaks come from an 8x zero-padded Hann FFT; each is refined by a golden-section
    search of the windowed DTFT magnitude."""
    n = force.size
    dt = (t[-1] - t[0]) / (n - 1)
    duration = n * dt
    padded = 1 << int(np.ceil(np.log2(8 * n)))
    centred = force - force.mean()
    spectrum = np.abs(np.fft.rfft(window * centred, padded))
    freqs = np.fft.rfftfreq(padded, dt)
    # Below 1.5 cycles per record the mean's leakage and the drift dominate.
    usable = freqs >= 1.5 / duration
    if not usable.any() or spectrum[usable].max() <= 0.0:
        raise record.error("no excitation found: the record holds fewer than 1.5 cycles of any frequency "
                           "or the force is constant", "reference_force_n")
    masked = np.where(usable, spectrum, -1.0)
    inner = masked[1:-1]
    maxima = np.flatnonzero((inner >= masked[:-2]) & (inner > masked[2:])) + 1
    maxima = maxima[np.argsort(-masked[maxima], kind="stable")]
    main = masked[maxima[0]]
    chosen: List[int] = []
    for k in maxima:
        if masked[k] < relative_threshold * main:
            break
        if all(abs(freqs[k] - freqs[j]) >= 4.0 / duration for j in chosen):
            chosen.append(int(k))
    step = freqs[1]

    def magnitude(f: float) -> float:
        return abs(_windowed_amplitude(centred, t, f, window))

    golden = (np.sqrt(5.0) - 1.0) / 2.0
    refined = []
    for k in chosen:
        a, b = max(freqs[k] - step, 0.5 / duration), freqs[k] + step
        c, d = b - golden * (b - a), a + golden * (b - a)
        fc, fd = magnitude(c), magnitude(d)
        for _ in range(60):  # bracket shrinks by 0.618^60: far below any meaningful frequency step
            if fc > fd:
                b, d, fd = d, c, fc
                c = b - golden * (b - a)
                fc = magnitude(c)
            else:
                a, c, fc = c, d, fd
                d = a + golden * (b - a)
                fd = magnitude(d)
        refined.append(0.5 * (a + b))
    return refined


def _clipped(x: np.ndarray, limit: Optional[float], min_run: int) -> np.ndarray:
    """Samples at the rails: at or beyond a known output limit, or in a run of at least
    ``min_run`` identical samples at the record's extreme (a flat top)."""
    mask = np.zeros(x.size, dtype=bool)
    if limit is not None:
        mask |= np.abs(x) >= 0.999 * limit
    for extreme in (x.max(), x.min()):
        at = x == extreme
        if at.sum() < min_run:
            continue
        # Run lengths of consecutive True values.
        edges = np.flatnonzero(np.diff(np.concatenate(([0], at.astype(np.int8), [0]))))
        longest = int(np.max(edges[1::2] - edges[::2]))
        # One flat top proves the rail; then every sample on it is clipped, short touches too.
        if longest >= min_run:
            mask |= at
    return mask


def _fit_segment(record: Record, label: int, t: np.ndarray, force: np.ndarray, charge: np.ndarray,
                 charge_limit_pc: Optional[float], min_cycles: float, check_peak_fraction: float,
                 warnings: List[str]) -> Tuple[SegmentFit, np.ndarray, np.ndarray]:
    n = t.size
    where = f"segment {label}" if label >= 0 else "record"
    if n < 32:
        raise record.error(f"too short: {where} has {n} samples, need at least 32 for a spectrum")
    dt = np.diff(t)
    bad = np.flatnonzero(dt <= 0.0)
    if bad.size:
        raise record.error("time does not increase", "t_s", int(bad[0]) + 2)
    median_dt = float(np.median(dt))
    uneven = np.flatnonzero(np.abs(dt - median_dt) > 0.01 * median_dt)
    if uneven.size:
        raise record.error(f"sampling is not uniform (step {dt[uneven[0]]:.6g} s against {median_dt:.6g} s); "
                           "resample before calibrating", "t_s", int(uneven[0]) + 2)
    window = np.hanning(n)
    peaks = _spectral_peaks(force, t, window, record, check_peak_fraction)
    frequency = peaks[0]
    duration = n * median_dt
    cycles = frequency * duration
    if cycles < min_cycles:
        warnings.append(f"{where}: only {cycles:.2f} cycles of the {frequency:.4g} Hz excitation "
                        f"(want at least {min_cycles:g}); the spectral estimate leaks")

    samples_per_period = 1.0 / (frequency * median_dt)
    min_run = max(3, int(round(0.01 * samples_per_period)))
    clipped = _clipped(charge, charge_limit_pc, min_run) | _clipped(force, None, min_run)
    if clipped.any():
        warnings.append(f"{where}: {int(clipped.sum())} samples look clipped (flat tops or at the amplifier "
                        "range); the spectral estimate is biased, least squares skips them")

    # Thesis eq. 4.21: ratio of the excitation-frequency amplitudes. The complex ratio keeps
    # the sign (a chain wired in compression reads negative).
    a_force = _windowed_amplitude(force - force.mean(), t, frequency, window)
    a_charge = _windowed_amplitude(charge - charge.mean(), t, frequency, window)
    ratio = a_charge / a_force
    s_fft = float(np.sign(ratio.real) * abs(a_charge) / abs(a_force))
    checks = []
    for f_other in peaks[1:]:
        other_force = _windowed_amplitude(force - force.mean(), t, f_other, window)
        other_charge = _windowed_amplitude(charge - charge.mean(), t, f_other, window)
        other_ratio = other_charge / other_force
        checks.append((f_other, float(np.sign(other_ratio.real) * abs(other_ratio))))

    # Least squares with offset and linear drift on the unclipped samples.
    keep = ~clipped
    if keep.sum() < 8:
        raise record.error(f"{where}: fewer than 8 unclipped samples remain")
    tc = t - 0.5 * (t[0] + t[-1])
    design = np.column_stack([force, np.ones(n), tc])
    coef, _, rank, _ = np.linalg.lstsq(design[keep], charge[keep], rcond=None)
    if rank < 3:
        raise record.error(f"{where}: force, offset and drift are not separable (constant force?)",
                           "reference_force_n")
    fitted = design @ coef
    residuals = charge - fitted
    dof = int(keep.sum()) - 3
    sigma2 = float(np.sum(residuals[keep] ** 2) / dof)
    covariance = sigma2 * np.linalg.inv(design[keep].T @ design[keep])
    s_ls, offset, drift = (float(c) for c in coef)
    s_ls_std = float(np.sqrt(covariance[0, 0]))

    # Spectral-estimate uncertainty: noise of each signal about its own fit by sinusoids at the
    # excitation frequencies plus offset and drift, propagated through the Hann amplitude
    # estimate (relative errors add in quadrature).
    basis = np.column_stack([np.ones(n), tc] + [g(2 * np.pi * f * tc) for f in peaks for g in (np.cos, np.sin)])

    def noise_sigma(x: np.ndarray) -> float:
        c, *_ = np.linalg.lstsq(basis[keep], x[keep], rcond=None)
        r = x[keep] - basis[keep] @ c
        return float(np.sqrt(np.sum(r ** 2) / max(r.size - basis.shape[1], 1)))

    amp_std = np.sqrt(HANN_AMPLITUDE_VARIANCE_FACTOR / n)
    rel = np.hypot(noise_sigma(charge) * amp_std / abs(a_charge), noise_sigma(force) * amp_std / abs(a_force))
    fit = SegmentFit(
        segment=label, excitation_hz=frequency, cycles=cycles,
        sensitivity_fft_pc_per_n=s_fft, sensitivity_fft_std_pc_per_n=float(abs(s_fft) * rel),
        sensitivity_ls_pc_per_n=s_ls, sensitivity_ls_std_pc_per_n=s_ls_std,
        offset_pc=offset, drift_pc_per_s=drift, force_amplitude_n=abs(a_force),
        clipped_samples=int(clipped.sum()), spectral_checks=checks,
    )
    return fit, fitted, residuals[keep]


def calibrate(data: Union[Record, pd.DataFrame], *, amplifier_scale_pc_per_v: Optional[float] = None,
              amplifier_output_range_v: Optional[float] = None, method: str = "fft",
              tolerance: float = 0.01, min_cycles: float = 3.0,
              check_peak_fraction: float = 0.25) -> TieRodCalibration:
    """Chain sensitivity [pC/N] from a reference-load-cell record.

    ``amplifier_scale_pc_per_v`` converts a ``chain_output_v`` column to pC (and, with
    ``amplifier_output_range_v``, sets the clipping limit). ``method`` picks the estimate
    written to the config; ``tolerance`` is the relative disagreement (between the two
    estimates, and between frequencies) above which a warning is raised. Besides segments,
    any other spectral peak of the reference force of at least ``check_peak_fraction`` of the
    main one (a multi-sine excitation, or runs at several frequencies in one record) is a
    check frequency: the amplitude ratio there is compared with the calibration.
    """
    if method not in ("fft", "least_squares"):
        raise ValueError(f"method must be 'fft' or 'least_squares', got {method!r}")
    record = as_record(data)
    record.require_rows(32, "a spectrum needs several samples per cycle over several cycles")
    t = record.numeric("t_s")
    force = record.numeric("reference_force_n")
    column = record.first_of(["chain_charge_pc", "chain_output_v"])
    chain = record.numeric(column)
    limit_pc: Optional[float] = None
    if column == "chain_output_v":
        if amplifier_scale_pc_per_v is None:
            raise ValueError(f"{record.source}: column 'chain_output_v' is in volts; the amplifier scale "
                             f"[{'.'.join(SCALE_KEY)}] is needed to convert it to pC")
        if not amplifier_scale_pc_per_v > 0.0:
            raise ValueError(f"amplifier_scale_pc_per_v must be > 0, got {amplifier_scale_pc_per_v!r}")
        charge = chain * amplifier_scale_pc_per_v
        if amplifier_output_range_v is not None:
            limit_pc = amplifier_output_range_v * amplifier_scale_pc_per_v
    else:
        charge = chain
        if amplifier_output_range_v is not None and amplifier_scale_pc_per_v is not None:
            limit_pc = amplifier_output_range_v * amplifier_scale_pc_per_v

    if record.has("segment"):
        labels = record.numeric("segment").astype(np.int64)
        order = list(dict.fromkeys(labels.tolist()))  # first appearance order
    else:
        labels = np.zeros(t.size, dtype=np.int64)
        order = [-1]
    warnings: List[str] = []
    segments: List[SegmentFit] = []
    primary_arrays: Tuple[np.ndarray, ...] = ()
    for label in order:
        rows = labels == label if label >= 0 else np.ones(t.size, dtype=bool)
        idx = np.flatnonzero(rows)
        if label >= 0 and np.any(np.diff(idx) != 1):
            raise record.error(f"segment {label} is not contiguous", "segment", int(idx[np.argmax(np.diff(idx) != 1)]) + 2)
        fit, fitted, residuals = _fit_segment(record, label, t[rows], force[rows], charge[rows], limit_pc,
                                              min_cycles, check_peak_fraction, warnings)
        segments.append(fit)
        if not primary_arrays:
            primary_arrays = (t[rows], force[rows], charge[rows], fitted, residuals)

    for fit in segments:
        where = f"segment {fit.segment}" if fit.segment >= 0 else "record"
        gap = abs(fit.sensitivity_fft_pc_per_n - fit.sensitivity_ls_pc_per_n) / abs(fit.sensitivity_ls_pc_per_n)
        if gap > tolerance:
            warnings.append(f"{where}: spectral ({fit.sensitivity_fft_pc_per_n:.6g}) and least-squares "
                            f"({fit.sensitivity_ls_pc_per_n:.6g}) sensitivities differ by {100 * gap:.2f} % "
                            f"(tolerance {100 * tolerance:g} %)")
    primary = segments[0]
    chosen = primary.sensitivity_fft_pc_per_n if method == "fft" else primary.sensitivity_ls_pc_per_n
    for fit in segments[1:]:
        other = fit.sensitivity_fft_pc_per_n if method == "fft" else fit.sensitivity_ls_pc_per_n
        gap = abs(other - chosen) / abs(chosen)
        if gap > tolerance:
            warnings.append(f"segment {fit.segment} at {fit.excitation_hz:.4g} Hz gives {other:.6g} pC/N, "
                            f"{100 * gap:.2f} % from the {primary.excitation_hz:.4g} Hz calibration "
                            f"(tolerance {100 * tolerance:g} %): frequency-dependent chain?")
    for fit in segments:
        where = f"segment {fit.segment}" if fit.segment >= 0 else "record"
        for frequency, other in fit.spectral_checks:
            gap = abs(other - chosen) / abs(chosen)
            if gap > tolerance:
                warnings.append(f"{where}: the {frequency:.4g} Hz component gives {other:.6g} pC/N, {100 * gap:.2f} % "
                                f"from the {primary.excitation_hz:.4g} Hz calibration (tolerance "
                                f"{100 * tolerance:g} %): frequency-dependent chain?")

    t_p, f_p, q_p, fit_p, res_p = primary_arrays
    confidence = {
        "sensitivity_fft_pc_per_n": primary.sensitivity_fft_pc_per_n,
        "sensitivity_fft_ci95_pc_per_n": Z95 * primary.sensitivity_fft_std_pc_per_n,
        "sensitivity_least_squares_pc_per_n": primary.sensitivity_ls_pc_per_n,
        "sensitivity_least_squares_ci95_pc_per_n": Z95 * primary.sensitivity_ls_std_pc_per_n,
        "drift_pc_per_s": primary.drift_pc_per_s,
        "excitation_hz": primary.excitation_hz,
        "cycles": primary.cycles,
    }
    for fit in segments:
        for frequency, other in fit.spectral_checks:
            confidence[f"check_{frequency:.4g}_hz_sensitivity_pc_per_n"] = other
    return TieRodCalibration(
        parameters={SENSITIVITY_KEY: chosen}, residuals=res_p, residual_unit="pC", confidence=confidence,
        warnings=warnings, method=method, segments=segments, t_s=t_p, reference_force_n=f_p,
        chain_charge_pc=q_p, fitted_charge_pc=fit_p,
    )


def plot(result: TieRodCalibration, path: str) -> None:
    figure, axes = new_figure(2, 1)
    top, bottom = axes[0, 0], axes[1, 0]
    s = result.parameters[SENSITIVITY_KEY]
    top.plot(result.t_s, result.chain_charge_pc, lw=0.8, label="chain output [pC]")
    top.plot(result.t_s, s * result.reference_force_n, lw=0.8, ls="--", label=f"reference force x {s:.5g} pC/N")
    top.plot(result.t_s, result.fitted_charge_pc, lw=0.8, ls=":", label="least squares with drift")
    top.set_xlabel("t [s]")
    top.set_ylabel("charge [pC]")
    top.legend(loc="upper right", fontsize="small")
    top.set_title(f"tie-rod chain: {result.primary.excitation_hz:.4g} Hz, {result.primary.cycles:.1f} cycles")
    n = result.t_s.size
    dt = (result.t_s[-1] - result.t_s[0]) / (n - 1)
    window = np.hanning(n)
    freqs = np.fft.rfftfreq(n, dt)
    for signal, label in ((result.chain_charge_pc, "chain / s"), (s * result.reference_force_n, "reference")):
        spectrum = 2.0 * np.abs(np.fft.rfft(window * (signal - signal.mean()))) / window.sum()
        bottom.semilogy(freqs, np.maximum(spectrum / abs(s), 1e-9), lw=0.8, label=f"{label} [N]")
    bottom.axvline(result.primary.excitation_hz, color="k", lw=0.5)
    bottom.set_xlim(0.0, min(freqs[-1], 10 * result.primary.excitation_hz))
    bottom.set_xlabel("f [Hz]")
    bottom.set_ylabel("Hann amplitude [N]")
    bottom.legend(fontsize="small")
    figure.savefig(path, dpi=100)


def _run(args: argparse.Namespace) -> int:
    sensor = validated_config(args.config).to_dict()["sensors"]["tie_rod"]
    scale = args.amplifier_scale_pc_per_v
    if scale is None:
        scale = sensor["amplifier_scale_pc_per_v"]
    output_range = sensor["amplifier_output_range_v"]
    result = calibrate(read_record(args.data), amplifier_scale_pc_per_v=scale, amplifier_output_range_v=output_range,
                       method=args.method, tolerance=args.tolerance, min_cycles=args.min_cycles,
                       check_peak_fraction=args.check_peak_fraction)
    if args.amplifier_scale_pc_per_v is not None:
        result.parameters[SCALE_KEY] = args.amplifier_scale_pc_per_v
    return finish_command(args, result, plot)


def register(subparsers: "argparse._SubParsersAction[argparse.ArgumentParser]") -> None:
    parser = subparsers.add_parser(NAME, aliases=list(ALIASES), help="tie-rod force chain sensitivity [pC/N] (docs/method.md 7.1)",
                                   description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_common_arguments(parser)
    parser.add_argument("--method", choices=("fft", "least_squares"), default="fft",
                        help="estimate written to the config (default: fft, the thesis' method)")
    parser.add_argument("--amplifier-scale-pc-per-v", type=float, default=None,
                        help="charge amplifier scale [pC/V]; default from the config; written if given")
    parser.add_argument("--tolerance", type=float, default=0.01, help="relative disagreement to warn at")
    parser.add_argument("--min-cycles", type=float, default=3.0, help="fewest excitation cycles without a warning")
    parser.add_argument("--check-peak-fraction", type=float, default=0.25,
                        help="other force spectrum peaks above this fraction of the main one are check "
                             "frequencies (default 0.25)")
    parser.set_defaults(func=_run)
