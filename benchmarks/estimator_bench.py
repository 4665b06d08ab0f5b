"""Estimator benchmark on a simulated drive, every figure against a named baseline in one run.

The input is a drive of ``tyrefric.sim`` (default ``steady_high_mu``, 200 Hz) repeated end to
end up to ``--samples`` rows (time continues at the same step, so the filters see one long
record). Printed:

- C++ ``FrictionEstimator::step()`` per sample over the same rows, p50 / p90 / p99.9
  (``benchmarks/estimator_step_bench``, each step timed on its own), with the bundled
  configuration (the thesis' brush), with the bundled calibrated table, and with the
  benchmark's configuration below;
- ``Estimator.run`` per sample (C++ loop called from Python, DataFrame in and out): with every
  output column, with a few (``columns=``) and with none (the loop and the steps alone), and its
  overhead over the C++ step mean (what the binding adds: inputs, output blocks, DataFrame);
- a NumPy implementation of the same equations (docs/method.md 2-6, the bundled car's
  configuration: slip-angle split, vertical-load moment, brush inversion with model error,
  fusion with its bounds and validity), vectorised wherever the equations allow; the
  recursive part (yaw-acceleration low-pass; the per-sample split -> inversion -> fusion, since
  the split feeds back each wheel's fused estimate) is a plain Python loop, as anyone would
  first write it;
- a per-row ``Estimator.step`` loop over the first ``--step-rows`` rows.

It checks that the NumPy implementation and the C++ give the same numbers on every row
(``agreement``, with the tolerance printed). The NumPy version has no plausibility monitors
(docs/monitors.md): the C++ runs them (they cost it time) and the check fails if one of them
changes a result, so the drive must be one where they stay quiet.

    python benchmarks/estimator_bench.py [--samples 1000000] [--scenario steady_high_mu] [--json]

``--json`` also prints every figure as one JSON object on the last line (benchmarks/run_all.py).

Needs the C++ build (build/cpp, or it configures build/bench itself). Runs in about a minute.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import pathlib
import subprocess
import sys
import tempfile
import time

import numpy as np
import pandas as pd

import tyrefric
from tyrefric import sim
from tyrefric.config import config_from_mapping, read_document, to_toml
from tyrefric.estimator import INPUT_COLUMNS, Flag

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent
CALIBRATED_CONFIG = "golf_mk5_variant_calibrated.toml"  # bundled beside the default config
TOLERANCE = 1e-9  # max |C++ - NumPy| of every compared column (double round-off through the chain)


def cpp_bench_binary() -> pathlib.Path:
    for build in ("build/cpp", "build/rel", "build/bench"):
        candidate = ROOT / build / "benchmarks" / "estimator_step_bench"
        if candidate.exists():
            return candidate
    build = ROOT / "build" / "bench"
    subprocess.run(["cmake", "-S", str(ROOT), "-B", str(build), "-G", "Ninja", "-DCMAKE_BUILD_TYPE=Release",
                    "-DBUILD_TESTING=OFF"], check=True, stdout=subprocess.DEVNULL)
    subprocess.run(["cmake", "--build", str(build), "--target", "estimator_step_bench"], check=True)
    return build / "benchmarks" / "estimator_step_bench"


# Both watch the inputs' continuity, which the seams of the repeated drive break (a jump of every
# signal, dvy/dt against ay): off for the comparison, on in the bundled-config step timing.
SEAM_MONITORS = ("input_health", "kinematics")
# What a caller who only wants the estimate asks for (Estimator.run(columns=...)).
FEW_COLUMNS = ("t", "mu_potential_fl", "mu_potential_fr", "flags_fl", "flags_fr")


def benchmark_document() -> dict:
    doc = read_document()
    for name in SEAM_MONITORS:
        doc["estimator"]["monitors"][name]["enabled"] = False
    return doc


def drive(scenario: str, n: int) -> pd.DataFrame:
    """The scenario's sensor DataFrame repeated to n rows, time continuing at the output step."""
    one = sim.simulate(scenario, frames=False).sensors
    dt = float(np.median(np.diff(one["t"].to_numpy())))
    span = float(one["t"].iloc[-1] - one["t"].iloc[0]) + dt
    reps = -(-n // len(one))
    df = pd.concat([one] * reps, ignore_index=True).iloc[:n].copy()
    df["t"] = one["t"].iloc[0] + np.arange(n) * dt
    assert reps == 1 or abs(span - len(one) * dt) < 1e-9 * span
    return df


# ---- the same equations in NumPy (docs/method.md 2-6) ------------------------------------------

def _unit(v):
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _rotate(axis, angle, v):
    """Rodrigues: rotate rows of v about unit axis rows by angle."""
    c, s = np.cos(angle)[:, None], np.sin(angle)[:, None]
    return v * c + np.cross(axis, v) * s + axis * np.sum(axis * v, axis=1, keepdims=True) * (1 - c)


def numpy_corner(points, arm_angle, steer, side):
    """Per unit tie-rod force and per unit Fy / Fz: (lever arm, caster arm, vertical arm, e_z)
    about the steering axis (docs/method.md 3): forces at the lowest point of the steered, jounced
    wheel, Fy along the wheel's lateral direction."""
    P = {k: np.asarray(v, float) for k, v in points.items()}
    n = arm_angle.size
    pivot = _unit(P["control_arm_front_bush"] - P["control_arm_rear_bush"])
    lever0 = P["lower_ball_joint"] - P["control_arm_rear_bush"]
    sense = 1.0 if np.cross(pivot, lever0)[2] > 0 else -1.0
    a2 = P["control_arm_rear_bush"] + _rotate(np.tile(pivot, (n, 1)), sense * arm_angle, np.tile(lever0, (n, 1)))
    e = _unit(P["upper_strut_mount"] - a2)
    e0 = _unit(P["upper_strut_mount"] - P["lower_ball_joint"])
    k = np.cross(np.tile(e0, (n, 1)), e)
    sin_q = np.linalg.norm(k, axis=1)
    q_axis = np.where(sin_q[:, None] > 1e-15, k / np.maximum(sin_q, 1e-300)[:, None], np.array([1.0, 0, 0]))
    q_angle = np.arctan2(sin_q, e @ e0)

    def turn(v):
        return _rotate(e, steer, _rotate(q_axis, q_angle, np.tile(v, (n, 1))))

    def upright(x):
        return a2 + turn(x - P["lower_ball_joint"])

    ez = np.array([0.0, 0.0, 1.0])
    radial = P["wheel_centre"] - P["contact_patch_centre"]
    spin = turn(_unit(np.cross(radial, np.array([1.0, 0.0, 0.0]))[None, :])[0] * (1.0 if side == "left" else -1.0))
    down = _unit(ez - np.sum(spin * ez, axis=1, keepdims=True) * spin)
    c = upright(P["wheel_centre"]) - np.linalg.norm(radial) * down
    heading = np.cross(spin, ez) * (1.0 if side == "left" else -1.0)
    heading[:, 2] = 0.0
    lateral = np.cross(ez, _unit(heading))
    s = upright(P["steering_arm_ball_joint"])
    r0 = P["rack_inner_joint"]
    length = np.linalg.norm(P["steering_arm_ball_joint"] - r0)
    reach = np.sqrt(length**2 - (s[:, 0] - r0[0]) ** 2 - (s[:, 2] - r0[2]) ** 2)
    ya, yb = s[:, 1] - reach, s[:, 1] + reach
    ry = np.where(np.abs(ya - r0[1]) <= np.abs(yb - r0[1]), ya, yb)
    rack = np.column_stack([np.full(n, r0[0]), ry, np.full(n, r0[2])])
    u = (s - rack) / length
    lever = np.sum(e * np.cross(s - a2, u), axis=1)  # the moment the tie rod supports per newton
    arm_c = c - a2
    caster = np.sum(e * np.cross(arm_c, lateral), axis=1)
    vertical = np.sum(e * np.cross(arm_c, ez), axis=1)
    return lever, caster, vertical, e[:, 2]


def numpy_inversion(fy, mz, fz, a, t, upper_end=True):
    """Brush inversion of one sample (docs/method.md 6) with the model error in sigma.

    Returns (adhesion fraction, mu_potential_fy output, mu if observable else None, sigma, model
    sigma, mu_used, sigma of mu_used, trail sign inconsistent)."""
    sd, me = t["input_std"], t["model_error"]
    sig_fy = math.hypot(sd["lateral_force"], me["lateral_force_relative"] * abs(fy))
    mod_fy = me["lateral_force_relative"] * abs(fy)
    mod_mz = math.hypot(me["trail_relative"] * abs(mz), math.hypot(me["aligning_moment"], me["reset_moment"]))
    sig_mz = math.hypot(sd["aligning_moment"], mod_mz)
    mu_used = abs(fy) / fz
    none = (1.0, 0.0, None, 0.0, 0.0, mu_used, sig_fy / fz, False)
    if abs(fy) < t["min_lateral_force"]:
        return none
    trail = -mz / fy
    if trail < 0.0:
        return (0.0, 0.0, None, 0.0, 0.0, mu_used, sig_fy / fz, True)
    rho = trail / a
    if rho > 1.0 / 3.0:
        return none
    lam = min(1.0, (3.0 * rho) ** (1.0 / 3.0))  # above the root, where p is convex: Newton descends
    for _ in range(60):  # Newton on l^3 - rho (1 + l + l^2) = 0
        dp = 3 * lam * lam - rho * (1 + 2 * lam)
        if not dp > 0.0:
            break
        step = (lam**3 - rho * (1 + lam + lam * lam)) / dp
        lam -= step
        if abs(step) <= 1e-15 * lam:
            break
    if lam > t["adhesion_max"]:
        return (lam,) + none[1:]
    if lam < t["adhesion_min"]:
        sigma = mu_used * math.hypot(sig_fy / fy, sd["wheel_load"] / fz)
        model = mu_used * mod_fy / abs(fy)
        mu = mu_used
    else:
        kk = 3 * (1 + lam + lam * lam) / ((1 - lam) * (3 + 2 * lam + lam * lam))
        k_rho = 3 * lam**3 / ((1 - lam) * (3 + 2 * lam + lam * lam))

        def rel(s_fy, s_mz, s_fz, s_a):
            return math.sqrt(((1 - k_rho) / fy * s_fy) ** 2 + (kk / (fy * a) * s_mz) ** 2 + (s_fz / fz) ** 2
                             + (k_rho / a * s_a) ** 2)

        mu = abs(fy) / (fz * (1 - lam**3))
        sigma = mu * rel(sig_fy, sig_mz, sd["wheel_load"], sd["half_length"])
        model = mu * rel(mod_fy, mod_mz, 0.0, 0.0)
    bounded = True
    if upper_end:
        # The upper end of the sample's interval: a trail k sigma longer, k = upper_bound_sigmas
        # (docs/method.md 6); unbounded, the sample is a lower bound only.
        k = t["upper_bound_sigmas"]
        up = numpy_inversion(fy, mz + math.copysign(k * sig_mz, mz), fz, a, t, upper_end=False)
        bounded = up[1] > 0.0
        upper = (up[1] - mu) / k if bounded else 0.25 * mu
        sigma = max(sigma, upper)
        if bounded and sig_mz > 0.0:
            model = max(model, upper * mod_mz / sig_mz)
    observable = mu_used >= t["min_mu_used"] and math.isfinite(sigma) and bounded
    return lam, mu, mu if observable else None, sigma, model, mu_used, sig_fy / fz, False


def numpy_trail_residual(fy, mz, fz, a, mu, mu_std, t):
    """The sample's trail against the brush's prediction at the estimate, normalised (docs/method.md 6,
    "Trail residual"), and that prediction [m]; None where there is no prediction."""
    sd, me = t["input_std"], t["model_error"]
    f = abs(fy)
    if f < t["min_lateral_force"] or f / fz < t["min_mu_used"] or not mu > 0.0:
        return None
    sig_fy = math.hypot(sd["lateral_force"], me["lateral_force_relative"] * f)
    sig_mz = math.hypot(sd["aligning_moment"], math.hypot(me["trail_relative"] * abs(mz),
                                                           math.hypot(me["aligning_moment"], me["reset_moment"])))
    trail, u = -mz / fy, f / (mu * fz)
    lam = (1.0 - min(max(u, 0.0), 1.0)) ** (1.0 / 3.0)
    q = 1.0 + lam + lam * lam
    pred = a * lam**3 / q
    slope = -a * (3.0 + 2.0 * lam + lam * lam) / (3.0 * q * q) if u < 1.0 else 0.0
    d_f, d_fz, d_mu = -(trail + slope * u) / f, slope * u / fz, slope * u / mu
    d_a = -pred / a
    var = ((sig_mz / f) ** 2 + (d_f * sig_fy) ** 2 + (d_fz * sd["wheel_load"]) ** 2 + (d_a * sd["half_length"]) ** 2
           + (d_mu * mu_std) ** 2)
    return ((trail - pred) / math.sqrt(var), pred) if var > 0.0 else None


def numpy_estimate_upper_end(fy, fz, a, trail, t):
    """The samples' mean trail, as it is and k model sigmas of Mz longer (docs/method.md 6, "The
    estimate's upper end"): (bounded, the estimate's model sigma there)."""
    mz = -trail * fy
    if not trail > 0.0:
        return True, 0.0
    me = t["model_error"]
    mod_mz = math.hypot(me["trail_relative"] * abs(mz), math.hypot(me["aligning_moment"], me["reset_moment"]))
    k = t["model_upper_bound_sigmas"]
    at = numpy_inversion(fy, mz, fz, a, t, upper_end=False)
    up = numpy_inversion(fy, mz + math.copysign(k * mod_mz, mz), fz, a, t, upper_end=False)
    if not (at[1] > 0.0 and up[1] > 0.0):  # full adhesion (or no trail): no sliding at all
        return False, 0.0
    return True, max(0.0, (up[1] - at[1]) / k)


def numpy_yaw_acceleration(t, r, cutoff_hz):
    tau = math.sqrt(math.sqrt(2) - 1) / (2 * math.pi * cutoff_hz)
    out = np.zeros_like(r)
    y1 = y2 = float(r[0])
    for i in range(1, r.size):  # recursive: a Python loop
        dt = t[i] - t[i - 1]
        g = -math.expm1(-dt / tau)
        prev = y2
        y1 += g * (r[i] - y1)
        y2 += g * (y1 - y2)
        out[i] = (y2 - prev) / dt
    return out


def _saturating(alpha, fz, mu, c):
    x = c * abs(math.tan(alpha)) / (3.0 * mu * fz)
    lam = 0.0 if x >= 1.0 else 1.0 - x
    f = mu * fz * (1.0 - lam * lam * lam)
    return f if alpha >= 0.0 else -f


class _Fusion:
    """The per-wheel scalar Kalman filter (docs/method.md 6 step 5), one sample at a time."""

    def __init__(self, f):
        self.f = f
        self.mean, self.var, self.model, self.gated = f["initial_mu"], f["initial_std"] ** 2, 0.0, [0.0, 0.0, 0.0]
        self.cusum, self.primed, self.updates, self.gated_count = [0.0, 0.0], False, 0, 0
        self.trail, self.trail_mean, self.trail_primed, self.trail_offset = [0.0, 0.0], 0.0, False, 0.0

    def reopen(self):
        f = self.f
        self.var, self.model, self.primed, self.updates = max(self.var, f["initial_std"] ** 2), 0.0, False, 0
        self.cusum[:], self.trail[:], self.trail_mean, self.trail_primed = [0.0, 0.0], [0.0, 0.0], 0.0, False
        self.trail_offset = 0.0
        self.gated[:] = [0.0, 0.0, 0.0]
        self.gated_count = 0

    def check_trail(self, dt, z, residual=0.0):
        """The trail check (docs/method.md 6): "none", "accepted", "rejected" or "reopened". Also the
        running mean of the residuals in metres, where the samples lie ("The estimate's upper end")."""
        f = self.f
        if self.updates == 0:
            return "none"
        gate = f["outlier_gate_sigma"]
        change = z - self.trail_mean if self.trail_primed else 0.0
        zc = min(max(z, -gate), gate)
        kappa = -math.expm1(-dt / f["follow_time_s"])
        self.trail_mean = self.trail_mean + kappa * (zc - self.trail_mean) if self.trail_primed else zc
        self.trail_offset = self.trail_offset + kappa * (residual - self.trail_offset) if self.trail_primed else residual
        self.trail_primed = True
        if f["change_threshold_sigma"] > 0.0:
            c = min(max(change, -gate), gate)
            self.trail[0] = max(0.0, self.trail[0] + c - f["change_drift_sigma"])
            self.trail[1] = max(0.0, self.trail[1] - c - f["change_drift_sigma"])
            if max(self.trail) > f["change_threshold_sigma"]:
                self.reopen()
                return "reopened"
        k = f["trail_contradiction_sigma"]
        return "rejected" if k > 0.0 and (abs(z) > k or max(self.trail) > k) else "accepted"

    def std(self):
        return math.sqrt(self.var + self.model * self.model)

    def step(self, dt, ok, z, sigma, model):
        """Returns "none", "accepted", "rejected", "reacquired" or "reopened"."""
        f = self.f
        self.var = min(self.var + f["process_noise_per_sqrt_s"] ** 2 * dt, 100.0)
        if not ok:
            return "none"
        s = max(sigma, f["min_std"], 1e-6)
        rr = s * s
        kappa = min(0.9, -math.expm1(-3 * dt / f["follow_time_s"]))
        self.var = max(self.var, kappa / (1 - kappa) * rr)
        nu = z - self.mean
        m = min(max(model, 0.0), s)
        g = self.gated
        gate = f["outlier_gate_sigma"]
        reopened = False
        if f["change_threshold_sigma"] > 0.0:
            zn = min(max(nu / math.sqrt(self.var + rr), -gate), gate)
            self.cusum[0] = max(0.0, self.cusum[0] + zn - f["change_drift_sigma"])
            self.cusum[1] = max(0.0, self.cusum[1] - zn - f["change_drift_sigma"])
            if max(self.cusum) > f["change_threshold_sigma"]:
                self.reopen()
                reopened = True
        if nu * nu > gate ** 2 * (self.var + rr):
            g[0] += dt
            g[1] += z / rr
            g[2] += 1 / rr
            self.gated_count += 1
            if g[0] >= 0.5 * f["follow_time_s"]:
                self.mean, self.var, self.model, self.primed = g[1] / g[2], rr, m, True
                self.updates, self.gated_count = self.gated_count, 0
                g[:] = [0.0, 0.0, 0.0]
                self.trail[:], self.trail_mean, self.trail_primed, self.trail_offset = [0.0, 0.0], 0.0, False, 0.0
                return "reacquired"
            return "rejected"
        g[:] = [0.0, 0.0, 0.0]
        self.gated_count = 0
        gain = self.var / (self.var + rr)
        self.mean += gain * nu
        self.var *= 1 - gain
        self.model = self.model + kappa * (m - self.model) if self.primed else m
        self.primed = True
        self.updates += 1
        return "reopened" if reopened else "accepted"


def numpy_estimate(config, df: pd.DataFrame) -> dict:
    d, doc = config.to_dict(), benchmark_document()
    p, t, sensors = d["vehicle"], dict(d["estimator"]), d["sensors"]
    te = doc["estimator"]
    mu_max, k_lower = te["mu_max"], te["lower_bound_sigmas"]
    max_std = te["monitors"]["max_valid_std"]
    assert te["lateral_force_split"] == "slip_angle" and d["tyre"]["characteristic"] == "brush"
    # The bundled brush drops the samples without a value; the reference has no linearised path.
    assert not t["fusion"]["linearise_lower_bounds"]
    stiff = doc["tyre"]["cornering_stiffness"]
    n = len(df)
    tt = df["t"].to_numpy()
    r = df["yaw_rate"].to_numpy()
    delta = df["steering_wheel_angle"].to_numpy() / d["steering"]["ratio"]
    xs, ys = sensors["optical_sensor_position"]
    vx = df["vx_sensor"].to_numpy() + r * ys
    vy = df["vy_sensor"].to_numpy() - r * xs
    rdot = numpy_yaw_acceleration(tt, r, t["yaw_acceleration_cutoff_hz"])
    fy_axle = (p["mass"] * df["ay"].to_numpy() * p["cg_to_rear_axle"] + p["yaw_inertia"] * rdot) / (
        p["wheelbase"] * np.cos(delta))
    table = sensors["wheel_load"]
    arm = {w: df[f"arm_angle_{w}"].to_numpy() for w in ("fl", "fr")}
    fz = {w: np.interp(arm[w], table["arm_angles"], table["loads"]) for w in arm}
    lo_v, hi_v = table["valid"]
    load_bad = np.zeros(n, bool)
    for w in arm:
        load_bad |= ((arm[w] < table["arm_angles"][0]) | (arm[w] > table["arm_angles"][-1]) | (fz[w] < lo_v)
                     | (fz[w] > hi_v))
    blocked = load_bad | (vx < t["min_speed"])
    lateral = vy + p["cg_to_front_axle"] * r
    # Each wheel's steer: toe-in and compliance steer from the last sample's split (in the loop).
    toe, compliance = d["steering"]["toe_in"], d["steering"]["compliance_steer"]
    kinematic = {"fl": np.arctan2(lateral, vx - r * 0.5 * p["track_width"]),
                 "fr": np.arctan2(lateral, vx + r * 0.5 * p["track_width"])}
    c_alpha = {w: np.interp(fz[w], stiff["fz_n"], stiff["stiffness_n_per_rad"]) for w in arm}
    foot = d["tyre"]["footprint"]
    geo = {}
    for w, side in (("fl", "left"), ("fr", "right")):
        points = d["suspension"][side]
        lever, caster, vertical, ez = numpy_corner(points, arm[w], delta, side)
        # The piezo zero as a force (docs/method.md 3): the wheel load's moment and the tyre's own
        # straight-ahead forces at the reset (left tyre; the right one mirrored), over the lever then.
        l0, c0, v0, ez0 = numpy_corner(points, np.array([t["vertical_load_reset_arm_angle"]]), np.zeros(1), side)
        mirror = 1.0 if side == "left" else -1.0
        reset_force = (v0[0] * t["vertical_load_reset_load"] + mirror * t["vertical_load_reset_lateral_force"] * c0[0]
                       + mirror * t["vertical_load_reset_aligning_moment"] * ez0[0]) / l0[0]
        geo[w] = ((df[f"tie_rod_force_{w}"].to_numpy() + reset_force) * lever, caster, vertical * fz[w], ez,
                  np.interp(fz[w], foot["fz"], foot["values"]))

    # The recursive part, one sample at a time: the split uses each wheel's fused estimate.
    fusion = [_Fusion(t["fusion"]), _Fusion(t["fusion"])]
    trusted = [False, False]
    contradicted = [False, False]  # a trail contradiction holds until a sample is taken (docs/method.md 6)
    wheels = ("fl", "fr")
    out = {f"{k}_{w}": np.empty(n) for k in ("mz_tyre", "fy", "adhesion_fraction", "mu_potential_fy",
                                             "mu_potential", "mu_potential_std") for w in wheels}
    mu0 = t["fusion"]["initial_mu"]
    fy_last = [0.0, 0.0]
    for i in range(n):
        dt = tt[i] - tt[i - 1] if i else 0.0
        f0, f1 = fz["fl"][i], fz["fr"][i]
        share = f0 / (f0 + f1)
        if vx[i] >= 1e-3:
            mus = [min(max(fusion[j].mean, 0.1), mu_max) if trusted[j] else mu0 for j in (0, 1)]
            slip_fl = delta[i] - toe - compliance * fy_last[0] - kinematic["fl"][i]
            slip_fr = delta[i] + toe - compliance * fy_last[1] - kinematic["fr"][i]
            p0 = _saturating(slip_fl, f0, mus[0], c_alpha["fl"][i])
            p1 = _saturating(slip_fr, f1, mus[1], c_alpha["fr"][i])
            if p0 * p1 > 0.0 and abs(p0 + p1) > 0.02 * (mus[0] * f0 + mus[1] * f1):
                share = p0 / (p0 + p1)
        for j, w in enumerate(wheels):
            fy = fy_axle[i] * (share if j == 0 else 1.0 - share)
            fy_last[j] = fy
            total, caster, vertical, ez, a = (g[i] for g in geo[w])
            mz = (total - caster * fy - vertical) / ez
            mirror = -1.0 if j else 1.0
            lam, mu_fy, mu, sigma, model, mu_used, used_std, sign_bad = numpy_inversion(
                mirror * fy, mirror * mz, fz[w][i], a, t)
            check, residual = "none", None
            if not blocked[i] and not sign_bad:
                residual = numpy_trail_residual(mirror * fy, mirror * mz, fz[w][i], a, fusion[j].mean,
                                                fusion[j].std(), t)
                if residual is not None:
                    check = fusion[j].check_trail(dt, residual[0], -mz / fy - residual[1])
            value = not blocked[i] and mu is not None and mu <= mu_max + 3.0 * sigma
            unbounded = False
            if value and residual is not None and fusion[j].trail_primed and t["model_upper_bound_sigmas"] > 0.0:
                bounded, e_std = numpy_estimate_upper_end(mirror * fy, fz[w][i], a,
                                                          residual[1] + fusion[j].trail_offset, t)
                if not bounded:  # the estimate is not bounded at this excitation: unknown
                    value, unbounded = False, True
                else:
                    model = max(model, e_std)
                    sigma = max(sigma, model)
            outcome = fusion[j].step(dt, value, mu, sigma, model)
            if not blocked[i] and not sign_bad:
                lower = max(0.0, mu_used - k_lower * used_std)
                fusion[j].mean = max(fusion[j].mean, min(lower, mu_max))
            if outcome == "reopened" or check == "reopened":  # a fresh estimate: nothing contradicted
                contradicted[j] = False
            elif check == "rejected":
                contradicted[j] = True
            elif outcome in ("accepted", "reacquired"):
                contradicted[j] = False
            trusted[j] = (not load_bad[i] and outcome != "rejected" and not contradicted[j] and not unbounded
                          and fusion[j].updates >= t["fusion"]["min_updates"]
                          and fusion[j].std() <= max_std and fusion[j].mean <= mu_max)
            out[f"mz_tyre_{w}"][i], out[f"fy_{w}"][i], out[f"adhesion_fraction_{w}"][i] = mz, fy, lam
            out[f"mu_potential_fy_{w}"][i] = mu_fy
            out[f"mu_potential_{w}"][i], out[f"mu_potential_std_{w}"][i] = fusion[j].mean, fusion[j].std()
    return out


def cpp_step_times(config_path, df: pd.DataFrame) -> dict:
    """Run estimator_step_bench over the rows (raw float64, INPUT_COLUMNS order)."""
    binary = cpp_bench_binary()
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "inputs.f64")
        np.ascontiguousarray(df[list(INPUT_COLUMNS)].to_numpy(np.float64)).tofile(path)
        text = subprocess.run([str(binary), str(config_path), path], check=True, capture_output=True,
                              text=True).stdout
    return {k: float(v) for k, v in (line.split() for line in text.strip().splitlines())}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=1_000_000)
    parser.add_argument("--numpy-samples", type=int, default=100_000,
                        help="rows for the NumPy implementation and the agreement check (its loop is slow)")
    parser.add_argument("--step-rows", type=int, default=20_000, help="rows for the per-row Estimator.step loop")
    parser.add_argument("--scenario", default="steady_high_mu")
    parser.add_argument("--json", action="store_true", help="also print the figures as one JSON line")
    args = parser.parse_args()
    doc = benchmark_document()
    config = config_from_mapping(doc, "bundled config without " + ", ".join(SEAM_MONITORS))
    n = args.samples
    df = drive(args.scenario, n)

    bundled = cpp_step_times(tyrefric.default_config_path(), df)
    # The calibrated table (the configuration the accuracy scorecard recommends): its inversion is
    # iterative, the brush's closed form, so its step is the slow path (docs/benchmarks.md).
    bundled_calibrated = cpp_step_times(tyrefric.default_config_path().with_name(CALIBRATED_CONFIG), df)
    with tempfile.TemporaryDirectory() as tmp:
        path = pathlib.Path(tmp) / "bench.toml"
        path.write_text(to_toml(doc))
        cpp = cpp_step_times(path, df)

    def timed_run(columns=None):
        est = tyrefric.Estimator(config)
        t0 = time.perf_counter()
        result = est.run(df, columns=columns)
        return result, (time.perf_counter() - t0) / n * 1e9

    out, run_ns = timed_run()
    _, run_few_ns = timed_run(FEW_COLUMNS)
    _, run_none_ns = timed_run([])

    rows = df.iloc[: args.step_rows]
    records = rows[list(INPUT_COLUMNS)].to_dict("records")
    stepper = tyrefric.Estimator(config)
    t0 = time.perf_counter()
    for rec in records:
        stepper.step(rec)
    step_loop_ns = (time.perf_counter() - t0) / len(records) * 1e9

    m = min(args.numpy_samples, n)
    sub = df.iloc[:m]
    t0 = time.perf_counter()
    ref = numpy_estimate(config, sub)
    numpy_ns = (time.perf_counter() - t0) / m * 1e9

    head = out.iloc[:m]
    diffs = {c: float(np.max(np.abs(head[c].to_numpy() - ref[c]))) for c in ref}
    monitor_faults = int(Flag.tie_rod_offset_drift | Flag.tie_rod_clipping | Flag.amplifier_reset
                         | Flag.wheel_load_implausible | Flag.signal_stuck | Flag.signal_jump | Flag.time_base_fault
                         | Flag.longitudinal_slip | Flag.kinematics_inconsistent)
    flags = head[["flags_fl", "flags_fr"]].to_numpy().astype(np.uint32)
    fired = float(np.mean(np.any(flags & np.uint32(monitor_faults), axis=1)))
    accepted = float(np.mean(flags & np.uint32(int(Flag.measurement_accepted)) != 0))

    print(f"drive: {args.scenario} repeated to {n} rows at {1 / (df['t'].iloc[1] - df['t'].iloc[0]):.0f} Hz; "
          f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs")
    print(f"configuration: the bundled car without the {' and '.join(SEAM_MONITORS)} monitors (the seams "
          "of the repeated drive trip them), except where it says 'bundled'")
    for name, c in (("C++ step(), bundled config", bundled), ("C++ step(), bundled calibrated", bundled_calibrated),
                    ("C++ FrictionEstimator::step()", cpp)):
        print(f"{name:31s} p50 {c['step_p50_ns']:7.0f} ns  p90 {c['step_p90_ns']:7.0f} ns  "
              f"p99.9 {c['step_p999_ns']:7.0f} ns  mean {c['step_mean_ns']:7.0f} ns  ({c['samples']:.0f} steps, "
              f"each timed; clock overhead {c['clock_overhead_ns']:.0f} ns included)")
    print(f"Estimator.run                   {run_ns:9.0f} ns/sample  ({n} rows, {len(out.columns)} output columns)")
    print(f"Estimator.run, {len(FEW_COLUMNS)} columns         {run_few_ns:9.0f} ns/sample  ({', '.join(FEW_COLUMNS)})")
    print(f"Estimator.run, no columns       {run_none_ns:9.0f} ns/sample  (the loop and the steps alone)")
    print(f"NumPy implementation            {numpy_ns:9.0f} ns/sample  ({m} rows)")
    print(f"per-row Estimator.step loop     {step_loop_ns:9.0f} ns/sample  ({len(records)} rows)")
    print(f"ratio NumPy / Estimator.run            {numpy_ns / run_ns:8.1f}x  (goal >= 10)")
    print(f"ratio step loop / Estimator.run        {step_loop_ns / run_ns:8.1f}x  (goal >= 50)")
    print(f"ratio Estimator.run / C++ step mean    {run_ns / cpp['step_mean_ns']:8.2f}x  "
          f"(run overhead {run_ns - cpp['step_mean_ns']:.0f} ns/sample; writing the outputs "
          f"{run_ns - run_none_ns:.0f} ns/sample)")
    print(f"samples accepted by the fusion {accepted:.1%}; with a monitor fault {fired:.1%}")
    for name, value in diffs.items():
        print(f"max |C++ - NumPy| {name:24s} {value:.3e}")
    ok = all(v <= TOLERANCE for v in diffs.values())
    print(f"agreement: {'yes' if ok else 'NO'} (tolerance {TOLERANCE:g} on every column above, {m} rows)")
    if args.json:
        print(json.dumps({
            "samples": n, "numpy_samples": m, "step_rows": len(records), "load_average": os.getloadavg()[0],
            "step_bundled_ns": bundled, "step_bundled_calibrated_ns": bundled_calibrated, "step_ns": cpp, "run_ns": run_ns, "run_few_columns_ns": run_few_ns,
            "run_no_columns_ns": run_none_ns, "numpy_ns": numpy_ns, "step_loop_ns": step_loop_ns,
            "max_abs_difference": diffs, "agreement": ok, "accepted_share": accepted, "monitor_fault_share": fired}))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
