"""Fleet batch: every CAN log through the estimator on a Dask ``distributed`` cluster.

``run(logs, config, out, client=None)`` (and ``tyrefric batch LOGS... --config FILE -o OUT``)
expands ``logs`` (paths, directories, globs, any fsspec URL), runs one task per log -
:func:`tyrefric.replay` on a worker, the same C++ path as ``tyrefric-ecu`` - and writes one
Parquet file per log into a dataset partitioned by car and date
(``OUT/car=<car>/date=<YYYY-MM-DD>/<log>-<id>.parquet``). The file holds the replay's
columns unchanged plus the antenna position (``latitude_deg``/``longitude_deg``) when the
log carries a GNSS message; its key-value metadata ``tyrefric`` (JSON) names the package
version, the configuration's hash, the source log and the replay's counters, so a rerun
with the same configuration and version skips the log (``force=True`` redoes it).

A failing log is retried once (Dask ``retries=1``), then recorded in ``OUT/failures.csv``;
it never stops the batch. Workers that die are survived by Dask's rescheduling. Every file
is written to a temporary name in its directory and renamed, so a reader never sees half a
file. Docs: docs/fleet.md.
"""

from __future__ import annotations

import contextlib
import csv
import dataclasses
import datetime as _dt
import hashlib
import io
import json
import logging
import os
import pathlib
import re
import sys
import tempfile
import time
import uuid
from dataclasses import dataclass, field
from typing import Any, Dict, Iterable, List, Optional, Sequence, TextIO, Tuple, Union

import numpy as np

PathLike = Union[str, "os.PathLike[str]"]

#: Parquet key-value metadata key of the batch record (JSON).
METADATA_KEY = b"tyrefric"
#: File names the directory expansion takes as CAN logs.
LOG_SUFFIXES = (".log", ".log.gz", ".candump", ".candump.gz")
#: Default: a ``car=NAME`` path segment names the car (Hive style), as ``date=`` names the day.
DEFAULT_CAR_PATTERN = r"(?:^|/)car=(?P<car>[^/]+)/"
_DATE_PATTERNS = (re.compile(r"(?:^|/)date=(?P<y>\d{4})-(?P<m>\d{2})-(?P<d>\d{2})(?:/|$)"),
                  re.compile(r"(?<!\d)(?P<y>20\d{2})-(?P<m>[01]\d)-(?P<d>[0-3]\d)(?!\d)"),
                  re.compile(r"(?<!\d)(?P<y>20\d{2})(?P<m>[01]\d)(?P<d>[0-3]\d)(?!\d)"))
UNKNOWN = "unknown"
#: The exit status of ``tyrefric batch`` is the number of failed logs, at most this.
MAX_EXIT_STATUS = 100


@dataclass(frozen=True)
class PositionSource:
    """Where a log's position comes from: a GNSS message on one configured bus (degrees in the DBC)."""

    dbc: str = "gnss_position.dbc"        # path, or a file name under tyrefric/data/dbc
    message: str = "GNSS_Position"
    latitude: str = "Latitude"            # [deg]
    longitude: str = "Longitude"          # [deg]
    bus: str = "vehicle"                  # configured bus ([can.buses.<name>]) whose interface carries it
    latency_s: float = 0.05               # measurement -> frame [s], subtracted from the frame time
    max_gap_s: float = 1.0                # no position at estimates farther than this from a fix [s]


