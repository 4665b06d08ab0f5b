"""benchmarks/observability_ceiling.py on one drive: its cases are ordered as their ellipses are."""

from __future__ import annotations

import importlib.util
import pathlib

from tyrefric import accuracy

ROOT = pathlib.Path(__file__).resolve().parents[2]


def _module():
    spec = importlib.util.spec_from_file_location("observability_ceiling", ROOT / "benchmarks/observability_ceiling.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_a_smaller_error_ellipse_never_identifies_fewer_samples(tmp_path):
    ceiling = _module()
    tyre = "pacejka2006_205_60R15"
    config = accuracy.estimator_configs(ROOT / "tests/data/tyres" / f"{tyre}.tir", tmp_path)["calibrated"]
    rows = ceiling.job((tyre, "steady_low_mu", 1, 0.5, 40, str(config)))
    assert {r["wheel"] for r in rows} == {"fl", "fr"}
    for r in rows:
        assert r["samples"] > 5
        for k in ceiling.LIMITS:
            chain = r[f"chain_{k:g}"]
            # Each other case's half-widths are at most the chain's (an exact force, or the spread
            # about the mean instead of the RMS), so it identifies at least as many samples ...
            for case in ("fy_exact", "mz_exact", "offsets"):
                assert r[f"{case}_{k:g}"] >= chain, (r["wheel"], case, k)
        # ... and a looser limit at least as many as a tighter one.
        assert r["chain_0.15"] >= r["chain_0.08"]
        assert 0.0 <= r["coverage"] <= 1.0
    # On this low-mu circle the outer wheel's forces do pin mu down (measured 0.9 of its samples).
    outer = next(r for r in rows if r["wheel"] == "fr")
    assert outer["chain_0.15"] > 0.5


def test_unknown_drive_is_refused(capsys):
    assert _module().main(["--drives", "no_such_drive"]) == 2
    assert "--drives: unknown drive 'no_such_drive'" in capsys.readouterr().err

