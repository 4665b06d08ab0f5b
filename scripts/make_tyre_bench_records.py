#!/usr/bin/env python3
"""Generate the example tyre bench records in python/tyrefric/data/bench/ with known truths.

Records (columns fz_n, slip_angle_deg, fy_n, mz_nm; docs/method.md 0 signs):

- tyre_brush_sweeps.csv: the parabolic brush (docs/method.md 5) with mu = 1.0, C_alpha = 60 kN/rad
  and half length a(Fz) = 0.045 / 0.060 / 0.075 m at 2000 / 4000 / 6000 N, so the zero-slip
  trail is t0 = a/3 exactly; slip -8 ... 8 deg (0.01 deg steps within +-1 deg), Gaussian
  noise 2 N on Fy and 0.03 N m on Mz. For ``tyrefric calibrate trail``.
- tyre_mf_sweeps.csv: the bundled Magic Formula tyre (pacejka2006_205_60R15.tir) at 3000 and
  5000 N, friction scaling 1, slip -15 ... 15 deg in 0.1 deg steps, with a ``mu`` column
  holding the formula's truth mu, noise-free. For ``tyrefric calibrate characteristic``.

The truths go to bench/tyre_truths.json. Deterministic (fixed seed and number formats).

    python3 scripts/make_tyre_bench_records.py [OUTPUT_DIR]
"""

from __future__ import annotations

import json
import pathlib
import sys

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
DEFAULT_OUT = HERE.parent / "python" / "tyrefric" / "data" / "bench"


def brush_sweeps(out: pathlib.Path) -> dict:
    from tyrefric import brush

    rng = np.random.default_rng(8)
    truth = {"mu": 1.0, "cornering_stiffness_n_per_rad": 60000.0,
             "half_length_m": {"2000": 0.045, "4000": 0.060, "6000": 0.075},
             "fy_noise_n": 2.0, "mz_noise_nm": 0.03}
    alpha_deg = np.unique(np.round(np.concatenate([np.arange(-8.0, 8.001, 0.1), np.arange(-1.0, 1.0001, 0.01)]), 4))
    lines = ["fz_n,slip_angle_deg,fy_n,mz_nm"]
    for fz_text, a in truth["half_length_m"].items():
        fz = float(fz_text)
        f = brush.forward(truth["mu"], fz, a, np.radians(alpha_deg), truth["cornering_stiffness_n_per_rad"])
        fy = f.fy + rng.normal(0.0, truth["fy_noise_n"], alpha_deg.size)
        mz = f.mz + rng.normal(0.0, truth["mz_noise_nm"], alpha_deg.size)
        lines += [f"{fz:.0f},{a_:.2f},{y:.2f},{m:.3f}" for a_, y, m in zip(alpha_deg, fy, mz)]
    (out / "tyre_brush_sweeps.csv").write_text("\n".join(lines) + "\n", encoding="utf-8")
    return truth


def mf_sweeps(out: pathlib.Path) -> dict:
    from tyrefric import magic_formula as mf

    tyre = mf.load()
    alpha_deg = np.round(np.arange(-15.0, 15.0001, 0.1), 4)
    truth = {"property_file": mf.DEFAULT_PROPERTY_FILE.name, "friction_scaling": 1.0, "mu": {}}
    lines = ["fz_n,slip_angle_deg,fy_n,mz_nm,mu"]
    for fz in (3000.0, 5000.0):
        r = tyre.evaluate(np.radians(alpha_deg), fz, 1.0)
        mu = float(r.mu[0])
        truth["mu"][f"{fz:.0f}"] = mu
        lines += [f"{fz:.0f},{a:.2f},{y:.3f},{m:.4f},{mu:.6f}" for a, y, m in zip(alpha_deg, r.fy, r.mz)]
    (out / "tyre_mf_sweeps.csv").write_text("\n".join(lines) + "\n", encoding="utf-8")
    return truth


def main(argv) -> int:
    out = pathlib.Path(argv[1]) if len(argv) > 1 else DEFAULT_OUT
    out.mkdir(parents=True, exist_ok=True)
    truths = {"tyre_brush_sweeps.csv": brush_sweeps(out), "tyre_mf_sweeps.csv": mf_sweeps(out)}
    (out / "tyre_truths.json").write_text(json.dumps(truths, indent=2, sort_keys=True) + "\n", encoding="utf-8")
    print(f"wrote tyre bench records to {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
