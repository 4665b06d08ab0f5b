"""CAN logs through the estimator: ``tyrefric.replay(log, config)``.

Reading, DBC decoding, signal supervision (timeouts, counters, checksums, CANopen tie-rod
channel), sampling at the configured rate (``[can.estimator] rate_hz``) and estimation all
run in C++ - the same code as the ``tyrefric-ecu`` program - so the result equals what the
ECU would have produced on that log. The DataFrame has the columns of
``Estimator.run`` (``OUTPUT_COLUMNS``), one row per estimator step, plus ``stale_signals``
(the supervisor's stale mask that was fed to the estimator) and ``t_absolute``;
``df.attrs["stats"]`` holds the counters (frames per bus, decode errors, drops, stale
periods, bus-state changes, ``first_frame_ns``).

Time base: ``t`` is the time since the log's first frame [s] (so a simulated drive's
results share the axis of its ``truth.csv``, whose t = 0 is the first frame); the
absolute time stamp of each estimate (the log's clock, e.g. Unix time) is ``t_absolute``.
"""

from __future__ import annotations

import os
import pathlib
from typing import Any, Iterable, Mapping, Optional, Union

import numpy as np
import pandas as pd

from tyrefric import _core
from tyrefric.config import EstimatorConfig, load_config
from tyrefric.estimator import OUTPUT_COLUMNS

PathLike = Union[str, "os.PathLike[str]"]
ConfigLike = Union[EstimatorConfig, PathLike, None]

__all__ = ["replay", "replay_messages"]


def _config(config: ConfigLike) -> EstimatorConfig:
    cfg = config if isinstance(config, EstimatorConfig) else load_config(config)
    if not cfg.has_can:
        raise ValueError(f"configuration {cfg.source}: no [can] section (which bus, message and signal feeds "
                         "each input); see the bundled golf_mk5_variant.toml")
    return cfg


def _frame(out: Mapping[str, Any], first_frame_ns: Optional[int] = None) -> pd.DataFrame:
    df = pd.DataFrame({name: out[name] for name in OUTPUT_COLUMNS})
    df["stale_signals"] = out["stale_signals"]
    stats = dict(out["stats"])
    if first_frame_ns is not None:
        stats["first_frame_ns"] = int(first_frame_ns)
    first = stats.get("first_frame_ns")
    absolute = df["t"].to_numpy(dtype=float)
    # Relative time from the integer origin: exact to the nanosecond, not 1.6e9 - 1.6e9 in doubles.
    origin_s = (int(first) // 1_000_000_000, (int(first) % 1_000_000_000) * 1e-9) if first is not None else (0, 0.0)
    df["t"] = (absolute - origin_s[0]) - origin_s[1]
    df["t_absolute"] = absolute
    df.attrs["stats"] = stats
    return df


def replay(log: Union[PathLike, Mapping[str, PathLike], Iterable[Any]], config: ConfigLike = None) -> pd.DataFrame:
    """Run the estimator over a CAN log, as ``tyrefric-ecu --replay`` does.

    ``log`` is one of

    * a candump log path (plain or ``.gz``) holding every bus; each line's interface name
      is matched against the configured bus names and ``interface`` values
      (``[can.buses.<name>]``), other interfaces are counted and ignored;
    * a mapping ``{bus name: path}`` when the buses were logged into separate files; every
      frame of a file belongs to its bus whatever the interface is called there. The files
      are merged by time stamp;
    * an iterable of python-can ``Message`` objects (any log python-can reads: ASC, BLF,
      TRC, MF4, ...), see :func:`replay_messages`.

    ``config`` is what :func:`tyrefric.load_config` returns, or a path (None = bundled car).
    Returns a DataFrame with the columns of ``Estimator.run`` plus ``stale_signals``.
    """
    cfg = _config(config)
    if isinstance(log, (str, os.PathLike)):
        path = pathlib.Path(log)
        if not path.is_file():
            raise FileNotFoundError(f"CAN log not found: {path}")
        return _frame(_core.pipeline.replay_logs(cfg, [str(path)], [""]))
    if isinstance(log, Mapping):
        paths, buses = [], []
        for bus, p in log.items():
            path = pathlib.Path(p)
            if not path.is_file():
                raise FileNotFoundError(f"CAN log for bus '{bus}' not found: {path}")
            paths.append(str(path))
            buses.append(str(bus))
        if not paths:
            raise ValueError("replay: the mapping of bus name -> log path is empty")
        return _frame(_core.pipeline.replay_logs(cfg, paths, buses))
    return replay_messages(log, cfg)


def replay_messages(messages: Iterable[Any], config: ConfigLike = None,
                    channels: Optional[Mapping[str, str]] = None) -> pd.DataFrame:
    """python-can ``Message`` objects through the same C++ path as :func:`replay`.

    A message's ``channel`` names its bus (a configured bus name or interface);
    ``channels`` maps other channel names (e.g. ``{"0": "vehicle"}`` for a BLF file, or
    ``{"": "vehicle"}`` for messages without a channel) onto configured bus names.
    Time stamps are rounded to whole microseconds (python-can gives float seconds).
    """
    from tyrefric.can import frames_from_messages

    cfg = _config(config)
    frames = frames_from_messages(messages)
    names = [str(n) for n in frames["bus_names"]]  # type: ignore[union-attr]
    if channels:
        names = [channels.get(n, n) for n in names]
    t_ns = np.asarray(frames["t_ns"])
    return _frame(_core.pipeline.run_frames(
        cfg, frames["t_ns"], frames["bus"], names, frames["id"], frames["extended"], frames["kind"],
        frames["fd"], np.ascontiguousarray(frames["data"]), frames["length"]),
        first_frame_ns=int(t_ns.min()) if t_ns.size else None)
