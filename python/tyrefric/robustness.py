"""Fault-injection drives (issue 7): each thesis drive rerun with one injected fault at a time,
through the simulator's sensor and bus transforms and the estimator with its plausibility
monitors (docs/monitors.md). For every run it measures

- time to flag: from the fault's start until an affected wheel's output carries a fault flag or
  ``estimate_invalid`` that the fault-free run does not have at that sample;
- worst valid error: the largest |fused mu_potential - truth| over the samples the faulted run
  reports as valid (no ``estimate_invalid``) on the affected wheels, from the fault's start until
  ``RECOVERY_WINDOW_S`` after its end, next to the same number of the fault-free run (the brush
  inversion is biased on the simulator's Magic Formula tyre, issue 8, so the fault's own effect
  is the difference);
- recovery time: from the fault's end until the faulted run agrees with the fault-free one again
  (same validity, fused mu within ``RECOVERY_TOLERANCE``) and stays so to the end of the window.

Bus-level faults reach the estimator as CAN supervision would report them: a signal whose last
frame is older than ``STALE_AFTER_S`` is marked stale (``stale_signals``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np
import pandas as pd

import tyrefric
from tyrefric import evaluation
from tyrefric.estimator import FAULT_FLAGS, SIGNALS, Flag
from tyrefric.sim import sensors as sn
from tyrefric.sim.config import load_sim_config
from tyrefric.sim.run import SENSOR_COLUMNS, simulate

STALE_AFTER_S = 0.1          # the estimator's signal_timeout_s [s]
RECOVERY_WINDOW_S = 2.5      # after the fault's end [s]
RECOVERY_TOLERANCE = 0.05    # |mu_fault - mu_fault_free| for "recovered" [-]
SETTLE_S = 0.5               # recovered only if it stays so this long (or to the end) [s]

# Drives and the fault window on each (reduced durations; the fault lies in a steady part).
DRIVES = {
    "steady_high_mu": (5.0, 1.5, 2.5),
    "steady_low_mu": (5.0, 1.5, 2.5),
    "mu_split": (5.0, 1.5, 2.5),
    "ramp_high_to_low": (9.5, 2.5, 3.5),
}


@dataclass(frozen=True)
class Saturate:
    """The channel reads ``value`` in [start_s, end_s): a sensor pinned at its range end."""

    start_s: float
    end_s: float
    value: float

    def apply(self, t, x, rng):
        return np.where((t >= self.start_s) & (t < self.end_s), self.value, x)


@dataclass(frozen=True)
class Scale:
    """Multiplies the channel by ``factor`` in [start_s, end_s)."""

    start_s: float
    end_s: float
    factor: float

    def apply(self, t, x, rng):
        return np.where((t >= self.start_s) & (t < self.end_s), x * self.factor, x)


@dataclass(frozen=True)
class Fault:
    name: str
    description: str
    wheels: Tuple[str, ...]  # the wheels whose estimate the fault can corrupt
    # (start, end) -> (channel transforms, frame transforms)
    build: Callable[[float, float], Tuple[Dict[str, list], Dict[str, list]]]
    end_override: Optional[Callable[[float, float], float]] = None  # e.g. a 0.5 s bus silence
    # Applied to the decoded sensor frame (faults a DBC cannot carry, e.g. NaN): (df, start, end) -> df
    after_decoding: Optional[Callable[[pd.DataFrame, float, float], pd.DataFrame]] = None


def _drift(start: float, end: float, rate: float) -> list:
    # A drift from start that is removed at end (the chain re-zeroed): rate*(t - start) inside.
    return [sn.Ramp(start, rate), sn.Ramp(end, -rate), sn.OffsetStep(end, -rate * (end - start))]


def _nan(df: pd.DataFrame, start: float, end: float, columns) -> pd.DataFrame:
    out = df.copy()
    inside = (out["t"] >= start) & (out["t"] < end)
    for c in columns:
        out.loc[inside, c] = np.nan
    return out


FAULTS: Dict[str, Fault] = {f.name: f for f in [
    Fault("tie_rod_offset_step", "left tie-rod force +400 N (offset step)", ("fl",),
          lambda s, e: ({"tie_rod_force_fl": [sn.OffsetStep(s, 400.0, e)]}, {})),
    Fault("tie_rod_drift", "left tie-rod force drifting at +400 N/s", ("fl",),
          lambda s, e: ({"tie_rod_force_fl": _drift(s, e, 400.0)}, {})),
    Fault("tie_rod_frozen", "left tie-rod channel frozen", ("fl",),
          lambda s, e: ({"tie_rod_force_fl": [sn.Freeze(s, e)]}, {})),
    Fault("arm_angle_saturated", "left arm-angle sensor pinned at +45 deg", ("fl", "fr"),
          lambda s, e: ({"arm_angle_fl": [Saturate(s, e, math.radians(45.0))]}, {})),
    Fault("yaw_rate_bias", "yaw rate +0.05 rad/s bias", ("fl", "fr"),
          lambda s, e: ({"yaw_rate": [sn.OffsetStep(s, 0.05, e)]}, {})),
    Fault("optical_dropout", "optical sensor reads zero velocity (lost surface)", ("fl", "fr"),
          lambda s, e: ({"vx_sensor": [Saturate(s, e, 0.0)], "vy_sensor": [Saturate(s, e, 0.0)]}, {})),
    Fault("can_bus_silent", "vehicle CAN bus (ESC, steering) silent for 0.5 s", ("fl", "fr"),
          lambda s, e: ({}, {"vehicle": [sn.BusSilence(s, s + 0.5)]}), lambda s, e: s + 0.5),
    Fault("frames_delayed", "vehicle CAN bus frames delayed 0.15 s (reordered)", ("fl", "fr"),
          lambda s, e: ({}, {"vehicle": [sn.FrameDelay(s, e, 0.15)]})),
    Fault("nan_burst", "NaN on the right tie-rod force and ay after decoding", ("fl", "fr"),
          lambda s, e: ({}, {}), None, lambda df, s, e: _nan(df, s, e, ("tie_rod_force_fr", "ay"))),
    Fault("traction_torque", "traction: front wheel speeds 8 % above rolling (pure-lateral model invalid)",
          ("fl", "fr"),
          lambda s, e: ({"wheel_speed_fl": [Scale(s, e, 1.08)], "wheel_speed_fr": [Scale(s, e, 1.08)]}, {})),
]}


def stale_from_buses(sim) -> np.ndarray:
    """``stale_signals`` per output sample: bit set where the signal's last frame is older than
    STALE_AFTER_S (what CAN supervision reports for a silent or late bus)."""
    t_ns = np.round(sim.sensors["t"].to_numpy() * 1e9).astype(np.int64)
    mask = np.zeros(t_ns.size, dtype=np.uint32)
    for _, streams in sim.buses.values():
        for st in streams:
            if st.times_ns.size == 0:
                continue
            times = np.sort(st.times_ns)
            idx = np.searchsorted(times, t_ns, side="right") - 1
            age = np.where(idx >= 0, (t_ns - times[np.clip(idx, 0, None)]) / 1e9, np.inf)
            for column in st.values:
                if column in SIGNALS and column in SENSOR_COLUMNS:
                    mask |= np.where(age > STALE_AFTER_S, np.uint32(1 << SIGNALS.index(column)), np.uint32(0))
    return mask


def run_drive(drive: str, config, estimator_config, fault: Optional[Fault] = None,
              duration: Optional[float] = None):
    total, start, end = DRIVES[drive]
    channel, frame = fault.build(start, end) if fault else ({}, {})
    sim = simulate(drive, config, duration_s=duration or total, channel_transforms=channel, frame_transforms=frame)
    frame_in = sim.sensors.copy()
    if fault and fault.after_decoding:
        frame_in = fault.after_decoding(frame_in, start, end)
    frame_in["stale_signals"] = stale_from_buses(sim)
    results = tyrefric.Estimator(estimator_config).run(frame_in)
    return sim, results


@dataclass
class FaultResult:
    drive: str
    fault: str
    description: str
    start_s: float
    end_s: float
    time_to_flag_s: float           # nan: never flagged
    worst_valid_error: float        # faulted run, affected wheels [-]
    worst_valid_error_fault_free: float
    recovery_s: float               # nan: not recovered within the window
    flags: List[str]                # flags the fault raised that the fault-free run did not

    @property
    def excess_error(self) -> float:
        return max(0.0, self.worst_valid_error - self.worst_valid_error_fault_free)


def _flags(results: pd.DataFrame, w: str) -> np.ndarray:
    return results[f"flags_{w}"].to_numpy().astype(np.int64)


def _worst(results, truth, wheels, window) -> float:
    t = results["t"].to_numpy()
    worst = 0.0
    for w in wheels:
        valid = (_flags(results, w) & int(Flag.estimate_invalid)) == 0
        sel = window & valid
        if sel.any():
            err = np.abs(results[f"mu_potential_{w}"].to_numpy()[sel] - evaluation.truth_at(truth, t[sel], "mu", w))
            worst = max(worst, float(err.max()))
    return worst


def compare(drive: str, fault: Fault, base: Tuple, faulted: Tuple) -> FaultResult:
    (sim0, r0), (sim1, r1) = base, faulted
    total, start, end = DRIVES[drive]
    if fault.end_override:
        end = fault.end_override(start, end)
    t = r1["t"].to_numpy()
    n = min(len(r0), len(r1))
    t, r0, r1 = t[:n], r0.iloc[:n], r1.iloc[:n]
    after = t >= start
    watched = int(FAULT_FLAGS) | int(Flag.estimate_invalid)
    new_flags = np.zeros(n, dtype=np.int64)
    for w in fault.wheels:
        new_flags |= _flags(r1, w) & ~_flags(r0, w) & watched
    hit = np.flatnonzero(after & (new_flags != 0))
    time_to_flag = float(t[hit[0]] - start) if hit.size else math.nan
    raised = 0
    for v in np.unique(new_flags[after]):
        raised |= int(v)
    window = (t >= start) & (t <= end + RECOVERY_WINDOW_S)
    worst = _worst(r1, sim1.truth, fault.wheels, window)
    worst0 = _worst(r0, sim0.truth, fault.wheels, window)
    # Recovery: from the end on, validity and estimate agree with the fault-free run.
    agree = np.ones(n, dtype=bool)
    for w in fault.wheels:
        v0 = (_flags(r0, w) & int(Flag.estimate_invalid)) == 0
        v1 = (_flags(r1, w) & int(Flag.estimate_invalid)) == 0
        close = np.abs(r1[f"mu_potential_{w}"].to_numpy() - r0[f"mu_potential_{w}"].to_numpy()) <= RECOVERY_TOLERANCE
        agree &= (v0 == v1) & close
    recovery = math.nan
    horizon = (t >= end) & (t <= end + RECOVERY_WINDOW_S)
    idx = np.flatnonzero(horizon)
    for i in idx:
        stay = horizon & (t >= t[i]) & (t <= t[i] + SETTLE_S)
        if agree[stay].all():
            recovery = float(t[i] - end)
            break
    return FaultResult(drive, fault.name, fault.description, start, end, time_to_flag, worst, worst0, recovery,
                       tyrefric.decode_flags(raised))


def run_all(drives: Sequence[str] = tuple(DRIVES), faults: Sequence[str] = tuple(FAULTS),
            estimator_config=None, progress: Optional[Callable[[str], None]] = None) -> List[FaultResult]:
    config = load_sim_config()
    est_config = estimator_config or tyrefric.load_config(str(config.vehicle_config_path))
    out = []
    for drive in drives:
        base = run_drive(drive, config, est_config)
        for name in faults:
            if progress:
                progress(f"{drive}: {name}")
            out.append(compare(drive, FAULTS[name], base, run_drive(drive, config, est_config, FAULTS[name])))
    return out


def _fmt(v: float, unit: str = "") -> str:
    return "never" if not np.isfinite(v) else f"{v:.2f}{unit}"


def format_markdown(results: Sequence[FaultResult]) -> str:
    lines = ["| drive | fault | window [s] | time to flag [s] | worst valid error (fault-free) [-] | recovery [s] | flags raised |",
             "|---|---|---|---|---|---|---|"]
    for r in results:
        lines.append(f"| {r.drive} | {r.description} | {r.start_s:.1f}-{r.end_s:.1f} | {_fmt(r.time_to_flag_s)} | "
                     f"{r.worst_valid_error:.2f} ({r.worst_valid_error_fault_free:.2f}) | {_fmt(r.recovery_s)} | "
                     f"{', '.join(f for f in r.flags) or '-'} |")
    return "\n".join(lines) + "\n"

def reading_notes(results: Sequence[FaultResult]) -> str:
    """'Reading the table', from the results themselves: every number it quotes is in the table
    above it, so a rerun cannot leave it stale."""
    lines = ["", "## Reading the table", ""]
    if results:
        free = max(results, key=lambda r: r.worst_valid_error_fault_free)
        lines.append(f"- The fault-free worst valid errors (in brackets) reach {free.worst_valid_error_fault_free:.2f} "
                     f"({free.drive}): the estimator's own error without any fault. A fault's own effect is "
                     "the difference between a row and its bracket.")
        worst = max(results, key=lambda r: r.excess_error)
        if worst.excess_error > 0.0:
            lines.append(f"- The largest such difference is {worst.excess_error:+.2f} ({worst.fault} on {worst.drive}).")
        else:
            lines.append("- No fault raises the worst valid error above the fault-free run's.")
        silent = sorted({r.drive for r in results if r.worst_valid_error == 0.0 and r.worst_valid_error_fault_free == 0.0})
        if silent:
            lines.append("- `0.00 (0.00)`: no sample of the wheels the fault can corrupt is valid in the window, "
                         "with or without the fault (on " + ", ".join(silent) + " for some faults).")
        unflagged = [r for r in results if not np.isfinite(r.time_to_flag_s)]
        lines.append("- Every fault is flagged." if not unflagged else
                     "- Not flagged: " + "; ".join(f"{r.fault} on {r.drive}" for r in unflagged) + ".")
        never = [r for r in results if not np.isfinite(r.recovery_s)]
        lines.append(f"- Every run recovers within {RECOVERY_WINDOW_S:g} s of the fault's end." if not never else
                     f"- Not recovered within {RECOVERY_WINDOW_S:g} s (\"never\"): "
                     + "; ".join(f"{r.fault} on {r.drive}" for r in never) + ".")
        # The yaw rate enters only the bicycle model, whose own inputs cannot tell a bias: what
        # catches it is the kinematic check ay = dvy/dt + vx r (docs/monitors.md).
        yaw = [r for r in results if r.fault == "yaw_rate_bias"]
        if yaw:
            caught = [r.drive for r in yaw if "kinematics_inconsistent" in r.flags]
            missed = [r.drive for r in yaw if "kinematics_inconsistent" not in r.flags]
            lines.append(f"- The yaw-rate bias raises `kinematics_inconsistent` (the check ay = dvy/dt + vx r, "
                         f"docs/monitors.md) on {len(caught)} of {len(yaw)} drives"
                         + (f"; not on {', '.join(missed)}." if missed else "."))
    return "\n".join(lines) + "\n"


def report(results: Sequence[FaultResult], command: str = "tyrefric robustness -o docs/robustness.md",
           configuration: Optional[str] = None) -> str:
    """docs/robustness.md: what was run, how it is measured, the table, and the command.
    ``configuration`` names the estimator's (default: the bundled configuration)."""
    head = """# Robustness: fault-injection drives

Generated by `{command}` (module `tyrefric.robustness`; the
fast subset runs in `tests/python/test_robustness.py`). Each thesis drive (docs/method.md 9) is
simulated with the Magic Formula truth tyre at reduced duration, once without and once with
each fault; both go through the estimator with {configuration} and its plausibility
monitors (docs/monitors.md). Sensor faults are transforms of the simulator's channels,
bus faults transforms of its CAN frames (the estimator then sees a signal as stale when its last
frame is older than {stale} s, as CAN supervision reports it); NaN is injected after decoding
(a DBC cannot carry it).

- **time to flag**: from the fault's start until a wheel the fault can corrupt carries a fault
  flag or `estimate_invalid` that the fault-free run does not have at that sample;
- **worst valid error**: max |fused μ_potential − truth| over the samples reported valid (no
  `estimate_invalid`) on those wheels, from the fault's start until {window} s after its end;
  in brackets the same for the fault-free run, so the fault's own effect is the difference;
- **recovery**: from the fault's end until validity and fused μ agree with the fault-free run
  again (within {tol}) for {settle} s; "never" = not within {window} s.

""".format(stale=STALE_AFTER_S, window=RECOVERY_WINDOW_S, tol=RECOVERY_TOLERANCE, settle=SETTLE_S, command=command,
           configuration=configuration or "the bundled configuration")
    faults = "| fault | injected as |\n|---|---|\n" + "".join(
        f"| `{f.name}` | {f.description} |\n" for f in FAULTS.values())
    return head + faults + "\n" + format_markdown(results) + reading_notes(results)
