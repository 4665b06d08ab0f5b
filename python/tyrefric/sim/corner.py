"""The truth chain's front corner: the moment balance about each steering axis, from first principles.

This is the simulator's own rigid-body model of a McPherson corner, written independently
of the estimator's C++ corner geometry (the model the estimator inverts), vectorised over samples.
It uses only the car's design hard points (from the validated estimator configuration,
the same car) and physics:

- the lower ball joint A2 turns with the control arm about the bush axis A1r → A1f; the
  steering axis e runs from A2 to the strut mount B1;
- the upright follows A2 by the smallest rotation taking the design axis to the new one
  (the strut's own rotation about its axis is the steer angle), then turns about e by the
  true wheel steer angle δ_w;
- the **contact point is where the steered, jounced wheel touches the ground**: the lowest
  point of the wheel's circle (centre, spin axis and radius carried by the upright), not
  the design contact point carried rigidly (which leaves the ground when the wheel turns
  about an inclined axis);
- the ground forces act there in the **wheel's** frame: Fx along the wheel's heading, Fy
  perpendicular to it in the ground plane, Fz upwards, and the aligning moment Mz about the
  vertical; their moment about the axis is e · ((P − A2) × F) + e_z Mz;
- the tie rod (length fixed by the design points, inner joint on the rack line) carries that
  moment: F_TR = M / (e · ((S − A2) × u)), tension > 0, u = (S − R)/|S − R|.

The wheel-load term e · ((P − A2) × Fz e_z) is the "jacking" moment of kingpin inclination
and caster (issue 18); it is always part of the truth. Angles in rad, SI throughout.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, Mapping

import numpy as np

_EZ = np.array([0.0, 0.0, 1.0])


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _rotate(v: np.ndarray, axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Rodrigues: ``v`` turned by ``angle`` about unit ``axis`` (rows broadcast)."""
    angle = np.asarray(angle, dtype=float)[..., None]
    c, s = np.cos(angle), np.sin(angle)
    return v * c + np.cross(axis, v) * s + axis * np.sum(axis * v, axis=-1, keepdims=True) * (1.0 - c)


@dataclass(frozen=True)
class HardPoints:
    """Design positions of one front corner [m], body frame (ISO 8855, origin on the ground under
    the front-axle centre)."""

    lower_ball_joint: np.ndarray
    upper_strut_mount: np.ndarray
    control_arm_front_bush: np.ndarray
    control_arm_rear_bush: np.ndarray
    contact_patch_centre: np.ndarray
    wheel_centre: np.ndarray
    steering_arm_ball_joint: np.ndarray
    rack_inner_joint: np.ndarray

    @classmethod
    def from_mapping(cls, points: Mapping[str, object]) -> "HardPoints":
        return cls(**{k: np.asarray(points[k], dtype=float) for k in cls.__dataclass_fields__})


