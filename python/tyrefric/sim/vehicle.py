"""Two-track vehicle model (longitudinal, lateral, yaw) with a path-following driver.

Planar rigid body, ISO 8855 axes, state in the body frame at the CG: vx, vy, r, plus the
ground-plane pose X, Y, ψ. Four wheels at (±track/2, l_F | −l_R); the front wheels steer by
δ (both the same, no Ackermann: the estimator's default δ_w = δ, docs/method.md 3). Slip angles
are exact, α_i = δ_i − atan2(v_y,i, v_x,i): no small-angle assumption in the truth.

Loads are quasi-static (no roll or pitch degrees of freedom): static axle loads plus
longitudinal transfer m·ax·h/L and lateral transfer k·m·ay·h/t_w per axle with the
roll-stiffness share k (docs/method.md 2), using the accelerations of the previous step (the
algebraic loop of load ↔ force is broken by one step, 2 ms, far below the ≈ 0.3 s of
the load transfer's roll dynamics that this model leaves out).

Coasting with the clutch disengaged (docs/method.md 9): rolling resistance −f_r·Fz at each
wheel (in the wheel plane) and aerodynamic drag ½ρ·c_dA·V² against the velocity. The
tyres are in pure lateral slip. Before t = 0 a pre-roll at held speed (an ideal force
along x, not recorded) lets the driver trim the car onto its circle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Dict, Optional

import numpy as np

GRAVITY = 9.80665  # [m/s^2]
WHEELS = ("fl", "fr", "rl", "rr")


@dataclass(frozen=True)
class SimulatedCar:
    """The simulated car's rigid-body and steering parameters (SI), read from the estimator
    config it drives; not the C++ vehicle::VehicleParameters the estimator uses."""

    mass: float             # [kg]
    yaw_inertia: float      # [kg m^2]
    cg_to_front: float      # l_F [m]
    cg_to_rear: float       # l_R [m]
    cg_height: float        # h [m]
    track: float            # t_w [m]
    front_roll_share: float  # k_F [-]
    steering_ratio: float   # i_s [-]
    rolling_radius: float   # r_dyn [m]

    @property
    def wheelbase(self) -> float:
        return self.cg_to_front + self.cg_to_rear

    @classmethod
    def from_config(cls, vehicle_config: dict) -> "SimulatedCar":
        v = vehicle_config["vehicle"]
        return cls(mass=v["mass_kg"], yaw_inertia=v["yaw_inertia_kgm2"], cg_to_front=v["cg_to_front_axle_m"],
                   cg_to_rear=v["cg_to_rear_axle_m"], cg_height=v["cg_height_m"], track=v["track_width_m"],
                   front_roll_share=v["front_roll_stiffness_share"], steering_ratio=vehicle_config["steering"]["ratio"],
                   rolling_radius=vehicle_config["tyre"]["dynamic_rolling_radius_m"])

    def wheel_positions(self):
        """(x, y) of each wheel's contact point from the CG, body frame [m]."""
        half = 0.5 * self.track
        return ((self.cg_to_front, half), (self.cg_to_front, -half), (-self.cg_to_rear, half), (-self.cg_to_rear, -half))


@dataclass(frozen=True)
class CirclePath:
    """Circle to follow: centre (x, y) [m], radius [m], direction +1 counter-clockwise / -1 clockwise."""

    centre: tuple
    radius: float
    direction: int


@dataclass(frozen=True)
class SteerRamp:
    """Open-loop steering ramp (the thesis' ramp steer): from ``start_s`` the road-wheel angle
    grows by ``rate_rad_s`` in the turning direction, starting from the controller's angle."""

    start_s: float
    rate_rad_s: float


@dataclass(frozen=True)
class WheelSteer:
    """How each wheel's true steer angle follows the driver's road-wheel angle delta:
    delta_w = delta -/+ toe_in (fl/fr) - compliance * Fy_w (a lateral force steers the wheel
    out of the turn; Fy of the previous step, 1 ms earlier). Rear wheels: 0."""

    toe_in: tuple = (0.0, 0.0)     # fl, fr [rad], > 0 points the wheel's front inboard
    compliance: float = 0.0        # [rad/N]

    def angles(self, delta: float, fy) -> np.ndarray:
        c = self.compliance
        return np.array([delta - self.toe_in[0] - c * fy[0], delta + self.toe_in[1] - c * fy[1], 0.0, 0.0])


