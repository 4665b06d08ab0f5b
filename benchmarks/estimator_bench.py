"""Estimator benchmark: C++ step() median time per sample, and Estimator.run over 1 M samples
against a straightforward NumPy implementation of the same equations, printed as ratios in
one run. The NumPy version is vectorised wherever the equations allow; the two recursive
parts (yaw-acceleration low-pass, per-wheel Kalman fusion) are plain Python loops, as anyone
would first write them. It also cross-checks that both give the same numbers.

    python benchmarks/estimator_bench.py [--samples 1000000]

Needs the C++ build (build/cpp from scripts/test.sh, or it configures build/bench itself).
"""

from __future__ import annotations

import argparse
import math
import pathlib
import subprocess
import sys
import time

import numpy as np
import pandas as pd

import tyrefric
from tyrefric import brush, geometry, vehicle

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent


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


def samples(config, n: int, seed: int = 1) -> pd.DataFrame:
    """A steady 12 m/s, R 40 m corner at mu 0.8 with sensor noise (every sample observable)."""
    d = config.to_dict()
    p = d["vehicle"]
    vx, radius, mu, c_alpha = 12.0, 40.0, 0.8, 70000.0
    r = vx / radius
    ay = vx * r
    delta = p["wheelbase"] / radius
    loads = vehicle.load_transfer_wheel_loads(config, ay)
    fz = np.array([loads["fz_fl"], loads["fz_fr"]])
    fy = p["mass"] * ay * p["cg_to_rear_axle"] / (p["wheelbase"] * math.cos(delta)) * fz / fz.sum()
    a = vehicle.half_contact_length(config, fz)["half_length"]
    lam = np.cbrt(1.0 - fy / (mu * fz))
    tyre = brush.forward(mu, fz, a, np.arctan((1.0 - lam) * 3.0 * mu * fz / c_alpha), c_alpha)
    arm = vehicle.arm_angle_from_wheel_load(config, fz)
    force = [float(geometry.tie_rod_force(config, s, fy[i], tyre.mz[i], fz[i], delta, arm[i]))
             for i, s in enumerate(("fl", "fr"))]
    sensor = vehicle.sensor_velocity(config, vx, 0.0, r)
    rng = np.random.default_rng(seed)
    return pd.DataFrame({
        "t": np.arange(n) * 0.001,
        "steering_wheel_angle": np.full(n, delta * d["steering"]["ratio"]),
        "ay": ay + 0.01 * rng.standard_normal(n),
        "yaw_rate": np.full(n, r),
        "vx_sensor": np.full(n, float(sensor["vx_sensor"])),
        "vy_sensor": np.full(n, float(sensor["vy_sensor"])),
        "tie_rod_force_fl": force[0] + 5.0 * rng.standard_normal(n),
        "tie_rod_force_fr": force[1] + 5.0 * rng.standard_normal(n),
        "arm_angle_fl": np.full(n, float(arm[0])),
        "arm_angle_fr": np.full(n, float(arm[1])),
    })


# ---- the same equations in NumPy (docs/method.md 2-6) ------------------------------------------

def _unit(v):
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _rotate(axis, angle, v):
    """Rodrigues: rotate rows of v about unit axis rows by angle."""
    c, s = np.cos(angle)[:, None], np.sin(angle)[:, None]
    return v * c + np.cross(axis, v) * s + axis * np.sum(axis * v, axis=1, keepdims=True) * (1 - c)


