"""CAN: DBC databases, decoding frames to physical signals, candump logs (tyrefric::can).

Reading and decoding run in C++ (``tyrefric._core.can``); this module turns the arrays
into pandas DataFrames and adapts python-can ``Message`` iterators, so any log python-can
reads (ASC, BLF, TRC, MF4, ...) goes through the same C++ decoder.

Values are in the DBC's units (physical = raw*factor + offset); the conversion to the
estimator's SI inputs is the signal supervisor's job (``[can]`` in the config).
Time stamps stay integer nanoseconds (``t_ns``) all the way.
"""

from __future__ import annotations

import os
import pathlib
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Dict, Iterable, List, Mapping, Optional, Tuple, Union

import numpy as np

from tyrefric import _core

if TYPE_CHECKING:  # pandas is imported where a DataFrame is made: `import tyrefric` stays light
    import pandas as pd

_can = _core.can

DecodeStatus = _can.DecodeStatus
CandumpParseError = _can.CandumpParseError

DBC_DIR = pathlib.Path(__file__).resolve().parent / "data" / "dbc"
BUNDLED_DBCS = ("vehicle_esc", "correvit_s350", "bk5150_canopen", "arm_angle_adc", "estimator_output")

PathLike = Union[str, "os.PathLike[str]"]


def bundled_dbc(name: str) -> pathlib.Path:
    """Path of a DBC shipped with tyrefric (``name`` with or without ``.dbc``)."""
    stem = name[:-4] if name.endswith(".dbc") else name
    if stem not in BUNDLED_DBCS:
        raise ValueError(f"bundled DBC: expected one of {', '.join(BUNDLED_DBCS)}, got {name!r}")
    return DBC_DIR / f"{stem}.dbc"


@dataclass
class Dbc:
    """A parsed DBC plus its C++ decoder and the DataFrame column name of every signal."""

    database: Any
    decoder: Any = field(init=False)
    messages: List[Dict[str, Any]] = field(init=False)
    columns: List[List[str]] = field(init=False)  # columns[message][signal]

    def __post_init__(self) -> None:
        self.decoder = _can.Decoder(self.database)
        self.messages = self.database.messages()
        counts: Dict[str, int] = {}
        for m in self.messages:
            for s in m["signals"]:
                counts[s["name"]] = counts.get(s["name"], 0) + 1
        # Bare signal names when unique in the database, else "Message.Signal".
        self.columns = [
            [s["name"] if counts[s["name"]] == 1 else f"{m['name']}.{s['name']}" for s in m["signals"]]
            for m in self.messages
        ]

    @classmethod
    def load(cls, path: PathLike, strict: bool = True) -> "Dbc":
        """Load a DBC file (UTF-8 or cp1252). ``strict`` as cantools' ``strict``: when False,
        signals that overrun their message or overlap are kept and syntax slips repaired,
        each listed in :attr:`report`. A directory is a ``ValueError``."""
        return cls(_can.Database.load(os.fspath(path), strict))

    @classmethod
    def parse(cls, text: Union[str, bytes], source_name: str = "<dbc>", strict: bool = True) -> "Dbc":
        return cls(_can.Database.parse(text, source_name, strict))

    @property
    def report(self) -> List[Tuple[int, str, str]]:
        """``(line, kind, text)`` for everything read but not kept as written (kinds:
        ``skipped``, ``dropped``, ``lenient``, ``changed``)."""
        return list(self.database.report)


DbcLike = Union[Dbc, PathLike]


def load_dbc(dbc: DbcLike, strict: bool = True) -> Dbc:
    """A :class:`Dbc` from a path, a bundled name (``"vehicle_esc"``) or an existing Dbc."""
    if isinstance(dbc, Dbc):
        return dbc
    text = os.fspath(dbc)
    if not os.path.exists(text) and text.replace(".dbc", "") in BUNDLED_DBCS:
        return Dbc.load(bundled_dbc(text), strict)
    return Dbc.load(text, strict)


def expected_checksum(kind: str, payload: bytes, checksum_byte: int, counter: int = 0, data_id: int = 0,
                      data_id_mode: str = "both", data_id_list: Optional[List[int]] = None) -> int:
    """The checksum byte a sender writes (the C++ implementation the supervisor checks with).

    ``kind``: ``xor8`` (VW PQ), ``crc8_sae_j1850``, ``autosar_e2e_p1`` (``data_id``,
    ``data_id_mode``) or ``autosar_e2e_p2`` (``data_id_list``: 16 Data IDs, one per counter
    value, as VW MQB). See cpp/include/tyrefric/can/checksum.hpp."""
    return int(_can.expected_checksum(kind, bytes(payload), checksum_byte, counter, data_id, data_id_mode,
                                      list(data_id_list or [])))


