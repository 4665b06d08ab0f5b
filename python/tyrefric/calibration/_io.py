"""Shared input/output of the calibration workflows: bench records in, a config copy out.

Records are CSV (``#`` comment lines allowed) or Parquet with named columns. Every data
problem raises :class:`CalibrationDataError` naming the file, the column and the (1-based,
data) row, so an engineer can open the file and find it. Results go into a COPY of a TOML
config through tomlkit, so the comments of the input survive; the input is overwritten only
with ``in_place=True``, and no other existing file is ever overwritten.

This module is not the config validator (that is the C++ loader); it writes exactly the keys
a workflow names and leaves the rest of the document byte-for-byte as it was.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import os
import pathlib
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import pandas as pd

PathLike = Union[str, "os.PathLike[str]"]

# A config key path such as ("sensors", "tie_rod", "load_washer_sensitivity_pc_per_n").
KeyPath = Tuple[str, ...]


class CalibrationDataError(ValueError):
    """A bench record is unusable. ``file``, ``column`` and ``row`` (1-based data row, the
    header not counted) say where; any of them is ``None`` when it does not apply."""

    def __init__(self, file: str, message: str, column: Optional[str] = None, row: Optional[int] = None):
        self.file = file
        self.column = column
        self.row = row
        where = [file]
        if column is not None:
            where.append(f"column '{column}'")
        if row is not None:
            where.append(f"row {row}")
        super().__init__(f"{', '.join(where)}: {message}")


class ConfigWriteError(ValueError):
    """The config copy cannot be written (would overwrite, or the input is not a config)."""


@dataclasses.dataclass
class CalibrationResult:
    """What every workflow returns. ``parameters`` maps config key paths to the values the
    workflow writes; ``residuals`` are the fit residuals in the unit ``residual_unit``;
    ``confidence`` holds named uncertainty figures (their meaning is documented by the
    workflow); ``warnings`` are human-readable findings that did not stop the calibration."""

    parameters: Dict[KeyPath, Any]
    residuals: np.ndarray
    residual_unit: str
    confidence: Dict[str, float]
    warnings: List[str]

    def summary(self) -> str:
        lines = []
        for path, value in self.parameters.items():
            lines.append(f"{'.'.join(path)} = {_format_value(value)}")
        if self.residuals.size:
            rms = float(np.sqrt(np.mean(np.square(self.residuals))))
            lines.append(f"residual rms = {rms:.6g} {self.residual_unit} (n = {self.residuals.size})")
        for name, value in self.confidence.items():
            lines.append(f"{name} = {value:.6g}")
        lines.extend(f"warning: {w}" for w in self.warnings)
        return "\n".join(lines)


def _format_value(value: Any) -> str:
    if isinstance(value, np.ndarray):
        return np.array2string(value, precision=6)
    return repr(value)


@dataclasses.dataclass(frozen=True)
class Record:
    """A bench record: a table with named columns and the name of the file it came from."""

    frame: pd.DataFrame
    source: str

    def __len__(self) -> int:
        return len(self.frame)

    def has(self, column: str) -> bool:
        return column in self.frame.columns

    def error(self, message: str, column: Optional[str] = None, row: Optional[int] = None) -> CalibrationDataError:
        return CalibrationDataError(self.source, message, column, row)

    def require_rows(self, minimum: int, why: str) -> None:
        if len(self.frame) < minimum:
            raise self.error(f"too short: {len(self.frame)} rows, need at least {minimum} ({why})")

    def numeric(self, column: str) -> np.ndarray:
        """The column as float64; missing column, non-numbers and NaN runs are errors."""
        if column not in self.frame.columns:
            have = ", ".join(map(str, self.frame.columns)) or "none"
            raise self.error(f"missing column (columns present: {have})", column)
        raw = self.frame[column]
        values = pd.to_numeric(raw, errors="coerce").to_numpy(dtype=np.float64)
        not_a_number = np.isnan(values) & raw.notna().to_numpy()
        if not_a_number.any():
            row = int(np.argmax(not_a_number))
            raise self.error(f"not a number: {raw.iloc[row]!r}", column, row + 1)
        bad = ~np.isfinite(values)
        if bad.any():
            first = int(np.argmax(bad))
            last = first
            while last + 1 < values.size and bad[last + 1]:
                last += 1
            count = last - first + 1
            span = f"rows {first + 1}-{last + 1}" if count > 1 else f"row {first + 1}"
            total = int(bad.sum())
            more = f"; {total} missing values in the column in all" if total > count else ""
            raise self.error(f"missing values (NaN/inf) in {span}, a run of {count}{more}", column, first + 1)
        return values

    def strings(self, column: str) -> np.ndarray:
        if column not in self.frame.columns:
            have = ", ".join(map(str, self.frame.columns)) or "none"
            raise self.error(f"missing column (columns present: {have})", column)
        raw = self.frame[column]
        missing = raw.isna().to_numpy()
        if missing.any():
            row = int(np.argmax(missing))
            raise self.error("missing value", column, row + 1)
        return raw.astype(str).str.strip().to_numpy()

    def first_of(self, columns: Sequence[str]) -> str:
        """The first of ``columns`` present (alternatives such as pC or V); error if none."""
        for column in columns:
            if column in self.frame.columns:
                return column
        have = ", ".join(map(str, self.frame.columns)) or "none"
        raise self.error(f"missing column: need one of {', '.join(repr(c) for c in columns)} (columns present: {have})",
                         columns[0])


def as_record(data: Union[Record, pd.DataFrame, Mapping[str, Any]], source: str = "<data>") -> Record:
    """Accept a :class:`Record`, a DataFrame or a mapping of columns (for library callers)."""
    if isinstance(data, Record):
        return data
    if isinstance(data, pd.DataFrame):
        return Record(data.reset_index(drop=True), source)
    return Record(pd.DataFrame(dict(data)), source)


def read_record(path: PathLike) -> Record:
    """Read a CSV (``.csv``/``.txt``; ``#`` starts a comment line) or Parquet file."""
    path = pathlib.Path(path)
    name = str(path)
    if not path.is_file():
        raise CalibrationDataError(name, "no such file")
    suffix = path.suffix.lower()
    if suffix in (".parquet", ".pq"):
        try:
            frame = pd.read_parquet(path)
        except ImportError as err:
            raise CalibrationDataError(name, f"reading Parquet needs pyarrow (pip install 'tyrefric[parquet]'): {err}") from None
    else:
        try:
            frame = pd.read_csv(path, comment="#", skipinitialspace=True)
        except pd.errors.EmptyDataError:
            raise CalibrationDataError(name, "too short: the file holds no header and no rows") from None
        except pd.errors.ParserError as err:
            raise CalibrationDataError(name, f"not a readable CSV table: {err}") from None
    frame.columns = [str(c).strip() for c in frame.columns]
    return Record(frame.reset_index(drop=True), name)


# ---------------------------------------------------------------- config copy


def validated_config(config_path: PathLike):
    """The ``--config`` as the estimator's loader validates it (``tyrefric.load_config``): a
    workflow reads what it needs from this object (SI, ``to_dict()``), never raw TOML with
    defaults of its own, and a broken config fails here, naming the key."""
    from tyrefric.config import load_config

    return load_config(config_path)


def _to_toml_value(value: Any) -> Any:
    """Plain Python values tomlkit can write; floats rounded to 9 significant digits so the
    file stays readable (far below any bench measurement's resolution)."""
    if isinstance(value, np.ndarray):
        return _to_toml_value(value.tolist())
    if isinstance(value, (list, tuple)):
        return [_to_toml_value(v) for v in value]
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        f = float(value)
        if not math.isfinite(f):
            raise ConfigWriteError(f"refusing to write a non-finite value {f!r} into the config")
        return float(f"{f:.9g}")
    return value


def apply_updates(document: Any, updates: Mapping[KeyPath, Any]) -> None:
    """Set each key path in a tomlkit document, creating tables as needed and keeping the
    inline comment of a value that is replaced."""
    import tomlkit

    for path, value in updates.items():
        node = document
        for key in path[:-1]:
            if key not in node:
                node[key] = tomlkit.table()
            node = node[key]
            if not hasattr(node, "item"):
                raise ConfigWriteError(f"config key '{'.'.join(path)}': '{key}' is a value, not a table")
        leaf = path[-1]
        plain = _to_toml_value(value)
        if isinstance(plain, list) and plain and isinstance(plain[0], list):
            # A 2-D table: one row per line so it reads as a matrix.
            new_item = tomlkit.array()
            for row in plain:
                new_item.add_line(row)
            new_item.add_line(indent="")
        else:
            new_item = tomlkit.item(plain)
        if leaf in node:
            old = node.item(leaf)
            trivia = getattr(old, "trivia", None)
            if trivia is not None and trivia.comment:
                new_item.trivia.comment_ws = trivia.comment_ws
                new_item.trivia.comment = trivia.comment
        node[leaf] = new_item


def output_target(config_in: PathLike, output: Optional[PathLike], in_place: bool) -> pathlib.Path:
    """Where a calibration writes: ``output``, or ``config_in`` itself with ``in_place``.
    Refuses (``ConfigWriteError``) an output that is the input (also through a symlink or
    hard link) without ``in_place``, an existing file, a missing folder or a directory."""
    from tyrefric import _files

    source = pathlib.Path(config_in)
    try:
        _files.input_file(source, "--config")
    except _files.FileProblem as err:
        raise ConfigWriteError(str(err)) from None
    if in_place:
        if output is not None and not _files.same_file(output, source):
            raise ConfigWriteError(f"--in-place writes into {source}; do not also give a different output {output}")
        return source
    if output is None:
        raise ConfigWriteError("no output config given: pass -o OUT.toml (or --in-place to modify the input)")
    target = pathlib.Path(output)
    if os.path.lexists(target) and _files.same_file(target, source):
        raise ConfigWriteError(f"-o '{target}': is the input config '{source}'; refusing to overwrite it without --in-place")
    try:
        _files.output_file(target, "-o", overwrite=False)
    except _files.FileProblem as err:
        raise ConfigWriteError(str(err)) from None
    return target


def validate_config_file(path: PathLike, shown_as: Optional[PathLike] = None, argument: Optional[str] = None) -> None:
    """Load ``path`` with the estimator's own loader; ``ConfigWriteError`` naming
    ``shown_as`` (default ``path``) if the estimator refuses it. With ``argument`` (an input
    such as ``--config``) the message names the argument and the file instead."""
    from tyrefric.config import load_config

    try:
        load_config(path)
    except (ValueError, OSError) as err:
        name = os.fspath(shown_as if shown_as is not None else path)
        text = str(err).replace(os.fspath(path), name)
        if argument is not None:
            raise ConfigWriteError(f"{argument} '{name}': {text}") from None
        raise ConfigWriteError(f"{name}: the estimator would refuse this config: {text}") from None


def write_document(config_in: PathLike, edit: Any, output: Optional[PathLike] = None, in_place: bool = False,
                   extra: Sequence[Tuple[PathLike, Any]] = ()) -> pathlib.Path:
    """Apply ``edit(document)`` to a tomlkit copy of ``config_in`` and write it to
    :func:`output_target`, only if the estimator's loader accepts the result. ``extra`` are
    (path, writer(tmp_path)) pairs, e.g. the plot, written and renamed together with the
    config: on any failure nothing new is left on disk and the input is unchanged."""
    import tomlkit

    from tyrefric import _files

    source = pathlib.Path(config_in)
    target = output_target(source, output, in_place)
    try:
        document = tomlkit.parse(source.read_text(encoding="utf-8"))
    except tomlkit.exceptions.ParseError as err:
        raise ConfigWriteError(f"{source}: not valid TOML: {err}") from None
    except UnicodeDecodeError as err:
        raise ConfigWriteError(f"{source}: not a UTF-8 text file ({err.reason} at byte {err.start})") from None
    edit(document)
    text = tomlkit.dumps(document)
    with _files.StagedOutputs() as staged:
        tmp = staged.stage(target, "-o")
        with open(tmp, "w", encoding="utf-8") as handle:
            handle.write(text)
        validate_config_file(tmp, target)
        for path, writer in extra:
            writer(staged.stage(path, "--plot"))
        staged.commit()
    return target


def write_config_copy(config_in: PathLike, updates: Mapping[KeyPath, Any], output: Optional[PathLike] = None,
                      in_place: bool = False) -> pathlib.Path:
    """Write ``config_in`` with ``updates`` applied to ``output`` (or back to ``config_in``
    when ``in_place``), after the estimator's loader accepted the result. Never overwrites
    an existing file otherwise. Returns the path written."""
    return write_document(config_in, lambda document: apply_updates(document, updates), output, in_place)


# ---------------------------------------------------------------- CLI plumbing


def add_common_arguments(parser: argparse.ArgumentParser,
                         data_help: str = "bench record (CSV or Parquet, named columns)",
                         plot_help: str = "save a PNG of data and fit") -> None:
    """DATA --config IN.toml -o OUT.toml [--in-place] [--plot out.png], shared by workflows."""
    parser.add_argument("data", metavar="DATA", help=data_help)
    parser.add_argument("--config", required=True, metavar="IN.toml", help="config to start from")
    parser.add_argument("-o", "--output", metavar="OUT.toml", help="where to write the updated copy")
    parser.add_argument("--in-place", action="store_true", help="write the result back into --config")
    parser.add_argument("--plot", metavar="out.png", help=plot_help)


def check_command_files(args: argparse.Namespace) -> None:
    """Before any work: ``--config`` loads in the estimator, the output and ``--plot`` can be
    written and are not inputs. Raises ``ConfigWriteError`` with one line."""
    from tyrefric import _files

    target = output_target(args.config, args.output, args.in_place)
    validate_config_file(args.config, argument="--config")
    if getattr(args, "plot", None):
        inputs = [("--config", args.config), ("DATA", getattr(args, "data", None))]
        try:
            _files.output_file(args.plot, "--plot", inputs)
        except _files.FileProblem as err:
            raise ConfigWriteError(str(err)) from None
        if _files.same_file(args.plot, target) or os.path.abspath(args.plot) == os.path.abspath(target):
            raise ConfigWriteError(f"--plot '{args.plot}': is also the output config")


def finish_edit(args: argparse.Namespace, edit: Any, plot: Any = None) -> int:
    """Write the edited config copy (and the plot, ``plot(path)``) all or nothing."""
    extra = [(args.plot, plot)] if getattr(args, "plot", None) and plot is not None else []
    written = write_document(args.config, edit, args.output, args.in_place, extra)
    print(f"wrote {written}")
    if extra:
        print(f"wrote {args.plot}")
    return 0


def finish_command(args: argparse.Namespace, result: CalibrationResult, plot: Any) -> int:
    """Print the summary, write the config copy and the plot; shared tail of every command."""
    print(result.summary())
    return finish_edit(args, lambda document: apply_updates(document, result.parameters),
                       lambda path: plot(result, path))


def new_figure(rows: int = 1, cols: int = 1, size: Tuple[float, float] = (8.0, 6.0)):
    """A matplotlib figure on the Agg canvas, without touching pyplot's global backend."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    figure = Figure(figsize=size, layout="constrained")
    FigureCanvasAgg(figure)
    axes = figure.subplots(rows, cols, squeeze=False)
    return figure, axes
