"""Fleet summary (``tyrefric fleet-report OUT``): per car and day, from the batch's Parquet files.

Per car and day: hours of estimates, the distribution of valid μ_potential (both front
wheels pooled; valid = ``estimate_invalid`` clear, nothing else), the share of time with a
valid estimate, the time above 80 % utilisation (μ_used / μ_potential > 0.8 while valid),
and how often each plausibility monitor's fault started (rising edges of the fault bits of
``flags_fl | flags_fr | vehicle_flags``; docs/monitors.md). Written as Markdown and HTML
with two figures; docs/fleet.md.
"""

from __future__ import annotations

import html
import os
import pathlib
from dataclasses import dataclass, field
from typing import Dict, List, Tuple, Union

import numpy as np
import pandas as pd

from tyrefric.estimator import FAULT_FLAGS, Flag
from tyrefric.fleet.dataset import WHEELS, iter_logs, valid

PathLike = Union[str, "os.PathLike[str]"]
UTILISATION_THRESHOLD = 0.8
QUANTILES = (0.05, 0.25, 0.5, 0.75, 0.95)
FAULTS = tuple(f for f in Flag if f & FAULT_FLAGS)
_COLUMNS = ["t", "vehicle_flags"] + [f"{c}_{w}" for w in WHEELS for c in ("mu_potential", "mu_used", "flags")]


@dataclass
class _Group:
    logs: int = 0
    samples: int = 0             # wheel-samples
    valid_samples: int = 0
    seconds: float = 0.0         # per wheel, summed over both: 2 x drive time
    high_utilisation_s: float = 0.0
    mu_values: List[np.ndarray] = field(default_factory=list)
    faults: Dict[str, int] = field(default_factory=dict)


def _onsets(mask: np.ndarray, bit: int) -> int:
    on = (mask & np.uint32(bit)) != 0
    return int(on[0]) + int(np.count_nonzero(on[1:] & ~on[:-1])) if on.size else 0


def _row(car: str, date: str, g: _Group) -> Dict:
    mu = np.concatenate(g.mu_values) if g.mu_values else np.zeros(0)
    q = np.quantile(mu, QUANTILES) if mu.size else np.full(len(QUANTILES), np.nan)
    return {
        "car": car, "date": date, "logs": g.logs, "hours": g.seconds / 2 / 3600.0,
        "valid_share": g.valid_samples / g.samples if g.samples else 0.0,
        **{f"mu_p{int(round(100 * p)):02d}": float(v) for p, v in zip(QUANTILES, q)},
        "high_utilisation_s": g.high_utilisation_s / 2,  # wheel-seconds -> seconds (mean of the wheels)
        "faults": dict(sorted(g.faults.items())),
    }


def summarise(out: PathLike) -> pd.DataFrame:
    """One row per (car, date). Reads one log at a time; the files come sorted by partition, so
    a car-day's valid mu values (for exact quantiles) are the most ever held."""
    rows: List[Dict] = []
    key, g = None, _Group()
    for record, df in iter_logs(out, _COLUMNS):
        if (record["car"], record["date"]) != key:
            if key is not None:
                rows.append(_row(*key, g))
            key, g = (record["car"], record["date"]), _Group()
        g.logs += 1
        dt = 1.0 / float(record["stats"]["rate_hz"])
        union = df["vehicle_flags"].to_numpy(np.uint32).copy()
        for w in WHEELS:
            flags = df[f"flags_{w}"].to_numpy(np.uint32)
            union |= flags
            ok = valid(flags)
            mu = df[f"mu_potential_{w}"].to_numpy()[ok]
            used = df[f"mu_used_{w}"].to_numpy()[ok]
            g.samples += flags.size
            g.valid_samples += int(ok.sum())
            g.seconds += flags.size * dt
            with np.errstate(divide="ignore", invalid="ignore"):
                util = np.where(mu > 0, used / mu, np.inf)
            g.high_utilisation_s += float(np.count_nonzero(util > UTILISATION_THRESHOLD)) * dt
            g.mu_values.append(mu.astype(np.float32))
        for fault in FAULTS:
            n = _onsets(union, int(fault))
            if n:
                g.faults[fault.name] = g.faults.get(fault.name, 0) + n
    if key is not None:
        rows.append(_row(*key, g))
    table = pd.DataFrame(rows)
    return table.sort_values(["car", "date"], ignore_index=True) if len(table) else table


