"""Tyre bench data for the trail and characteristic workflows: sweeps of Fy and Mz over
slip angle at several loads, from a CSV/Parquet record or computed from a property file.

Columns: ``fz_n`` [N], ``slip_angle_deg`` [deg, docs/method.md 0 sign: positive gives Fy > 0],
``fy_n`` [N], ``mz_nm`` [N m]; optional ``mu`` (friction coefficient of the sweep, e.g. a
surface of known friction) or ``friction_scaling``. Rows with the same ``fz_n`` (and ``mu``)
form one sweep. Errors name the file, the column and the 1-based data row.
"""

from __future__ import annotations

import os
import pathlib
from dataclasses import dataclass
from typing import Callable, List, Mapping, Optional, Sequence, Union

import numpy as np
import pandas as pd

PathLike = Union[str, "os.PathLike[str]"]
COLUMNS = ("fz_n", "slip_angle_deg", "fy_n", "mz_nm")


class TyreBenchError(ValueError):
    """A tyre bench record is unusable; the message names file, column and row."""


@dataclass(frozen=True)
class Sweep:
    """One slip-angle sweep at one load (and friction level), sorted by slip angle."""

    fz: float  # [N]
    slip_angle: np.ndarray  # [rad]
    fy: np.ndarray  # [N]
    mz: np.ndarray  # [N m]
    mu: Optional[float] = None  # known friction coefficient of the sweep (None: unknown)
    friction_scaling: Optional[float] = None  # LMUY multiplier (property-file sweeps)


def _where(source: str, column: Optional[str] = None, row: Optional[int] = None) -> str:
    parts = [source]
    if column is not None:
        parts.append(f"column '{column}'")
    if row is not None:
        parts.append(f"row {row}")
    return ", ".join(parts)


def read_sweeps(data: Union[PathLike, pd.DataFrame], source: Optional[str] = None,
                min_points: int = 5) -> List[Sweep]:
    """Sweeps from a CSV (``#`` comments) / Parquet file or a DataFrame."""
    if isinstance(data, pd.DataFrame):
        frame, name = data.reset_index(drop=True), source or "<data>"
    else:
        path = pathlib.Path(data)
        name = source or str(path)
        if not path.is_file():
            raise TyreBenchError(f"{name}: no such file")
        if path.suffix.lower() in (".parquet", ".pq"):
            frame = pd.read_parquet(path)
        else:
            try:
                frame = pd.read_csv(path, comment="#", skipinitialspace=True)
            except pd.errors.EmptyDataError:
                raise TyreBenchError(f"{name}: too short: no header and no rows") from None
        frame.columns = [str(c).strip() for c in frame.columns]
    values = {}
    for column in COLUMNS + tuple(c for c in ("mu", "friction_scaling") if c in frame.columns):
        if column not in frame.columns:
            have = ", ".join(map(str, frame.columns)) or "none"
            raise TyreBenchError(f"{_where(name, column)}: missing column (columns present: {have})")
        raw = frame[column]
        v = pd.to_numeric(raw, errors="coerce").to_numpy(dtype=np.float64)
        bad = ~np.isfinite(v)
        if bad.any():
            row = int(np.argmax(bad))
            raise TyreBenchError(f"{_where(name, column, row + 1)}: not a finite number: {raw.iloc[row]!r}")
        values[column] = v
    fz = values["fz_n"]
    if np.any(fz <= 0.0):
        row = int(np.argmax(fz <= 0.0))
        raise TyreBenchError(f"{_where(name, 'fz_n', row + 1)}: load must be positive, got {fz[row]:g} N")
    alpha_deg = values["slip_angle_deg"]
    if np.any(np.abs(alpha_deg) >= 90.0):
        row = int(np.argmax(np.abs(alpha_deg) >= 90.0))
        raise TyreBenchError(f"{_where(name, 'slip_angle_deg', row + 1)}: |slip angle| must be < 90 deg")
    level_column = "mu" if "mu" in values else ("friction_scaling" if "friction_scaling" in values else None)
    level = values[level_column] if level_column else np.zeros_like(fz)
    sweeps: List[Sweep] = []
    for key in dict.fromkeys(zip(fz.tolist(), level.tolist())):
        idx = np.flatnonzero((fz == key[0]) & (level == key[1]))
        if idx.size < min_points:
            raise TyreBenchError(f"{_where(name, 'fz_n', int(idx[0]) + 1)}: too short: the sweep at {key[0]:g} N has "
                                 f"{idx.size} rows, need at least {min_points}")
        order = idx[np.argsort(alpha_deg[idx], kind="stable")]
        a = alpha_deg[order]
        if np.any(np.diff(a) == 0.0):
            row = int(order[np.argmax(np.diff(a) == 0.0) + 1])
            raise TyreBenchError(f"{_where(name, 'slip_angle_deg', row + 1)}: repeated slip angle "
                                 f"{alpha_deg[row]:g} deg in the sweep at {key[0]:g} N")
        sweeps.append(Sweep(fz=float(key[0]), slip_angle=np.radians(a), fy=values["fy_n"][order],
                            mz=values["mz_nm"][order],
                            mu=float(key[1]) if level_column == "mu" else None,
                            friction_scaling=float(key[1]) if level_column == "friction_scaling" else None))
    return sweeps


