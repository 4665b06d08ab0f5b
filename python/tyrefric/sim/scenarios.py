"""The thesis' four test drives (docs/method.md 9, thesis ch. 5 and 7) as named, seeded scenarios.

Tracks are circles centred at the origin. The Nokian proving-ground circle (R ≈ 40 m,
thesis 5.2) is uniform; the Vantaa circle (thesis 5.3) has three lanes — inner asphalt,
middle slippery concrete, outer asphalt — modelled as rings whose radii put the lane
boundary where each drive needs it. Each drive starts coasting (clutch disengaged) at
t = 0, after an unrecorded pre-roll on its circle; the thesis' runs before the clutch
opened are not pure lateral slip and were not evaluated there either.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Dict, Optional

from tyrefric.sim.surface import Ring, Sector, SurfaceMap
from tyrefric.sim.vehicle import CirclePath, SteerRamp

HIGH_MU = 1.0   # thesis: dry asphalt (Nokian circle and Vantaa asphalt lanes), friction potential about 1.0
LOW_MU = 0.4    # thesis: wet slippery concrete at Vantaa


@dataclass(frozen=True)
class Scenario:
    name: str
    description: str
    path: CirclePath
    speed_kmh: float                 # at t = 0 (clutch disengaged)
    duration_s: float
    surface: SurfaceMap
    seed: int
    ramp: Optional[SteerRamp] = None
    # Expected surface changes for the evaluation: wheel -> (time [s] approx, mu before, mu after);
    # the measured crossing times come from the truth.
    thesis_events: Optional[Dict[str, float]] = None


def _vantaa_lanes(inner_boundary: float, outer_boundary: float) -> SurfaceMap:
    """Asphalt everywhere except the concrete lane between the two radii [m]."""
    return SurfaceMap(default_mu=HIGH_MU,
                      patches=(Ring((0.0, 0.0), inner_boundary, outer_boundary, LOW_MU, name="concrete lane"),))


SCENARIOS: Dict[str, Scenario] = {
    # Thesis 7.2.1: dry asphalt circle R ~ 40 m, clockwise, about 55 km/h when the clutch opened
    # (text: "about 55 km/h"; docs/method.md 9: 55-60 km/h decaying), 8 s record (Figs. 76-79).
    "steady_high_mu": Scenario(
        name="steady_high_mu",
        description="steady-state cornering, dry asphalt circle R 40 m, clockwise, coasting from 55 km/h",
        path=CirclePath((0.0, 0.0), 40.0, -1), speed_kmh=55.0, duration_s=8.0,
        surface=SurfaceMap.uniform(HIGH_MU), seed=1),
    # Thesis 7.2.2: wet concrete, 40 km/h, counter-clockwise; yaw rate about 18 deg/s at 40 km/h
    # gives R ~ 35 m; mu_used ~ 0.36 at the start, near the 0.4 limit, falling with speed.
    "steady_low_mu": Scenario(
        name="steady_low_mu",
        description="steady-state cornering, wet concrete (mu 0.4), R 35 m, counter-clockwise, coasting from 40 km/h",
        path=CirclePath((0.0, 0.0), 35.0, +1), speed_kmh=40.0, duration_s=6.0,
        surface=SurfaceMap.uniform(LOW_MU), seed=2),
    # Thesis 7.2.3: left wheels on the inner asphalt lane, right wheels on the concrete lane,
    # counter-clockwise at 40 km/h: the car's path runs along the lane boundary.
    "mu_split": Scenario(
        name="mu_split",
        description="mu-split cornering (left asphalt 1.0, right concrete 0.4), R 35 m, counter-clockwise, 40 km/h",
        path=CirclePath((0.0, 0.0), 35.0, +1), speed_kmh=40.0, duration_s=6.0,
        surface=_vantaa_lanes(35.0, 45.0), seed=3),
    # Thesis 7.3: counter-clockwise on the outer asphalt lane at 60 km/h, steering ramp from 5 s
    # towards the concrete middle lane; left front enters low mu at about 6.0 s, right at about 7.5 s.
    "ramp_high_to_low": Scenario(
        name="ramp_high_to_low",
        description="ramp steer from the outer asphalt lane into the concrete lane, counter-clockwise, 60 km/h",
        path=CirclePath((0.0, 0.0), 60.0, +1), speed_kmh=60.0, duration_s=10.0,
        surface=_vantaa_lanes(40.0, 59.05), seed=4,
        ramp=SteerRamp(start_s=5.0, rate_rad_s=0.010),
        thesis_events={"fl": 6.0, "fr": 7.5}),
}


# --- Accuracy-scorecard drives (docs/accuracy.md) -----------------------------------------
# Beyond the thesis' four: steady circles on three surfaces in both directions, the mu-split
# with the low side on either side, and a change of surface along a circle in both senses.
# Speeds put the start at about 70 % of the surface's grip (ay = 0.7 mu g on R 40 m), so the
# trail is informative; the car coasts, so utilisation falls through the record.
SCORECARD_RADIUS_M = 40.0


def _circle_speed_kmh(mu: float, utilisation: float, radius: float = SCORECARD_RADIUS_M) -> float:
    return 3.6 * math.sqrt(utilisation * mu * 9.80665 * radius)


PREROLL_S = 4.0  # the bundled sim config's [integration] preroll_s: the car circles this long before t = 0


def _change_surface(first_mu: float, second_mu: float, t_change_s: float, speed_kmh: float,
                    radius: float = SCORECARD_RADIUS_M) -> SurfaceMap:
    """Counter-clockwise from polar angle 0 at t = -PREROLL_S (the pre-roll holds the speed): the
    first surface covers the pre-roll and the first ``t_change_s`` of the record (at the start
    speed; the car coasts, so the change comes a little later), the second surface the rest."""
    arc = (speed_kmh / 3.6) * (PREROLL_S + t_change_s) / radius
    if not arc < 2.0 * math.pi:
        raise ValueError(f"surface change after {t_change_s} s at {speed_kmh} km/h: more than one lap")
    patch = Sector((0.0, 0.0), 0.0, arc, first_mu, name="first surface")
    return SurfaceMap(default_mu=second_mu, patches=(patch,))


def _scorecard_scenarios() -> Dict[str, Scenario]:
    out: Dict[str, Scenario] = {}
    seed = 100
    for mu in (0.3, 0.6, 1.0):
        for direction, sense in ((+1, "ccw"), (-1, "cw")):
            name = f"circle_mu{int(round(mu * 10)):02d}_{sense}"
            speed = _circle_speed_kmh(mu, 0.7)
            out[name] = Scenario(
                name=name, description=f"steady circle R 40 m, uniform mu {mu}, {sense}, coasting from {speed:.0f} km/h",
                path=CirclePath((0.0, 0.0), SCORECARD_RADIUS_M, direction), speed_kmh=speed, duration_s=7.0,
                surface=SurfaceMap.uniform(mu), seed=seed)
            seed += 1
    # mu-split along the lane edge at R 35 m (as "mu_split"): counter-clockwise puts the left
    # (inner) wheels on the asphalt, clockwise puts them outside, on the concrete.
    for direction, low in ((+1, "right"), (-1, "left")):
        name = f"mu_split_low_{low}"
        out[name] = Scenario(
            name=name, description=f"mu-split cornering, low side {low} (asphalt {HIGH_MU}, concrete {LOW_MU}), R 35 m, 40 km/h",
            path=CirclePath((0.0, 0.0), 35.0, direction), speed_kmh=40.0, duration_s=6.0,
            surface=_vantaa_lanes(35.0, 45.0), seed=seed)
        seed += 1
    # A change of surface along a circle at 0.3 g (within the low surface's grip).
    speed = _circle_speed_kmh(1.0, 0.3)
    for first, second, name in ((LOW_MU, HIGH_MU, "change_low_to_high"), (HIGH_MU, LOW_MU, "change_high_to_low")):
        out[name] = Scenario(
            name=name, description=f"circle R 40 m ccw at {speed:.0f} km/h, surface {first} -> {second} after about 3.5 s",
            path=CirclePath((0.0, 0.0), SCORECARD_RADIUS_M, +1), speed_kmh=speed, duration_s=8.0,
            surface=_change_surface(first, second, 3.5, speed), seed=seed)
        seed += 1
    return out


SCORECARD_SCENARIOS: Dict[str, Scenario] = _scorecard_scenarios()
SCENARIOS.update(SCORECARD_SCENARIOS)


# ---- fleet friction map (issue 17, docs/fleet.md) ------------------------------------------
# Several cars, several runs over the same circular road with one low-mu patch. Each run is
# the ordinary circle drive (it starts at angle 0 of its circle in the simulator's frame);
# the run's start point on the real road is the pose of that frame on the Earth
# (GnssConfig.heading_rad), and the patch is placed in the simulator's frame accordingly,
# so each run passes the patch at a different time or not at all.

@dataclass(frozen=True)
class FleetTrack:
    """A circular road centred at the GNSS reference, with one round low-mu patch."""

    radius_m: float = 37.0                   # road centre line [m]
    patch_angle_rad: float = 1.2             # patch centre's angle on the road, from east, counter-clockwise [rad]
    patch_radius_m: float = 9.0              # [m]
    patch_mu: float = LOW_MU
    base_mu: float = HIGH_MU

    @property
    def patch_east_north(self):
        import math

        return (self.radius_m * math.cos(self.patch_angle_rad), self.radius_m * math.sin(self.patch_angle_rad))


def fleet_drive(track: FleetTrack, start_angle_rad: float, direction: int = +1, radius_offset_m: float = 0.0,
                speed_kmh: float = 40.0, duration_s: float = 6.0, seed: int = 0, noise_std_m: float = 0.3,
                preroll_s: float = 4.0):
    """(Scenario, GnssConfig) of one run whose record starts near ``start_angle_rad`` on the road
    (from east, counter-clockwise). ``preroll_s`` is the SimConfig's: the unrecorded trimming run
    at the start speed moves the car that far along its circle before t = 0."""
    from tyrefric.sim.gnss import GnssConfig
    from tyrefric.sim.surface import Disc

    radius = track.radius_m + radius_offset_m
    heading = start_angle_rad - direction * preroll_s * speed_kmh / 3.6 / radius
    gnss = GnssConfig(heading_rad=heading, noise_std_m=noise_std_m)
    centre = tuple(float(v) for v in gnss.local_xy(*track.patch_east_north))
    surface = SurfaceMap(default_mu=track.base_mu,
                         patches=(Disc(centre, track.patch_radius_m, track.patch_mu, name="low-mu patch"),))
    scenario = Scenario(name=f"fleet_{seed}", description="fleet friction-map run on a circular road with a low-mu patch",
                        path=CirclePath((0.0, 0.0), radius, direction), speed_kmh=speed_kmh,
                        duration_s=duration_s, surface=surface, seed=seed)
    return scenario, gnss


def fleet_drives(track: FleetTrack, cars: int = 3, runs_per_car: int = 2, duration_s: float = 4.0,
                 preroll_s: float = 4.0, seed: int = 100):
    """[(car, run, Scenario, GnssConfig)]: each run reaches the patch at a different point of its
    record, on a slightly different line, speed and direction, so every run sees part of it."""

    import numpy as np

    rng = np.random.default_rng(seed)
    out = []
    for car in range(cars):
        for run in range(runs_per_car):
            direction = +1 if (car + run) % 2 == 0 else -1
            speed = float(rng.uniform(38.0, 42.0))
            lead_m = float(rng.uniform(3.0, 12.0))       # road before the patch's edge at t = 0 [m]
            radius_offset = float(rng.uniform(-1.5, 1.5))
            arc = (track.patch_radius_m + lead_m) / track.radius_m
            start = track.patch_angle_rad - direction * arc
            k = car * runs_per_car + run
            scenario, gnss = fleet_drive(track, start, direction, radius_offset, speed, duration_s,
                                         seed=seed + k, preroll_s=preroll_s)
            out.append((f"car{car + 1:02d}", run, scenario, gnss))
    return out
