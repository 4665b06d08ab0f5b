"""Figures are non-empty PNGs of the expected size; the CLI commands run headless."""

from __future__ import annotations

import struct

import numpy as np
import pandas as pd
import pytest

from tyrefric import cli, evaluation
from tyrefric.progress import ProgressBar


def png_size(path):
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", f"{path} is not a PNG"
    width, height = struct.unpack(">II", data[16:24])
    return width, height, len(data)


def test_brush_figures_68_to_74(tmp_path):
    paths = cli_main_ok(["figures", "brush", "-o", str(tmp_path)], tmp_path, "fig*.png")
    assert [p.name[:5] for p in paths] == [f"fig{n}" for n in range(68, 75)]
    for p in paths:
        w, h, size = png_size(p)
        assert (w, h) == (1200, 900)
        assert size > 20_000  # a blank 1200x900 PNG is ~5 kB; these carry curves and text


def cli_main_ok(argv, folder, pattern):
    assert cli.main(argv) == 0
    return sorted(folder.glob(pattern))


def test_progress_bar_draws_to_completion():
    import io

    stream = io.StringIO()
    with ProgressBar("job", width=10, stream=stream) as bar:
        bar.sub(0.0, 0.5)(1.0)
    text = stream.getvalue()
    assert "[##########] 100.0%" in text and text.endswith("\n")


def test_progress_bar_into_a_log_writes_one_line_per_tenth():
    import io

    stream = io.StringIO()  # not a terminal: no carriage-return redraws
    with ProgressBar("job", width=10, stream=stream) as bar:
        for i in range(1001):
            bar(i / 1000)
    lines = stream.getvalue().splitlines()
    assert len(lines) == 11 and "\r" not in stream.getvalue()
    assert lines[0].split("]")[1].split()[0] == "0.0%" and lines[-1].split("]")[1].split()[0] == "100.0%"


def test_evaluate_statistics_against_a_hand_made_case(tmp_path, capsys):
    """Truth mu 1.0 then 0.4 from t = 5 s; the estimate is 1.1 until 5.5 s, then 0.45. The
    estimator flags it invalid (estimate_invalid, bit 24 of flags_fl) from 8 s to 9 s, where it is
    set to 3.0: statistics count only the 900 valid samples, so a leak of the invalid ones fails."""
    t = np.round(np.arange(0.0, 10.0, 0.01), 10)
    truth = pd.DataFrame({"t": t, "mu_fl": np.where(t < 5.0, 1.0, 0.4), "surface_mu_fl": np.where(t < 5.0, 1.0, 0.4),
                          "mu_used_fl": 0.3})
    invalid = (t >= 8.0) & (t < 9.0)
    est = np.where(t < 5.5, 1.1, np.where(invalid, 3.0, 0.45))
    results = pd.DataFrame({"t": t, "mu_potential_fl": est, "mu_used_fl": 0.3, "mu_available_fl": est - 0.3,
                            "time_since_update_fl": 0.0, "flags_fl": np.where(invalid, 1 << 24, 0)})
    (e,) = evaluation.evaluate(results, truth, wheels=("fl",))
    err = (est - truth["mu_fl"].to_numpy())[~invalid]
    assert e.coverage == pytest.approx(0.9)
    assert e.bias == pytest.approx(err.mean())
    assert e.rmse == pytest.approx(np.sqrt(np.mean(err ** 2)))
    assert e.p95_abs_error == pytest.approx(np.percentile(np.abs(err), 95))
    assert e.detection_delays_s == [pytest.approx(0.5)]
    results.to_csv(tmp_path / "r.csv", index=False)
    truth.to_csv(tmp_path / "t.csv", index=False)
    # the CLI on CSVs (both wheels are expected; give fr as a copy)
    for df, name in ((results, "r.csv"), (truth, "t.csv")):
        df2 = df.copy()
        for c in list(df.columns):
            if c.endswith("_fl"):
                df2[c[:-3] + "_fr"] = df[c]
        df2.to_csv(tmp_path / name, index=False)
    assert cli.main(["evaluate", str(tmp_path / "r.csv"), str(tmp_path / "t.csv")]) == 0
    out = capsys.readouterr().out
    assert "rmse" in out and "0.500" in out


def test_demo_writes_logs_table_and_thesis_figures(tmp_path, capsys):
    """One drive at reduced duration through the demo: table, CSVs, candump log, four figures."""
    assert cli.main(["demo", "-o", str(tmp_path), "--drives", "ramp_high_to_low", "--duration-scale", "0.8"]) == 0
    out = capsys.readouterr().out
    assert "chain:" in out and "ramp_high_to_low" in out and "follow_s" in out
    assert "0 bad lines, 0 time reversals" in out
    summary = pd.read_csv(tmp_path / "summary.csv")
    assert set(summary["wheel"]) == {"fl", "fr"}
    # the thesis' brush inversion (twice) and the calibrated characteristic, side by side (issue 8)
    assert set(summary["estimator"]) == {"brush_footprint", "brush_effective_trail", "calibrated_table"}
    assert "calibrated_table" in out
    import tyrefric

    assert tyrefric.load_config(tmp_path / "config_calibrated.toml").to_dict()["tyre"]["characteristic"] == "table"
    # 7.6 s: the left front enters the low-mu lane at about 6.1 s, so a surface change is timed
    # (0.4 s after it, with 6.5 s, no estimator was valid yet: a fresh estimate needs 10 samples)
    assert summary["detection_delays_s"].astype(str).str.contains(r"\d").any()
    drive = tmp_path / "ramp_high_to_low"
    assert (drive / "can.log").stat().st_size > 100_000
    for name in ("sensors.csv", "truth.csv", "results_brush_footprint.csv", "results_calibrated_table.csv"):
        assert (drive / name).exists()
    figures = sorted((tmp_path / "figures").glob("ramp_high_to_low_*.png"))
    assert [p.stem.split("ramp_high_to_low_")[1] for p in figures] == [
        "brush_model", "friction_state", "torques_forces", "vehicle"]
    for p in figures:
        w, h, size = png_size(p)
        assert (w, h) == (1200, 900) and size > 30_000


def test_simulate_command_writes_the_three_outputs(tmp_path, capsys):
    assert cli.main(["simulate", "steady_low_mu", "-o", str(tmp_path), "--duration", "0.5"]) == 0
    sensors = pd.read_csv(tmp_path / "sensors.csv")
    assert list(sensors.columns[:3]) == ["t", "steering_wheel_angle", "ay"]
    assert (tmp_path / "truth.csv").exists() and (tmp_path / "can.log").read_text().startswith("(1600000000.")


def test_cli_reports_an_unknown_scenario():
    with pytest.raises(SystemExit):
        cli.main(["simulate", "no_such_drive", "-o", "x"])
