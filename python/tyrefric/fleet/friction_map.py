"""Friction map: valid μ estimates of a fleet aggregated into road cells (docs/fleet.md).

Every valid sample (``estimate_invalid`` clear) of each front wheel that has a position
(``latitude_deg``/``longitude_deg`` from the log's GNSS message, ``tyrefric batch``) is one
observation (μ_potential, σ = mu_potential_std, time = ``t_absolute``, the log's clock).
Cells are a fixed metric grid (east/north squares of ``cell_m`` around a reference point,
``tyrefric.fleet.geo``) or, with the optional ``h3`` package, H3 cells of a resolution. Per cell:

* ``mu``: the weighted mean, weights ``w = 1/σ² · 2^(−age/half_life)`` (confidence, and
  freshness when a half-life is given; age from the newest observation of the map);
* ``sigma``: the weighted spread of the observations including their own σ
  (√(Σw(σ² + (μ−mu)²)/Σw)), what one pass over the cell tells;
* ``sigma_mean = sigma/√logs``: the mean's uncertainty counting each log's pass as one
  independent observation (samples 5 ms apart are not independent);
* ``count`` (samples), ``logs`` (passes), ``cars``, ``last_seen_utc`` (freshness).

The position is the antenna's (the simulator puts it at the centre of gravity), not the
wheel's: a front wheel is about 1 m ahead and 0.8 m to the side, small against a road cell.
"""

from __future__ import annotations

import datetime as _dt
import json
import math
import os
import pathlib
from dataclasses import dataclass
from typing import Dict, List, Optional, Tuple, Union

import numpy as np
import pandas as pd

from tyrefric.fleet import geo
from tyrefric.fleet.dataset import WHEELS, iter_logs, valid

PathLike = Union[str, "os.PathLike[str]"]
_COLUMNS = ["t_absolute", "latitude_deg", "longitude_deg"] + [f"{c}_{w}" for w in WHEELS
                                                     for c in ("mu_potential", "mu_potential_std", "flags")]
MIN_SIGMA = 1e-3  # floor on an observation's sigma so one over-confident sample cannot own a cell


@dataclass(frozen=True)
class MetricGrid:
    """Squares of ``cell_m`` on the local east/north plane around ``reference`` (lat, lon) [rad]."""

    cell_m: float = 10.0
    reference: Optional[Tuple[float, float]] = None   # None: the first observation, rounded to 0.01 deg

    def __post_init__(self) -> None:
        if not (math.isfinite(self.cell_m) and self.cell_m > 0):
            raise ValueError(f"friction map: cell size {self.cell_m!r} m, expected > 0")

    def with_reference(self, lat_deg: np.ndarray, lon_deg: np.ndarray) -> "MetricGrid":
        if self.reference is not None:
            return self
        ref = (math.radians(round(float(lat_deg[0]), 2)), math.radians(round(float(lon_deg[0]), 2)))
        return MetricGrid(self.cell_m, ref)

    def index(self, lat_deg, lon_deg) -> Tuple[np.ndarray, np.ndarray]:
        """(i east, j north) integer cell indices."""
        east, north = geo.to_local(np.radians(lat_deg), np.radians(lon_deg), self.reference)
        return np.floor(east / self.cell_m).astype(np.int64), np.floor(north / self.cell_m).astype(np.int64)

    def centre_en(self, i, j) -> Tuple[np.ndarray, np.ndarray]:
        return (np.asarray(i) + 0.5) * self.cell_m, (np.asarray(j) + 0.5) * self.cell_m

    def polygon(self, i: int, j: int) -> List[List[float]]:
        """Cell outline as GeoJSON [lon, lat] degrees, closed."""
        corners = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1), (i, j)]
        ring = []
        for ci, cj in corners:
            lat, lon = geo.to_geodetic(ci * self.cell_m, cj * self.cell_m, self.reference)
            ring.append([float(np.degrees(lon)), float(np.degrees(lat))])
        return ring


