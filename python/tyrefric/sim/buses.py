"""The simulated buses: which DBC message carries which channel, frame timing, encoding, candump.

Four buses as in the thesis car (docs/method.md 1): the vehicle ESC bus, the optical sensor's
bus, the BK5150 CANopen bus of the tie-rod chain and the arm-angle ADC node. Message
layouts, ids and cycle times come from the bundled DBC files (``tyrefric/data/dbc``,
encoded with cantools); counters and checksums are filled as each DBC's comments specify,
so the C++ decoder sees frames it accepts. Each message samples its channels at
(arrival − bus latency); arrival times are int64 ns on whole microseconds.

The sensor-level DataFrame is built from the same quantised values the frames carry
(zero-order hold of the latest frame, what a real-time consumer sees).
"""

from __future__ import annotations

import math
import pathlib
from dataclasses import dataclass, field
from typing import Any, Callable, Dict, List, Mapping, Optional, Tuple

import numpy as np

from tyrefric.sim.sensors import NS_PER_S, NS_PER_US, Channel, FrameTransform

DBC_DIR = pathlib.Path(__file__).resolve().parents[1] / "data" / "dbc"
LOG_EPOCH_NS = 1_600_000_000 * NS_PER_S  # absolute time of t = 0 in the candump logs (arbitrary, fixed)

# SI -> the unit a DBC signal is written in.
_TO_UNIT: Dict[str, Callable[[np.ndarray], np.ndarray]] = {
    "deg": np.degrees, "deg/s": np.degrees, "km/h": lambda x: x * 3.6,
    "rpm": lambda x: x * (60.0 / (2.0 * math.pi)), "m/s^2": lambda x: x, "V": lambda x: x,
    "m/s": lambda x: x, "rad": lambda x: x, "rad/s": lambda x: x, "": lambda x: x,
}
_FROM_UNIT: Dict[str, Callable[[np.ndarray], np.ndarray]] = {
    "deg": np.radians, "deg/s": np.radians, "km/h": lambda x: x / 3.6,
    "rpm": lambda x: x * (2.0 * math.pi / 60.0), "m/s^2": lambda x: x, "V": lambda x: x,
    "m/s": lambda x: x, "rad": lambda x: x, "rad/s": lambda x: x, "": lambda x: x,
}


def checksum(kind: str, payload: bytes, byte: int) -> int:
    """The checksum byte ``byte`` of ``payload`` must carry: the supervisor's own C++ function
    (``tyrefric::can::compute_checksum``), so the writer and the checker cannot disagree."""
    from tyrefric import _core

    return int(_core.can.compute_checksum(kind, bytes(payload), int(byte)))


def message_checksums(can_signals: Mapping[str, Mapping[str, Any]]) -> Dict[str, Tuple[str, str]]:
    """message -> (checksum signal, checksum kind), from the validated ``[can.signals]``
    mapping (``PipelineConfig.can_signals()``): which message carries which checksum is
    declared once, in the estimator's configuration."""
    out: Dict[str, Tuple[str, str]] = {}
    for mapping in can_signals.values():
        if mapping["checksum"]:
            out[mapping["message"]] = (mapping["checksum"], mapping["checksum_kind"])
    return out


@dataclass
class MessagePlan:
    """One periodic DBC message: signal -> channel column (or a constant), counter, checksum."""

    message: str
    signals: Dict[str, str] = field(default_factory=dict)          # DBC signal -> channel column
    constants: Dict[str, float] = field(default_factory=dict)      # DBC signal -> fixed value
    counter: Optional[str] = None                                   # rolling counter signal
    checksum: Optional[Tuple[str, str]] = None                      # (checksum signal, kind), see message_checksums
    period_s: Optional[float] = None                                # default: the DBC cycle time
    offset_s: float = 0.0                                           # first frame after t = 0


@dataclass
class MessageStream:
    """Frames of one message: arrival times [ns], payloads, and per column the SI value carried."""

    can_id: int
    times_ns: np.ndarray
    payloads: List[bytes]
    values: Dict[str, np.ndarray]
    extended: bool = False

    def select(self, mask: np.ndarray) -> "MessageStream":
        idx = np.flatnonzero(mask)
        return MessageStream(self.can_id, self.times_ns[idx], [self.payloads[i] for i in idx],
                             {k: v[idx] for k, v in self.values.items()}, self.extended)


@dataclass
class BusPlan:
    name: str
    dbc_file: str
    interface: str
    latency_s: float
    messages: List[MessagePlan]
    frame_transforms: List[FrameTransform] = field(default_factory=list)
    one_shot: List[Tuple[float, str, Dict[str, float]]] = field(default_factory=list)  # (t, message, signals)


def _period_ns(period_s: float) -> int:
    return int(round(period_s * 1e6)) * NS_PER_US