def _save(fig, path: pathlib.Path) -> None:
    import io

    import matplotlib.pyplot as plt

    from tyrefric.batch import atomic_write_bytes

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90)
    plt.close(fig)
    atomic_write_bytes(path, buf.getvalue())


def _figures(table: pd.DataFrame, directory: pathlib.Path) -> List[pathlib.Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    directory.mkdir(parents=True, exist_ok=True)
    labels = [f"{r.car}\n{r.date}" for r in table.itertuples()]
    paths = []
    fig, ax = plt.subplots(figsize=(max(6, 1.1 * len(labels)), 4))
    stats = [{"med": r.mu_p50, "q1": r.mu_p25, "q3": r.mu_p75, "whislo": r.mu_p05, "whishi": r.mu_p95,
              "label": label} for r, label in zip(table.itertuples(), labels)]
    ax.bxp(stats, showfliers=False)  # from the quantiles: the values are not kept
    ax.set_ylabel("valid mu_potential [-] (box: quartiles, whiskers: 5-95 %)")
    ax.set_title("Friction potential per car and day")
    fig.tight_layout()
    paths.append(directory / "mu_distribution.png")
    _save(fig, paths[-1])
    fig, ax = plt.subplots(figsize=(max(6, 1.1 * len(labels)), 3.5))
    ax.bar(range(len(labels)), 100 * table["valid_share"].to_numpy())
    ax.set_xticks(range(len(labels)), labels, fontsize=8)
    ax.set_ylabel("time with a valid estimate [%]")
    ax.set_ylim(0, 100)
    fig.tight_layout()
    paths.append(directory / "valid_share.png")
    _save(fig, paths[-1])
    return paths


def _fmt(v: float, digits: int = 2) -> str:
    return "-" if not np.isfinite(v) else f"{v:.{digits}f}"


def _rows(table: pd.DataFrame) -> Tuple[List[str], List[List[str]]]:
    head = ["car", "date", "logs", "hours", "valid [%]", "mu p5", "p25", "median", "p75", "p95",
            "> 80 % util. [s]", "monitor faults (onsets)"]
    body = []
    for r in table.itertuples():
        faults = ", ".join(f"{k} {v}" for k, v in r.faults.items()) or "none"
        body.append([r.car, r.date, str(r.logs), _fmt(r.hours, 3), _fmt(100 * r.valid_share, 1), _fmt(r.mu_p05),
                     _fmt(r.mu_p25), _fmt(r.mu_p50), _fmt(r.mu_p75), _fmt(r.mu_p95), _fmt(r.high_utilisation_s, 1),
                     faults])
    return head, body


def write_report(out: PathLike, destination: PathLike = None) -> Dict[str, pathlib.Path]:
    """``fleet_report.md``, ``fleet_report.html`` and figures under ``destination`` (default
    OUT/_report: outside the dataset, Parquet readers skip names starting with "_")."""
    from tyrefric.batch import atomic_write_bytes

    table = summarise(out)
    dest = pathlib.Path(destination) if destination is not None else pathlib.Path(out) / "_report"
    figures = _figures(table, dest)
    head, body = _rows(table)
    intro = ("Valid means the estimator's `estimate_invalid` flag is clear. Utilisation is "
             "mu_used / mu_potential while valid. Faults count the onsets of each monitor's fault bit.")
    md = ["# Fleet friction report", "", f"Source: `{out}`", "", intro, "",
          "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    md += ["| " + " | ".join(row) + " |" for row in body]
    md += [""] + [f"![{p.stem}]({p.name})" for p in figures] + [""]
    page = ["<!doctype html><html><head><meta charset='utf-8'><title>Fleet friction report</title>",
            "<style>table{border-collapse:collapse}td,th{border:1px solid #999;padding:2px 6px}</style></head><body>",
            "<h1>Fleet friction report</h1>", f"<p>Source: <code>{html.escape(str(out))}</code></p>",
            f"<p>{html.escape(intro)}</p>", "<table><tr>" + "".join(f"<th>{html.escape(h)}</th>" for h in head) + "</tr>"]
    page += ["<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in row) + "</tr>" for row in body]
    page += ["</table>"] + [f"<p><img src='{p.name}' alt='{p.stem}'></p>" for p in figures] + ["</body></html>"]
    paths = {"markdown": dest / "fleet_report.md", "html": dest / "fleet_report.html"}
    atomic_write_bytes(paths["markdown"], "\n".join(md).encode())
    atomic_write_bytes(paths["html"], "\n".join(page).encode())
    for p in figures:
        paths[p.stem] = p
    return paths