@dataclass(frozen=True)
class H3Grid:
    """H3 cells of ``resolution`` (needs the ``h3`` package; resolution 12 is about 10 m across)."""

    resolution: int = 12

    def __post_init__(self) -> None:
        try:
            import h3  # noqa: F401
        except ModuleNotFoundError:
            raise ValueError("friction map: H3 cells need the 'h3' package (pip install h3)") from None
        if not 0 <= self.resolution <= 15:
            raise ValueError(f"friction map: H3 resolution {self.resolution}, expected 0..15")

    def cells(self, lat_deg: np.ndarray, lon_deg: np.ndarray) -> np.ndarray:
        import h3

        return np.array([h3.latlng_to_cell(float(a), float(b), self.resolution) for a, b in zip(lat_deg, lon_deg)])

    def polygon(self, cell: str) -> List[List[float]]:
        import h3

        ring = [[float(lon), float(lat)] for lat, lon in h3.cell_to_boundary(cell)]
        return ring + ring[:1]


Grid = Union[MetricGrid, H3Grid]


_OBS_COLUMNS = ["latitude_deg", "longitude_deg", "mu", "sigma", "t", "log", "car"]


def _log_observations(k: int, record: Dict, df: pd.DataFrame) -> pd.DataFrame:
    """The valid, positioned wheel samples of one log (both front wheels)."""
    if "latitude_deg" not in df.columns:
        return pd.DataFrame(columns=_OBS_COLUMNS)
    has_pos = np.isfinite(df["latitude_deg"].to_numpy()) & np.isfinite(df["longitude_deg"].to_numpy())
    parts = []
    for w in WHEELS:
        ok = valid(df[f"flags_{w}"].to_numpy()) & has_pos
        parts.append(pd.DataFrame({
            "latitude_deg": df["latitude_deg"].to_numpy()[ok], "longitude_deg": df["longitude_deg"].to_numpy()[ok],
            "mu": df[f"mu_potential_{w}"].to_numpy()[ok],
            "sigma": np.maximum(df[f"mu_potential_std_{w}"].to_numpy()[ok], MIN_SIGMA),
            "t": df["t_absolute"].to_numpy()[ok], "log": k, "car": record["car"]}))
    return pd.concat(parts, ignore_index=True)


def observations(out: PathLike) -> pd.DataFrame:
    """Every valid, positioned wheel sample of the batch results (for inspection; :func:`build`
    streams them log by log instead)."""
    parts = [_log_observations(k, rec, df) for k, (rec, df) in enumerate(iter_logs(out, _COLUMNS))]
    return pd.concat(parts, ignore_index=True) if parts else pd.DataFrame(columns=_OBS_COLUMNS)


def _check_half_life(half_life_s: Optional[float]) -> None:
    if half_life_s is not None and not half_life_s > 0:
        raise ValueError(f"friction map: half-life {half_life_s!r} s, expected > 0")


def _partials(obs: pd.DataFrame, grid: Grid, newest_t: float, half_life_s: Optional[float]) -> pd.DataFrame:
    """Per (cell, log) sums: Σw, Σwμ, Σw(σ² + μ²), count, newest t, car. Sums of these over a
    cell's logs give the cell (so logs can be read one at a time)."""
    lat, lon = obs["latitude_deg"].to_numpy(float), obs["longitude_deg"].to_numpy(float)
    if isinstance(grid, MetricGrid):
        i, j = grid.index(lat, lon)
        keys = {"i": i, "j": j}
    else:
        keys = {"cell": grid.cells(lat, lon)}
    t = obs["t"].to_numpy(float)
    mu = obs["mu"].to_numpy(float)
    sigma = obs["sigma"].to_numpy(float)
    fresh = np.ones(t.size) if half_life_s is None else np.exp2(-(newest_t - t) / half_life_s)
    w = fresh / sigma ** 2
    df = pd.DataFrame({**keys, "log": obs["log"].to_numpy(), "car": obs["car"].to_numpy(), "w": w, "wm": w * mu,
                       "wq": w * (sigma ** 2 + mu ** 2), "t": t})
    return df.groupby(list(keys) + ["log", "car"], sort=False).agg(
        weight=("w", "sum"), wm=("wm", "sum"), wq=("wq", "sum"), count=("w", "size"), last_t=("t", "max")).reset_index()


