"""Decode throughput: tyrefric's C++ candump reader + decoder vs python-can + cantools, and
vs the time to count the file's lines.

Writes one candump log of N frames (default 1 000 000) of the bundled vehicle bus
(the three ESC/SAS messages in turn, random payloads), then reads the same file:

  * C++ arrays:    tyrefric._core.can.read_candump_decoded (read + decode in C++, arrays out)
  * C++ DataFrame: tyrefric.can.read_candump (the same, the DataFrame's columns written in C++)
  * baseline:      python-can's CanutilsLogReader + cantools Database.decode_message per frame
  * lower bound:   `wc -l` of the file (counting newlines in C, no parsing at all)

and prints frames/s for each, by wall and by CPU time, with its ratio to the baseline and to
the line count (medians of --repeat runs; the Python baseline runs once, it takes ~20 s). Every signal of the first
--check frames is compared with cantools' value, and the DataFrame with the arrays. Usage:

  python benchmarks/can_decode_bench.py [--frames N] [--log PATH] [--repeat 5]
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import statistics
import subprocess
import tempfile
import time
from typing import Tuple

import numpy as np


def write_log(path: str, n: int) -> None:
    rng = np.random.default_rng(1)
    ids = np.array([0x086, 0x101, 0x102])[np.arange(n) % 3]
    payload = rng.integers(0, 256, size=(n, 8), dtype=np.uint8)
    t_us = 1_700_000_000_000_000 + np.arange(n, dtype=np.int64) * 333
    hexdata = np.char.upper(np.array([row.tobytes().hex() for row in payload]))
    with open(path, "w") as f:
        for k in range(n):
            t = int(t_us[k])
            f.write(f"({t // 1_000_000:010d}.{t % 1_000_000:06d}) can0 {ids[k]:03X}#{hexdata[k]}\n")


def cpu_seconds() -> float:
    """CPU time of this process and its finished children (`wc`)."""
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    return time.process_time() + children.ru_utime + children.ru_stime


def median_seconds(fn, repeat: int) -> Tuple[float, float]:
    """Median wall and CPU seconds of fn()."""
    wall, cpu = [], []
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), cpu_seconds()
        fn()
        wall.append(time.perf_counter() - t0)
        cpu.append(cpu_seconds() - c0)
    return statistics.median(wall), statistics.median(cpu)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--frames", type=int, default=1_000_000)
    parser.add_argument("--log", default=None, help="where to write the log (default: a temp file; reused if it "
                                                    "exists with --frames lines)")
    parser.add_argument("--repeat", type=int, default=5, help="runs of each fast reader (median)")
    parser.add_argument("--check", type=int, default=30_000, help="frames compared signal by signal with cantools")
    args = parser.parse_args()

    import can
    import cantools

    from tyrefric import _core
    from tyrefric import can as tcan

    path = args.log or os.path.join(tempfile.mkdtemp(), "bench.log")
    n = args.frames
    wc = shutil.which("wc")
    if not (os.path.exists(path) and wc and int(subprocess.run([wc, "-l", path], capture_output=True, text=True,
                                                                check=True).stdout.split()[0]) == n):
        t0 = time.perf_counter()
        write_log(path, n)
        print(f"wrote {n} frames to {path} in {time.perf_counter() - t0:.1f} s")
    print(f"log: {n} frames, {os.path.getsize(path) / 1e6:.1f} MB; load average {open('/proc/loadavg').read().split()[:3]}")

    dbc = tcan.load_dbc("vehicle_esc")
    result = _core.can.read_candump_decoded(path, dbc.decoder, False)
    assert len(result["t_ns"]) == n
    cpp_s = median_seconds(lambda: _core.can.read_candump_decoded(path, dbc.decoder, False), args.repeat)
    df = tcan.read_candump(path, dbc)
    assert len(df) == n
    cpp_df_s = median_seconds(lambda: tcan.read_candump(path, dbc), args.repeat)
    wc_s = median_seconds(lambda: subprocess.run([wc, "-l", path], capture_output=True, check=True), args.repeat) \
        if wc else (float("nan"), float("nan"))

    # The DataFrame holds the arrays' values, column by column.
    values = np.asarray(result["values"])
    message = np.asarray(result["message"])
    for index, names in enumerate(dbc.columns):
        rows = message == index
        for j, name in enumerate(names):
            column = df[name].to_numpy()
            assert np.array_equal(column[rows], values[rows, j]) and np.isnan(column[~rows]).all(), name

    db = cantools.database.load_file(str(tcan.bundled_dbc("vehicle_esc")))
    # Every signal of the first --check frames equals cantools' (same doubles).
    for k, msg in zip(range(args.check), can.CanutilsLogReader(path)):
        decoded = db.decode_message(msg.arbitration_id, msg.data, decode_choices=False)
        assert list(decoded.values()) == list(values[k, :len(decoded)]), (k, decoded, values[k])

    t0, c0 = time.perf_counter(), cpu_seconds()
    count = 0
    checksum = 0.0
    for msg in can.CanutilsLogReader(path):
        decoded = db.decode_message(msg.arbitration_id, msg.data, decode_choices=False)
        checksum += next(iter(decoded.values()))
        count += 1
    py_s = time.perf_counter() - t0, cpu_seconds() - c0
    assert count == n
    ours = values[:, 0].sum()
    assert abs(ours - checksum) <= 1e-6 * max(1.0, abs(checksum)), (ours, checksum)

    def row(label: str, seconds: Tuple[float, float]) -> None:
        # CPU time too: on a shared machine the wall time mostly measures the other jobs.
        wall, cpu = seconds
        print(f"{label:34s} wall {n / wall:12,.0f} frames/s {wall * 1e3:8.1f} ms | CPU {n / cpu:12,.0f} frames/s "
              f"{cpu * 1e3:8.1f} ms | {py_s[1] / cpu:6.1f}x python-can+cantools {wc_s[1] / cpu:5.2f}x wc -l (CPU)")

    print(f"medians of {args.repeat} runs (python-can + cantools: one run)")
    row("C++ read+decode (arrays)", cpp_s)
    row("C++ read+decode (DataFrame)", cpp_df_s)
    row("python-can + cantools (baseline)", py_s)
    row("wc -l (lower bound: count lines)", wc_s)


if __name__ == "__main__":
    main()