@dataclass(frozen=True)
class ConfigBundle:
    """The configuration file and the DBC directory beside it, as bytes, so a worker on another
    machine loads exactly what the client named. ``hash`` covers every byte."""

    name: str
    files: Tuple[Tuple[str, bytes], ...]   # (relative path, content); the config file first

    @classmethod
    def from_path(cls, path: PathLike) -> "ConfigBundle":
        target = pathlib.Path(path)
        if not target.is_file():
            raise FileNotFoundError(f"configuration file not found: {target}")
        files = [(target.name, target.read_bytes())]
        dbc_dir = target.parent / "dbc"
        if dbc_dir.is_dir():
            files += [(f"dbc/{p.name}", p.read_bytes()) for p in sorted(dbc_dir.iterdir()) if p.is_file()]
        return cls(str(target), tuple(files))

    @property
    def hash(self) -> str:
        h = hashlib.sha256()
        for rel, data in self.files:
            h.update(rel.encode() + b"\0" + len(data).to_bytes(8, "little") + data)
        return h.hexdigest()

    def materialise(self) -> pathlib.Path:
        """The files under a per-hash temporary directory (once per process); the config's path."""
        root = pathlib.Path(tempfile.gettempdir()) / f"tyrefric-config-{self.hash[:16]}"
        target = root / self.files[0][0]
        if not target.is_file():
            tmp = pathlib.Path(tempfile.mkdtemp(prefix="tyrefric-config-"))
            for rel, data in self.files:
                (tmp / rel).parent.mkdir(parents=True, exist_ok=True)
                (tmp / rel).write_bytes(data)
            try:
                os.replace(tmp, root)
            except OSError:  # another task of this machine was first
                import shutil

                shutil.rmtree(tmp, ignore_errors=True)
        return target


@dataclass(frozen=True)
class LogItem:
    """One log of the batch and where its results go."""

    source: str          # local path or fsspec URL
    size: int            # [bytes], part of the skip check
    car: str
    date: str            # YYYY-MM-DD or "unknown" (then the log's own time stamps decide)
    output: str          # relative to OUT, without the date partition when the date is unknown


@dataclass
class BatchSummary:
    """What a batch did. ``failed`` maps source -> error message."""

    written: List[str] = field(default_factory=list)
    skipped: List[str] = field(default_factory=list)
    failed: Dict[str, str] = field(default_factory=dict)
    seconds: float = 0.0
    frames: int = 0
    estimates: int = 0
    peak_worker_rss_bytes: int = 0
    task_seconds: float = 0.0    # sum of the written logs' task times on the workers [s]
    workers: int = 0
    dashboard: Optional[str] = None

    @property
    def exit_status(self) -> int:
        return min(len(self.failed), MAX_EXIT_STATUS)

    def as_dict(self) -> Dict[str, Any]:
        return {**dataclasses.asdict(self), "exit_status": self.exit_status}

    def text(self) -> str:
        n = len(self.written) + len(self.skipped) + len(self.failed)
        rate = (f"; {len(self.written) / self.seconds:.2f} logs/s, {self.frames / self.seconds:,.0f} frames/s"
                if self.seconds > 0 and self.written else "")
        return (f"{n} logs: {len(self.written)} written, {len(self.skipped)} skipped (same config), "
                f"{len(self.failed)} failed in {self.seconds:.1f} s on {self.workers} worker{'' if self.workers == 1 else 's'}{rate}; "
                f"peak worker memory {self.peak_worker_rss_bytes / 2**20:.0f} MiB")


# ---- expanding LOGS ------------------------------------------------------------------------

def _is_url(text: str) -> bool:
    return "://" in text


def _has_glob(text: str) -> bool:
    return any(c in text for c in "*?[")


def expand_logs(logs: Union[PathLike, Iterable[PathLike]]) -> List[Tuple[str, int]]:
    """(source, size) of every log named by paths, directories (recursively: ``LOG_SUFFIXES``),
    globs and fsspec URLs, in a stable order without duplicates."""
    import fsspec

    if isinstance(logs, (str, os.PathLike)):
        logs = [logs]
    found: Dict[str, int] = {}
    for item in logs:
        text = os.fspath(item)
        fs, root = fsspec.core.url_to_fs(text)
        url = _is_url(text)
        protocol = fs.protocol[0] if isinstance(fs.protocol, (tuple, list)) else fs.protocol

        def name(p: str, protocol=protocol, fs=fs, url=url) -> str:
            # Local files by their absolute path (also when named file://...), so a log named
            # both ways is one log; other filesystems by their full URL.
            if protocol in ("file", "local"):
                return str(pathlib.Path(p).resolve())
            return fs.unstrip_protocol(p) if url else p

        if _has_glob(root):
            matches = sorted(fs.glob(root))
            if not matches:
                raise FileNotFoundError(f"LOGS: '{text}' matches no file")
            for p in matches:
                if fs.isfile(p):
                    found.setdefault(name(p), int(fs.size(p)))
        elif fs.isdir(root):
            files = sorted(p for p in fs.find(root) if p.endswith(LOG_SUFFIXES))
            if not files:
                raise FileNotFoundError(f"LOGS: directory '{text}' holds no {'/'.join(LOG_SUFFIXES)} file")
            for p in files:
                found.setdefault(name(p), int(fs.size(p)))
        elif fs.isfile(root):
            found.setdefault(name(root), int(fs.size(root)))
        else:
            raise FileNotFoundError(f"LOGS: '{text}' is not a file, directory or matching glob")
    return list(found.items())