def _cells(partials: pd.DataFrame, grid: Grid) -> pd.DataFrame:
    keys = ["i", "j"] if isinstance(grid, MetricGrid) else ["cell"]
    cells = partials.groupby(keys, sort=True).agg(
        weight=("weight", "sum"), wm=("wm", "sum"), wq=("wq", "sum"), count=("count", "sum"),
        logs=("log", "nunique"), cars=("car", "nunique"), last_t=("last_t", "max")).reset_index()
    cells["mu"] = cells["wm"] / cells["weight"]
    # sum w (sigma^2 + (mu_i - mu)^2) / sum w = sum w (sigma^2 + mu_i^2) / sum w - mu^2
    cells["sigma"] = np.sqrt(np.clip(cells["wq"] / cells["weight"] - cells["mu"] ** 2, 0.0, None))
    cells["sigma_mean"] = cells["sigma"] / np.sqrt(cells["logs"])
    cells["last_seen_utc"] = [_dt.datetime.fromtimestamp(float(v), tz=_dt.timezone.utc).isoformat()
                              for v in cells["last_t"]]
    if isinstance(grid, MetricGrid):
        east, north = grid.centre_en(cells["i"].to_numpy(), cells["j"].to_numpy())
        clat, clon = geo.to_geodetic(east, north, grid.reference)
        cells["east_m"], cells["north_m"] = east, north
    else:
        import h3

        centres = [h3.cell_to_latlng(c) for c in cells["cell"]]
        clat = np.radians([c[0] for c in centres])
        clon = np.radians([c[1] for c in centres])
    cells["latitude_deg"], cells["longitude_deg"] = np.degrees(clat), np.degrees(clon)
    return cells.drop(columns=["wm", "wq"])


_NO_DATA = "friction map: no valid estimate with a position (does the log carry GNSS_Position?)"


def aggregate(obs: pd.DataFrame, grid: Grid = MetricGrid(), half_life_s: Optional[float] = None):
    """(cells DataFrame, grid with its reference fixed) from a table of observations (the
    columns of :func:`observations`). See the module doc for the cell columns."""
    _check_half_life(half_life_s)
    if obs.empty:
        raise ValueError(_NO_DATA)
    if isinstance(grid, MetricGrid):
        grid = grid.with_reference(obs["latitude_deg"].to_numpy(float), obs["longitude_deg"].to_numpy(float))
    newest = float(obs["t"].max())
    return _cells(_partials(obs, grid, newest, half_life_s), grid), grid


def aggregate_results(out: PathLike, grid: Grid = MetricGrid(), half_life_s: Optional[float] = None):
    """:func:`aggregate` over a batch output directory, one log in memory at a time (a first
    pass finds the newest observation when a half-life is given: a valid, positioned sample, as
    :func:`aggregate` takes it, not merely the newest row)."""
    _check_half_life(half_life_s)
    newest = -np.inf
    if half_life_s is not None:
        for k, (record, df) in enumerate(iter_logs(out, _COLUMNS)):
            obs = _log_observations(k, record, df)
            if len(obs):
                newest = max(newest, float(obs["t"].max()))
    partials = []
    for k, (record, df) in enumerate(iter_logs(out, _COLUMNS)):
        obs = _log_observations(k, record, df)
        del df
        if obs.empty:
            continue
        if isinstance(grid, MetricGrid):
            grid = grid.with_reference(obs["latitude_deg"].to_numpy(float), obs["longitude_deg"].to_numpy(float))
        partials.append(_partials(obs, grid, newest, half_life_s))
    if not partials:
        raise ValueError(_NO_DATA)
    return _cells(pd.concat(partials, ignore_index=True), grid), grid


