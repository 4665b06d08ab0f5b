"""Time of ``import tyrefric`` in a fresh interpreter, against named baselines, in one run.

Each figure is the median wall time of ``--runs`` fresh ``python -c`` processes: an empty
interpreter (``pass``), ``import numpy`` (what the estimator's functions take and return),
``import pandas`` (what ``import tyrefric`` used to pull in), ``import tyrefric`` (the public
names resolve on first use, so this is the package alone), and ``from tyrefric import Estimator``
(the first real use: the extension and NumPy). The differences to the empty interpreter are what
the package itself costs.

    python benchmarks/import_bench.py [--runs 15] [--json]

``--json`` prints one JSON object (seconds) as the last line, for benchmarks/run_all.py.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time

CASES = (("empty interpreter", "pass"), ("import numpy", "import numpy"), ("import pandas", "import pandas"),
         ("import tyrefric", "import tyrefric"), ("from tyrefric import Estimator", "from tyrefric import Estimator"))
HEAVY = ("numpy", "pandas", "matplotlib", "scipy", "can", "cantools", "tyrefric._core")


def walls(runs: int) -> dict:
    """Median wall time per case; the cases take turns, so a change of the machine's load hits all alike."""
    times = {name: [] for name, _ in CASES}
    for _ in range(runs):
        for name, code in CASES:
            t0 = time.perf_counter()
            subprocess.run([sys.executable, "-c", code], check=True)
            times[name].append(time.perf_counter() - t0)
    return {name: statistics.median(v) for name, v in times.items()}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=15)
    parser.add_argument("--json", action="store_true", help="also print the figures as one JSON line")
    args = parser.parse_args()
    heavy = subprocess.run([sys.executable, "-c", f"import sys, tyrefric; print(' '.join(m for m in {HEAVY!r} "
                            "if m in sys.modules))"], check=True, capture_output=True, text=True).stdout.strip()
    load = os.getloadavg()[0]
    t = walls(args.runs)
    empty = t["empty interpreter"]
    print(f"median of {args.runs} fresh processes; load average {load:.2f} on {os.cpu_count()} CPUs")
    for name, value in t.items():
        print(f"{name:31s} {value * 1e3:7.1f} ms   (- empty interpreter: {(value - empty) * 1e3:6.1f} ms)")
    print(f"ratio import tyrefric / import pandas  {t['import tyrefric'] / t['import pandas']:.2f}")
    print(f"heavy modules loaded by import tyrefric: {heavy or 'none'}")
    if args.json:
        print(json.dumps({"runs": args.runs, "load_average": load, "heavy_modules": heavy.split(),
                          "seconds": t}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