def car_and_date(source: str, car_pattern: str = DEFAULT_CAR_PATTERN) -> Tuple[str, str]:
    """Car and day named by a log's path (``UNKNOWN`` where it names none)."""
    path = source.replace("\\", "/")
    match = re.search(car_pattern, path)
    car = match.group("car") if match and match.groupdict().get("car") else UNKNOWN
    date = UNKNOWN
    for pattern in _DATE_PATTERNS:
        for m in pattern.finditer(path):
            try:
                date = _dt.date(int(m["y"]), int(m["m"]), int(m["d"])).isoformat()
            except ValueError:
                continue
            break
        if date != UNKNOWN:
            break
    return car, date


def _safe(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9._-]+", "_", text) or "_"


def output_name(source: str) -> str:
    """``<stem>-<8 hex of the source>.parquet``: stable across reruns, distinct for equal names."""
    base = source.rstrip("/").rsplit("/", 1)[-1]
    for suffix in sorted(LOG_SUFFIXES, key=len, reverse=True):
        if base.endswith(suffix):
            base = base[: -len(suffix)]
            break
    return f"{_safe(base)}-{hashlib.sha1(source.encode()).hexdigest()[:8]}.parquet"


def partition_dir(car: str, date: str) -> str:
    return f"car={_safe(car)}/date={date}"


# ---- one log on a worker -------------------------------------------------------------------

_CONFIGS: Dict[str, Any] = {}  # per worker process: config hash -> EstimatorConfig


def _load(bundle: ConfigBundle):
    key = bundle.hash
    if key not in _CONFIGS:
        from tyrefric.config import load_config

        _CONFIGS[key] = load_config(bundle.materialise())
    return _CONFIGS[key]


def _local_copy(source: str, tmpdir: str) -> str:
    """A local path for the C++ reader: the file itself, or a copy of a remote one (same name,
    so a ``.gz`` stays recognisable)."""
    if not _is_url(source) or source.startswith("file://"):
        return source[len("file://"):] if source.startswith("file://") else source
    import fsspec

    target = os.path.join(tmpdir, source.rstrip("/").rsplit("/", 1)[-1])
    with fsspec.open(source, "rb") as src, open(target, "wb") as dst:
        while True:
            chunk = src.read(1 << 22)
            if not chunk:
                break
            dst.write(chunk)
    return target


def _peak_rss_bytes() -> int:
    import resource

    return int(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss) * 1024  # Linux: KiB


def _interface_of(cfg_path: pathlib.Path, bus: str) -> Optional[str]:
    from tyrefric.config import read_document

    buses = read_document(cfg_path).get("can", {}).get("buses", {})
    return buses.get(bus, {}).get("interface") if bus in buses else None


def read_position(log_path: str, cfg_path: pathlib.Path, position: PositionSource):
    """(t [s] of measurement, latitude [deg], longitude [deg]) of a log's GNSS frames, or None."""
    from tyrefric import can

    interface = _interface_of(cfg_path, position.bus)
    if interface is None:
        return None
    dbc_path = pathlib.Path(position.dbc)
    if not dbc_path.is_file():
        dbc_path = can.DBC_DIR / position.dbc
    table = can.read_candump(log_path, {interface: can.load_dbc(dbc_path)})
    if "message" not in table.columns:
        return None
    rows = table[(table["message"] == position.message) & (table["status"] == int(can.DecodeStatus.ok))]
    if rows.empty:
        return None
    t = rows["t_ns"].to_numpy(dtype=np.int64) / 1e9 - position.latency_s
    return t, rows[position.latitude].to_numpy(dtype=float), rows[position.longitude].to_numpy(dtype=float)


