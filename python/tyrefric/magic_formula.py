"""Pacejka's Magic Formula tyre, pure lateral slip at zero camber (MF 5.2 and 6.1 ``.tir``).

The numerics are C++ (``tyrefric::tyre::MagicFormulaTyre``): one implementation for the
simulator's truth tyre and the calibration. Slip angles follow docs/method.md section 0
(positive alpha gives positive Fy); property files use the ISO/TYDEX slip angle of the
opposite sign, converted inside (alpha_ISO = -alpha; Fy and Mz are the same quantities in both).
``Mz = -pneumatic_trail * Fy + residual_torque``. Formats: FITTYP 6/21 or PROPERTY_FILE_FORMAT
'PAC2002'/'MF_05' use the MF 5.2 equations, FITTYP 61/62 or 'PAC2006'/'MF_61'/'MF_62' the
MF 6.1 ones. A file describes the tyre on its TYRESIDE; ``mounted_on`` gives the other side's.
``friction_scaling`` multiplies LMUY, so the truth friction coefficient of a sample is
``|PDY1 + PDY2 dfz| * LMUY * friction_scaling``.
"""

from __future__ import annotations

import os
import pathlib
import re
from dataclasses import dataclass
from typing import Dict, Mapping, Optional, Union

import numpy as np

from tyrefric import _core
from tyrefric._arrays import broadcast_named, reshape_all

_mf = _core.magic_formula

PathLike = Union[str, "os.PathLike[str]"]

#: The bundled, project-authored property file (Pacejka 2006, Table A3.1, 205/60R15).
DEFAULT_PROPERTY_FILE = pathlib.Path(__file__).resolve().parent / "data" / "pacejka2006_205_60R15.tir"


@dataclass(frozen=True)
class LateralResult:
    fy: np.ndarray  # lateral force [N]
    mz: np.ndarray  # aligning moment [N m]
    pneumatic_trail: np.ndarray  # t of the trail part [m]
    residual_torque: np.ndarray  # Mzr [N m]
    apparent_trail: np.ndarray  # -Mz/Fy [m]
    mu: np.ndarray  # truth friction coefficient [-]
    valid: np.ndarray  # bool: False for non-finite input, Fz <= 0, |alpha| >= pi/2, scaling <= 0


class MagicFormulaTyre:
    """A Magic Formula tyre loaded from a property file (``from_tir``) or its text."""

    def __init__(self, core_tyre: "_mf.MagicFormulaTyre", source: str):
        self._tyre = core_tyre
        self.source = source

    @classmethod
    def from_tir(cls, path: PathLike = DEFAULT_PROPERTY_FILE) -> "MagicFormulaTyre":
        return cls(_mf.MagicFormulaTyre.from_tir_file(os.fspath(path)), os.fspath(path))

    @classmethod
    def from_tir_text(cls, text: str, source: str = "<text>") -> "MagicFormulaTyre":
        return cls(_mf.MagicFormulaTyre.from_tir_text(text, source), source)

    @property
    def coefficients(self) -> Dict[str, float]:
        """The coefficients the evaluator uses, keyed by property-file name (FITTYP 6 or 61)."""
        return dict(self._tyre.coefficients())

    def mounted_on(self, side: str) -> "MagicFormulaTyre":
        """The tyre mounted on ``side`` ("left"/"right"): itself on its TYRESIDE, else its mirror
        image (asymmetric coefficients negated): Fy(alpha) -> -Fy(-alpha), Mz(alpha) -> -Mz(-alpha)."""
        return MagicFormulaTyre(self._tyre.mounted_on(side), f"{self.source} ({side})")

    @property
    def measured_side(self) -> str:
        """TYRESIDE of the file ("left" when absent)."""
        return str(self.coefficients["TYRESIDE"]).lower()

    @property
    def nominal_load(self) -> float:
        return float(self.coefficients["FNOMIN"])

    def evaluate(self, alpha, fz, friction_scaling=1.0) -> LateralResult:
        """Fy, Mz, trails and truth mu at slip angle ``alpha`` [rad] and load ``fz`` [N]; broadcasts."""
        shape, x = broadcast_named(alpha=alpha, fz=fz, friction_scaling=friction_scaling)
        out = self._tyre.evaluate_batch(x["alpha"], x["fz"], x["friction_scaling"])
        return LateralResult(**reshape_all(out, shape))

    def friction_coefficient(self, fz, friction_scaling=1.0):
        """Truth mu = |PDY1 + PDY2 dfz| * LMUY * friction_scaling at load ``fz`` [N]."""
        shape, x = broadcast_named(fz=fz, friction_scaling=friction_scaling)
        values = np.array([self._tyre.friction_coefficient(f, s) for f, s in zip(x["fz"], x["friction_scaling"])])
        return reshape_all({"v": values}, shape)["v"]


def with_scaling_coefficients(text: str, factors: Mapping[str, float]) -> str:
    """Property-file text with the given ``[SCALING_COEFFICIENTS]`` entries (LTR, LRES, LMUY, ...)
    replaced, or added to that section when the file does not list them."""
    for key, value in factors.items():
        if not re.fullmatch(r"L[A-Z0-9]+", key):
            raise ValueError(f"scaling coefficient {key!r}: expected a property-file scaling name such as LTR or LRES")
        value = float(value)
        if not (np.isfinite(value) and value >= 0.0):
            raise ValueError(f"scaling coefficient {key} = {value!r}: expected a finite number >= 0")
        line = f"{key:<25}= {value!r}"
        pattern = re.compile(rf"^{key}\s*=.*$", re.MULTILINE)
        if pattern.search(text):
            text = pattern.sub(line, text, count=1)
        elif "[SCALING_COEFFICIENTS]" in text:
            text = text.replace("[SCALING_COEFFICIENTS]", "[SCALING_COEFFICIENTS]\n" + line, 1)
        else:
            text = text + "\n[SCALING_COEFFICIENTS]\n" + line + "\n"
    return text


def load(path: PathLike = DEFAULT_PROPERTY_FILE, scaling: Optional[Mapping[str, float]] = None) -> MagicFormulaTyre:
    """Load a ``.tir`` property file (MF 5.2: FITTYP 6 or 21; MF 6.1: FITTYP 61), optionally with
    some of its scaling coefficients overridden (e.g. ``{"LTR": 0.5, "LRES": 0.5}``)."""
    if not scaling:
        return MagicFormulaTyre.from_tir(path)
    text = pathlib.Path(path).read_text()
    return MagicFormulaTyre.from_tir_text(with_scaling_coefficients(text, scaling), os.fspath(path))