def build_bus(plan: BusPlan, channels: Dict[str, Channel], truth_t: np.ndarray, truth: Dict[str, np.ndarray],
              duration_s: float, rng: np.random.Generator, encode: bool = True) -> List[MessageStream]:
    """Sample, quantise and encode every message of one bus (``encode=False``: the carried values
    only, no payloads; frame transforms then cannot run)."""
    if not encode and plan.frame_transforms:
        raise ValueError(f"bus {plan.name}: frame transforms need encoded frames (simulate(frames=True))")
    import cantools

    db = cantools.database.load_file(str(DBC_DIR / plan.dbc_file))
    latency_ns = int(round(plan.latency_s * 1e6)) * NS_PER_US
    streams: List[MessageStream] = []
    for t_s, name, sig in plan.one_shot:
        msg = db.get_message_by_name(name)
        data = {s.name: sig.get(s.name, 0) for s in msg.signals}
        t_ns = int(round(t_s * 1e6)) * NS_PER_US
        streams.append(MessageStream(msg.frame_id, np.array([t_ns], dtype=np.int64), [bytes(msg.encode(data))], {},
                                     msg.is_extended_frame))
    for mp in plan.messages:
        msg = db.get_message_by_name(mp.message)
        period_s = mp.period_s if mp.period_s is not None else (msg.cycle_time or 0) / 1000.0
        if period_s <= 0:
            raise ValueError(f"bus {plan.name}: message {mp.message} has no cycle time in {plan.dbc_file}")
        period = _period_ns(period_s)
        first = int(round(mp.offset_s * 1e6)) * NS_PER_US
        n = int((int(round(duration_s * 1e6)) * NS_PER_US - first) // period) + 1
        arrival = first + period * np.arange(n, dtype=np.int64)
        measured_s = (arrival - latency_ns) / NS_PER_S
        raw_columns: Dict[str, np.ndarray] = {}
        values: Dict[str, np.ndarray] = {}
        for sig_name, column in mp.signals.items():
            sig = msg.get_signal_by_name(sig_name)
            ch = channels[column]
            if ch.hold:
                source = truth[column][np.clip(np.searchsorted(truth_t, measured_s, side="right") - 1, 0, None)]
            else:
                source = np.interp(measured_s, truth_t, truth[column])
            transmitted = ch.measure(measured_s, source, rng)
            in_unit = _TO_UNIT[sig.unit or ""](transmitted)
            # The DBC's resolution and range: what the frame can carry.
            raw_int = np.round((in_unit - sig.offset) / sig.scale)
            lo = (sig.minimum - sig.offset) / sig.scale if sig.minimum is not None else -np.inf
            hi = (sig.maximum - sig.offset) / sig.scale if sig.maximum is not None else np.inf
            raw_int = np.clip(raw_int, math.ceil(lo - 1e-9), math.floor(hi + 1e-9))
            carried = raw_int * sig.scale + sig.offset
            raw_columns[sig_name] = carried
            values[column] = ch.from_raw(_FROM_UNIT[sig.unit or ""](carried))
        payloads = []
        names = [s.name for s in msg.signals]
        checksum_byte = -1
        if mp.checksum is not None:
            cs = msg.get_signal_by_name(mp.checksum[0])
            # A whole byte, as the supervisor requires (Intel: start bit 8k; Motorola: 8k + 7).
            aligned = cs.start % 8 == (0 if cs.byte_order == "little_endian" else 7)
            if cs.length != 8 or not aligned:
                raise ValueError(f"bus {plan.name}: {mp.message}.{cs.name}: expected an 8-bit signal on a byte boundary")
            checksum_byte = cs.start // 8
        for i in range(n if encode else 0):
            data = {s: 0 for s in names}
            data.update(mp.constants)
            for sig_name, col in raw_columns.items():
                data[sig_name] = col[i]
            if mp.counter is not None:
                c = msg.get_signal_by_name(mp.counter)
                data[mp.counter] = i % (1 << c.length)
            payload = bytearray(msg.encode(data, scaling=True, strict=False))
            if mp.checksum is not None:
                payload[checksum_byte] = checksum(mp.checksum[1], payload, checksum_byte)
            payloads.append(bytes(payload))
        streams.append(MessageStream(msg.frame_id, arrival, payloads, values, msg.is_extended_frame))
    for ft in plan.frame_transforms:
        streams = ft.apply(streams, rng)
    return streams


def write_candump(path, buses: Dict[str, Tuple[str, List[MessageStream]]]) -> None:
    """All buses into one candump log (``candump -l`` text, time order, stable per bus) through the
    CAN area's C++ writer (``tyrefric._core.can.write_candump``, can-utils' format)."""
    from tyrefric import _core

    interfaces: List[str] = []
    t, bus, order_key, ids, ext, lengths, payloads = [], [], [], [], [], [], []
    for plan_index, (interface, streams) in enumerate(buses.values()):
        if interface not in interfaces:
            interfaces.append(interface)
        for stream in streams:
            n = stream.times_ns.size
            t.append(LOG_EPOCH_NS + stream.times_ns.astype(np.int64))
            bus.append(np.full(n, interfaces.index(interface), dtype=np.uint8))
            order_key.append(np.full(n, plan_index, dtype=np.int64))
            ids.append(np.full(n, stream.can_id, dtype=np.uint32))
            ext.append(np.full(n, 1 if stream.extended else 0, dtype=np.uint8))
            lengths.append(np.array([len(p) for p in stream.payloads], dtype=np.uint8))
            payloads.extend(stream.payloads)
    t_all = np.concatenate(t)
    data = np.zeros((t_all.size, 8), dtype=np.uint8)
    for i, payload in enumerate(payloads):
        data[i, :len(payload)] = np.frombuffer(payload, dtype=np.uint8)
    order = np.lexsort((np.concatenate(order_key), t_all))  # by time, then bus plan; stable
    _core.can.write_candump(str(path), np.ascontiguousarray(t_all[order]),
                            np.ascontiguousarray(np.concatenate(bus)[order]),
                            np.ascontiguousarray(np.concatenate(ids)[order]),
                            np.ascontiguousarray(np.concatenate(ext)[order]), np.ascontiguousarray(data[order]),
                            np.ascontiguousarray(np.concatenate(lengths)[order]), interfaces)