def position_at(t: np.ndarray, fixes, max_gap_s: float) -> Tuple[np.ndarray, np.ndarray]:
    """Linear interpolation of the fixes at ``t`` [s]; NaN farther than ``max_gap_s`` from a fix."""
    ft, lat, lon = fixes
    order = np.argsort(ft, kind="stable")
    ft, lat, lon = ft[order], lat[order], lon[order]
    out_lat = np.interp(t, ft, lat)
    out_lon = np.interp(t, ft, lon)
    idx = np.clip(np.searchsorted(ft, t), 1, max(ft.size - 1, 1))
    near = np.minimum(np.abs(t - ft[idx - 1]), np.abs(ft[np.minimum(idx, ft.size - 1)] - t))
    far = (near > max_gap_s) | (t < ft[0] - max_gap_s) | (t > ft[-1] + max_gap_s)
    out_lat[far] = np.nan
    out_lon[far] = np.nan
    return out_lat, out_lon


class LogError(ValueError):
    """A log that cannot give estimates (corrupt, no configured bus, wrong DBC)."""


def _check(stats: Dict[str, Any], source: str, estimates: int) -> None:
    """Reject a log whose frames the configuration does not describe."""
    on_buses = sum(int(v) for v in stats["frames_per_bus"].values())
    if on_buses == 0:
        raise LogError(f"{source}: no frame on a configured bus ({', '.join(stats['frames_per_bus'])}); "
                       f"{stats['frames']} frames read, {stats.get('unknown_bus_frames', 0)} on other interfaces, "
                       f"{stats.get('bad_lines', 0)} unreadable lines (not a candump log, or corrupt?)")
    if estimates == 0:
        raise LogError(f"{source}: {on_buses} frames on the configured buses but no estimate")
    decoded_badly = int(stats["unknown_ids"]) + int(stats["decode_errors"])
    if decoded_badly > on_buses // 2:
        raise LogError(f"{source}: {decoded_badly} of {on_buses} frames have an unknown id or do not decode "
                       "(wrong DBC for this car?)")


def _log_date(t: np.ndarray) -> str:
    """UTC day of the first estimate when the log's time stamps are absolute (after 2000)."""
    if t.size and np.isfinite(t[0]) and t[0] > 946_684_800:
        return _dt.datetime.fromtimestamp(float(t[0]), tz=_dt.timezone.utc).date().isoformat()
    return UNKNOWN


