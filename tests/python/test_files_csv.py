"""``tyrefric._files.write_csv`` writes what ``DataFrame.to_csv(index=False, float_format=...)``
writes, byte for byte (pandas is the reference), on the values that format specially."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tyrefric import _files


def _both(frame, tmp_path, float_format="%.9g"):
    ours, theirs = tmp_path / "ours.csv", tmp_path / "pandas.csv"
    _files.write_csv(frame, ours, float_format)
    frame.to_csv(theirs, index=False, float_format=float_format)
    return ours.read_bytes(), theirs.read_bytes()


def test_special_values_and_dtypes_match_pandas(tmp_path):
    frame = pd.DataFrame({
        "t": [0.0, -0.0, 1e-300, 123456789.123, np.nan],
        "x": [np.inf, -np.inf, 1.0 / 3.0, -2.5e17, 7.0],
        "flags": np.array([0, 1, 2**32 - 1, 5, 6], dtype=np.uint32),
        "n": np.array([-3, 0, 2**62, 1, 2], dtype=np.int64),
        "ok": [True, False, True, True, False],
        "f32": np.array([0.1, 2.0, np.nan, -1.5, 3.25], dtype=np.float32),
    })
    ours, theirs = _both(frame, tmp_path)
    assert ours == theirs
    assert b",," in ours or b",\n" in ours or b"\n," in ours  # NaN written as an empty field


def test_frames_pandas_must_quote_go_to_pandas(tmp_path):
    frame = pd.DataFrame({"a,b": [1.0], "label": ["x, y"]})
    ours, theirs = _both(frame, tmp_path)
    assert ours == theirs


def test_an_empty_frame_matches_pandas(tmp_path):
    ours, theirs = _both(pd.DataFrame({"t": np.array([], dtype=float), "k": np.array([], dtype=np.uint32)}), tmp_path)
    assert ours == theirs


@settings(max_examples=50, deadline=None)
@given(st.lists(st.floats(allow_nan=True, allow_infinity=True), min_size=1, max_size=20),
       st.sampled_from(["%.9g", "%.17g", "%.6g"]))
def test_any_float_column_matches_pandas(tmp_path_factory, values, float_format):
    tmp = tmp_path_factory.mktemp("csv")
    ours, theirs = _both(pd.DataFrame({"v": values, "w": values[::-1]}), tmp, float_format)
    assert ours == theirs


@pytest.mark.parametrize("name", ["sensors", "truth"])
def test_a_simulated_drive_matches_pandas(tmp_path, name):
    from tyrefric import sim

    result = sim.simulate("steady_low_mu", duration_s=0.5, frames=False)
    ours, theirs = _both(getattr(result, name), tmp_path)
    assert ours == theirs
