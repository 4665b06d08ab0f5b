"""Time of ``import tyrefric`` in a fresh interpreter, against named baselines, in one run.

Each figure is the median wall time of ``--runs`` fresh ``python -c`` processes: an empty
interpreter (``pass``), ``import numpy`` (every tyrefric function takes arrays), ``import
pandas`` (what ``import tyrefric`` used to pull in), and ``import tyrefric``. The difference
tyrefric - numpy is what the package itself costs.

    python benchmarks/import_bench.py [--runs 15]
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time

CASES = (("empty interpreter", "pass"), ("import numpy", "import numpy"), ("import pandas", "import pandas"),
         ("import tyrefric", "import tyrefric"))


def wall(code: str, runs: int) -> float:
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-c", code], check=True)
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=15)
    args = parser.parse_args()
    heavy = subprocess.run([sys.executable, "-c", "import sys, tyrefric; print(' '.join(m for m in ('pandas', "
                            "'matplotlib', 'scipy', 'can', 'cantools') if m in sys.modules))"],
                           check=True, capture_output=True, text=True).stdout.strip()
    t = {name: wall(code, args.runs) for name, code in CASES}
    print(f"median of {args.runs} fresh processes; load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs")
    for name, value in t.items():
        print(f"{name:20s} {value * 1e3:7.1f} ms")
    print(f"tyrefric - numpy      {(t['import tyrefric'] - t['import numpy']) * 1e3:7.1f} ms")
    print(f"ratio tyrefric / pandas import  {t['import tyrefric'] / t['import pandas']:.2f}")
    print(f"heavy modules loaded by import tyrefric: {heavy or 'none'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
