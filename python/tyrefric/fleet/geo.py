"""Local metric coordinates around a WGS 84 origin (equirectangular), for road cells.

East/north in metres from ``origin`` = (latitude, longitude) [rad]:
``north = R (lat - lat0)``, ``east = R cos(lat0) (lon - lon0)`` with the mean Earth radius.
Over a few kilometres (a proving ground, a city's roads) the error against a geodesic is
below a centimetre per hundred metres, far below a road cell; the simulator's GNSS receiver
(``tyrefric.sim.gnss``) uses the same two functions, so the map and the truth agree by
construction of the projection only, not of the estimates.
"""

from __future__ import annotations

import math
from typing import Tuple

import numpy as np

EARTH_RADIUS_M = 6_371_008.8  # IUGG mean radius [m]


def to_local(lat, lon, origin: Tuple[float, float]):
    """(east, north) [m] of points (lat, lon) [rad] around ``origin`` (lat0, lon0) [rad]."""
    lat0, lon0 = origin
    lat = np.asarray(lat, dtype=float)
    lon = np.asarray(lon, dtype=float)
    return EARTH_RADIUS_M * math.cos(lat0) * (lon - lon0), EARTH_RADIUS_M * (lat - lat0)


def to_geodetic(east, north, origin: Tuple[float, float]):
    """(lat, lon) [rad] of local points (east, north) [m] around ``origin`` (lat0, lon0) [rad]."""
    lat0, lon0 = origin
    east = np.asarray(east, dtype=float)
    north = np.asarray(north, dtype=float)
    return lat0 + north / EARTH_RADIUS_M, lon0 + east / (EARTH_RADIUS_M * math.cos(lat0))
