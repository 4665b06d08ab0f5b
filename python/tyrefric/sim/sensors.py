"""Sensor layer of the simulator: composable signal transforms, buses with rates and latencies.

A *channel* turns one truth signal (SI, sampled on the integration grid) into what a sensor
sends: a chain of ``Transform``s in the physical domain (bias, noise, drift, the piezo
chain's reset), then the conversion to the transmitted quantity (volts, counts) and a chain
in that raw domain (clipping, quantisation). The bus layer (``buses``) samples channels at
each message's rate, delays them by the bus latency and encodes them; frame-level
transforms (``FrameTransform``) act on a bus's frames afterwards. Faults (issue 7) are further transforms appended to a channel or a bus —
the normal imperfections and the faults use the same mechanism.

Times are int64 nanoseconds on whole microseconds, so the candump text (µs resolution)
and the DataFrame (seconds) describe the same instants exactly.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, List, Protocol, Sequence

import numpy as np

NS_PER_S = 1_000_000_000
NS_PER_US = 1_000


class Transform(Protocol):
    """A signal transform: ``apply(t_s, x, rng) -> x'`` on a sampled signal (arrays of equal length)."""

    def apply(self, t: np.ndarray, x: np.ndarray, rng: np.random.Generator) -> np.ndarray: ...


@dataclass(frozen=True)
class Bias:
    value: float

    def apply(self, t, x, rng):
        return x + self.value


@dataclass(frozen=True)
class WhiteNoise:
    std: float

    def apply(self, t, x, rng):
        return x + rng.normal(0.0, self.std, size=x.shape) if self.std > 0 else x


@dataclass(frozen=True)
class ChargeAmplifierReset:
    """Piezo chain (thesis 4.4): while the reset/measure input is in reset the amplifier output
    is zero; when it switches to measure, the charge present then is the new zero, so the output
    is the change since that instant plus a drift that restarts there (a linear leakage rate and
    a random walk).

    Reset k spans [reset_times[k], reset_times[k] + reset_duration). ``baseline`` is the value at
    the end of a reset that lies before the record (the tie-rod force straight ahead, where the
    drive's reset is done); a reset inside the record takes the signal's own value then."""

    reset_times: Sequence[float]
    baseline: float = 0.0
    drift_rate: float = 0.0          # [unit/s]
    drift_random_walk: float = 0.0   # [unit/sqrt(s)]
    reset_duration: float = 0.0      # [s]

    def apply(self, t, x, rng):
        ends = np.asarray(self.reset_times, dtype=float) + self.reset_duration
        last = np.searchsorted(ends, t, side="right") - 1        # last reset that ended at or before t
        zero = np.array([self.baseline if e <= t[0] else float(np.interp(e, t, x)) for e in ends])
        idx = np.clip(last, 0, None)
        since = np.where(last >= 0, t - ends[idx], t - t[0])
        out = x - np.where(last >= 0, zero[idx], self.baseline) + self.drift_rate * since
        if self.drift_random_walk > 0 and t.size > 1:
            steps = rng.normal(0.0, 1.0, size=t.size) * self.drift_random_walk * np.sqrt(np.diff(t, prepend=t[0]))
            walk = np.empty_like(out)
            for segment in np.unique(last):  # the walk restarts at every reset
                mask = last == segment
                walk[mask] = np.cumsum(steps[mask])
            out = out + walk
        return np.where(self.in_reset(t), 0.0, out)

    def in_reset(self, t: np.ndarray) -> np.ndarray:
        starts = np.asarray(self.reset_times, dtype=float)
        inside = np.zeros(np.shape(t), dtype=bool)
        for r in starts:
            inside |= (t >= r) & (t < r + self.reset_duration)
        return inside


@dataclass(frozen=True)
class Clip:
    low: float
    high: float

    def apply(self, t, x, rng):
        return np.clip(x, self.low, self.high)


@dataclass(frozen=True)
class Quantise:
    """Round to a step (an ADC's LSB or a CAN signal's resolution)."""

    step: float

    def apply(self, t, x, rng):
        return np.round(x / self.step) * self.step if self.step > 0 else x


# ---- fault transforms (issue 7): the same mechanism as the normal imperfections ----

@dataclass(frozen=True)
class OffsetStep:
    """Adds ``value`` from ``start_s`` on (until ``end_s``): a sensor offset that appears."""

    start_s: float
    value: float
    end_s: float = float("inf")

    def apply(self, t, x, rng):
        return x + np.where((t >= self.start_s) & (t < self.end_s), self.value, 0.0)