def _frame_table(result: Mapping[str, Any], dbc: Dbc, t_ns: np.ndarray, bus: np.ndarray,
                 bus_names: List[str]) -> pd.DataFrame:
    import pandas as pd

    message = np.asarray(result["message"])
    values = np.asarray(result["values"])
    keep = message >= 0
    n = int(keep.sum())
    msg = message[keep]
    vals = values[keep]
    data: Dict[str, Any] = {
        "t_ns": np.asarray(t_ns)[keep].astype(np.int64),
        "bus": pd.Categorical.from_codes(np.asarray(bus)[keep].astype(np.int16), categories=bus_names)
        if bus_names else np.asarray(bus)[keep],
        "message": pd.Categorical.from_codes(msg.astype(np.int16), categories=[m["name"] for m in dbc.messages]),
        "status": np.asarray(result["status"])[keep],
    }
    for index, names in enumerate(dbc.columns):
        rows = msg == index
        for j, name in enumerate(names):
            column = np.full(n, np.nan)
            column[rows] = vals[rows, j]
            data[name] = column
    return pd.DataFrame(data)


def read_candump(path: PathLike, dbc: Union[DbcLike, Mapping[str, DbcLike]], strict: bool = False) -> pd.DataFrame:
    """Decoded signals of a candump log (plain or gzip), one row per known frame.

    ``dbc`` is one DBC for every interface, or a mapping ``{interface: dbc}`` (frames of
    other interfaces are dropped). Columns: ``t_ns`` (int64 ns), ``bus`` (interface name),
    ``message``, ``status`` (:class:`DecodeStatus` code), then one float column per signal
    (NaN where a multiplexed signal is absent). ``df.attrs["stats"]`` holds the reader's
    counters, bad lines with their numbers, and unknown-id / short-frame counts.
    """
    import pandas as pd

    path = os.fspath(path)
    if isinstance(dbc, Mapping):
        frames = _can.read_candump_frames(path, strict)
        stats = dict(frames["stats"])
        interfaces = list(stats["interfaces"])
        parts = []
        for interface, one in dbc.items():
            if interface not in interfaces:
                continue
            bus_index = interfaces.index(interface)
            rows = (frames["bus"] == bus_index) & (frames["kind"] == 0)
            sub = {k: np.asarray(frames[k])[rows] for k in ("t_ns", "bus", "id", "extended", "length", "data")}
            table = decode(sub, one, bus_names=interfaces)
            parts.append(table)
        out = pd.concat(parts, ignore_index=True) if parts else pd.DataFrame({"t_ns": np.zeros(0, np.int64)})
        out = out.sort_values("t_ns", kind="stable", ignore_index=True)
        out.attrs["stats"] = stats
        return out
    one = load_dbc(dbc)
    # C++ writes the DataFrame's columns (one per signal, NaN in other messages' rows); they
    # go into the DataFrame as they are, without a copy.
    result = _can.read_candump_decoded(path, one.decoder, strict, True)
    stats = dict(result["stats"])
    bus_names = list(stats["interfaces"])
    bus = np.asarray(result["bus"])
    data: Dict[str, Any] = {
        "t_ns": result["t_ns"],
        "bus": pd.Categorical.from_codes(bus.astype(np.int16), categories=bus_names) if bus_names else bus,
        "message": pd.Categorical.from_codes(np.asarray(result["message"]).astype(np.int16),
                                             categories=[m["name"] for m in one.messages]),
        "status": result["status"],
    }
    data.update(zip((name for names in one.columns for name in names), result["columns"]))
    table = pd.DataFrame(data, copy=False)
    table.attrs["stats"] = stats
    return table


