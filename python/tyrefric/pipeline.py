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

The log format follows the file name (:func:`log_format`): candump text (``.log``, any
other name, ``.gz``) through the C++ reader; ``.asc``, ``.blf``, ``.trc`` and ``.mf4``
through python-can's readers (MF4 needs asammdf) with their numbered channels mapped onto
the configured buses (:func:`default_channels`). :func:`iter_estimates` is the streaming
form for a live python-can bus or an endless iterator of messages.
"""

from __future__ import annotations

import os
import pathlib
from typing import TYPE_CHECKING, Any, Callable, Dict, Iterable, Iterator, List, Mapping, Optional, Tuple, Union

import numpy as np

from tyrefric import _core
from tyrefric.config import EstimatorConfig, load_config
from tyrefric.estimator import OUTPUT_COLUMNS

if TYPE_CHECKING:  # pandas is imported where a DataFrame is made: `import tyrefric` stays light
    import pandas as pd

PathLike = Union[str, "os.PathLike[str]"]
ConfigLike = Union[EstimatorConfig, PathLike, None]

__all__ = ["UnusableLogError", "default_channels", "iter_estimates", "log_format", "replay", "replay_messages",
           "replay_stream"]

# python-can readers by suffix; the channel numbering each format's reader returns.
PYTHON_CAN_FORMATS = {".asc": 0, ".blf": 0, ".mf4": 0, ".trc": 1}  # first channel's number


class UnusableLogError(ValueError):
    """A log gave no frame on any configured bus (empty, not a CAN log, wrong interfaces)."""


def _config(config: ConfigLike) -> EstimatorConfig:
    cfg = config if isinstance(config, EstimatorConfig) else load_config(config)
    if not cfg.has_can:
        raise ValueError(f"configuration {cfg.source}: no [can] section (which bus, message and signal feeds "
                         "each input); see the bundled golf_mk5_variant.toml")
    return cfg


def _frame(out: Mapping[str, Any], first_frame_ns: Optional[int] = None) -> pd.DataFrame:
    import pandas as pd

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


def log_format(path: PathLike) -> str:
    """``"candump"`` or the python-can suffix (``".asc"``, ``".blf"``, ``".trc"``, ``".mf4"``)
    a log is read as, from its name (a trailing ``.gz`` is looked through)."""
    suffixes = [s.lower() for s in pathlib.Path(path).suffixes]
    if suffixes and suffixes[-1] == ".gz":
        suffixes = suffixes[:-1]
    if suffixes and suffixes[-1] in PYTHON_CAN_FORMATS:
        return suffixes[-1]
    return "candump"


def default_channels(config: ConfigLike, first_channel: int = 0) -> Dict[str, str]:
    """python-can channel -> configured bus name, for logs whose channels are numbers.

    python-can's writers number a channel by the digits at the end of its name (``can2`` ->
    2, its ``channel2int``); the inverse is taken from each bus's ``interface``. Where the
    interfaces carry no (or no distinct) numbers, channel k is the k-th configured bus.
    ``first_channel`` is the number of the first channel in the format (TRC counts from 1).
    """
    import re

    cfg = _config(config)
    buses: List[Tuple[str, str]] = [tuple(b) for b in _core.pipeline.can_buses(cfg)]  # type: ignore[misc]
    numbers = []
    for _, interface in buses:
        match = re.match(r".*?(\d+)$", interface or "")
        numbers.append(int(match.group(1)) if match else None)
    if None in numbers or len(set(numbers)) != len(numbers):
        numbers = list(range(len(buses)))
    return {str(n + first_channel): name for (name, _), n in zip(buses, numbers)}


def _check_usable(stats: Mapping[str, Any], cfg: EstimatorConfig, what: str) -> None:
    """A log with no frame on any configured bus gives no estimate worth having: say so,
    with the interfaces it holds and the buses the configuration expects."""
    per_bus = stats.get("frames_per_bus", {})
    if sum(int(n) for n in per_bus.values()) > 0:
        return
    configured = ", ".join(f"{name} ({interface})" if interface else name
                           for name, interface in _core.pipeline.can_buses(cfg))
    frames = int(stats.get("frames", 0))
    found = list(stats.get("interfaces_seen", []))
    if frames == 0 and not found:
        lines = int(stats.get("lines", 0))
        bad = int(stats.get("bad_lines", 0))
        problem = "the log is empty" if lines == 0 and bad == 0 else \
            f"no CAN frame could be read ({bad} bad lines: not a CAN log of this format?)"
    else:
        problem = (f"no frame is on a configured bus ({frames} frames on "
                   f"{', '.join(found) if found else 'unnamed channels'})")
    raise UnusableLogError(f"{what}: {problem}; configured buses: {configured}")


def _candump_paths(log: Union[PathLike, Mapping[str, PathLike]]) -> Tuple[List[str], List[str]]:
    from tyrefric import _files

    if isinstance(log, Mapping):
        if not log:
            raise ValueError("replay: the mapping of bus name -> log path is empty")
        items = [(str(bus), p) for bus, p in log.items()]
    else:
        items = [("", log)]
    paths, buses = [], []
    for bus, p in items:
        path = _files.input_file(p, f"CAN log for bus '{bus}'" if bus else "CAN log")
        if log_format(path) != "candump":
            raise ValueError(f"CAN log '{path}': one file per bus is read as candump text only; "
                             f"convert {path.suffix} logs or pass the one file with every bus")
        paths.append(str(path))
        buses.append(bus)
    return paths, buses


def read_messages(path: PathLike) -> Iterator[Any]:
    """python-can messages of an ASC/BLF/TRC/MF4 file (ASC with absolute time stamps)."""
    import can  # python-can

    from tyrefric import _files

    p = _files.input_file(path, "CAN log")
    fmt = log_format(p)
    kwargs = {"relative_timestamp": False} if fmt == ".asc" else {}
    if fmt == ".mf4":
        try:
            import asammdf  # noqa: F401
        except ImportError:
            raise ValueError(f"CAN log '{p}': reading MF4 needs asammdf (pip install asammdf)") from None
    try:
        with can.LogReader(os.fspath(p), **kwargs) as reader:
            yield from reader
    except (ValueError, KeyError, IndexError, OSError, EOFError, UnicodeDecodeError, AttributeError) as err:
        # python-can's readers raise whatever the parser met; one line naming the file.
        reason = str(err) or type(err).__name__
        raise ValueError(f"CAN log '{p}': not a readable {fmt[1:].upper()} file: {reason}") from None


def replay(log: Union[PathLike, Mapping[str, PathLike], Iterable[Any]], config: ConfigLike = None,
           channels: Optional[Mapping[str, str]] = None) -> pd.DataFrame:
    """Run the estimator over a CAN log, as ``tyrefric-ecu --replay`` does.

    ``log`` is one of

    * a log path. candump text (plain or ``.gz``) holds every bus; each line's interface
      name is matched against the configured bus names and ``interface`` values
      (``[can.buses.<name>]``), other interfaces are counted and ignored. ``.asc``,
      ``.blf``, ``.trc`` and ``.mf4`` are read by python-can and their numbered channels
      mapped by :func:`default_channels` unless ``channels`` is given;
    * a mapping ``{bus name: path}`` when the buses were logged into separate candump
      files; every frame of a file belongs to its bus whatever the interface is called
      there. The files are merged by time stamp;
    * an iterable of python-can ``Message`` objects, see :func:`replay_messages`.

    ``config`` is what :func:`tyrefric.load_config` returns, or a path (None = bundled car).
    Returns a DataFrame with the columns of ``Estimator.run`` plus ``stale_signals``.
    Raises :class:`UnusableLogError` when no frame of the log is on a configured bus.
    """
    cfg = _config(config)
    if isinstance(log, (str, os.PathLike)):
        fmt = log_format(log)
        if fmt != "candump":
            chosen = dict(default_channels(cfg, PYTHON_CAN_FORMATS[fmt]))
            chosen.update(channels or {})
            return replay_messages(read_messages(log), cfg, chosen, source=f"CAN log '{os.fspath(log)}'")
    if isinstance(log, (str, os.PathLike, Mapping)):
        paths, buses = _candump_paths(log)
        df = _frame(_core.pipeline.replay_logs(cfg, paths, buses))
        _check_usable(df.attrs["stats"], cfg, "CAN log " + ", ".join(f"'{p}'" for p in paths))
        return df
    return replay_messages(log, cfg, channels)


def _bus_lookup(cfg: EstimatorConfig, channels: Optional[Mapping[str, str]]) -> Callable[[Any], int]:
    """channel -> configured bus index (-1: none), by bus name or interface after ``channels``."""
    buses = list(_core.pipeline.can_buses(cfg))
    index: Dict[str, int] = {}
    for k, (name, interface) in enumerate(buses):
        index.setdefault(name, k)
        if interface:
            index.setdefault(interface, k)
    mapping = {str(k): str(v) for k, v in (channels or {}).items()}
    cache: Dict[Any, int] = {}

    def lookup(channel: Any) -> int:
        try:
            return cache[channel]
        except KeyError:
            text = "" if channel is None else str(channel)
            bus = index.get(mapping.get(text, text), -1)
            cache[channel] = bus
            return bus

    return lookup


def replay_messages(messages: Iterable[Any], config: ConfigLike = None,
                    channels: Optional[Mapping[str, str]] = None, source: str = "CAN messages") -> pd.DataFrame:
    """python-can ``Message`` objects (a finite iterable) through the same C++ path as :func:`replay`.

    A message's ``channel`` names its bus (a configured bus name or interface);
    ``channels`` maps other channel names (e.g. ``{"0": "vehicle"}`` for a BLF file, or
    ``{"": "vehicle"}`` for messages without a channel) onto configured bus names.
    Time stamps are rounded to whole microseconds (python-can gives float seconds). Error
    frames (``is_error_frame``) reach the supervisor's bus-state model, never the decoder.
    For a live bus or an endless iterator use :func:`iter_estimates`.
    """
    from tyrefric.can import frames_from_messages

    cfg = _config(config)
    frames = frames_from_messages(messages)
    lookup = _bus_lookup(cfg, channels)
    bus_names = [str(n) for n in frames["bus_names"]]  # type: ignore[union-attr]
    buses = list(_core.pipeline.can_buses(cfg))
    names = [buses[lookup(n)][0] if lookup(n) >= 0 else n for n in bus_names]
    t_ns = np.asarray(frames["t_ns"])
    df = _frame(_core.pipeline.run_frames(
        cfg, frames["t_ns"], frames["bus"], names, frames["id"], frames["extended"], frames["kind"],
        frames["fd"], np.ascontiguousarray(frames["data"]), frames["length"]),
        first_frame_ns=int(t_ns.min()) if t_ns.size else None)
    stats = df.attrs["stats"]
    stats["interfaces_seen"] = bus_names
    stats["lines"] = len(frames["t_ns"])
    _check_usable(stats, cfg, source)
    return df


_ROW_COLUMNS = tuple(OUTPUT_COLUMNS) + ("stale_signals",)


def _message_kind(msg: Any) -> int:
    return 2 if msg.is_error_frame else 1 if msg.is_remote_frame else 0


def iter_estimates(messages: Iterable[Any], config: ConfigLike = None,
                   channels: Optional[Mapping[str, str]] = None) -> Iterator[Dict[str, float]]:
    """Estimates as they become due, from python-can messages that may never end.

    ``messages`` is any iterable of ``Message`` objects: a live ``can.Bus`` (iterating a
    bus blocks in ``recv``), a generator, a log reader. Each frame is pushed into the C++
    pipeline as it arrives; the estimator ticks whose time a frame's stamp has passed are
    yielded at once as a dict ``{column: value}`` (the columns of :func:`replay` plus
    ``stale_signals``). At the end of a finite input the remaining ticks up to its last
    stamp are yielded. Channels map as in :func:`replay_messages`. Frames of channels no
    configured bus matches are counted (``unknown_bus_frames``) and skipped.
    """
    cfg = _config(config)
    stream = _core.pipeline.FrameStream(cfg)
    lookup = _bus_lookup(cfg, channels)
    for msg in messages:
        if msg is None:  # Bus.recv timeout
            continue
        rows = stream.push(int(round(msg.timestamp * 1e6)) * 1000, lookup(msg.channel), int(msg.arbitration_id),
                           bool(msg.is_extended_id), _message_kind(msg), bool(msg.is_fd), bytes(msg.data or b""))
        for row in rows:
            yield dict(zip(_ROW_COLUMNS, row))
    for row in stream.finish():
        yield dict(zip(_ROW_COLUMNS, row))


def replay_stream(messages: Iterable[Any], on_estimate: Callable[[Dict[str, float]], Any], config: ConfigLike = None,
                  channels: Optional[Mapping[str, str]] = None) -> int:
    """Callback form of :func:`iter_estimates`: ``on_estimate(row)`` per estimate; returns
    the number of estimates. An endless source runs until the callback raises (the
    exception propagates) or the iterable ends."""
    n = 0
    for row in iter_estimates(messages, config, channels):
        on_estimate(row)
        n += 1
    return n