def sweeps_from_tir(path: PathLike, loads: Sequence[float], friction_scalings: Sequence[float] = (1.0,),
                    max_slip_deg: float = 20.0, step_deg: float = 0.02,
                    scaling_coefficients: Optional[Mapping[str, float]] = None) -> List[Sweep]:
    """Evaluate a property file (with ``scaling_coefficients`` overriding its LTR, LRES, ...)
    over slip angle at each load and friction scaling, as the tyre mounted on the LEFT (the
    file's own tyre when TYRESIDE is 'LEFT', else its mirror image): a characteristic describes
    the left tyre and the estimator reads it mirrored for the right one (docs/characteristic.md)."""
    from tyrefric.magic_formula import load as load_tir

    tyre = load_tir(path, scaling_coefficients).mounted_on("left")
    alpha = np.radians(np.arange(-max_slip_deg, max_slip_deg + 0.5 * step_deg, step_deg))
    sweeps = []
    for s in friction_scalings:
        for fz in loads:
            r = tyre.evaluate(alpha, float(fz), float(s))
            if not np.all(r.valid):
                raise TyreBenchError(f"{path}: the Magic Formula is not valid at Fz = {fz:g} N, scaling {s:g}")
            mu = float(tyre.friction_coefficient(float(fz), float(s)))
            sweeps.append(Sweep(fz=float(fz), slip_angle=alpha, fy=r.fy, mz=r.mz, mu=mu, friction_scaling=float(s)))
    return sweeps


def write_config_copy(config_in: PathLike, output: Optional[PathLike], in_place: bool,
                      edit: Callable[[object], None]) -> pathlib.Path:
    """Apply ``edit`` to a tomlkit document of ``config_in`` and write it to ``output`` (never
    overwriting an existing file) or back to the input with ``in_place``; the shared writer
    of every calibration (validated by the estimator's loader, atomic)."""
    from tyrefric.calibration._io import write_document

    return write_document(config_in, edit, output, in_place)


def table_of(document, *path: str):
    """The tomlkit table at ``path``, created if missing."""
    import tomlkit

    node = document
    for key in path:
        if key not in node:
            node[key] = tomlkit.table()
        node = node[key]
    return node


def new_figure(rows: int, cols: int, size=(8.0, 6.0)):
    """A matplotlib figure on the Agg canvas, without touching pyplot's global backend."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    figure = Figure(figsize=size, layout="constrained")
    FigureCanvasAgg(figure)
    return figure, figure.subplots(rows, cols, squeeze=False)
