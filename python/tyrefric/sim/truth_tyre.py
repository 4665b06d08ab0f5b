"""Truth tyres of the simulator: the Magic Formula (default) and the thesis' brush model.

The truth must not be only the estimator's own model, so the default is a Magic Formula
tyre read from a property file (``tyrefric.magic_formula``, C++), whose aligning moment
carries the residual torque the brush lacks (issue 8). The stiff-carcass parabolic brush
(``tyrefric.brush``, C++) is the option that matches the estimator's assumptions exactly.

Both are evaluated in C++; this module only maps the surface μ to each model's friction
input and names the outputs. Surface μ means the tyre's friction coefficient at its
nominal load on that surface: for the MF the friction scaling is μ / μ_MF(FNOMIN), and
the truth μ per sample is the MF's own load-dependent |PDY1 + PDY2·dfz|·LMUY·scaling.

Sides. A property file names the side it was measured on (``TYRESIDE``, 'LEFT' when absent).
Mounted there the tyre is the file; on the other side it is its mirror image (the file's
asymmetric coefficients negated, ``MagicFormulaTyre.mounted_on``), so that
Fy_other(α) = −Fy(−α) and Mz_other(α) = −Mz(−α). Wheels fl, rl are left, fr, rr right.
Slip-angle sign: the file's ISO-W slip angle is the negative of ours (docs/method.md 0: α > 0
gives Fy > 0); the C++ evaluator converts (α_ISO = −α), Fy and Mz are the same quantities.
"""

from __future__ import annotations

import pathlib
import re
from dataclasses import dataclass
from typing import Dict, Mapping, Optional

import numpy as np

from tyrefric import _core

#: Which side each wheel index (fl, fr, rl, rr) is on.
WHEEL_SIDES = ("left", "right", "left", "right")

#: A worn tyre (issue 11 scorecard): cornering stiffness -12 %, peak trail +15 %, residual torque
#: +20 %, as factors on the file's own LKY, LTR and LRES.
WORN_FACTORS = {"LKY": 0.88, "LTR": 1.15, "LRES": 1.20}


def _scaling_value(text: str, key: str) -> float:
    match = re.search(rf"^\s*{key}\s*=\s*([^\s$!]+)", text, re.MULTILINE | re.IGNORECASE)
    return float(match.group(1)) if match else 1.0


def worn_property_text(text: str, factors: Optional[Mapping[str, float]] = None) -> str:
    """Property-file text of the "worn" variant of a tyre: each scaling coefficient of ``factors``
    (default ``WORN_FACTORS``) multiplied onto whatever the file has (1 when it lists none)."""
    from tyrefric.magic_formula import with_scaling_coefficients

    factors = WORN_FACTORS if factors is None else factors
    return with_scaling_coefficients(text, {k: _scaling_value(text, k) * float(f) for k, f in factors.items()})


@dataclass
class TyreOutput:
    fy: np.ndarray            # lateral force [N], docs/method.md 0 sign
    mz: np.ndarray            # aligning moment [N m]
    mu: np.ndarray            # true friction coefficient at this load [-]
    apparent_trail: np.ndarray  # -Mz/Fy [m] (0 where |Fy| is tiny)
    utilisation: np.ndarray   # |Fy| / (mu Fz) [-]
    adhesion_fraction: np.ndarray  # brush lambda; for the MF the brush-equivalent (1-u)^(1/3)