def simulate_vehicle(params: SimulatedCar, resistance, driver, tyre, surface, path: CirclePath,
                     speed0: float, duration_s: float, step_s: float, preroll_s: float,
                     ramp: Optional[SteerRamp] = None,
                     progress: Optional[Callable[[float], None]] = None,
                     wheel_steer: Optional[WheelSteer] = None,
                     relaxation_length: Optional[Callable[[np.ndarray], np.ndarray]] = None) -> Dict[str, np.ndarray]:
    """Integrate the drive (Heun, fixed step). Returns per-step truth arrays from t = 0.

    ``relaxation_length(fz) -> sigma [m]`` (None: off) makes each tyre's slip angle a state,
    d alpha / dt = |u_w| / sigma (alpha_kinematic - alpha) (Pacejka 2006 ch. 7, first order)."""
    wheel_steer = wheel_steer or WheelSteer()
    m, iz = params.mass, params.yaw_inertia
    lf, lr, h, tw, kf = params.cg_to_front, params.cg_to_rear, params.cg_height, params.track, params.front_roll_share
    wb = params.wheelbase
    pos = params.wheel_positions()
    wx = np.array([p[0] for p in pos])
    wy = np.array([p[1] for p in pos])
    fz_static = np.array([m * GRAVITY * lr / (2 * wb)] * 2 + [m * GRAVITY * lf / (2 * wb)] * 2)
    fr_coef = resistance.rolling_resistance_coefficient
    drag_k = 0.5 * resistance.air_density_kg_m3 * resistance.drag_area_m2
    d = path.direction
    cx, cy = path.centre

    # Initial pose: on the circle at angle 0 from its centre, heading along the tangent.
    X, Y = cx + path.radius, cy
    psi = d * 0.5 * math.pi
    vx, vy, r = speed0, 0.0, d * speed0 / path.radius
    delta = d * math.atan(wb / path.radius)
    integral = 0.0
    ax_prev, ay_prev = 0.0, 0.0

    n_pre = int(round(preroll_s / step_s))
    n = int(round(duration_s / step_s)) + 1
    rec = {k: np.empty(n) for k in ("t", "x", "y", "yaw", "vx", "vy", "yaw_rate", "ax", "ay", "delta")}
    for k in ("fz", "fy", "mz", "alpha", "surface_mu", "wheel_x", "wheel_y", "fx", "steer", "alpha_kinematic"):
        rec[k] = np.empty((n, 4))
    ramp_delta0: Optional[float] = None

    def loads(ax: float, ay: float) -> np.ndarray:
        dlong = m * ax * h / (2 * wb)          # per wheel; ax < 0 moves load to the front
        dlat_f = kf * m * ay * h / tw          # per front wheel; ay > 0 loads the right side
        dlat_r = (1 - kf) * m * ay * h / tw
        fz = fz_static + np.array([-dlong - dlat_f, -dlong + dlat_f, dlong - dlat_r, dlong + dlat_r])
        return np.maximum(fz, 1.0)

    def dynamics(vx, vy, r, delta, fz, mu, hold, alpha_state, fy_prev):
        u = vx - r * wy
        w = vy + r * wx
        steer = wheel_steer.angles(delta, fy_prev)
        alpha_kin = steer - np.arctan2(w, u)
        if relaxation_length is None:
            alpha, dalpha = alpha_kin, np.zeros(4)
        else:
            # Wheel-plane speed of each wheel over its relaxation length.
            rate = np.abs(u * np.cos(steer) + w * np.sin(steer)) / relaxation_length(fz)
            alpha, dalpha = alpha_state, rate * (alpha_kin - alpha_state)
        fy, mz = tyre.forces(alpha, fz, mu)
        fx = -fr_coef * fz * np.sign(u)
        c, s = np.cos(steer), np.sin(steer)
        fxb = fx * c - fy * s
        fyb = fx * s + fy * c
        speed = math.hypot(vx, vy)
        drag = drag_k * speed * speed
        sum_fx = float(fxb.sum()) - (drag * vx / speed if speed > 0 else 0.0)
        sum_fy = float(fyb.sum()) - (drag * vy / speed if speed > 0 else 0.0)
        yaw_moment = float((wx * fyb - wy * fxb).sum())
        ax = sum_fx / m
        ay = sum_fy / m
        dvx = 0.0 if hold else ax + r * vy
        dvy = ay - r * vx
        dr = yaw_moment / iz
        return dvx, dvy, dr, ax, ay, alpha, fy, mz, fx, steer, alpha_kin, dalpha

    alpha_state = wheel_steer.angles(delta, np.zeros(4)) - np.arctan2(
        np.array([vy + r * x for x in wx]), np.array([vx - r * y for y in wy]))
    fy_prev = np.zeros(4)
    total = n_pre + n
    report_every = max(1, total // 50)
    for k in range(-n_pre, n):
        t = k * step_s
        hold = k < 0
        # Wheel contact points on the ground -> surface mu per wheel.
        cpsi, spsi = math.cos(psi), math.sin(psi)
        gx = X + cpsi * wx - spsi * wy
        gy = Y + spsi * wx + cpsi * wy
        mu = surface.mu_at(gx, gy)
        fz = loads(ax_prev, ay_prev)

        # Driver: circle follower (yaw-rate PI around a curvature demand), or the open-loop ramp.
        speed = math.hypot(vx, vy)
        rho = math.hypot(X - cx, Y - cy)
        theta = math.atan2(Y - cy, X - cx)
        heading_path = theta + d * 0.5 * math.pi
        heading_err = math.atan2(math.sin(heading_path - (psi + math.atan2(vy, vx))),
                                 math.cos(heading_path - (psi + math.atan2(vy, vx))))
        kappa = d * (1.0 / path.radius + driver.path_gain * (rho - path.radius)) + driver.heading_gain * heading_err
        r_err = kappa * speed - r
        if ramp is not None and t >= ramp.start_s:
            if ramp_delta0 is None:
                ramp_delta0 = delta
            target = ramp_delta0 + d * ramp.rate_rad_s * (t - ramp.start_s)
        else:
            integral += driver.yaw_rate_integral_gain * r_err * step_s
            target = math.atan(wb * kappa) + driver.yaw_rate_gain * r_err + integral
        max_change = driver.steering_rate_limit * step_s
        delta += min(max(target - delta, -max_change), max_change)

        # Heun step.
        d1 = dynamics(vx, vy, r, delta, fz, mu, hold, alpha_state, fy_prev)
        vx1, vy1, r1 = vx + step_s * d1[0], vy + step_s * d1[1], r + step_s * d1[2]
        d2 = dynamics(vx1, vy1, r1, delta, fz, mu, hold, alpha_state + step_s * d1[11], fy_prev)
        if k >= 0:
            i = k
            rec["t"][i] = t
            rec["x"][i], rec["y"][i], rec["yaw"][i] = X, Y, psi
            rec["vx"][i], rec["vy"][i], rec["yaw_rate"][i] = vx, vy, r
            rec["ax"][i], rec["ay"][i], rec["delta"][i] = d1[3], d1[4], delta
            rec["fz"][i], rec["alpha"][i], rec["fy"][i], rec["mz"][i], rec["fx"][i] = fz, d1[5], d1[6], d1[7], d1[8]
            rec["surface_mu"][i], rec["wheel_x"][i], rec["wheel_y"][i] = mu, gx, gy
            rec["steer"][i], rec["alpha_kinematic"][i] = d1[9], d1[10]
        # Pose from the body velocities (trapezoidal).
        vx_n = vx + 0.5 * step_s * (d1[0] + d2[0])
        vy_n = vy + 0.5 * step_s * (d1[1] + d2[1])
        r_n = r + 0.5 * step_s * (d1[2] + d2[2])
        psi_n = psi + 0.5 * step_s * (r + r_n)
        psi_m = 0.5 * (psi + psi_n)
        vxm, vym = 0.5 * (vx + vx_n), 0.5 * (vy + vy_n)
        X += step_s * (vxm * math.cos(psi_m) - vym * math.sin(psi_m))
        Y += step_s * (vxm * math.sin(psi_m) + vym * math.cos(psi_m))
        vx, vy, r, psi = vx_n, vy_n, r_n, psi_n
        alpha_state = alpha_state + 0.5 * step_s * (d1[11] + d2[11])
        fy_prev = d1[6]
        ax_prev, ay_prev = 0.5 * (d1[3] + d2[3]), 0.5 * (d1[4] + d2[4])
        if progress is not None and (k + n_pre) % report_every == 0:
            progress((k + n_pre) / total)
    return rec
