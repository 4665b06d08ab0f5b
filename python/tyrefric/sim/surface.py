"""Road surface map: friction coefficient as a function of position in the ground plane.

A map is a default μ plus an ordered list of patches; at a point the last patch that
contains it wins. Patches are lanes of a circular track (``Ring``: radial band around a
centre, the thesis' three-lane circle) and straight lanes (``Strip``: band of lateral
offset from a line, e.g. a μ-split along a straight). Each wheel's contact point decides
which μ applies to that wheel, so a μ-split or a lane change follows from the path.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence, Tuple

import numpy as np


@dataclass(frozen=True)
class Ring:
    """Annular lane: points whose distance from ``centre`` lies in [r_inner, r_outer) [m]."""

    centre: Tuple[float, float]
    r_inner: float
    r_outer: float
    mu: float
    name: str = "ring"

    def __post_init__(self) -> None:
        if not (0.0 <= self.r_inner < self.r_outer):
            raise ValueError(f"Ring {self.name!r}: expected 0 <= r_inner < r_outer, got {self.r_inner}, {self.r_outer}")
        _check_mu(self.mu, self.name)

    def contains(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        rho = np.hypot(x - self.centre[0], y - self.centre[1])
        return (rho >= self.r_inner) & (rho < self.r_outer)


@dataclass(frozen=True)
class Strip:
    """Straight lane: points whose signed offset left of the line through ``origin`` along
    ``heading`` [rad] lies in [offset_min, offset_max) [m]."""

    origin: Tuple[float, float]
    heading: float
    offset_min: float
    offset_max: float
    mu: float
    name: str = "strip"

    def __post_init__(self) -> None:
        if not self.offset_min < self.offset_max:
            raise ValueError(f"Strip {self.name!r}: expected offset_min < offset_max, got {self.offset_min}, {self.offset_max}")
        _check_mu(self.mu, self.name)

    def contains(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        lateral = -(x - self.origin[0]) * np.sin(self.heading) + (y - self.origin[1]) * np.cos(self.heading)
        return (lateral >= self.offset_min) & (lateral < self.offset_max)


@dataclass(frozen=True)
class Sector:
    """Angular sector of a circular track: points whose polar angle about ``centre``, measured
    counter-clockwise from +x and wrapped to [0, 2 pi), lies in [angle_start, angle_end) [rad].
    A car on a circle about the same centre crosses its edges with both front wheels at once,
    which makes a clean change of surface along the path."""

    centre: Tuple[float, float]
    angle_start: float
    angle_end: float
    mu: float
    name: str = "sector"

    def __post_init__(self) -> None:
        if not (0.0 <= self.angle_start < self.angle_end <= 2.0 * np.pi):
            raise ValueError(f"Sector {self.name!r}: expected 0 <= angle_start < angle_end <= 2 pi, got "
                             f"{self.angle_start}, {self.angle_end}")
        _check_mu(self.mu, self.name)

    def contains(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        angle = np.mod(np.arctan2(y - self.centre[1], x - self.centre[0]), 2.0 * np.pi)
        return (angle >= self.angle_start) & (angle < self.angle_end)


def _check_mu(mu: float, name: str) -> None:
    if not (np.isfinite(mu) and 0.0 < mu <= 2.0):
        raise ValueError(f"surface patch {name!r}: mu = {mu!r}, expected 0 < mu <= 2")


@dataclass(frozen=True)
class SurfaceMap:
    default_mu: float
    patches: Sequence = field(default_factory=tuple)

    def __post_init__(self) -> None:
        _check_mu(self.default_mu, "default")

    def mu_at(self, x, y) -> np.ndarray:
        """μ at ground-plane points (arrays broadcast)."""
        x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        mu = np.full(x.shape, self.default_mu)
        for patch in self.patches:
            mu = np.where(patch.contains(x, y), patch.mu, mu)
        return mu

    @classmethod
    def uniform(cls, mu: float) -> "SurfaceMap":
        return cls(default_mu=mu)


@dataclass(frozen=True)
class Disc:
    """Round patch: points within ``radius`` [m] of ``centre`` (a puddle, an oil or ice patch)."""

    centre: Tuple[float, float]
    radius: float
    mu: float
    name: str = "disc"

    def __post_init__(self) -> None:
        if not self.radius > 0.0:
            raise ValueError(f"Disc {self.name!r}: expected radius > 0, got {self.radius}")
        _check_mu(self.mu, self.name)

    def contains(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        return np.hypot(x - self.centre[0], y - self.centre[1]) < self.radius
