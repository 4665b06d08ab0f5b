#!/usr/bin/env python3
"""Generate the example bench records in python/tyrefric/data/bench/ with known true parameters.

Each record imitates one bench procedure of docs/method.md 7 (thesis 4.4) with realistic
imperfections; the true parameters used go into bench/truths.json beside the records, so
the tests know the answer without trusting the calibration code. Deterministic (fixed seeds,
fixed number formats): running it again reproduces the files byte for byte.

    python3 scripts/make_bench_records.py [OUTPUT_DIR]

Records:
- tie_rod_drift_noise.csv: 0.5 Hz, +-5000 N, 10.3 s at 200 Hz (deliberately not a whole
  number of cycles), chain in pC with offset, linear charge-amplifier drift and noise on both
  signals.
- tie_rod_multifrequency.csv: three 10 s segments at 0.5, 1 and 2 Hz, chain read in volts
  through the amplifier scale (2300 pC/V) and the KL3132's 16-bit +-10 V quantisation.
- arm_angle_multipoint.csv: u1/u2 at -45 ... 45 deg in 5 deg steps, opposed outputs with a
  small bow (nonlinearity) and noise. arm_angle_two_point.csv: differential at -40/+40 deg.
- wheel_load_hysteresis_saturation.csv: 5 sweeps up, 5 down, 100 ... 800 kg in 50 kg steps,
  scale readings jittered, joint-friction hysteresis, saturation below 200 and above 700 kg.
- contact_length_table.csv: a = k Fz^n plus measurement noise at the thesis' seven loads.
- contact_length_profiles.csv: longitudinal pressure profiles p = p0 (1 - |x/a|^m) at five loads.
- lever_arm_table.csv: a smooth lever-arm grid over steering and arm angle, exported to 1 um.
"""

from __future__ import annotations

import json
import pathlib
import sys

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
DEFAULT_OUT = HERE.parent / "python" / "tyrefric" / "data" / "bench"


def _write_csv(path: pathlib.Path, header: str, columns, formats) -> None:
    lines = [header]
    for row in zip(*columns):
        lines.append(",".join(fmt.format(v) for fmt, v in zip(formats, row)))
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")


def tie_rod(out: pathlib.Path) -> dict:
    rng = np.random.default_rng(61)
    truth = {
        "sensitivity_pc_per_n": 3.92,
        "excitation_hz": 0.5,
        "force_amplitude_n": 5000.0,
        "force_phase_rad": 0.7,
        "offset_pc": 150.0,
        "drift_pc_per_s": 25.0,
        "force_noise_n": 5.0,
        "charge_noise_pc": 30.0,
        "sample_rate_hz": 200.0,
        "duration_s": 10.3,
    }
    t = np.arange(int(round(truth["duration_s"] * truth["sample_rate_hz"]))) / truth["sample_rate_hz"]
    force_true = truth["force_amplitude_n"] * np.sin(2 * np.pi * truth["excitation_hz"] * t + truth["force_phase_rad"])
    charge = (truth["sensitivity_pc_per_n"] * force_true + truth["offset_pc"] + truth["drift_pc_per_s"] * t
              + rng.normal(0.0, truth["charge_noise_pc"], t.size))
    force = force_true + rng.normal(0.0, truth["force_noise_n"], t.size)
    _write_csv(out / "tie_rod_drift_noise.csv", "t_s,reference_force_n,chain_charge_pc", [t, force, charge],
               ["{:.3f}", "{:.2f}", "{:.2f}"])
    return truth


def tie_rod_multifrequency(out: pathlib.Path) -> dict:
    rng = np.random.default_rng(62)
    truth = {
        "sensitivity_pc_per_n": 3.92,
        "amplifier_scale_pc_per_v": 2300.0,  # = the bundled config's value
        "frequencies_hz": [0.5, 1.0, 2.0],
        "force_amplitude_n": 5000.0,
        "drift_pc_per_s": 10.0,
        "force_noise_n": 5.0,
        "charge_noise_pc": 20.0,
        "adc_bits": 16,
        "adc_range_v": 10.0,
        "sample_rate_hz": 100.0,
        "segment_duration_s": 10.0,
    }
    fs = truth["sample_rate_hz"]
    n = int(truth["segment_duration_s"] * fs)
    lsb = 2 * truth["adc_range_v"] / 2 ** truth["adc_bits"]
    columns = [[], [], [], []]
    for segment, f in enumerate(truth["frequencies_hz"]):
        t = segment * truth["segment_duration_s"] + np.arange(n) / fs
        force_true = truth["force_amplitude_n"] * np.sin(2 * np.pi * f * t)
        charge = (truth["sensitivity_pc_per_n"] * force_true + truth["drift_pc_per_s"] * (t - t[0])
                  + rng.normal(0.0, truth["charge_noise_pc"], n))
        volts = np.round(charge / truth["amplifier_scale_pc_per_v"] / lsb) * lsb
        force = force_true + rng.normal(0.0, truth["force_noise_n"], n)
        for column, values in zip(columns, (t, np.full(n, segment), force, volts)):
            column.extend(values.tolist())
    _write_csv(out / "tie_rod_multifrequency.csv", "t_s,segment,reference_force_n,chain_output_v", columns,
               ["{:.3f}", "{:d}", "{:.2f}", "{:.6f}"])
    return truth