class CornerModel:
    """One front corner (``side`` "left"/"right") of the truth chain."""

    def __init__(self, points: HardPoints, side: str):
        if side not in ("left", "right"):
            raise ValueError(f"side = {side!r}: expected 'left' or 'right'")
        self.points, self.side = points, side
        p = points
        self._pivot = _unit(p.control_arm_front_bush - p.control_arm_rear_bush)
        lever = p.lower_ball_joint - p.control_arm_rear_bush
        # Positive arm angle lifts A2 on both sides (the sensor convention of the configuration).
        self._bump_sense = 1.0 if np.cross(self._pivot, lever)[2] > 0 else -1.0
        self._design_axis = _unit(p.upper_strut_mount - p.lower_ball_joint)
        self.tie_rod_length = float(np.linalg.norm(p.steering_arm_ball_joint - p.rack_inner_joint))
        self.wheel_radius = float(np.linalg.norm(p.wheel_centre - p.contact_patch_centre))
        # Design spin axis: perpendicular to the wheel plane through C and the wheel centre,
        # pointing outboard (the design wheel plane contains x).
        radial = _unit(p.wheel_centre - p.contact_patch_centre)
        spin = np.cross(radial, np.array([1.0, 0.0, 0.0]))
        self._design_spin = _unit(spin) * (1.0 if side == "left" else -1.0)

    # ---- kinematics ----
    def axis_pose(self, arm_angle) -> Dict[str, np.ndarray]:
        """A2 and the unit steering axis e at arm angle ``arm_angle`` [rad] (arrays of shape (n, 3))."""
        phi = np.atleast_1d(np.asarray(arm_angle, dtype=float))
        p = self.points
        a2 = p.control_arm_rear_bush + _rotate(np.broadcast_to(p.lower_ball_joint - p.control_arm_rear_bush,
                                                               phi.shape + (3,)),
                                               self._pivot, self._bump_sense * phi)
        e = _unit(p.upper_strut_mount - a2)
        return {"a2": a2, "axis": e}

    def _bump_rotation(self, e: np.ndarray, v: np.ndarray) -> np.ndarray:
        """``v`` (design offset) under the smallest rotation taking the design axis to ``e``."""
        d = self._design_axis
        k = np.cross(d, e)
        s = np.linalg.norm(k, axis=-1)
        c = np.sum(d * e, axis=-1)
        angle = np.arctan2(s, c)
        k_unit = np.where(s[..., None] > 1e-15, k / np.maximum(s, 1e-300)[..., None], np.array([1.0, 0.0, 0.0]))
        return _rotate(np.broadcast_to(v, e.shape), k_unit, angle)

    def upright_point(self, pose, design_point: np.ndarray, steer) -> np.ndarray:
        a2, e = pose["a2"], pose["axis"]
        offset = self._bump_rotation(e, design_point - self.points.lower_ball_joint)
        return a2 + _rotate(offset, e, steer)

    def upright_vector(self, pose, design_vector: np.ndarray, steer) -> np.ndarray:
        return _rotate(self._bump_rotation(pose["axis"], design_vector), pose["axis"], steer)

    def wheel(self, arm_angle, steer) -> Dict[str, np.ndarray]:
        """Wheel centre, spin axis, heading (ground plane), lateral direction and the contact point
        (lowest point of the wheel) of the steered, jounced wheel."""
        pose = self.axis_pose(arm_angle)
        steer = np.broadcast_to(np.asarray(steer, dtype=float), pose["axis"].shape[:-1])
        centre = self.upright_point(pose, self.points.wheel_centre, steer)
        spin = self.upright_vector(pose, self._design_spin, steer)
        down_in_plane = _unit(_EZ - np.sum(_EZ * spin, axis=-1, keepdims=True) * spin)
        contact = centre - self.wheel_radius * down_in_plane
        heading = np.cross(spin, _EZ) * (1.0 if self.side == "left" else -1.0)
        heading = _unit(heading * np.array([1.0, 1.0, 0.0]))
        lateral = np.cross(_EZ, heading)
        return {"pose": pose, "centre": centre, "spin": spin, "contact": contact, "heading": heading,
                "lateral": lateral, "steer": steer}

    def tie_rod(self, pose, steer) -> Dict[str, np.ndarray]:
        """Outer joint S, inner joint R on the rack line (the root nearer the design position) and
        the lever e · ((S − A2) × u) per unit tension."""
        p = self.points
        s = self.upright_point(pose, p.steering_arm_ball_joint, steer)
        r0 = p.rack_inner_joint
        reach_sq = self.tie_rod_length ** 2 - (s[..., 0] - r0[0]) ** 2 - (s[..., 2] - r0[2]) ** 2
        if np.any(reach_sq < 0):
            bad = int(np.argmax(reach_sq < 0))
            raise ValueError(f"truth corner ({self.side}): the tie rod cannot reach the rack at sample {bad} "
                             f"(steer {np.ravel(steer)[bad]:.3f} rad)")
        reach = np.sqrt(reach_sq)
        ya, yb = s[..., 1] - reach, s[..., 1] + reach
        ry = np.where(np.abs(ya - r0[1]) <= np.abs(yb - r0[1]), ya, yb)
        r = np.stack([np.full_like(ry, r0[0]), ry, np.full_like(ry, r0[2])], axis=-1)
        u = (s - r) / self.tie_rod_length
        lever = np.sum(pose["axis"] * np.cross(s - pose["a2"], u), axis=-1)
        return {"outer_joint": s, "inner_joint": r, "direction": u, "lever_arm": lever, "rack_position": ry - r0[1]}

    # ---- statics ----
    def moments(self, arm_angle, steer, fx, fy, fz, mz) -> Dict[str, np.ndarray]:
        """Moments about the steering axis [N m] of the ground forces on the wheel and the tie-rod
        force [N] that balances them. ``fy`` in the wheel's lateral direction (docs/method.md 0 sign),
        ``fx`` along its heading, ``fz`` up, ``mz`` about the vertical."""
        w = self.wheel(arm_angle, steer)
        pose = w["pose"]
        e, arm = pose["axis"], w["contact"] - pose["a2"]
        fx, fy, fz, mz = (np.broadcast_to(np.asarray(v, dtype=float), e.shape[:-1]) for v in (fx, fy, fz, mz))

        def about_axis(force):
            return np.sum(e * np.cross(arm, force), axis=-1)

        lateral = about_axis(w["lateral"] * fy[..., None])
        longitudinal = about_axis(w["heading"] * fx[..., None])
        vertical = about_axis(_EZ * fz[..., None])
        aligning = e[..., 2] * mz
        total = lateral + longitudinal + vertical + aligning
        rod = self.tie_rod(pose, w["steer"])
        return {"lateral": lateral, "longitudinal": longitudinal, "vertical": vertical, "aligning": aligning,
                "total": total, "lever_arm": rod["lever_arm"], "tie_rod_force": total / rod["lever_arm"],
                "contact_point": w["contact"], "axis": e}


def corners_from_config(estimator_config) -> Dict[str, CornerModel]:
    """Both front corners from a validated estimator configuration (``tyrefric.load_config``)."""
    suspension = estimator_config.to_dict()["suspension"]
    return {side: CornerModel(HardPoints.from_mapping(suspension[side]), side) for side in ("left", "right")}