@contextlib.contextmanager
def atomic_path(path: pathlib.Path):
    """Yield a temporary path in the target's directory; on success rename it over the target,
    on error remove it. Readers see the old file or the whole new one, never a part."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.parent / f".{path.name}.{uuid.uuid4().hex}.tmp"
    try:
        yield tmp
        with open(tmp, "rb+") as f:
            os.fsync(f.fileno())
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def atomic_write_bytes(path: pathlib.Path, data: bytes) -> None:
    with atomic_path(path) as tmp:
        tmp.write_bytes(data)


def process_log(item: LogItem, bundle: ConfigBundle, out: str, position: Optional[PositionSource],
                version: str) -> Dict[str, Any]:
    """The worker task: replay one log, write its Parquet file, return a small record."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    from tyrefric.pipeline import replay

    start = time.perf_counter()
    cfg_path = bundle.materialise()
    cfg = _load(bundle)
    with tempfile.TemporaryDirectory(prefix="tyrefric-log-") as tmpdir:
        local = _local_copy(item.source, tmpdir)
        if not os.path.isfile(local):
            raise FileNotFoundError(f"{item.source}: CAN log not found on worker")
        try:
            # Position first: its decoded frame table is freed before the estimates exist.
            fixes = read_position(local, cfg_path, position) if position is not None else None
            df = replay(local, cfg)
        except (ValueError, RuntimeError) as err:
            raise LogError(f"{item.source}: {err}") from None
        stats = df.attrs.pop("stats")
        _check(stats, item.source, len(df))
    # The fixes are on the log's clock; replay's t counts from the first frame, t_absolute is that clock.
    if fixes is not None:
        lat, lon = position_at(df["t_absolute"].to_numpy(), fixes, position.max_gap_s)  # type: ignore[union-attr]
        df["latitude_deg"] = lat
        df["longitude_deg"] = lon
    date = item.date if item.date != UNKNOWN else _log_date(df["t_absolute"].to_numpy())
    rel = f"{partition_dir(item.car, date)}/{item.output}"
    record = {
        "version": version, "config_hash": bundle.hash, "config": bundle.name, "source": item.source,
        "source_size": item.size, "car": item.car, "date": date, "stats": stats, "estimates": len(df),
        "position": fixes is not None, "written_utc": _dt.datetime.now(_dt.timezone.utc).isoformat(),
    }
    table = pa.Table.from_pandas(df, preserve_index=False)
    del df  # the Arrow table is the one copy kept while writing
    table = table.replace_schema_metadata({**(table.schema.metadata or {}),
                                           METADATA_KEY: json.dumps(record).encode()})
    with atomic_path(pathlib.Path(out) / rel) as tmp:
        pq.write_table(table, tmp, compression="zstd")
    del table
    return {"source": item.source, "output": rel, "frames": int(stats["frames"]), "estimates": record["estimates"],
            "seconds": time.perf_counter() - start, "peak_rss_bytes": _peak_rss_bytes()}


# ---- the batch ------------------------------------------------------------------------------

def read_record(path: PathLike) -> Optional[Dict[str, Any]]:
    """The ``tyrefric`` metadata record of a batch Parquet file (footer only), None if unreadable."""
    import pyarrow.parquet as pq

    try:
        meta = pq.read_schema(os.fspath(path)).metadata or {}
    except (OSError, ValueError):
        return None
    raw = meta.get(METADATA_KEY)
    return json.loads(raw) if raw else None


def _existing(out: pathlib.Path) -> Dict[str, Tuple[pathlib.Path, Dict[str, Any]]]:
    """Source -> (file, record) of every result already in OUT."""
    done: Dict[str, Tuple[pathlib.Path, Dict[str, Any]]] = {}
    for path in sorted(out.glob("car=*/date=*/*.parquet")):
        record = read_record(path)
        if record is not None:
            done[record["source"]] = (path, record)
    return done


def _open_client(client, scheduler: Optional[str], workers: Optional[int], processes: bool):
    """(client, things to close). Default: a LocalCluster of one single-threaded worker per core,
    so a worker holds one log at a time."""
    from distributed import Client, LocalCluster

    if client is not None:
        return client, []
    if scheduler:
        c = Client(scheduler)
        return c, [c]
    n = workers or os.cpu_count() or 1
    # Worker logs would print each failed log's traceback; failures.csv has the message.
    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=processes, dashboard_address=":0",
                           silence_logs=logging.CRITICAL)
    c = Client(cluster)
    return c, [c, cluster]


def _progress(futures, stream: TextIO, started: float) -> None:
    """Dask's bar on a terminal, otherwise one line per tenth of the logs."""
    from distributed import as_completed, progress

    if not futures:
        return
    if getattr(stream, "isatty", lambda: False)():
        progress(futures)
        return
    n = len(futures)
    last = -1
    for count, _done in enumerate(as_completed(futures), start=1):
        tenth = count * 10 // n
        if tenth > last:
            last = tenth
            failed = sum(1 for f in futures if f.status == "error")
            stream.write(f"batch: {count}/{n} logs ({100 * count // n} %), {failed} failed, "
                         f"{time.perf_counter() - started:.1f} s\n")
            stream.flush()


_TEMPORARY = re.compile(r"^\..+\.[0-9a-f]{32}\.tmp$")


def _remove_orphans(out: pathlib.Path) -> None:
    """Temporary files of writers that were killed (a dead worker cannot clean up); run after
    every task of the batch has finished, so none is still being written. One batch per OUT."""
    for path in out.glob("car=*/date=*/.*.tmp"):
        if _TEMPORARY.match(path.name):
            path.unlink(missing_ok=True)