def to_geojson(cells: pd.DataFrame, grid: Grid) -> Dict:
    features = []
    props = ["mu", "sigma", "sigma_mean", "count", "logs", "cars", "weight", "last_seen_utc"]
    for row in cells.itertuples(index=False):
        ring = grid.polygon(int(row.i), int(row.j)) if isinstance(grid, MetricGrid) else grid.polygon(row.cell)
        p = {k: (getattr(row, k).item() if hasattr(getattr(row, k), "item") else getattr(row, k)) for k in props}
        p["cell"] = f"{int(row.i)},{int(row.j)}" if isinstance(grid, MetricGrid) else row.cell
        features.append({"type": "Feature", "geometry": {"type": "Polygon", "coordinates": [ring]}, "properties": p})
    meta: Dict = {"type": "FeatureCollection", "features": features}
    if isinstance(grid, MetricGrid):
        meta["tyrefric_grid"] = {"kind": "metric", "cell_m": grid.cell_m,
                                 "reference_deg": [math.degrees(v) for v in grid.reference]}
    else:
        meta["tyrefric_grid"] = {"kind": "h3", "resolution": grid.resolution}
    return meta


def plot(cells: pd.DataFrame, grid: Grid, path: PathLike, obs: Optional[pd.DataFrame] = None) -> pathlib.Path:
    import io

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import PolyCollection

    from tyrefric.batch import atomic_write_bytes

    if isinstance(grid, MetricGrid):
        ref = grid.reference
    else:
        ref = (math.radians(float(cells["latitude_deg"].iloc[0])), math.radians(float(cells["longitude_deg"].iloc[0])))
    polys = []
    for row in cells.itertuples(index=False):
        ring = grid.polygon(int(row.i), int(row.j)) if isinstance(grid, MetricGrid) else grid.polygon(row.cell)
        lon, lat = np.radians(np.array(ring)).T
        e, n = geo.to_local(lat, lon, ref)
        polys.append(np.column_stack([e, n]))
    fig, ax = plt.subplots(figsize=(7, 6))
    coll = PolyCollection(polys, array=cells["mu"].to_numpy(), cmap="RdYlGn", edgecolors="none")
    coll.set_clim(0.2, 1.2)
    ax.add_collection(coll)
    ax.autoscale_view()
    ax.set_aspect("equal")
    fig.colorbar(coll, ax=ax, label="mu_potential, cell mean [-]")
    ax.set_xlabel("east [m]")
    ax.set_ylabel("north [m]")
    ax.set_title(f"Friction map: {len(cells)} cells, {int(cells['count'].sum())} valid samples")
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90)
    plt.close(fig)
    target = pathlib.Path(path)
    atomic_write_bytes(target, buf.getvalue())
    return target


def build(out: PathLike, destination: Optional[PathLike] = None, grid: Grid = MetricGrid(),
          half_life_s: Optional[float] = None, parquet: bool = True) -> Dict[str, pathlib.Path]:
    """Aggregate OUT's results; write ``friction_map.geojson``, ``friction_map.png`` (and the cell
    table ``friction_map_cells.parquet``) under ``destination`` (default OUT/_map, outside the dataset)."""
    from tyrefric.batch import atomic_write_bytes

    dest = pathlib.Path(destination) if destination is not None else pathlib.Path(out) / "_map"
    cells, grid = aggregate_results(out, grid, half_life_s)
    paths = {"geojson": dest / "friction_map.geojson", "png": dest / "friction_map.png"}
    atomic_write_bytes(paths["geojson"], json.dumps(to_geojson(cells, grid)).encode())
    plot(cells, grid, paths["png"])
    if parquet:
        import io

        buf = io.BytesIO()
        cells.to_parquet(buf, index=False)
        paths["cells"] = dest / "friction_map_cells.parquet"
        atomic_write_bytes(paths["cells"], buf.getvalue())
    return paths