def arm_angle(out: pathlib.Path) -> dict:
    rng = np.random.default_rng(63)
    angle = np.arange(-45.0, 45.0 + 1e-9, 5.0)
    # Bow c (theta^2 - mean theta^2): orthogonal to 1 and theta on this symmetric grid, so the
    # least-squares line is exactly the true line and the linearity error is closed-form.
    bow = 2.0e-5  # V/deg^2 on the differential output
    m2 = float(np.mean(angle ** 2))
    truth = {
        "u1_sensitivity_v_per_deg": 0.0444,
        "u2_sensitivity_v_per_deg": -0.0445,
        "u1_zero_v": 2.52,
        "u2_zero_v": 2.47,
        "bow_v_per_deg2": bow,
        "noise_v": 0.0005,
        "angles_deg": angle.tolist(),
    }
    truth["differential_sensitivity_v_per_deg"] = truth["u1_sensitivity_v_per_deg"] - truth["u2_sensitivity_v_per_deg"]
    truth["zero_offset_v"] = truth["u1_zero_v"] - truth["u2_zero_v"]
    truth["linearity_error_deg"] = bow * float(np.max(np.abs(angle ** 2 - m2))) / truth["differential_sensitivity_v_per_deg"]
    # The bow is split between the outputs (half each, opposite signs in the difference).
    u1 = (truth["u1_zero_v"] + truth["u1_sensitivity_v_per_deg"] * angle + 0.5 * bow * (angle ** 2 - m2)
          + rng.normal(0.0, truth["noise_v"], angle.size))
    u2 = (truth["u2_zero_v"] + truth["u2_sensitivity_v_per_deg"] * angle - 0.5 * bow * (angle ** 2 - m2)
          + rng.normal(0.0, truth["noise_v"], angle.size))
    _write_csv(out / "arm_angle_multipoint.csv", "angle_deg,u1_v,u2_v", [angle, u1, u2], ["{:.1f}", "{:.5f}", "{:.5f}"])
    two = np.array([-40.0, 40.0])
    diff = truth["zero_offset_v"] + truth["differential_sensitivity_v_per_deg"] * two
    _write_csv(out / "arm_angle_two_point.csv", "angle_deg,differential_v", [two, diff], ["{:.1f}", "{:.5f}"])
    return truth


def wheel_load(out: pathlib.Path) -> dict:
    rng = np.random.default_rng(64)
    truth = {
        "load_at_zero_angle_kg": 450.0,
        "slope_kg_per_deg": 16.0,
        "valid_kg": [200.0, 700.0],
        "saturated_slope_fraction": 0.1,  # outside the valid range the arm follows at 10 % of the slope
        "hysteresis_deg": 1.0,  # down minus up, from joint friction
        "noise_deg": 0.04,
        "scale_jitter_kg": 1.5,  # uniform +-, the scale reading vs the nominal load point
        "load_points_kg": np.arange(100.0, 800.0 + 1e-9, 50.0).tolist(),
        "sweeps_up": 5,
        "sweeps_down": 5,
    }
    lo, hi = truth["valid_kg"]
    slope = 1.0 / truth["slope_kg_per_deg"]

    def true_angle(load):
        inside = (np.clip(load, lo, hi) - truth["load_at_zero_angle_kg"]) * slope
        return inside + truth["saturated_slope_fraction"] * slope * (load - np.clip(load, lo, hi))

    nominal = np.asarray(truth["load_points_kg"])
    columns = [[], [], [], []]
    for sweep in range(truth["sweeps_up"] + truth["sweeps_down"]):
        up = sweep % 2 == 0  # alternate up and down, as on the bench
        points = nominal if up else nominal[::-1]
        load = points + rng.uniform(-truth["scale_jitter_kg"], truth["scale_jitter_kg"], points.size)
        angle = (true_angle(load) + (-0.5 if up else 0.5) * truth["hysteresis_deg"]
                 + rng.normal(0.0, truth["noise_deg"], points.size))
        for column, values in zip(columns, ([sweep + 1] * points.size, ["up" if up else "down"] * points.size,
                                            load.tolist(), angle.tolist())):
            column.extend(values)
    _write_csv(out / "wheel_load_hysteresis_saturation.csv", "sweep,direction,load_kg,arm_angle_deg", columns,
               ["{:d}", "{}", "{:.1f}", "{:.4f}"])
    return truth


