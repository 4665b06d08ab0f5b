"""Replay throughput of the CAN -> estimator pipeline: tyrefric-ecu --replay and
tyrefric.replay on the same synthetic candump log of the bundled buses.

    python benchmarks/ecu_replay_bench.py --seconds 60

The log carries every mapped message at its DBC rate (SAS/ESC 100 Hz, wheel speeds 50 Hz,
S-350 250 Hz, arm-angle ADC 200 Hz, CANopen SYNC + TxPDO2 500 Hz, TxPDO1 100 Hz,
heartbeat 10 Hz) with valid counters and checksums; the estimator steps at 200 Hz.
"""

from __future__ import annotations

import argparse
import pathlib
import shutil
import subprocess
import sys
import tempfile
import time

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


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--seconds", type=float, default=60.0)
    parser.add_argument("--ecu", default=shutil.which("tyrefric-ecu"))
    args = parser.parse_args()
    config = tyrefric.default_config_path()
    with tempfile.TemporaryDirectory() as tmp:
        log = pathlib.Path(tmp) / "bench.log"
        frames = write_log(log, args.seconds)
        print(f"log: {frames} frames, {args.seconds:g} s of driving, {log.stat().st_size / 1e6:.1f} MB")
        if args.ecu:
            start = time.perf_counter()
            run = subprocess.run([args.ecu, "--config", str(config), "--replay", str(log), "--output",
                                  str(pathlib.Path(tmp) / "out.csv")], capture_output=True, text=True)
            elapsed = time.perf_counter() - start
            if run.returncode != 0:
                print(run.stderr, file=sys.stderr)
                return 1
            print(f"tyrefric-ecu --replay (CSV to a file): {elapsed:.3f} s, {frames / elapsed:,.0f} frames/s, "
                  f"{args.seconds / elapsed:,.0f}x real time")
        cfg = tyrefric.load_config(config)
        start = time.perf_counter()
        out = tyrefric.replay(log, cfg)
        elapsed = time.perf_counter() - start
        print(f"tyrefric.replay (DataFrame): {elapsed:.3f} s, {frames / elapsed:,.0f} frames/s, "
              f"{len(out)} estimates, {args.seconds / elapsed:,.0f}x real time")
    return 0


if __name__ == "__main__":
    sys.exit(main())
