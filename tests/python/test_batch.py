"""Fleet scale (issue 17): ``tyrefric batch`` on a 2-worker Dask LocalCluster, the fleet report
and the friction map, on one simulated fleet (3 cars x 2 runs over a circular road with a
low-mu patch, GNSS on the vehicle bus) simulated once per session.

Expected values: the batch's Parquet columns must equal single-process ``tyrefric.replay`` of
the same log bit for bit; the report's numbers are recomputed here from their definitions
(bit 24 of the flags, mu_used / mu_potential > 0.8); the map's patch is the simulator's
``FleetTrack`` (true centre and mu), an independent truth.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import pathlib
import re

import numpy as np
import pandas as pd
import pytest

import tyrefric
from tyrefric import batch, cli
from tyrefric.config import default_config_path
from tyrefric.fleet import friction_map as fm
from tyrefric.fleet import geo
from tyrefric.fleet.report import summarise, write_report
from tyrefric.sim.buses import LOG_EPOCH_NS
from tyrefric.sim.fleet import simulate_fleet
from tyrefric.sim.gnss import DEFAULT_REFERENCE
from tyrefric.sim.scenarios import FleetTrack

# The calibrated tyre characteristic: the brush inversion of the default config reads about
# 0.65 on the 0.4 patch and fails the friction-map bound below.
CONFIG = default_config_path().parent / "golf_mk5_variant_calibrated.toml"
TRACK = FleetTrack()


def _window(src: pathlib.Path, dst: pathlib.Path, t0: float, t1: float) -> None:
    """The candump lines of ``src`` with t0 <= t - t_first < t1 (a logger's file rotation)."""
    lines = src.read_text().splitlines(keepends=True)
    first = float(lines[0][1:lines[0].index(")")])
    dst.parent.mkdir(parents=True, exist_ok=True)
    with open(dst, "w") as f:
        for line in lines:
            dt = float(line[1:line.index(")")]) - first
            if t0 <= dt < t1:
                f.write(line)


@pytest.fixture(scope="session")
def fleet(tmp_path_factory):
    """The six simulated drives (4 s each) and a batch input of 20 logs built from them."""
    root = tmp_path_factory.mktemp("fleet")
    drives = simulate_fleet(root / "drives", TRACK, cars=3, runs_per_car=2, duration_s=4.0)
    logs = root / "logs"
    inputs = []
    for k, drive in enumerate(drives):
        car = drive.parent.parent.name  # car=carNN
        full = logs / car / "2026-12-01" / f"drive{k}.log"
        full.parent.mkdir(parents=True, exist_ok=True)
        full.write_bytes(drive.read_bytes())
        inputs.append(full)
        for half, (a, b) in enumerate(((0.0, 2.0), (2.0, 4.1))):  # the day after: the same drive in two files
            inputs.append(logs / car / "2026-12-02" / f"drive{k}_part{half}.log")
            _window(drive, inputs[-1], a, b)
    inputs.append(logs / "car=car01" / "2026-12-03" / "drive0_middle.log")
    _window(drives[0], inputs[-1], 1.0, 3.0)
    corrupt = logs / "car=car02" / "2026-12-03" / "corrupt.log"
    corrupt.parent.mkdir(parents=True, exist_ok=True)
    corrupt.write_bytes(bytes(np.random.default_rng(7).integers(0, 256, 4000, dtype=np.uint8)))
    inputs.append(corrupt)
    assert len(inputs) == 20
    return {"root": root, "drives": drives, "logs": logs, "inputs": inputs, "corrupt": corrupt}


@pytest.fixture(scope="session")
def batch_out(fleet):
    """``tyrefric batch`` on the 20 logs with a 2-worker LocalCluster (threads: fast to start)."""
    out = fleet["root"] / "out"
    status = cli.main(["batch", str(fleet["logs"]), "--config", str(CONFIG), "-o", str(out),
                       "--workers", "2", "--threads"])
    return out, status


def _results(out: pathlib.Path):
    return {batch.read_record(p)["source"]: p for p in out.glob("car=*/date=*/*.parquet")}


def test_batch_matches_single_process_replay(fleet, batch_out, capsys):
    out, status = batch_out
    assert status == 1  # one failed log
    files = _results(out)
    good = [p for p in fleet["inputs"] if p != fleet["corrupt"]]
    assert sorted(files) == sorted(str(p.resolve()) for p in good)
    bundle = batch.ConfigBundle.from_path(CONFIG)
    for log in good:
        path = files[str(log.resolve())]
        expected = tyrefric.replay(log, CONFIG)
        got = pd.read_parquet(path)
        for column in expected.columns:
            np.testing.assert_array_equal(got[column].to_numpy(), expected[column].to_numpy(), err_msg=column)
            assert got[column].dtype == expected[column].dtype, column
        assert np.isfinite(got["latitude_deg"]).mean() > 0.95  # every log carries GNSS_Position
        record = batch.read_record(path)
        assert record["config_hash"] == bundle.hash and record["version"] == tyrefric.__version__
        assert record["stats"] == expected.attrs["stats"]
        car, date = re.search(r"car=(car\d\d)/(\d{4}-\d{2}-\d{2})/", str(log)).groups()
        assert (record["car"], record["date"]) == (car, date)
        assert path.parent == out / f"car={car}" / f"date={date}"
    assert not list(out.rglob("*.tmp"))  # atomic writes leave nothing behind


def test_failure_record_and_summary(fleet, batch_out):
    out, _ = batch_out
    with open(out / "failures.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 1
    assert rows[0]["source"] == str(fleet["corrupt"].resolve())
    assert rows[0]["attempts"] == "2"  # tried, retried once
    # The replay's own refusal (tyrefric.pipeline), prefixed with the source.
    assert rows[0]["error"].startswith(f"LogError: {fleet['corrupt'].resolve()}: ")
    assert "no CAN frame could be read (" in rows[0]["error"]
    assert "bad lines: not a CAN log of this format?); configured buses: optical (can1), tie_rod (can2), vehicle (can0)" \
        in rows[0]["error"]
    summary = json.loads((out / "batch_summary.json").read_text())
    assert len(summary["written"]) == 19 and summary["skipped"] == [] and len(summary["failed"]) == 1
    assert summary["exit_status"] == 1 and summary["workers"] == 2
    frames = sum(batch.read_record(p)["stats"]["frames"] for p in _results(out).values())
    assert summary["frames"] == frames
    assert summary["peak_worker_rss_bytes"] > 50 * 2**20


def test_rerun_skips_done_logs_and_force_redoes(fleet, batch_out, capsys):
    out, _ = batch_out
    before = {s: p.stat().st_mtime_ns for s, p in _results(out).items()}
    orphan = next(iter(_results(out).values())).with_name(f".x.parquet.{'ab' * 16}.tmp")  # a killed writer's
    orphan.write_bytes(b"PAR1")
    capsys.readouterr()
    status = cli.main(["batch", str(fleet["logs"]), "--config", str(CONFIG), "-o", str(out), "--workers", "2",
                       "--threads"])
    printed = capsys.readouterr().out
    assert status == 1  # the corrupt log is tried again and fails again
    assert "19 skipped" in printed and "0 written" in printed
    assert {s: p.stat().st_mtime_ns for s, p in _results(out).items()} == before
    assert not orphan.exists()
    one = fleet["inputs"][0]
    progress = io.StringIO()
    summary = batch.run([f"file://{one}"], CONFIG, out, workers=1, processes=False, force=True, stream=progress)
    assert summary.written == [str(one.resolve())] and not summary.failed
    lines = progress.getvalue().splitlines()
    assert lines[0].startswith("batch: dashboard http") and lines[-1].startswith("batch: 1/1 logs (100 %), 0 failed")
    assert _results(out)[str(one.resolve())].stat().st_mtime_ns > before[str(one.resolve())]
    # A changed configuration is not "done": the same log runs again.
    other = fleet["root"] / "other_config" / "car.toml"
    other.parent.mkdir(exist_ok=True)
    other.write_text(CONFIG.read_text() + "\n# another calibration\n")
    summary = batch.run([one], other, out, workers=1, processes=False)
    assert summary.written == [str(one.resolve())] and summary.skipped == []


def test_fsspec_url_of_another_filesystem(fleet, tmp_path):
    """A memory:// log is copied to the worker's disk and gives the same estimates."""
    import fsspec

    source = fleet["inputs"][0]
    with fsspec.open("memory://fleet-test/car=car09/2026-12-05/x.log", "wb") as f:
        f.write(source.read_bytes())
    summary = batch.run(["memory://fleet-test/car=car09/*/*.log"], CONFIG, tmp_path, workers=1, processes=False)
    assert summary.written == ["memory:///fleet-test/car=car09/2026-12-05/x.log"]
    (path,) = tmp_path.glob("car=car09/date=2026-12-05/*.parquet")
    np.testing.assert_array_equal(pd.read_parquet(path)["mu_potential_fl"],
                                  tyrefric.replay(source, CONFIG)["mu_potential_fl"])


def test_fleet_report_numbers_follow_their_definitions(batch_out, tmp_path):
    out, _ = batch_out
    table = summarise(out)
    expected = [(f"car0{c}", d) for c in (1, 2, 3) for d in ("2026-12-01", "2026-12-02")] + [("car01", "2026-12-03")]
    assert sorted(zip(table["car"], table["date"])) == sorted(expected)
    row = table[(table["car"] == "car02") & (table["date"] == "2026-12-01")].iloc[0]
    frames = [pd.read_parquet(p) for p in sorted((out / "car=car02" / "date=2026-12-01").glob("*.parquet"))]
    flags = np.concatenate([np.concatenate([f["flags_fl"], f["flags_fr"]]) for f in frames]).astype(np.uint32)
    mu = np.concatenate([np.concatenate([f["mu_potential_fl"], f["mu_potential_fr"]]) for f in frames])
    used = np.concatenate([np.concatenate([f["mu_used_fl"], f["mu_used_fr"]]) for f in frames])
    ok = (flags & np.uint32(1 << 24)) == 0
    assert row["logs"] == 2
    assert row["valid_share"] == pytest.approx(ok.mean(), abs=1e-12)
    assert 0.05 < row["valid_share"] < 1.0
    assert row["mu_p50"] == pytest.approx(np.median(mu[ok]), abs=1e-6)
    assert row["high_utilisation_s"] == pytest.approx(np.count_nonzero(used[ok] / mu[ok] > 0.8) / 200.0 / 2)
    assert row["hours"] == pytest.approx(len(flags) / 2 / 200.0 / 3600.0)
    paths = write_report(out, tmp_path / "report")
    md = paths["markdown"].read_text()
    assert "| car02 | 2026-12-01 | 2 |" in md and "mu_distribution.png" in md
    assert paths["mu_distribution"].stat().st_size > 1000 and "<table>" in paths["html"].read_text()


def test_friction_map_finds_the_low_mu_patch(fleet, tmp_path):
    """Six partial passes (3 cars, both directions): the lowest cell is within one cell of the
    patch's true centre and within 0.1 of its mu."""
    drives = fleet["root"] / "drives"
    out = tmp_path / "out"
    summary = batch.run(drives, CONFIG, out, workers=2, processes=False)
    assert len(summary.written) == 6
    paths = fm.build(out, tmp_path / "map", grid=fm.MetricGrid(10.0))
    cells = pd.read_parquet(paths["cells"])
    seen = cells[cells["logs"] >= 3]
    lowest = seen.loc[seen["mu"].idxmin()]
    grid_info = json.loads(paths["geojson"].read_text())["tyrefric_grid"]
    grid = fm.MetricGrid(grid_info["cell_m"], tuple(math.radians(v) for v in grid_info["reference_deg"]))
    lat, lon = geo.to_geodetic(*TRACK.patch_east_north, DEFAULT_REFERENCE)
    i, j = grid.index(np.degrees(lat), np.degrees(lon))
    assert abs(int(lowest["i"]) - int(i)) <= 1 and abs(int(lowest["j"]) - int(j)) <= 1, (lowest, i, j)
    assert abs(lowest["mu"] - TRACK.patch_mu) <= 0.1, lowest
    assert lowest["cars"] == 3 and lowest["sigma_mean"] < 0.1
    geojson = json.loads(paths["geojson"].read_text())
    assert len(geojson["features"]) == len(cells) and paths["png"].stat().st_size > 1000
    # The same on H3 cells (resolution 11, about 25 m edge to edge, the patch's size): the lowest cell is the
    # patch centre's cell or a neighbour.
    import h3

    streamed, _ = fm.aggregate_results(out, grid, half_life_s=2.0)  # one log at a time
    in_memory, _ = fm.aggregate(fm.observations(out), grid, half_life_s=2.0)
    pd.testing.assert_frame_equal(streamed, in_memory, check_exact=False, rtol=1e-12)
    hex_cells, _ = fm.aggregate_results(out, fm.H3Grid(11))
    low = hex_cells[hex_cells["logs"] >= 3].sort_values("mu").iloc[0]
    true_cell = h3.latlng_to_cell(float(np.degrees(lat)), float(np.degrees(lon)), 11)
    assert h3.grid_distance(low["cell"], true_cell) <= 1 and abs(low["mu"] - TRACK.patch_mu) <= 0.1
    ring = geojson["features"][0]["geometry"]["coordinates"][0]
    assert ring[0] == ring[-1] and len(ring) == 5


def _strip_gnss(src: pathlib.Path, dst: pathlib.Path) -> int:
    """Copy without the GNSS_Position frames (id 0x620); their number."""
    kept, dropped = [], 0
    for line in src.read_text().splitlines(keepends=True):
        if line.split()[2].startswith("620#"):
            dropped += 1
        else:
            kept.append(line)
    dst.write_text("".join(kept))
    return dropped


def test_gnss_frames_leave_the_estimates_unchanged_and_carry_the_truth_position(fleet, batch_out, tmp_path):
    out, _ = batch_out
    drive = fleet["inputs"][3]  # drive1.log, untouched by the rerun test
    bare = tmp_path / "bare.log"
    assert _strip_gnss(drive, bare) == 40  # 10 Hz over 4 s
    with_gnss, without = tyrefric.replay(drive, CONFIG), tyrefric.replay(bare, CONFIG)
    for column in without.columns:
        np.testing.assert_array_equal(with_gnss[column].to_numpy(), without[column].to_numpy(), err_msg=column)
    # Decoded position against the simulator's truth of the antenna (0.3 m noise, 50 ms latency corrected).
    result = pd.read_parquet(_results(out)[str(drive.resolve())])
    truth = pd.read_csv(fleet["drives"][1].with_name("run1.truth.csv"))
    t = result["t_absolute"].to_numpy() - LOG_EPOCH_NS / 1e9  # the log's clock; the truth counts from the epoch
    inside = (t > 0.2) & (t < 3.8)
    lat_true = np.degrees(np.interp(t[inside], truth["t"], truth["gnss_latitude"]))
    lon_true = np.degrees(np.interp(t[inside], truth["t"], truth["gnss_longitude"]))
    east, north = geo.to_local(np.radians(result["latitude_deg"].to_numpy()[inside]),
                               np.radians(result["longitude_deg"].to_numpy()[inside]),
                               (math.radians(lat_true[0]), math.radians(lon_true[0])))
    east_t, north_t = geo.to_local(np.radians(lat_true), np.radians(lon_true),
                                   (math.radians(lat_true[0]), math.radians(lon_true[0])))
    error = np.hypot(east - east_t, north - north_t)
    assert np.median(error) < 0.6 and error.max() < 2.0


def test_path_naming_and_position_gaps():
    assert batch.car_and_date("/data/car=ab-12/2026-01-31/x.log") == ("ab-12", "2026-01-31")
    assert batch.car_and_date("/data/car=ab/date=2025-02-03/drive_20240101.log") == ("ab", "2025-02-03")
    assert batch.car_and_date("/data/golf7_20240229_1.log") == (batch.UNKNOWN, "2024-02-29")
    assert batch.car_and_date("/data/x_20230230.log")[1] == batch.UNKNOWN  # not a day
    assert batch.car_and_date("/fleet/VIN123/a.log", r"/fleet/(?P<car>[^/]+)/") == ("VIN123", batch.UNKNOWN)
    a, b = batch.output_name("/x/a/drive.log.gz"), batch.output_name("/x/b/drive.log.gz")
    assert a.startswith("drive-") and a.endswith(".parquet") and a != b
    fixes = (np.array([0.0, 0.1, 0.2, 5.0]), np.array([1.0, 2.0, 3.0, 4.0]), np.array([0.0, 0.0, 0.0, 0.0]))
    lat, _ = batch.position_at(np.array([0.05, 0.2, 2.6, 4.5, 7.0]), fixes, max_gap_s=1.0)
    np.testing.assert_allclose(lat[:2], [1.5, 3.0])
    assert np.isnan(lat[2]) and lat[3] == pytest.approx(3.0 + (4.5 - 0.2) / 4.8) and np.isnan(lat[4])


def test_config_hash_covers_the_dbc_directory(tmp_path):
    (tmp_path / "dbc").mkdir()
    cfg = tmp_path / "car.toml"
    cfg.write_text(CONFIG.read_text())
    for name in ("vehicle_esc.dbc", "correvit_s350.dbc", "bk5150_canopen.dbc", "arm_angle_adc.dbc"):
        (tmp_path / "dbc" / name).write_bytes((tyrefric.can.DBC_DIR / name).read_bytes())
    first = batch.ConfigBundle.from_path(cfg).hash
    with open(tmp_path / "dbc" / "vehicle_esc.dbc", "a") as f:
        f.write("\n")
    assert batch.ConfigBundle.from_path(cfg).hash != first
    assert batch.ConfigBundle.from_path(CONFIG).hash != first


def test_batch_bad_input_is_one_line_and_exit_2(tmp_path, capsys):
    status = cli.main(["batch", str(tmp_path / "nowhere" / "*.log"), "--config", str(CONFIG), "-o", str(tmp_path / "o")])
    err = capsys.readouterr().err.strip().splitlines()
    assert status == 2 and len(err) == 1 and "matches no file" in err[0] and "nowhere" in err[0]
    status = cli.main(["batch", str(tmp_path), "--config", str(tmp_path / "missing.toml"), "-o", str(tmp_path / "o")])
    err = capsys.readouterr().err.strip().splitlines()
    assert status == 2 and len(err) == 1 and "missing.toml" in err[0]
    status = cli.main(["fleet-report", str(tmp_path)])
    assert status == 2 and "no batch results" in capsys.readouterr().err


def test_logs_the_configuration_does_not_describe_fail_with_their_reason(fleet, tmp_path):
    """Unknown buses: every interface renamed. Wrong DBC: most frames with ids the DBCs lack."""
    text = fleet["inputs"][0].read_text()
    renamed = tmp_path / "other_car.log"
    renamed.write_text(re.sub(r"\) can(\d) ", r") vcan\1 ", text))
    bundle = batch.ConfigBundle.from_path(CONFIG)
    item = batch.LogItem(str(renamed), renamed.stat().st_size, "x", "2026-12-01", "x.parquet")
    with pytest.raises(batch.LogError, match=r"no frame is on a configured bus \(\d+ frames on vcan\d, vcan\d, vcan\d\); "
                                             r"configured buses: optical \(can1\), tie_rod \(can2\), vehicle \(can0\)"):
        batch.process_log(item, bundle, str(tmp_path / "out"), batch.PositionSource(), tyrefric.__version__)
    stats = tyrefric.replay(fleet["inputs"][0], CONFIG).attrs["stats"]
    on_buses = sum(stats["frames_per_bus"].values())
    batch._check(stats, "ok.log", 10)  # the simulated log itself passes (GNSS ids are few)
    with pytest.raises(batch.LogError, match="wrong DBC"):
        batch._check({**stats, "unknown_ids": on_buses // 2 + 1}, "x.log", 10)
    assert not list(tmp_path.rglob("*.parquet"))  # nothing written for a failed log


def test_exit_status_is_the_failure_count_capped():
    assert batch.BatchSummary(failed={str(k): "e" for k in range(3)}).exit_status == 3
    assert batch.BatchSummary(failed={str(k): "e" for k in range(300)}).exit_status == batch.MAX_EXIT_STATUS == 100
    assert batch.BatchSummary().exit_status == 0


def test_map_weights_follow_confidence_and_freshness():
    """Closed forms: inverse-variance mean; a half-life equal to the age halves a weight."""
    lat0, lon0 = 60.3, 25.0
    obs = pd.DataFrame({"latitude_deg": [lat0] * 3, "longitude_deg": [lon0] * 3, "mu": [1.0, 0.4, 0.4],
                        "sigma": [0.1, 0.1, 0.2], "t": [1.7e9, 1.7e9 + 100.0, 1.7e9 + 100.0], "log": [0, 1, 1],
                        "car": ["a", "b", "b"]})
    grid = fm.MetricGrid(10.0, (math.radians(lat0 - 0.001), math.radians(lon0 - 0.001)))
    cells, _ = fm.aggregate(obs, grid)
    w = np.array([100.0, 100.0, 25.0])
    assert len(cells) == 1
    assert cells["mu"].iloc[0] == pytest.approx((w * obs["mu"]).sum() / w.sum())
    assert cells["count"].iloc[0] == 3 and cells["logs"].iloc[0] == 2 and cells["cars"].iloc[0] == 2
    fresh, _ = fm.aggregate(obs, grid, half_life_s=100.0)
    w_fresh = w * np.array([0.5, 1.0, 1.0])
    assert fresh["mu"].iloc[0] == pytest.approx((w_fresh * obs["mu"]).sum() / w_fresh.sum())
    mu = fresh["mu"].iloc[0]
    spread = np.sqrt((w_fresh * (obs["sigma"] ** 2 + (obs["mu"] - mu) ** 2)).sum() / w_fresh.sum())
    assert fresh["sigma"].iloc[0] == pytest.approx(spread)
    assert fresh["sigma_mean"].iloc[0] == pytest.approx(spread / np.sqrt(2))
    with pytest.raises(ValueError, match="half-life"):
        fm.aggregate(obs, grid, half_life_s=0.0)


def test_batch_on_an_existing_scheduler(fleet, tmp_path, capsys):
    """``--scheduler ADDR`` connects to a running cluster and leaves it running."""
    from distributed import Client, LocalCluster

    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=":0") as cluster:
        status = cli.main(["batch", str(fleet["inputs"][1]), "--config", str(CONFIG), "-o", str(tmp_path),
                           "--scheduler", cluster.scheduler_address])
        assert status == 0 and "1 written" in capsys.readouterr().out
        with Client(cluster.scheduler_address) as client:  # still serving
            assert client.submit(sum, [1, 2]).result() == 3
    assert len(list(tmp_path.glob("car=*/date=2026-12-02/*.parquet"))) == 1


def test_batch_survives_a_worker_that_dies(fleet, tmp_path):
    """SIGKILL one of two worker processes once the first result is written: the nanny restarts
    it, Dask reruns its tasks, every log is still written exactly once and whole."""
    import signal
    import threading
    import time

    from distributed import Client, LocalCluster

    good = [p for p in fleet["inputs"] if p != fleet["corrupt"]]
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0",
                      silence_logs=50) as cluster, Client(cluster) as client:
        pids = client.run(os.getpid)
        victim = sorted(pids.values())[0]
        killed = threading.Event()

        def kill_after_first_result():
            deadline = time.monotonic() + 60
            while time.monotonic() < deadline and not list(tmp_path.glob("car=*/date=*/*.parquet")):
                time.sleep(0.01)
            os.kill(victim, signal.SIGKILL)
            killed.set()

        threading.Thread(target=kill_after_first_result, daemon=True).start()
        summary = batch.run(good, CONFIG, tmp_path, client=client, stream=io.StringIO())
        assert killed.wait(5)
        client.wait_for_workers(2, timeout=60)
        assert victim not in client.run(os.getpid).values()
    assert not summary.failed and sorted(summary.written) == sorted(str(p.resolve()) for p in good)
    assert len(list(tmp_path.glob("car=*/date=*/*.parquet"))) == len(good) and not list(tmp_path.rglob("*.tmp"))