def frames_from_messages(messages: Iterable[Any]) -> Dict[str, np.ndarray]:
    """Frame arrays from python-can ``Message`` objects (any python-can log reader).

    python-can stamps are float seconds; they are rounded to whole microseconds here (the
    resolution of every log format it reads) and kept as int64 ns from then on.
    Remote and error frames are kept with ``kind`` 1 / 2 so the decoder skips them.
    """
    t, ids, ext, lengths, kinds, fd, channels = [], [], [], [], [], [], []
    data_rows = []
    for msg in messages:
        t.append(int(round(msg.timestamp * 1e6)) * 1000)
        ids.append(msg.arbitration_id)
        ext.append(bool(msg.is_extended_id))
        payload = bytes(msg.data)[:64]
        lengths.append(msg.dlc if msg.is_remote_frame else len(payload))
        kinds.append(2 if msg.is_error_frame else 1 if msg.is_remote_frame else 0)
        fd.append(bool(msg.is_fd))
        channels.append("" if msg.channel is None else str(msg.channel))
        data_rows.append(payload.ljust(64, b"\0"))
    names = sorted(set(channels))
    n = len(t)
    return {
        "t_ns": np.asarray(t, dtype=np.int64),
        "id": np.asarray(ids, dtype=np.uint32),
        "extended": np.asarray(ext, dtype=np.uint8),
        "length": np.asarray(lengths, dtype=np.uint8),
        "kind": np.asarray(kinds, dtype=np.uint8),
        "fd": np.asarray(fd, dtype=np.uint8),
        "bus": np.asarray([names.index(c) for c in channels], dtype=np.uint8),
        "bus_names": names,  # type: ignore[dict-item]
        "data": np.frombuffer(b"".join(data_rows), dtype=np.uint8).reshape(n, 64),
    }


def decode(frames: Union[Mapping[str, Any], pd.DataFrame, Iterable[Any]], dbc: DbcLike,
           bus_names: Optional[List[str]] = None) -> pd.DataFrame:
    """Decode frames with the C++ decoder; same columns as :func:`read_candump`.

    ``frames`` is a mapping/DataFrame of arrays (``id``, ``data`` as [n, <=64] uint8 or a
    sequence of bytes, optional ``extended``, ``length``, ``kind``, ``t_ns``, ``bus``) or an
    iterable of python-can ``Message`` objects.
    """
    import pandas as pd

    one = load_dbc(dbc)
    if not isinstance(frames, (Mapping, pd.DataFrame)):
        frames = frames_from_messages(frames)
        bus_names = bus_names or list(frames["bus_names"])  # type: ignore[arg-type]
    ids = np.ascontiguousarray(np.asarray(frames["id"]), dtype=np.uint32)
    n = ids.shape[0]
    raw = frames["data"]
    if isinstance(raw, np.ndarray) and raw.ndim == 2:
        data = np.ascontiguousarray(raw, dtype=np.uint8)
        lengths_default = np.full(n, data.shape[1], dtype=np.uint8)
    else:
        rows = [bytes(r) for r in raw]
        lengths_default = np.asarray([len(r) for r in rows], dtype=np.uint8)
        data = np.frombuffer(b"".join(r[:64].ljust(64, b"\0") for r in rows), dtype=np.uint8).reshape(n, 64)
    lengths = np.ascontiguousarray(np.asarray(frames["length"]) if "length" in frames else lengths_default, dtype=np.uint8)
    extended = np.ascontiguousarray(np.asarray(frames["extended"]) if "extended" in frames else np.zeros(n), dtype=np.uint8)
    result = dict(one.decoder.decode_arrays(ids, extended, data, lengths))
    if "kind" in frames:
        # Remote and error frames carry no signals.
        not_data = np.asarray(frames["kind"]) != 0
        result["message"] = np.where(not_data, -1, result["message"])
    t_ns = np.asarray(frames["t_ns"], dtype=np.int64) if "t_ns" in frames else np.zeros(n, dtype=np.int64)
    bus = np.asarray(frames["bus"]) if "bus" in frames else np.zeros(n, dtype=np.uint8)
    table = _frame_table(result, one, t_ns, bus, bus_names or [])
    table.attrs["stats"] = {
        "frames": n,
        "unknown_id": int((np.asarray(result["status"]) == int(DecodeStatus.unknown_id)).sum()),
        "too_short": int((np.asarray(result["status"]) == int(DecodeStatus.too_short)).sum()),
    }
    return table


def read_log(path: PathLike, dbc: DbcLike) -> pd.DataFrame:
    """Decode a CAN log through the C++ decoder, the reader chosen by the file name as
    :func:`tyrefric.replay` does: candump text (``.log``, ``.gz``, anything else) by the C++
    reader (:func:`read_candump`), ``.asc``/``.blf``/``.trc``/``.mf4`` by python-can. The
    ``bus`` column holds the interface name (candump) or python-can's channel."""
    from tyrefric.pipeline import log_format, read_messages

    if log_format(path) == "candump":
        from tyrefric import _files

        return read_candump(_files.input_file(path, "CAN log"), dbc)
    return decode(read_messages(path), dbc)


__all__ = [
    "BUNDLED_DBCS", "CandumpParseError", "DBC_DIR", "Dbc", "DecodeStatus", "bundled_dbc", "decode", "expected_checksum",
    "frames_from_messages", "load_dbc", "read_candump", "read_log",
]