@dataclass(frozen=True)
class Ramp:
    """Adds ``rate`` * (t - start_s) from ``start_s`` on: a drift that begins mid-drive."""

    start_s: float
    rate: float

    def apply(self, t, x, rng):
        return x + self.rate * np.clip(t - self.start_s, 0.0, None)


@dataclass(frozen=True)
class Freeze:
    """Holds the value of ``start_s`` until ``end_s``: a frozen (stuck) channel."""

    start_s: float
    end_s: float

    def apply(self, t, x, rng):
        inside = (t >= self.start_s) & (t < self.end_s)
        if not inside.any():
            return x
        out = x.copy()
        out[inside] = x[np.argmax(inside)]
        return out


@dataclass(frozen=True)
class NaNBurst:
    """Non-finite values in [start_s, end_s) (a sensor or gateway sending garbage)."""

    start_s: float
    end_s: float

    def apply(self, t, x, rng):
        return np.where((t >= self.start_s) & (t < self.end_s), np.nan, x)


def adc_step(full_scale: float, bits: int) -> float:
    """LSB of a signed ADC with 2^(bits-1) counts over +-full_scale (KL3132: 16 bit, +-10 V)."""
    return full_scale / 2 ** (bits - 1)


@dataclass
class Channel:
    """One transmitted signal: ``column`` (docs/method.md 1 name), its truth, and its chains.

    ``to_raw``/``from_raw`` convert between the physical SI value and the transmitted
    quantity (identity by default)."""

    column: str
    physical: List[Transform] = field(default_factory=list)
    raw: List[Transform] = field(default_factory=list)
    hold: bool = False  # sample the truth by zero-order hold (states such as a reset bit), not linearly
    to_raw: Callable[[np.ndarray], np.ndarray] = staticmethod(lambda x: x)  # type: ignore[assignment]
    from_raw: Callable[[np.ndarray], np.ndarray] = staticmethod(lambda x: x)  # type: ignore[assignment]

    def measure(self, t: np.ndarray, truth: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Transmitted (raw-domain) values at sample instants ``t`` [s] from truth values there."""
        x = np.asarray(truth, dtype=float)
        for tr in self.physical:
            x = tr.apply(t, x, rng)
        x = self.to_raw(x)
        for tr in self.raw:
            x = tr.apply(t, x, rng)
        return x


class FrameTransform(Protocol):
    """Acts on one bus's frames after sampling: ``apply(streams, rng) -> streams``
    (``buses.MessageStream`` list); faults such as a silent bus or delayed frames."""

    def apply(self, streams, rng: np.random.Generator): ...


@dataclass(frozen=True)
class BusSilence:
    """No frames on the bus in [start_s, end_s) (a silent bus, a disconnected node)."""

    start_s: float
    end_s: float

    def apply(self, streams, rng):
        lo, hi = int(round(self.start_s * NS_PER_S)), int(round(self.end_s * NS_PER_S))
        return [st.select((st.times_ns < lo) | (st.times_ns >= hi)) for st in streams]


@dataclass(frozen=True)
class FrameDelay:
    """Frames of the bus arriving in [start_s, end_s) are delayed by ``delay_s`` (reordering them
    against later frames of other messages)."""

    start_s: float
    end_s: float
    delay_s: float

    def apply(self, streams, rng):
        lo, hi = int(round(self.start_s * NS_PER_S)), int(round(self.end_s * NS_PER_S))
        shift = int(round(self.delay_s * 1e6)) * NS_PER_US
        out = []
        for st in streams:
            times = st.times_ns.copy()
            inside = (times >= lo) & (times < hi)
            times[inside] += shift
            order = np.argsort(times, kind="stable")
            moved = st.select(np.ones(times.size, dtype=bool))
            moved.times_ns = times[order]
            moved.payloads = [st.payloads[i] for i in order]
            moved.values = {k: v[order] for k, v in st.values.items()}
            out.append(moved)
        return out


def zero_order_hold(sample_ns: np.ndarray, frame_ns: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Latest value received at or before each sample instant (NaN before the first frame)."""
    idx = np.searchsorted(frame_ns, sample_ns, side="right") - 1
    if values.size == 0:
        return np.full(sample_ns.shape, np.nan)
    return np.where(idx >= 0, values[np.clip(idx, 0, None)], np.nan).astype(float)
