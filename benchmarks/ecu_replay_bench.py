"""Replay throughput of the CAN -> estimator pipeline: tyrefric-ecu --replay and
tyrefric.replay on the same synthetic candump log of the bundled buses.

    python benchmarks/ecu_replay_bench.py --seconds 60

The log carries every mapped message at its DBC rate (SAS/ESC 100 Hz, wheel speeds 50 Hz,
S-350 250 Hz, arm-angle ADC 200 Hz, CANopen SYNC + TxPDO2 500 Hz, TxPDO1 100 Hz,
heartbeat 10 Hz) with valid counters and checksums; the estimator steps at 200 Hz.

Printed: frames/s of `tyrefric-ecu --replay` (CSV to a file) and of `tyrefric.replay` (the
Python replay path, the baseline), each the median of --repeat runs, with their ratio; with
--baseline-ecu OLD also an earlier build of the program on the same log (e.g. the last commit
before a change), whose CSV must hold the same numbers.
"""

from __future__ import annotations

import argparse
import pathlib
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from typing import Tuple

import tyrefric

T0 = 1_700_000_000


def crc8_sae_j1850(data: bytes) -> int:
    """The supervisor's CRC-8/SAE-J1850 (the one implementation, bound from C++)."""
    return tyrefric._core.can.compute_checksum("crc8_sae_j1850", bytes(data), len(data))


def xor7(d: bytearray) -> bytearray:
    x = 0
    for b in d[:7]:
        x ^= b
    d[7] = x
    return d


def write_log(path: pathlib.Path, seconds: float) -> int:
    lines = []
    counters = {"sas": 0, "dyn": 0, "ws": 0, "adc": 0}

    def add(t_us: int, iface: str, frame_id: int, data: bytes) -> None:
        lines.append((t_us, f"({T0 + t_us // 1_000_000}.{t_us % 1_000_000:06d}) {iface} {frame_id:03X}#{data.hex().upper()}"))

    for t_ms in range(int(seconds * 1000)):
        us = t_ms * 1000
        if t_ms % 2 == 0:
            add(us, "can2", 0x080, b"")
            add(us + 200, "can2", 0x281, bytes.fromhex("001000F000000000"))
        if t_ms % 4 == 0:
            add(us + 700, "can1", 0x7E0, bytes.fromhex("201C98FE00000000"))
        if t_ms % 5 == 0:
            a = bytearray([0xC8, 0x00, 0x38, 0xFF, counters["adc"] & 0xFF, 0, 0, 0])
            counters["adc"] += 1
            a[7] = crc8_sae_j1850(bytes(a[:7]))
            add(us + 900, "can2", 0x310, bytes(a))
        if t_ms % 10 == 0:
            add(us + 60, "can2", 0x181, b"\x03")
            add(us + 100, "can0", 0x086, bytes(xor7(bytearray([0x64, 0, 0, 0, 0, 0, counters["sas"] & 0xF, 0]))))
            add(us + 300, "can0", 0x101, bytes(xor7(bytearray([0xC4, 0x09, 0xE8, 0x03, 0, 0, counters["dyn"] & 0xF, 0]))))
            counters["sas"] += 1
            counters["dyn"] += 1
        if t_ms % 20 == 0:
            add(us + 500, "can0", 0x102, bytes(xor7(bytearray([0x7D, 0x03, 0xE8, 0x1F, 0x40, 0xFA, counters["ws"] & 0xF, 0]))))
            counters["ws"] += 1
        if t_ms % 100 == 0:
            add(us + 50, "can2", 0x701, b"\x05")
    lines.sort(key=lambda x: x[0])
    path.write_text("\n".join(text for _, text in lines) + "\n")
    return len(lines)


def child_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def run_ecu(ecu: str, config: pathlib.Path, log: pathlib.Path, out: pathlib.Path, repeat: int) -> Tuple[float, float]:
    """Median wall and CPU seconds of `ecu --replay log`."""
    wall, cpu = [], []
    for _ in range(repeat):
        start, start_cpu = time.perf_counter(), child_cpu()
        run = subprocess.run([ecu, "--config", str(config), "--replay", str(log), "--output", str(out)],
                             capture_output=True, text=True)
        wall.append(time.perf_counter() - start)
        cpu.append(child_cpu() - start_cpu)
        if run.returncode != 0:
            raise SystemExit(f"{ecu}: {run.stderr.strip()}")
    return statistics.median(wall), statistics.median(cpu)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seconds", type=float, default=60.0)
    parser.add_argument("--ecu", default=shutil.which("tyrefric-ecu"))
    parser.add_argument("--baseline-ecu", default=None, help="an earlier tyrefric-ecu to compare with")
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    config = tyrefric.default_config_path()
    with tempfile.TemporaryDirectory() as tmp:
        log = pathlib.Path(tmp) / "bench.log"
        frames = write_log(log, args.seconds)
        print(f"log: {frames} frames, {args.seconds:g} s of driving, {log.stat().st_size / 1e6:.1f} MB; "
              f"load average {' '.join(open('/proc/loadavg').read().split()[:3])}")
        cfg = tyrefric.load_config(config)
        wall, cpu = [], []
        for _ in range(args.repeat):
            start, start_cpu = time.perf_counter(), time.process_time()
            out = tyrefric.replay(log, cfg)
            wall.append(time.perf_counter() - start)
            cpu.append(time.process_time() - start_cpu)
        py = statistics.median(wall), statistics.median(cpu)

        def row(label: str, seconds: Tuple[float, float]) -> None:
            # CPU time too: on a shared machine the wall time mostly measures the other jobs.
            print(f"{label:44s} wall {seconds[0]:6.3f} s {frames / seconds[0]:11,.0f} frames/s | "
                  f"CPU {seconds[1]:6.3f} s {frames / seconds[1]:11,.0f} frames/s {py[1] / seconds[1]:6.2f}x "
                  f"tyrefric.replay | {args.seconds / seconds[0]:6,.0f}x real time")

        print(f"medians of {args.repeat} runs; {len(out)} estimates")
        row("tyrefric.replay (DataFrame; baseline)", py)
        if args.ecu:
            csv = pathlib.Path(tmp) / "out.csv"
            row("tyrefric-ecu --replay (CSV to a file)", run_ecu(args.ecu, config, log, csv, args.repeat))
            if args.baseline_ecu:
                old = pathlib.Path(tmp) / "old.csv"
                row("earlier tyrefric-ecu (--baseline-ecu)", run_ecu(args.baseline_ecu, config, log, old, args.repeat))
                same = _same_numbers(csv, old)
                print(f"CSV of both builds: {'the same doubles' if same else 'DIFFERENT'}")
                if not same:
                    return 1
    return 0


def _same_numbers(a: pathlib.Path, b: pathlib.Path) -> bool:
    """Both CSVs hold the same header and, parsed, the same doubles (the text may differ)."""
    import numpy as np

    ha, hb = a.read_text().split("\n", 1)[0], b.read_text().split("\n", 1)[0]
    va, vb = np.loadtxt(a, delimiter=",", skiprows=1, ndmin=2), np.loadtxt(b, delimiter=",", skiprows=1, ndmin=2)
    return ha == hb and va.shape == vb.shape and bool(np.array_equal(va, vb, equal_nan=True))


if __name__ == "__main__":
    sys.exit(main())