def contact_length(out: pathlib.Path) -> dict:
    rng = np.random.default_rng(65)
    truth = {
        "power_law_k": 4.0e-4,  # m N^-n
        "power_law_n": 0.61,
        "noise_m": 0.0003,
        "fz_n": [1608.0, 2413.0, 3217.0, 4021.0, 4825.0, 5630.0, 6434.0],  # the thesis' loads
    }
    fz = np.asarray(truth["fz_n"])
    half = truth["power_law_k"] * fz ** truth["power_law_n"] + rng.normal(0.0, truth["noise_m"], fz.size)
    _write_csv(out / "contact_length_table.csv", "fz_n,contact_length_mm", [fz, 2e3 * half], ["{:.0f}", "{:.2f}"])

    profiles = {
        "shape_exponent_m": 4.0,  # p = p0 (1 - |x/a|^m): flat centre, sloping edges
        "fz_n": [2000.0, 3000.0, 4000.0, 5000.0, 6000.0],
        "peak_pressure": 100.0,
        "noise_fraction": 0.002,
        "x_step_mm": 1.0,
        "x_span_mm": 120.0,
    }
    profiles["half_length_m"] = [truth["power_law_k"] * f ** truth["power_law_n"] for f in profiles["fz_n"]]
    x = np.arange(-profiles["x_span_mm"], profiles["x_span_mm"] + 1e-9, profiles["x_step_mm"])
    columns = [[], [], []]
    for f, a in zip(profiles["fz_n"], profiles["half_length_m"]):
        u = np.abs(x * 1e-3 / a)
        p = profiles["peak_pressure"] * np.clip(1.0 - u ** profiles["shape_exponent_m"], 0.0, None)
        p = p + rng.normal(0.0, profiles["noise_fraction"] * profiles["peak_pressure"], x.size)
        for column, values in zip(columns, ([f] * x.size, x.tolist(), p.tolist())):
            column.extend(values)
    _write_csv(out / "contact_length_profiles.csv", "fz_n,x_mm,pressure", columns, ["{:.0f}", "{:.1f}", "{:.3f}"])
    truth["profiles"] = profiles
    return truth


def lever_arm(out: pathlib.Path) -> dict:
    truth = {
        # lever = c0 + c_d * delta + c_dd * delta^2 + c_p * phi  [m, deg]; M_tot per unit tension
        # of the LEFT tie rod, negative for the reference car (docs/config.md: a tension balances
        # a clockwise aligning moment; the bundled geometry gives -0.1356 m at zero steer).
        "c0_m": -0.135,
        "c_steer_m_per_deg": 4.0e-4,
        "c_steer2_m_per_deg2": 6.0e-6,
        "c_arm_m_per_deg": -6.0e-4,
        "steering_angle_deg": np.arange(-30.0, 30.0 + 1e-9, 5.0).tolist(),
        "arm_angle_deg": np.arange(-16.0, 16.0 + 1e-9, 4.0).tolist(),
        "export_resolution_m": 1e-6,
    }
    delta, phi = np.meshgrid(truth["steering_angle_deg"], truth["arm_angle_deg"], indexing="ij")
    lever = (truth["c0_m"] + truth["c_steer_m_per_deg"] * delta + truth["c_steer2_m_per_deg2"] * delta ** 2
             + truth["c_arm_m_per_deg"] * phi)
    _write_csv(out / "lever_arm_table.csv", "steering_angle_deg,arm_angle_deg,lever_arm_m",
               [delta.ravel(), phi.ravel(), lever.ravel()], ["{:.1f}", "{:.1f}", "{:.6f}"])
    return truth


def main(argv) -> int:
    out = pathlib.Path(argv[1]) if len(argv) > 1 else DEFAULT_OUT
    out.mkdir(parents=True, exist_ok=True)
    truths = {
        "tie_rod_drift_noise.csv": tie_rod(out),
        "tie_rod_multifrequency.csv": tie_rod_multifrequency(out),
        "arm_angle": arm_angle(out),
        "wheel_load_hysteresis_saturation.csv": wheel_load(out),
        "contact_length": contact_length(out),
        "lever_arm_table.csv": lever_arm(out),
    }
    (out / "truths.json").write_text(json.dumps(truths, indent=2, sort_keys=True) + "\n", encoding="utf-8")
    print(f"wrote bench records and truths.json to {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
