"""Contact length (docs/method.md 4, 7.4): table and power law against the generator's k and n,
threshold crossings against the closed form of the generator's profile shape, and the
thesis' own table (appendix A2) read back unchanged."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from _calibration_support import BENCH_DIR, truths
from tyrefric.calibration import CalibrationDataError, contact_length, read_record


def _power_law_std(fz, k, n, sigma):
    """Linearised std of (k, n) for noise sigma on a (least squares on a itself)."""
    jac = np.column_stack([fz ** n, k * fz ** n * np.log(fz)])
    return np.sqrt(np.diag(sigma ** 2 * np.linalg.inv(jac.T @ jac)))


def test_table_record_recovers_the_power_law():
    truth = truths()["contact_length"]
    result = contact_length.calibrate(read_record(BENCH_DIR / "contact_length_table.csv"))
    fz = np.asarray(truth["fz_n"])
    k_std, n_std = _power_law_std(fz, truth["power_law_k"], truth["power_law_n"], truth["noise_m"])
    assert result.power_law_n == pytest.approx(truth["power_law_n"], abs=4.5 * n_std)
    assert result.power_law_k == pytest.approx(truth["power_law_k"], abs=4.5 * k_std)
    # The table is the record itself (2a in mm -> a in m).
    raw = pd.read_csv(BENCH_DIR / "contact_length_table.csv")
    assert result.parameters[contact_length.HALF_LENGTH_KEY] == pytest.approx(raw.contact_length_mm / 2000.0, abs=1e-12)
    assert result.parameters[contact_length.FZ_KEY] == pytest.approx(fz)
    assert np.std(result.residuals) < 2 * truth["noise_m"]
    assert contact_length.MODEL_KEY not in result.parameters  # the config's choice is left alone


def test_profiles_give_the_threshold_crossing_of_the_true_shape():
    truth = truths()["contact_length"]
    prof = truth["profiles"]
    f = 0.05
    result = contact_length.calibrate(read_record(BENCH_DIR / "contact_length_profiles.csv"), threshold_fraction=f)
    # p = p0 (1 - |x/a|^m) crosses f p0 at |x| = a (1 - f)^(1/m). Noise 0.2 % of p0 over an edge
    # slope of about m p0 / a moves each crossing by ~0.04 mm; 1 mm sampling adds < 0.01 mm.
    expected = np.asarray(prof["half_length_m"]) * (1.0 - f) ** (1.0 / prof["shape_exponent_m"])
    assert result.half_length_m == pytest.approx(expected, abs=0.15e-3)
    assert result.fz_n == pytest.approx(prof["fz_n"])
    # A constant factor on a leaves the exponent alone.
    assert result.power_law_n == pytest.approx(truth["power_law_n"], abs=0.01)


def test_thesis_table_reads_back_and_fits(reference_dir):
    result = contact_length.calibrate(read_record(reference_dir / "contact_length.csv"), model="power_law")
    table = pd.read_csv(reference_dir / "contact_length.csv", comment="#")
    assert result.parameters[contact_length.HALF_LENGTH_KEY] == pytest.approx(table.half_length_m, abs=1e-12)
    assert result.parameters[contact_length.MODEL_KEY] == "power_law"
    # A power law describes the thesis' footprints to about a millimetre (worst point 1.1 mm).
    assert np.max(np.abs(result.residuals)) < 1.5e-3
    assert 0.4 < result.power_law_n < 0.7


def test_cut_off_profile_names_the_row():
    frame = pd.read_csv(BENCH_DIR / "contact_length_profiles.csv")
    # Cut the largest load's profile at x = 0: its rear edge is missing.
    big = frame.fz_n.max()
    keep = ~((frame.fz_n == big) & (frame.x_mm > 0.0))
    frame = frame[keep].reset_index(drop=True)
    last_row = int(np.flatnonzero(frame.fz_n == big)[-1]) + 1
    with pytest.raises(CalibrationDataError, match=rf"column 'pressure', row {last_row}: profile at 6000 N does not "
                                                   r"fall below 0.05 of its peak"):
        contact_length.calibrate(frame)


def test_loads_not_increasing_name_the_row():
    frame = pd.DataFrame({"fz_n": [1000.0, 3000.0, 2000.0, 4000.0], "half_length_m": [0.03, 0.05, 0.04, 0.06]})
    with pytest.raises(CalibrationDataError, match=r"column 'fz_n', row 3: loads not increasing: 3000 N then 2000 N"):
        contact_length.calibrate(frame)
