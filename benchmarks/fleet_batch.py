"""Throughput of ``tyrefric batch`` on Dask LocalClusters of 1, 2 and 4 workers against the same
logs in one process, and the per-task overhead (docs/fleet.md).

    python benchmarks/fleet_batch.py --logs 16 --seconds 30 --workers 1 2 4

The logs are copies of one synthetic candump log of the bundled buses (the generator of
``ecu_replay_bench.py``: every mapped message at its DBC rate, ~1 700 frames/s) of
``--seconds`` each, under ``car=benchNN/2026-12-01/``. "One process" runs
``tyrefric.batch.process_log`` - the task body: replay, Parquet, atomic rename - in a loop;
the batch adds Dask's scheduling, the pickling of the task and the result, and the
progress bookkeeping. Worker start-up, including each worker's first imports of tyrefric,
pandas and pyarrow, is timed separately (a cluster is started once and serves many batches). Per worker process the peak resident memory is reported as the
largest ``ru_maxrss`` of the tasks; its dependence on the log length is the memory line of
docs/fleet.md (``--seconds 60`` and ``--seconds 600``).
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import pathlib
import shutil
import tempfile
import time

from tyrefric import __version__, batch
from tyrefric.config import default_config_path


def _write_log(path: pathlib.Path, seconds: float) -> int:
    spec = importlib.util.spec_from_file_location("ecu_replay_bench", pathlib.Path(__file__).with_name("ecu_replay_bench.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)  # type: ignore[union-attr]
    return module.write_log(path, seconds)


def _warm() -> None:
    """What a worker imports for its first task (paid once per worker process)."""
    import pyarrow.parquet  # noqa: F401

    import tyrefric.can  # noqa: F401
    import tyrefric.pipeline  # noqa: F401


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--logs", type=int, default=16, help="number of logs (default 16)")
    parser.add_argument("--seconds", type=float, default=30.0, help="length of each log [s] (default 30)")
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2, 4])
    args = parser.parse_args()

    from distributed import Client, LocalCluster

    config = default_config_path()
    bundle = batch.ConfigBundle.from_path(config)
    with tempfile.TemporaryDirectory(prefix="tyrefric-fleet-bench-") as tmp:
        root = pathlib.Path(tmp)
        first = root / "logs" / "car=bench00" / "2026-12-01" / "log0.log"
        first.parent.mkdir(parents=True)
        _write_log(first, args.seconds)
        for k in range(1, args.logs):
            target = root / "logs" / f"car=bench{k:02d}" / "2026-12-01" / f"log{k}.log"
            target.parent.mkdir(parents=True)
            shutil.copyfile(first, target)
        items = [batch.LogItem(s, n, *batch.car_and_date(s), batch.output_name(s))
                 for s, n in batch.expand_logs(root / "logs")]
        size_mb = sum(i.size for i in items) / 1e6
        print(f"{args.logs} logs of {args.seconds:g} s ({size_mb:.1f} MB of candump text), tyrefric {__version__}, "
              f"{os.cpu_count()} cores")

        start = time.perf_counter()
        frames = 0
        peak = 0
        for item in items:
            res = batch.process_log(item, bundle, str(root / "serial"), batch.PositionSource(), __version__)
            frames += res["frames"]
            peak = max(peak, res["peak_rss_bytes"])
        serial = time.perf_counter() - start
        print(f"{'one process':<14} {args.logs / serial:7.2f} logs/s {frames / serial:12,.0f} frames/s "
              f"{serial:7.2f} s   peak RSS {peak / 2**20:5.0f} MiB   mean task {1e3 * serial / args.logs:6.1f} ms")

        for n in args.workers:
            t0 = time.perf_counter()
            cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0",
                                   silence_logs=50)
            client = Client(cluster)
            client.run(_warm)
            startup = time.perf_counter() - t0
            try:
                out = root / f"out{n}"
                summary = batch.run(root / "logs", config, out, client=client, force=True,
                                    stream=open(os.devnull, "w"))
                wall = summary.seconds
                overhead = (wall - serial) / args.logs if n == 1 else None
                extra = f"   overhead/task {1e3 * overhead:6.1f} ms" if overhead is not None else ""
                extra += f"   mean task on worker {1e3 * summary.task_seconds / max(len(summary.written), 1):6.1f} ms"
                print(f"{n} worker{'s' if n > 1 else ' '} {'':<5} {args.logs / wall:7.2f} logs/s "
                      f"{summary.frames / wall:12,.0f} frames/s {wall:7.2f} s   peak RSS/worker "
                      f"{summary.peak_worker_rss_bytes / 2**20:5.0f} MiB   (cluster start {startup:.1f} s){extra}")
                if summary.failed:
                    print(f"  failed: {summary.failed}")
            finally:
                client.close()
                cluster.close()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
