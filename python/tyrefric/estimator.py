"""The friction estimator (docs/method.md 2-6) on a configured car.

``Estimator(config).step(sample_dict) -> dict`` for one sample, ``.run(DataFrame) ->
DataFrame`` over a whole record (the loop runs in C++ over NumPy columns), ``.reset()``.
Input names are docs/method.md section 1's; outputs are ``OUTPUT_COLUMNS``. Flags are decoded by
``decode_flags``.
"""

from __future__ import annotations

import enum
import os
from typing import Dict, List, Optional, Sequence, Union

import numpy as np

from tyrefric import _core
from tyrefric._arrays import broadcast_named, reshape_all
from tyrefric.config import EstimatorConfig, load_config

_est = _core.estimator

# The data contract comes from the C++ schema (cpp/include/tyrefric/estimator/schema.hpp):
# ``INPUTS``/``OUTPUTS``/``FLAG_TABLE`` give every name with its unit and meaning.
INPUTS = tuple(dict(d) for d in _est.INPUTS)
OUTPUTS = tuple(dict(d) for d in _est.OUTPUTS)
FLAG_TABLE = tuple(dict(d) for d in _est.FLAG_TABLE)
INPUT_COLUMNS = tuple(d["name"] for d in INPUTS if d["required"])
OPTIONAL_INPUT_COLUMNS = tuple(d["name"] for d in INPUTS if not d["required"]) + ("stale_signals",)
OUTPUT_COLUMNS = tuple(d["name"] for d in OUTPUTS)
SIGNALS = tuple(_est.SIGNALS)  # bit i of ``stale_signals`` marks SIGNALS[i] stale

Flag = enum.IntFlag("Flag", {d["name"]: int(d["bit"]) for d in FLAG_TABLE})
Flag.__doc__ = "Validity bits of C++ tyrefric::estimator::Flag (same numbers)."
BLOCKING_FLAGS = Flag(int(_est.BLOCKING_FLAGS))
# Faults (plausibility monitors, docs/monitors.md): while one is set the estimate is "unknown".
FAULT_FLAGS = Flag(int(_est.FAULT_FLAGS))


def is_valid(mask) -> "np.ndarray | bool":
    """True where the fused friction potential may be used: ``estimate_invalid`` not set."""
    invalid = int(Flag.estimate_invalid)
    if np.isscalar(mask):
        return (int(mask) & invalid) == 0
    return (np.asarray(mask, dtype=np.uint32) & np.uint32(invalid)) == 0


def decode_flags(mask: int) -> List[str]:
    """Names of the set bits of a flags value, in bit order."""
    return list(_est.flag_names(int(mask)))


def stale_mask(*signals: str) -> int:
    """The ``stale_signals`` bitmask marking the named input signals stale."""
    mask = 0
    for s in signals:
        if s not in SIGNALS:
            raise ValueError(f"unknown signal {s!r}; expected one of {', '.join(SIGNALS)}")
        mask |= 1 << SIGNALS.index(s)
    return mask


def wheel_inversion(config, fy, mz, fz, half_length) -> Dict[str, np.ndarray]:
    """One wheel's inversion exactly as the estimator's step runs it (docs/method.md 6): for Fy [N],
    the tyre's Mz [N m], Fz [N] and the half contact length a [m] (broadcast), the arrays
    ``adhesion_fraction``, ``trail``, ``mu_potential_mz``/``_fy``, ``mu_potential`` with its
    ``_std`` and ``_model_std``, ``mu_used`` with its ``_std``, the sample's ``fy_std``/``mz_std``
    (sensor noise and model error) and their ``_model_std`` parts, ``flags``, ``observable`` and
    ``upper_bounded``. In the left tyre's convention: for the right wheel pass -Fy and -Mz, as the
    estimator does (a calibrated table describes the left tyre). ``config``: as for Estimator."""
    cfg = config if isinstance(config, EstimatorConfig) else load_config(config)
    shape, x = broadcast_named(fy=fy, mz=mz, fz=fz, half_length=half_length)
    return reshape_all(_est.wheel_inversion_batch(cfg, x["fy"], x["mz"], x["fz"], x["half_length"]), shape)


