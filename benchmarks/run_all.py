"""Every performance figure of issue 16 in one run, each beside its baseline, ratio and goal.

Runs the benchmark scripts as subprocesses (modest sizes by default: a few minutes on the shared
2-core box) and prints one table:

    python benchmarks/run_all.py [--quick] [--markdown] [--ecu build/cpp/tyrefric-ecu] [--only estimator import ...]

- ``estimator_bench.py --json``: C++ ``step()`` p50 / p90 / p99.9, ``Estimator.run`` against the
  NumPy implementation and a per-row ``step`` loop, and ``run``'s overhead over the C++ step;
- ``can_decode_bench.py``: candump read + decode (arrays, DataFrame) against python-can + cantools;
- ``ecu_replay_bench.py``: ``tyrefric-ecu --replay`` and ``tyrefric.replay``;
- ``import_bench.py --json``: ``import tyrefric`` against an empty interpreter and ``import numpy``;
- the demo: ``python -m tyrefric demo`` (as scripts/demo.sh runs it), wall time.

The CAN and replay scripts print text, not JSON: their ``frames/s`` lines are read loosely (label
and number), and what cannot be read is shown raw, so a change of their wording does not break
this runner. ``--raw`` prints every script's whole output as well.
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import re
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from typing import List, Optional

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent
SECTIONS = ("estimator", "can", "replay", "import", "demo")


@dataclass
class Row:
    quantity: str
    value: str
    baseline: str = ""
    baseline_value: str = ""
    ratio: str = ""
    goal: str = ""


def script(name: str, *args: str, raw: bool = False) -> str:
    """stdout of a benchmark script (its stderr passes through); a failure is reported, not raised."""
    start = time.perf_counter()
    run = subprocess.run([sys.executable, str(HERE / name), *args], capture_output=True, text=True)
    print(f"  {name} {' '.join(args)}: {time.perf_counter() - start:.0f} s", file=sys.stderr)
    if raw or run.returncode != 0:
        print(run.stdout, file=sys.stderr)
    if run.returncode != 0:
        print(f"{name} exited {run.returncode}:\n{run.stderr}", file=sys.stderr)
    return run.stdout


def last_json(text: str) -> Optional[dict]:
    for line in reversed(text.strip().splitlines()):
        if line.startswith("{"):
            try:
                return json.loads(line)
            except json.JSONDecodeError:
                return None
    return None


def ns(x: float) -> str:
    return f"{x / 1e3:.2f} µs" if x >= 1e4 else f"{x:.0f} ns"


def rate(x: float) -> str:
    return f"{x / 1e6:.2f} M frames/s" if x >= 1e5 else f"{x / 1e3:.1f} k frames/s"


def estimator_rows(quick: bool, raw: bool) -> List[Row]:
    sizes = ["--samples", "50000", "--numpy-samples", "5000", "--step-rows", "5000"] if quick else \
        ["--samples", "200000", "--numpy-samples", "20000", "--step-rows", "10000"]
    out = last_json(script("estimator_bench.py", *sizes, "--json", raw=raw))
    if out is None:
        return [Row("estimator benchmark", "failed (see above)")]
    step, bundled = out["step_ns"], out["step_bundled_ns"]
    run, numpy_ns, loop = out["run_ns"], out["numpy_ns"], out["step_loop_ns"]
    rows = [Row(f"C++ step() {p}, bundled config", ns(bundled[f"step_{k}_ns"]), goal=g)
            for p, k, g in (("p50", "p50", "<= 150 ns"), ("p90", "p90", ""), ("p99.9", "p999", "<= 1 µs"))]
    rows += [Row("C++ step() p50 / mean, benchmark config", f"{ns(step['step_p50_ns'])} / {ns(step['step_mean_ns'])}")]
    rows += [
        Row("Estimator.run per sample", ns(run), "NumPy implementation", ns(numpy_ns), f"{numpy_ns / run:.1f}x",
            ">= 10x"),
        Row("Estimator.run per sample", ns(run), "per-row Estimator.step loop", ns(loop), f"{loop / run:.1f}x",
            ">= 50x"),
        Row("Estimator.run overhead over step()", ns(run - step["step_mean_ns"]), "C++ step() mean",
            ns(step["step_mean_ns"]), f"{run / step['step_mean_ns']:.2f}x"),
        Row("Estimator.run, 5 columns", ns(out["run_few_columns_ns"]), "Estimator.run, all columns", ns(run),
            f"{out['run_few_columns_ns'] / run:.2f}x"),
        Row("NumPy vs C++ agreement", "yes" if out["agreement"] else "NO",
            goal="max abs difference <= 1e-9"),
    ]
    return rows


def loose_rates(text: str) -> List[tuple]:
    """(label, frames/s) of every line that names a rate, whatever else it says."""
    found = []
    for line in text.splitlines():
        match = re.search(r"([\d,]+(?:\.\d+)?)\s*(M\s*)?frames/s", line)
        if not match:
            continue
        value = float(match.group(1).replace(",", "")) * (1e6 if match.group(2) else 1.0)
        head = line[: match.start()].strip()
        # "name   wall   1,234 frames/s ...": the name ends at the first run of spaces; else at a colon.
        label = re.split(r"\s{2,}", head)[0] if re.search(r"\s{2,}", head) else head.split(":")[0]
        found.append((label.strip(" :-") or line.strip(), value))
    return found


def can_rows(quick: bool, raw: bool) -> List[Row]:
    text = script("can_decode_bench.py", "--frames", "50000" if quick else "200000", raw=raw)
    rates = loose_rates(text)
    base = next((v for k, v in rates if "python-can" in k or "cantools" in k), None)
    rows = []
    for label, value in rates:
        if "python-can" in label or "cantools" in label:
            continue
        goal = ">= 4 M frames/s" if "DataFrame" in label else ">= 10 M frames/s" if "array" in label else ""
        rows.append(Row(f"candump {label}", rate(value), "python-can + cantools" if base else "",
                        rate(base) if base else "", f"{value / base:.0f}x" if base else "", goal))
    if base is not None:
        rows.append(Row("candump python-can + cantools", rate(base)))
    if not rows:
        rows.append(Row("candump decode", "unparsed: " + " | ".join(text.strip().splitlines()[-3:])))
    return rows


def replay_rows(quick: bool, raw: bool, ecu: Optional[str]) -> List[Row]:
    args = ["--seconds", "10" if quick else "30"] + (["--ecu", ecu] if ecu else [])
    text = script("ecu_replay_bench.py", *args, raw=raw)
    rows = []
    for label, value in loose_rates(text):
        goal = ">= 3 M frames/s" if "ecu" in label else ""
        rows.append(Row(f"replay {label}", rate(value), goal=goal))
    if not rows:
        rows.append(Row("replay", "unparsed: " + " | ".join(text.strip().splitlines()[-3:])))
    return rows


def import_rows(quick: bool, raw: bool) -> List[Row]:
    out = last_json(script("import_bench.py", "--runs", "5" if quick else "11", "--json", raw=raw))
    if out is None:
        return [Row("import benchmark", "failed (see above)")]
    s = out["seconds"]
    empty = s["empty interpreter"]
    ms = lambda x: f"{x * 1e3:.0f} ms"  # noqa: E731
    return [
        Row("import tyrefric", ms(s["import tyrefric"]), "empty interpreter", ms(empty),
            f"{(s['import tyrefric'] - empty) * 1e3:+.0f} ms", "<= 100 ms"),
        Row("from tyrefric import Estimator", ms(s["from tyrefric import Estimator"]), "import numpy",
            ms(s["import numpy"]), f"{(s['from tyrefric import Estimator'] - s['import numpy']) * 1e3:+.0f} ms"),
        Row("heavy modules after import tyrefric", " ".join(out["heavy_modules"]) or "none", goal="none"),
    ]


def demo_rows(quick: bool) -> List[Row]:
    with tempfile.TemporaryDirectory() as tmp:
        args = [sys.executable, "-m", "tyrefric", "demo", "-o", tmp] + (["--drives", "steady_high_mu"] if quick else [])
        start = time.perf_counter()
        run = subprocess.run(args, capture_output=True, text=True)
        wall = time.perf_counter() - start
        figures = len(list(pathlib.Path(tmp).glob("figures/*.png")))
    print(f"  tyrefric demo: {wall:.0f} s", file=sys.stderr)
    if run.returncode != 0:
        print(run.stdout + run.stderr, file=sys.stderr)
        return [Row("tyrefric demo", "failed (see above)")]
    what = "1 drive" if quick else "4 drives"
    return [Row(f"tyrefric demo ({what}, {figures} figures)", f"{wall:.1f} s", goal="<= 8 s" if not quick else "")]


def table(rows: List[Row], markdown: bool = False) -> str:
    head = Row("quantity", "value", "baseline", "baseline value", "ratio", "goal")
    cells = [[r.quantity, r.value, r.baseline, r.baseline_value, r.ratio, r.goal] for r in [head] + rows]
    if markdown:  # for docs/benchmarks.md
        lines = ["| " + " | ".join(c) + " |" for c in cells]
        lines.insert(1, "|---|---|---|---|---|---|")
        return "\n".join(lines)
    widths = [max(len(c[i]) for c in cells) for i in range(6)]
    lines = [" | ".join(c[i].ljust(widths[i]) for i in range(6)).rstrip() for c in cells]
    lines.insert(1, "-+-".join("-" * w for w in widths))
    return "\n".join(lines)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="smaller sizes (about a minute), one demo drive")
    parser.add_argument("--only", nargs="+", choices=SECTIONS, default=list(SECTIONS))
    parser.add_argument("--ecu", default=None, help="tyrefric-ecu program (default: build/cpp's, else on PATH)")
    parser.add_argument("--raw", action="store_true", help="also print each script's whole output (stderr)")
    parser.add_argument("--markdown", action="store_true", help="print the table as Markdown")
    args = parser.parse_args()
    ecu = args.ecu or next((str(p) for p in (ROOT / "build/cpp/tyrefric-ecu",) if p.exists()), None) \
        or shutil.which("tyrefric-ecu")
    load_before = os.getloadavg()
    start = time.perf_counter()
    rows: List[Row] = []
    if "estimator" in args.only:
        rows += estimator_rows(args.quick, args.raw)
    if "can" in args.only:
        rows += can_rows(args.quick, args.raw)
    if "replay" in args.only:
        rows += replay_rows(args.quick, args.raw, ecu)
    if "import" in args.only:
        rows += import_rows(args.quick, args.raw)
    if "demo" in args.only:
        rows += demo_rows(args.quick)
    load_after = os.getloadavg()
    print(table(rows, args.markdown))
    print(f"\n{os.cpu_count()} CPUs; load average (1, 5, 15 min) before {' '.join(f'{x:.2f}' for x in load_before)}, "
          f"after {' '.join(f'{x:.2f}' for x in load_after)}; {time.perf_counter() - start:.0f} s in all")
    return 0


if __name__ == "__main__":
    sys.exit(main())