def numpy_corner(points, side, arm_angle, steer, tie_rod_force, fy, fz):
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

    def upright(x):
        offset = _rotate(q_axis, q_angle, np.tile(x - P["lower_ball_joint"], (n, 1)))
        return a2 + _rotate(e, steer, offset)

    c = upright(P["contact_patch_centre"])
    s = upright(P["steering_arm_ball_joint"])
    r0 = P["rack_inner_joint"]
    length = np.linalg.norm(P["steering_arm_ball_joint"] - r0)
    reach = np.sqrt(length**2 - (s[:, 0] - r0[0]) ** 2 - (s[:, 2] - r0[2]) ** 2)
    ya, yb = s[:, 1] - reach, s[:, 1] + reach
    ry = np.where(np.abs(ya - r0[1]) <= np.abs(yb - r0[1]), ya, yb)
    rack = np.column_stack([np.full(n, r0[0]), ry, np.full(n, r0[2])])
    u = (s - rack) / length
    lever = np.sum(e * np.cross(s - a2, -u), axis=1)
    total = tie_rod_force * lever
    caster = np.sum(e * np.cross(c - a2, np.column_stack([np.zeros(n), fy, np.zeros(n)])), axis=1)
    mz = (total - caster) / e[:, 2]
    caster_angle = np.arctan2(-e[:, 0], e[:, 2])
    return mz, total, caster, caster_angle


def numpy_inversion(fy, mz, fz, a, tuning):
    sd = tuning["input_std"]
    mu_used = np.abs(fy) / fz
    with np.errstate(divide="ignore", invalid="ignore"):
        trail = -mz / fy
        rho = np.clip(trail / a, 0.0, 1.0 / 3.0)
        lam = np.minimum(1.0, np.cbrt(3.0 * rho))
        for _ in range(60):  # Newton on l^3 - rho (1 + l + l^2) = 0
            p = lam**3 - rho * (1 + lam + lam**2)
            dp = 3 * lam**2 - rho * (1 + 2 * lam)
            lam = np.clip(np.where(dp > 0, lam - p / dp, lam), 0.0, 1.0)
        mu_fy = np.abs(fy) / (fz * (1 - lam**3))
        kk = 3 * (1 + lam + lam**2) / ((1 - lam) * (3 + 2 * lam + lam**2))
        k_rho = 3 * lam**3 / ((1 - lam) * (3 + 2 * lam + lam**2))
        rel = np.sqrt(((1 - k_rho) / fy * sd["lateral_force"]) ** 2 + (kk / (fy * a) * sd["aligning_moment"]) ** 2
                      + (sd["wheel_load"] / fz) ** 2 + (k_rho / a * sd["half_length"]) ** 2)
        sigma = mu_fy * rel
        sliding = lam < tuning["adhesion_min"]
        mu = np.where(sliding, mu_used, mu_fy)
        sigma = np.where(sliding, mu_used * np.hypot(sd["lateral_force"] / fy, sd["wheel_load"] / fz), sigma)
    ok = ((np.abs(fy) >= tuning["min_lateral_force"]) & (trail >= 0) & (trail / a <= 1 / 3)
          & (lam <= tuning["adhesion_max"]) & (mu_used >= tuning["min_mu_used"]) & np.isfinite(sigma))
    return np.where(ok, mu, 0.0), np.where(ok, sigma, 0.0), ok, lam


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


def numpy_fusion(t, z, sigma, ok, f):
    mean, var = f["initial_mu"], f["initial_std"] ** 2
    q2, gate2, follow, floor = f["process_noise_per_sqrt_s"] ** 2, f["outlier_gate_sigma"] ** 2, f["follow_time_s"], \
        max(f["min_std"], 1e-6)
    out = np.empty_like(z)
    gated_t = gated_s = gated_w = 0.0
    for i in range(z.size):  # recursive: a Python loop
        dt = t[i] - t[i - 1] if i else 0.0
        var = min(var + q2 * dt, 100.0)
        if ok[i]:
            rr = max(sigma[i], floor) ** 2
            kappa = min(0.9, -math.expm1(-3 * dt / follow))
            var = max(var, kappa / (1 - kappa) * rr)
            nu = z[i] - mean
            if nu * nu > gate2 * (var + rr):
                gated_t += dt
                gated_s += z[i] / rr
                gated_w += 1 / rr
                if gated_t >= 0.5 * follow:
                    mean, var = gated_s / gated_w, rr
                    gated_t = gated_s = gated_w = 0.0
            else:
                gated_t = gated_s = gated_w = 0.0
                gain = var / (var + rr)
                mean += gain * nu
                var *= 1 - gain
        out[i] = mean
    return out