class BrushTruthTyre:
    """Stiff-carcass parabolic brush with footprint half length a(Fz) and C_alpha = k a(Fz)^2."""

    name = "brush"

    def __init__(self, footprint_fz_n, footprint_half_length_m, cornering_stiffness_n_per_rad: float,
                 reference_load_n: float):
        self._fz_table = np.asarray(footprint_fz_n, dtype=float)
        self._a_table = np.asarray(footprint_half_length_m, dtype=float)
        if self._fz_table.size < 2 or np.any(np.diff(self._fz_table) <= 0):
            raise ValueError("brush truth tyre: footprint fz_n must be increasing with at least two points")
        a_ref = float(np.interp(reference_load_n, self._fz_table, self._a_table))
        # C_alpha = 2 c_p a^2 (docs/method.md 5): c_p fixed by the cornering stiffness at the reference load.
        self._stiffness_per_a2 = cornering_stiffness_n_per_rad / a_ref ** 2

    def half_length(self, fz: np.ndarray) -> np.ndarray:
        return np.interp(fz, self._fz_table, self._a_table)

    def forces(self, alpha: np.ndarray, fz: np.ndarray, mu: np.ndarray):
        a = self.half_length(fz)
        out = _core.brush.forward_batch(mu, fz, a, alpha, self._stiffness_per_a2 * a * a)
        return out["fy"], out["mz"]

    def relaxation_length(self, fz):
        return None

    def evaluate_wheels(self, alpha, fz, mu) -> TyreOutput:
        """Per wheel (arrays of shape (n, 4), fl fr rl rr), flattened row-major; the brush is symmetric."""
        return self.evaluate(alpha, fz, mu)

    def evaluate(self, alpha, fz, mu, side: str = "left") -> TyreOutput:
        alpha, fz, mu = (np.ascontiguousarray(v, dtype=float).ravel() for v in np.broadcast_arrays(alpha, fz, mu))
        a = self.half_length(fz)
        out = _core.brush.forward_batch(mu, fz, a, alpha, self._stiffness_per_a2 * a * a)
        util = np.abs(out["fy"]) / np.maximum(mu * fz, 1e-9)
        return TyreOutput(fy=out["fy"], mz=out["mz"], mu=mu.copy(), apparent_trail=out["trail"],
                          utilisation=util, adhesion_fraction=out["adhesion_fraction"])


class MagicFormulaTruthTyre:
    """Magic Formula tyre (pure lateral slip, zero camber) from a property file."""

    name = "magic_formula"

    def __init__(self, property_file: pathlib.Path, trail_scaling: float = 1.0, residual_torque_scaling: float = 1.0,
                 mirror_other_side: bool = True, relaxation: str = "off", relaxation_length_m: float = 0.45):
        self.property_file = pathlib.Path(property_file)
        if not self.property_file.exists():
            raise ValueError(f"truth_tyre.property_file = {str(self.property_file)!r}: file not found")
        # The property file's own scaling factors adapt it (LTR: pneumatic trail, LRES: residual torque);
        # 1.0 leaves the file's own value.
        text = self.property_file.read_text()
        factors = {k: v for k, v in (("LTR", trail_scaling), ("LRES", residual_torque_scaling)) if v != 1.0}
        self.property_text = _with_scaling(text, {k: _scaling_value(text, k) * v for k, v in factors.items()})
        # The C++ tyre directly: the integration calls it with 4-element arrays every stage.
        self._tyre = _core.magic_formula.MagicFormulaTyre.from_tir_text(self.property_text, str(self.property_file))
        coefficients = self._tyre.coefficients()
        self.measured_side = str(coefficients["TYRESIDE"]).lower()
        self.mirror_other_side = mirror_other_side
        if mirror_other_side:
            self._sides = {side: self._tyre.mounted_on(side) for side in ("left", "right")}
        else:
            self._sides = {"left": self._tyre, "right": self._tyre}
        self.fnomin = float(coefficients["FNOMIN"])
        self._mu_nominal = float(self._tyre.friction_coefficient(self.fnomin, 1.0))
        self._relaxation = self._relaxation_model(coefficients, relaxation, relaxation_length_m)

    @staticmethod
    def _relaxation_model(c, mode: str, fixed_length: float):
        """sigma(Fz) [m]: PAC2002's PTY1 sin(2 atan(Fz / (PTY2 Fz0'))) R0 LFZO LSGAL (Pacejka 2006
        the PAC2002 relaxation length, as in Project Chrono's ChPac02Tire), the fixed length, or None (off)."""
        if mode == "off":
            return None
        if mode == "property_file" and c["PTY1"] > 0.0 and c["PTY2"] > 0.0:
            pty1, fz0p = c["PTY1"], c["PTY2"] * c["FNOMIN"] * c["LFZO"]
            scale = c["UNLOADED_RADIUS"] * c["LFZO"] * c["LSGAL"]
            return lambda fz: np.maximum(pty1 * np.sin(2.0 * np.arctan(np.asarray(fz) / fz0p)) * scale, 0.02)
        return lambda fz: np.full(np.shape(fz), fixed_length)

    def relaxation_length(self, fz):
        """Relaxation length [m] at load ``fz`` [N], or None when relaxation is off."""
        return None if self._relaxation is None else self._relaxation(fz)

    def scaling(self, mu_surface: np.ndarray) -> np.ndarray:
        return np.ascontiguousarray(mu_surface, dtype=float) / self._mu_nominal

    def _batch(self, alpha, fz, mu_surface, side: str = "left") -> Dict[str, np.ndarray]:
        return self._sides[side].evaluate_batch(np.ascontiguousarray(alpha, dtype=float),
                                                np.ascontiguousarray(fz, dtype=float), self.scaling(mu_surface))

    def forces(self, alpha: np.ndarray, fz: np.ndarray, mu: np.ndarray):
        """Fy, Mz of the four wheels (fl, fr, rl, rr), each with the tyre as mounted on its side."""
        fy, mz = np.empty(4), np.empty(4)
        for side, idx in (("left", [0, 2]), ("right", [1, 3])):
            out = self._batch(alpha[idx], fz[idx], mu[idx], side)
            fy[idx], mz[idx] = out["fy"], out["mz"]
        return fy, mz

    def evaluate_wheels(self, alpha, fz, mu) -> TyreOutput:
        """Per wheel: arrays of shape (n, 4) (fl, fr, rl, rr), results flattened row-major."""
        alpha, fz, mu = (np.asarray(v, dtype=float) for v in np.broadcast_arrays(alpha, fz, mu))
        parts = {side: self.evaluate(alpha[:, idx], fz[:, idx], mu[:, idx], side)
                 for side, idx in (("left", [0, 2]), ("right", [1, 3]))}
        out = {}
        for name in TyreOutput.__dataclass_fields__:
            value = np.empty(alpha.shape)
            value[:, [0, 2]] = getattr(parts["left"], name).reshape(-1, 2)
            value[:, [1, 3]] = getattr(parts["right"], name).reshape(-1, 2)
            out[name] = value.ravel()
        return TyreOutput(**out)

    def evaluate(self, alpha, fz, mu, side: str = "left") -> TyreOutput:
        """Fy, Mz, truth mu, ... with the tyre as mounted on ``side`` (broadcast, flattened)."""
        alpha, fz, mu = (np.ascontiguousarray(v, dtype=float).ravel() for v in np.broadcast_arrays(alpha, fz, mu))
        out = self._batch(alpha, fz, mu, side)
        fy = np.asarray(out["fy"])
        mu_true = np.asarray(out["mu"])
        util = np.clip(np.abs(fy) / np.maximum(mu_true * fz, 1e-9), 0.0, None)
        # Brush-equivalent adhesion fraction: the lambda a brush tyre would have at this utilisation (1 - l^3 = u).
        lam = np.cbrt(np.clip(1.0 - util, 0.0, 1.0))
        return TyreOutput(fy=fy, mz=np.asarray(out["mz"]), mu=mu_true, apparent_trail=np.asarray(out["apparent_trail"]),
                          utilisation=util, adhesion_fraction=lam)


