"""A GNSS receiver on the simulated vehicle bus (fleet friction map, docs/fleet.md).

Off by default: ``simulate(..., gnss=GnssConfig(...))`` adds one message,
``GNSS_Position`` of ``data/dbc/gnss_position.dbc`` (WGS 84 latitude/longitude of the
antenna at the CG, 10 Hz), sent on the vehicle bus's interface with its own DBC, so the
estimator's configured buses and DBCs stay as they are (the supervisor counts the extra id
as unknown and otherwise ignores it).

The simulator's ground frame (x, y) [m] is placed on the Earth by a pose: the frame's
origin at ``origin_east_m``/``origin_north_m`` from the geodetic ``reference`` and its
x axis turned ``heading_rad`` counter-clockwise from east. Several runs over the same
roads are then the same track seen from differently placed frames (the vehicle model
always starts at angle 0 of its circle).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Dict, Tuple

import numpy as np

from tyrefric.fleet.geo import EARTH_RADIUS_M, to_geodetic
from tyrefric.sim import buses as busmod
from tyrefric.sim import sensors as sn

DBC_FILE = "gnss_position.dbc"
MESSAGE = "GNSS_Position"
#: Truth/channel columns (SI: radians) carried by the message.
COLUMNS = ("gnss_latitude", "gnss_longitude")
#: Geodetic reference of the simulated proving ground [rad] (Vantaa, where the thesis' low-mu lane was).
DEFAULT_REFERENCE = (math.radians(60.2934), math.radians(25.0378))


@dataclass(frozen=True)
class GnssConfig:
    reference: Tuple[float, float] = DEFAULT_REFERENCE   # (lat, lon) of the local east/north origin [rad]
    origin_east_m: float = 0.0                           # simulator frame origin, east of reference [m]
    origin_north_m: float = 0.0                          # ... north of reference [m]
    heading_rad: float = 0.0                             # simulator x axis, counter-clockwise from east [rad]
    noise_std_m: float = 0.3                             # horizontal white noise per axis [m] (DGNSS class)
    latency_s: float = 0.05                              # measurement -> frame on the bus [s]
    offset_s: float = 0.006                              # first frame after t = 0 [s]

    def east_north(self, x, y):
        """Simulator ground-frame points -> (east, north) [m] from ``reference``."""
        c, s = math.cos(self.heading_rad), math.sin(self.heading_rad)
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        return self.origin_east_m + c * x - s * y, self.origin_north_m + s * x + c * y

    def geodetic(self, x, y):
        """Simulator ground-frame points -> (lat, lon) [rad]."""
        return to_geodetic(*self.east_north(x, y), self.reference)

    def local_xy(self, east, north):
        """Inverse of :meth:`east_north`: (east, north) [m] -> simulator (x, y) [m]."""
        c, s = math.cos(self.heading_rad), math.sin(self.heading_rad)
        de = np.asarray(east, dtype=float) - self.origin_east_m
        dn = np.asarray(north, dtype=float) - self.origin_north_m
        return c * de + s * dn, -s * de + c * dn


def add_gnss(gnss: GnssConfig, vehicle_interface: str, channels: Dict[str, sn.Channel],
             truth: Dict[str, np.ndarray]) -> busmod.BusPlan:
    """Add the position truth and channels; return the bus plan to append (on ``vehicle_interface``)."""
    truth["gnss_latitude"], truth["gnss_longitude"] = gnss.geodetic(truth["x"], truth["y"])
    lat0 = gnss.reference[0]
    channels["gnss_latitude"] = sn.Channel("gnss_latitude", [sn.WhiteNoise(gnss.noise_std_m / EARTH_RADIUS_M)], [])
    channels["gnss_longitude"] = sn.Channel(
        "gnss_longitude", [sn.WhiteNoise(gnss.noise_std_m / (EARTH_RADIUS_M * math.cos(lat0)))], [])
    return busmod.BusPlan("gnss", DBC_FILE, vehicle_interface, gnss.latency_s, [
        busmod.MessagePlan(MESSAGE, {"Latitude": "gnss_latitude", "Longitude": "gnss_longitude"},
                           offset_s=gnss.offset_s)])