def numpy_estimate(config, df: pd.DataFrame) -> dict:
    d = config.to_dict()
    p, tuning, sensors = d["vehicle"], d["estimator"], d["sensors"]
    t = df["t"].to_numpy()
    r = df["yaw_rate"].to_numpy()
    delta = df["steering_wheel_angle"].to_numpy() / d["steering"]["ratio"]
    xs, ys = sensors["optical_sensor_position"]
    vx = df["vx_sensor"].to_numpy() + r * ys
    rdot = numpy_yaw_acceleration(t, r, tuning["yaw_acceleration_cutoff_hz"])
    fy_front = (p["mass"] * df["ay"].to_numpy() * p["cg_to_rear_axle"] + p["yaw_inertia"] * rdot) / (
        p["wheelbase"] * np.cos(delta))
    table = sensors["wheel_load"]
    fz = {w: np.interp(df[f"arm_angle_{w}"].to_numpy(), table["arm_angles"], table["loads"]) for w in ("fl", "fr")}
    foot = d["tyre"]["footprint"]
    out = {}
    for w, side in (("fl", "left"), ("fr", "right")):
        fy = fy_front * fz[w] / (fz["fl"] + fz["fr"])
        mz, total, caster, _ = numpy_corner(d["suspension"][side], side, df[f"arm_angle_{w}"].to_numpy(), delta,
                                            df[f"tie_rod_force_{w}"].to_numpy(), fy, fz[w])
        a = np.interp(fz[w], foot["fz"], foot["values"])
        mu, sigma, ok, lam = numpy_inversion(fy, mz, fz[w], a, tuning)
        ok &= vx >= tuning["min_speed"]
        out[f"mz_tyre_{w}"], out[f"adhesion_fraction_{w}"] = mz, lam
        out[f"mu_potential_sample_{w}"] = mu
        out[f"mu_potential_{w}"] = numpy_fusion(t, mu, sigma, ok, tuning["fusion"])
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=1_000_000)
    args = parser.parse_args()
    config = tyrefric.load_config()

    binary = cpp_bench_binary()
    text = subprocess.run([str(binary), str(tyrefric.default_config_path()), str(args.samples)], check=True,
                          capture_output=True, text=True).stdout
    cpp = dict(line.split() for line in text.strip().splitlines())
    step_ns = float(cpp["step_median_ns"])

    df = samples(config, args.samples)
    est = tyrefric.Estimator(config)
    t0 = time.perf_counter()
    out = est.run(df)
    run_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    ref = numpy_estimate(config, df)
    numpy_s = time.perf_counter() - t0

    diffs = {c: float(np.max(np.abs(out[c].to_numpy() - ref[c])))
             for c in ("mz_tyre_fl", "adhesion_fraction_fr", "mu_potential_fl", "mu_potential_fr")}
    diffs["mu_potential_fy_fl (per sample)"] = float(np.max(np.abs(out["mu_potential_fy_fl"] - ref["mu_potential_sample_fl"])))
    n = args.samples
    print(f"samples                               {n}")
    print(f"C++ step() median                     {step_ns:9.1f} ns/sample  (p90 {float(cpp['step_p90_ns']):.1f})")
    print(f"Estimator.run (C++ loop, from Python) {run_s:9.3f} s  = {run_s / n * 1e9:9.1f} ns/sample")
    print(f"NumPy implementation                  {numpy_s:9.3f} s  = {numpy_s / n * 1e9:9.1f} ns/sample")
    print(f"ratio NumPy / Estimator.run           {numpy_s / run_s:9.1f}")
    print(f"ratio Estimator.run / C++ step        {run_s / n * 1e9 / step_ns:9.2f}")
    for name, value in diffs.items():
        print(f"max |C++ - NumPy| {name:28s} {value:.3e}")
    ok = all(v < 1e-6 for v in diffs.values())
    print("agreement:", "yes" if ok else "NO")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