def _with_scaling(text: str, factors: Dict[str, float]) -> str:
    """Property-file text with the given [SCALING_COEFFICIENTS] entries replaced (or added)."""
    import re

    for key, value in factors.items():
        line = f"{key:<25}= {value!r:<18}$ set by the simulation config"
        pattern = re.compile(rf"^{key}\s*=.*$", re.MULTILINE)
        if pattern.search(text):
            text = pattern.sub(line, text, count=1)
        elif "[SCALING_COEFFICIENTS]" in text:
            text = text.replace("[SCALING_COEFFICIENTS]", "[SCALING_COEFFICIENTS]\n" + line, 1)
        else:
            text = text + "\n[SCALING_COEFFICIENTS]\n" + line + "\n"
    return text


def make_truth_tyre(sim_config, vehicle_config: dict):
    """The configured truth tyre (``truth_tyre.model``)."""
    tyre_cfg = sim_config.truth_tyre
    if tyre_cfg.model == "brush":
        footprint = vehicle_config["tyre"]["footprint"]
        return BrushTruthTyre(footprint["fz_n"], footprint["half_length_m"],
                              tyre_cfg.brush_cornering_stiffness_n_per_rad, tyre_cfg.brush_reference_load_n)
    return MagicFormulaTruthTyre(tyre_cfg.property_file, tyre_cfg.trail_scaling, tyre_cfg.residual_torque_scaling,
                                 mirror_other_side=tyre_cfg.mirror_other_side, relaxation=tyre_cfg.relaxation,
                                 relaxation_length_m=tyre_cfg.relaxation_length_m)