def _failure_text(exc: BaseException) -> str:
    return " ".join(f"{type(exc).__name__}: {exc}".split())


def write_failures(out: pathlib.Path, failed: Dict[str, str], attempts: int) -> pathlib.Path:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["source", "error", "attempts"])
    for source, error in sorted(failed.items()):
        w.writerow([source, error, attempts])
    path = out / "failures.csv"
    atomic_write_bytes(path, buf.getvalue().encode())
    return path


def run(logs: Union[PathLike, Sequence[PathLike]], config: Optional[PathLike], out: PathLike, client=None, *,
        force: bool = False, scheduler: Optional[str] = None, workers: Optional[int] = None,
        processes: bool = True, position: Optional[PositionSource] = PositionSource(),
        car_pattern: str = DEFAULT_CAR_PATTERN, retries: int = 1,
        stream: Optional[TextIO] = None) -> BatchSummary:
    """Run every log through the estimator on a Dask cluster; write the Parquet dataset in ``out``.

    ``client``: a ``distributed.Client`` to use (left open); else ``scheduler`` (an address such
    as ``tcp://host:8786``), else a ``LocalCluster`` of ``workers`` (default: one per core)
    single-threaded workers, closed at the end. ``config``: the estimator configuration file
    (None: the bundled car). Logs already in ``out`` with the same configuration hash, package
    version and source size are skipped unless ``force``. ``position=None`` ignores GNSS.
    """
    from distributed import wait

    from tyrefric import __version__
    from tyrefric.config import default_config_path, load_config

    stream = stream if stream is not None else sys.stderr
    started = time.perf_counter()
    cfg_path = pathlib.Path(config) if config is not None else default_config_path()
    load_config(cfg_path)  # a bad configuration fails here, once, with its own message
    bundle = ConfigBundle.from_path(cfg_path)
    out_dir = pathlib.Path(out)
    out_dir.mkdir(parents=True, exist_ok=True)

    summary = BatchSummary()
    existing = {} if force else _existing(out_dir)
    todo: List[LogItem] = []
    for source, size in expand_logs(logs):
        car, date = car_and_date(source, car_pattern)
        prior = existing.get(source)
        if prior is not None:
            rec = prior[1]
            if (rec.get("config_hash") == bundle.hash and rec.get("version") == __version__
                    and rec.get("source_size") == size):
                summary.skipped.append(source)
                continue
        todo.append(LogItem(source, size, car, date, output_name(source)))

    if todo:
        c, to_close = _open_client(client, scheduler, workers, processes)
        try:
            summary.workers = len(c.scheduler_info().get("workers", {}))
            summary.dashboard = getattr(c, "dashboard_link", None)
            if summary.dashboard:
                stream.write(f"batch: dashboard {summary.dashboard}\n")
            stream.write(f"batch: {len(todo)} logs to run, {len(summary.skipped)} already done, "
                         f"{summary.workers} workers\n")
            stream.flush()
            futures = [c.submit(process_log, item, bundle, str(out_dir.resolve()), position, __version__,
                                key=f"tyrefric-log-{uuid.uuid4().hex}", retries=retries, pure=False)
                       for item in todo]
            _progress(futures, stream, started)
            wait(futures)
            for item, fut in zip(todo, futures):
                if fut.status == "finished":
                    res = fut.result()
                    summary.written.append(item.source)
                    summary.frames += res["frames"]
                    summary.estimates += res["estimates"]
                    summary.task_seconds += res["seconds"]
                    summary.peak_worker_rss_bytes = max(summary.peak_worker_rss_bytes, res["peak_rss_bytes"])
                else:
                    summary.failed[item.source] = _failure_text(fut.exception())
            del futures
        finally:
            for obj in to_close:
                obj.close()
    _remove_orphans(out_dir)
    write_failures(out_dir, summary.failed, attempts=1 + retries)
    summary.seconds = time.perf_counter() - started
    atomic_write_bytes(out_dir / "batch_summary.json", json.dumps(summary.as_dict(), indent=2).encode())
    return summary