class Estimator:
    """Per-wheel friction potential from the physical signals; state persists between calls.

    ``config`` is what :func:`tyrefric.load_config` returns, a path to a configuration file,
    or None (the bundled car). One estimator's state is sequential: ``step``/``run`` called
    from several threads on the same object run one after the other (a lock in C++), never
    interleaved. ``copy.copy`` and ``copy.deepcopy`` give an independent estimator that
    continues from the same state.
    """

    def __init__(self, config: Union[EstimatorConfig, str, "os.PathLike[str]", None] = None):
        self.config = config if isinstance(config, EstimatorConfig) else load_config(config)
        self._core = _est.FrictionEstimator(self.config)

    def __repr__(self) -> str:
        return f"Estimator({self.config!r})"

    def __copy__(self) -> "Estimator":
        other = object.__new__(Estimator)
        other.config = self.config
        other._core = self._core.copy()
        return other

    def __deepcopy__(self, memo) -> "Estimator":
        return self.__copy__()

    def reset(self) -> None:
        """Back to the initial state (fusion, filters, learner)."""
        self._core.reset()

    def step(self, sample: Dict[str, float]) -> Dict[str, float]:
        """One sample (keys: INPUT_COLUMNS, optional OPTIONAL_INPUT_COLUMNS and ``age_s``)."""
        sample = dict(sample)
        if "stale_signals" in sample:  # a whole number of any type (a DataFrame row gives floats)
            value = sample["stale_signals"]
            try:
                mask = int(value)
            except (TypeError, ValueError, OverflowError):
                mask = None
            if mask is None or mask != value or not 0 <= mask < 1 << 32:
                raise TypeError(f"input 'stale_signals': expected an integer bit mask, got {value!r}")
            sample["stale_signals"] = mask
        return self._core.step(sample)

    def run(self, samples, columns: Optional[Sequence[str]] = None):
        """Step through a DataFrame of samples (continuing from the current state).

        ``columns``: the output columns to fill (names from ``OUTPUT_COLUMNS``; default all). They
        come back in ``OUTPUT_COLUMNS`` order, as ``pandas.read_csv``'s ``usecols`` does; the
        estimator steps the same whatever is asked, so the values are the same as with all columns.
        """
        import pandas as pd

        if isinstance(columns, (str, bytes)):
            raise TypeError(f"columns: expected a sequence of output column names, got the string {columns!r}")
        duplicated = sorted({str(c) for c in samples.columns[samples.columns.duplicated()]})
        if duplicated:
            raise ValueError(f"duplicate input column(s): {', '.join(repr(c) for c in duplicated)}")
        missing = [c for c in INPUT_COLUMNS if c not in samples.columns]
        if missing:
            raise KeyError(f"missing input column(s): {', '.join(repr(m) for m in missing)}")
        inputs = {}
        for c in INPUT_COLUMNS + OPTIONAL_INPUT_COLUMNS:
            if c not in samples.columns:
                continue
            dtype = np.uint32 if c == "stale_signals" else np.float64
            try:
                inputs[c] = np.ascontiguousarray(samples[c].to_numpy(dtype=dtype))
            except (TypeError, ValueError) as e:
                raise TypeError(f"input column {c!r}: expected numbers ({e})") from None
        real_names, reals, flag_names, flags = self._core.run(inputs, None if columns is None else list(columns))
        # Two blocks, one contiguous row per column: the frame's columns are views of them (no copy).
        frame = pd.DataFrame(reals.T, columns=real_names, index=samples.index, copy=False)
        if flag_names:
            frame = pd.concat([frame, pd.DataFrame(flags.T, columns=flag_names, index=samples.index, copy=False)],
                              axis=1)
        return frame
