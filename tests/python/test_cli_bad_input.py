"""Every `tyrefric` subcommand (as `tyrefric --help` lists them) against each kind of bad
input: exit code non-zero, exactly one line on stderr naming the argument/file and the
problem, no traceback, every file in the work folder byte-identical afterwards and nothing
new left behind (no partial output, no temporary file). The same for `tyrefric-ecu`.

The cases are a table: (id, argv builder, words the one line must contain)."""

from __future__ import annotations

import hashlib
import os
import pathlib
import shutil
import stat
import subprocess

import pytest

import tyrefric
from _calibration_support import BENCH_DIR
from test_calibration_cli import CASES as CALIBRATE_CASES
from test_replay import _ecu_program, encode_log, sensor_frame
from tyrefric.cli import build_parser, main

CONFIG = tyrefric.default_config_path()


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    """A folder of good and bad inputs; the tests compare it before and after each run."""
    import cantools

    from tyrefric.can import DBC_DIR

    w = tmp_path_factory.mktemp("bad_input")
    dbs = {name: cantools.database.load_file(str(DBC_DIR / f"{name}.dbc"))
           for name in ("vehicle_esc", "correvit_s350", "bk5150_canopen", "arm_angle_adc")}
    config = tyrefric.load_config()
    encode_log(sensor_frame(config, n=80), config, dbs, w / "drive.log")
    shutil.copy(CONFIG, w / "car.toml")
    (w / "dbc").mkdir()
    for dbc in DBC_DIR.glob("*.dbc"):
        shutil.copy(dbc, w / "dbc" / dbc.name)
    text = CONFIG.read_text(encoding="utf-8")
    (w / "negative_mass.toml").write_text(text.replace("mass_kg = ", "mass_kg = -", 1), encoding="utf-8")
    (w / "unknown_key.toml").write_text(text + "\n[vehicle_extra]\nfrobnicate = 1\n", encoding="utf-8")
    (w / "empty.toml").write_text("", encoding="utf-8")
    (w / "malformed.toml").write_text("schema_version = [1,\n", encoding="utf-8")
    (w / "a_dir").mkdir()
    (w / "empty.log").write_bytes(b"")
    (w / "binary.log").write_bytes(bytes(range(256)) * 16)
    (w / "blf_as_text.blf").write_bytes(b"LOGG" + bytes(range(200)))
    (w / "unknown_iface.log").write_text("(1700000000.000000) can7 086#0000000000000000\n"
                                         "(1700000000.001000) can7 101#0000000000000000\n")
    (w / "sensors.csv").write_text("t,ay\n0,1\n")
    (w / "truth.csv").write_text("t,mu_fl,mu_fr,mu_used_fl,mu_used_fr\n0,1,1,0.1,0.1\n0.1,1,1,0.1,0.1\n")
    (w / "results.csv").write_text("t,mu_potential_fl,mu_potential_fr,mu_used_fl,mu_used_fr,mu_available_fl,"
                                   "mu_available_fr,mu_potential_valid_fl,mu_potential_valid_fr\n"
                                   "0,1,1,0.1,0.1,0.9,0.9,1,1\n")
    (w / "header_only.csv").write_text("t,mu_potential_fl,mu_potential_fr\n")
    (w / "existing.png").write_bytes(b"not a png, must survive")
    os.link(w / "drive.log", w / "drive_hardlink.log")
    os.symlink(w / "car.toml", w / "car_symlink.toml")
    return w


def snapshot(folder: pathlib.Path):
    out = {}
    for p in sorted(folder.rglob("*")):
        if p.is_symlink():
            out[str(p)] = ("link", os.readlink(p))
        elif p.is_file():
            out[str(p)] = hashlib.sha256(p.read_bytes()).hexdigest()
        else:
            out[str(p)] = "dir"
    return out


def _c(w, *names):
    return [str(w / n) if isinstance(n, str) and "/" not in n and (w / n).exists() else str(n) for n in names]


def _bad_config_cases():
    """Bad --config kinds: (id, file name, words expected in the one line)."""
    return [
        ("negative-mass", "negative_mass.toml", ["negative_mass.toml", "mass_kg"]),
        ("unknown-key", "unknown_key.toml", ["unknown_key.toml", "vehicle_extra"]),
        ("empty", "empty.toml", ["empty.toml", "schema_version"]),
        ("missing", "missing.toml", ["missing.toml"]),
        ("directory", "a_dir", ["a_dir"]),
        ("malformed", "malformed.toml", ["malformed.toml"]),
    ]


def _cases():
    cases = []
    R = "replay"
    # --- replay: outputs onto inputs, bad output places, unusable logs, bad configs
    cases += [
        ("replay-o-onto-log", lambda w: [R, f"{w}/drive.log", "--config", f"{w}/car.toml", "-o", f"{w}/drive.log"],
         ["-o", "drive.log", "input"]),
        ("replay-o-onto-config", lambda w: [R, f"{w}/drive.log", "--config", f"{w}/car.toml", "-o", f"{w}/car.toml"],
         ["-o", "car.toml", "input"]),
        ("replay-o-onto-hardlink", lambda w: [R, f"{w}/drive.log", "--config", f"{w}/car.toml", "-o",
                                              f"{w}/drive_hardlink.log"], ["drive_hardlink.log", "input"]),
        ("replay-o-onto-symlink", lambda w: [R, f"{w}/drive.log", "--config", f"{w}/car.toml", "-o",
                                             f"{w}/car_symlink.toml"], ["car_symlink.toml", "input"]),
        ("replay-o-missing-dir", lambda w: [R, f"{w}/drive.log", "--config", f"{w}/car.toml", "-o",
                                            f"{w}/nowhere/out.csv"], ["nowhere", "does not exist"]),
        ("replay-o-directory", lambda w: [R, f"{w}/drive.log", "--config", f"{w}/car.toml", "-o", f"{w}/a_dir"],
         ["a_dir", "directory"]),
        ("replay-o-unwritable", lambda w: [R, f"{w}/drive.log", "--config", f"{w}/car.toml", "-o",
                                           "/proc/out.csv"], ["/proc/out.csv", "cannot create"]),
        ("replay-plot-unwritable", lambda w: [R, f"{w}/drive.log", "--config", f"{w}/car.toml", "-o",
                                              f"{w}/out.csv", "--plot", "/proc/p.png"],
         ["--plot", "/proc"]),
        ("replay-plot-onto-log", lambda w: [R, f"{w}/drive.log", "--config", f"{w}/car.toml", "-o",
                                            f"{w}/out.csv", "--plot", f"{w}/drive.log"], ["--plot", "input"]),
        ("replay-empty-log", lambda w: [R, f"{w}/empty.log", "--config", f"{w}/car.toml", "-o", f"{w}/out.csv"],
         ["empty.log", "empty", "configured buses"]),
        ("replay-binary-log", lambda w: [R, f"{w}/binary.log", "--config", f"{w}/car.toml", "-o", f"{w}/out.csv"],
         ["binary.log", "bad lines", "configured buses"]),
        ("replay-blf-garbage", lambda w: [R, f"{w}/blf_as_text.blf", "--config", f"{w}/car.toml", "-o",
                                          f"{w}/out.csv"], ["blf_as_text.blf"]),
        ("replay-unknown-interfaces", lambda w: [R, f"{w}/unknown_iface.log", "--config", f"{w}/car.toml", "-o",
                                                 f"{w}/out.csv"], ["can7", "vehicle (can0)"]),
        ("replay-log-is-directory", lambda w: [R, f"{w}/a_dir", "--config", f"{w}/car.toml", "-o", f"{w}/out.csv"],
         ["a_dir", "directory"]),
        ("replay-log-missing", lambda w: [R, f"{w}/nope.log", "--config", f"{w}/car.toml", "-o", f"{w}/out.csv"],
         ["nope.log", "no such file"]),
        ("replay-bus-log-bad-item", lambda w: [R, "vehicle=", "--config", f"{w}/car.toml", "-o", f"{w}/out.csv"],
         ["LOG", "BUS=PATH"]),
        ("replay-unknown-bus", lambda w: [R, f"chassis={w}/drive.log", "--config", f"{w}/car.toml", "-o",
                                          f"{w}/out.csv"], ["chassis", "configured buses"]),
    ]
    for kind, name, words in _bad_config_cases():
        cases.append((f"replay-config-{kind}",
                      lambda w, name=name: [R, f"{w}/drive.log", "--config", f"{w}/{name}", "-o", f"{w}/out.csv"],
                      words))
    # --- calibrate, every workflow: bad --config kinds and bad outputs
    for workflow, (record, _) in sorted(CALIBRATE_CASES.items()):
        data = str(BENCH_DIR / record)
        for kind, name, words in _bad_config_cases():
            cases.append((f"calibrate-{workflow}-config-{kind}",
                          lambda w, workflow=workflow, name=name, data=data:
                          ["calibrate", workflow, data, "--config", f"{w}/{name}", "-o", f"{w}/o.toml"], words))
        cases += [
            (f"calibrate-{workflow}-o-proc", lambda w, workflow=workflow, data=data:
             ["calibrate", workflow, data, "--config", f"{w}/car.toml", "-o", "/proc/x.toml"], ["/proc/x.toml"]),
            (f"calibrate-{workflow}-o-missing-dir", lambda w, workflow=workflow, data=data:
             ["calibrate", workflow, data, "--config", f"{w}/car.toml", "-o", f"{w}/nowhere/o.toml"],
             ["nowhere", "does not exist"]),
            (f"calibrate-{workflow}-o-onto-config-symlink", lambda w, workflow=workflow, data=data:
             ["calibrate", workflow, data, "--config", f"{w}/car.toml", "-o", f"{w}/car_symlink.toml"],
             ["car_symlink.toml", "input"]),
            (f"calibrate-{workflow}-o-existing", lambda w, workflow=workflow, data=data:
             ["calibrate", workflow, data, "--config", f"{w}/car.toml", "-o", f"{w}/truth.csv"],
             ["truth.csv", "exists"]),
            (f"calibrate-{workflow}-plot-unwritable", lambda w, workflow=workflow, data=data:
             ["calibrate", workflow, data, "--config", f"{w}/car.toml", "-o", f"{w}/o.toml", "--plot",
              "/proc/p.png"], ["--plot", "/proc"]),
            (f"calibrate-{workflow}-data-missing", lambda w, workflow=workflow:
             ["calibrate", workflow, f"{w}/nope.csv", "--config", f"{w}/car.toml", "-o", f"{w}/o.toml"],
             ["nope.csv"]),
            (f"calibrate-{workflow}-data-directory", lambda w, workflow=workflow:
             ["calibrate", workflow, f"{w}/a_dir", "--config", f"{w}/car.toml", "-o", f"{w}/o.toml"], ["a_dir"]),
        ]
    # --- calibrate characteristic's own options, refused before any work
    tir = str(BENCH_DIR / CALIBRATE_CASES["characteristic"][0])
    for value in ("-1", "nan", "inf", "2"):
        cases.append((f"calibrate-characteristic-toe-tolerance-{value}", lambda w, value=value:
                      ["calibrate", "characteristic", tir, "--config", f"{w}/car.toml", "-o", f"{w}/o.toml",
                       "--toe-tolerance-deg", value], ["--toe-tolerance-deg", value, "0.5 deg"]))
    # --- simulate
    S = "simulate"
    cases += [
        ("simulate-o-existing-file", lambda w: [S, "steady_high_mu", "-o", f"{w}/truth.csv"], ["-o", "truth.csv", "folder"]),
        ("simulate-o-missing-parent", lambda w: [S, "steady_high_mu", "-o", f"{w}/nowhere/sim"], ["nowhere"]),
        ("simulate-duration-0", lambda w: [S, "steady_high_mu", "-o", f"{w}/sim", "--duration", "0"], ["--duration", "0"]),
        ("simulate-duration-huge", lambda w: [S, "steady_high_mu", "-o", f"{w}/sim", "--duration", "1e9"],
         ["--duration", "1000000000", "600"]),
        ("simulate-duration-negative", lambda w: [S, "steady_high_mu", "-o", f"{w}/sim", "--duration", "-1"],
         ["--duration", "-1"]),
        ("simulate-duration-nan", lambda w: [S, "steady_high_mu", "-o", f"{w}/sim", "--duration", "nan"],
         ["--duration", "nan"]),
        ("simulate-duration-text", lambda w: [S, "steady_high_mu", "-o", f"{w}/sim", "--duration", "abc"],
         ["--duration", "abc"]),
        ("simulate-config-missing", lambda w: [S, "steady_high_mu", "-o", f"{w}/sim", "--config", f"{w}/nope.toml"],
         ["--config", "nope.toml"]),
        ("simulate-config-directory", lambda w: [S, "steady_high_mu", "-o", f"{w}/sim", "--config", f"{w}/a_dir"],
         ["--config", "a_dir"]),
        ("simulate-config-malformed", lambda w: [S, "steady_high_mu", "-o", f"{w}/sim", "--config",
                                                 f"{w}/malformed.toml"], ["--config", "malformed.toml"]),
        ("simulate-unknown-scenario", lambda w: [S, "moon", "-o", f"{w}/sim"], ["scenario", "moon"]),
    ]
    # --- demo, figures
    cases += [
        ("demo-o-existing-file", lambda w: ["demo", "-o", f"{w}/truth.csv"], ["-o", "truth.csv"]),
        ("demo-o-missing-parent", lambda w: ["demo", "-o", f"{w}/nowhere/demo"], ["nowhere"]),
        ("demo-duration-scale-0", lambda w: ["demo", "-o", f"{w}/demo", "--duration-scale", "0"],
         ["--duration-scale"]),
        ("demo-duration-scale-nan", lambda w: ["demo", "-o", f"{w}/demo", "--duration-scale", "nan"],
         ["--duration-scale"]),
        ("demo-duration-scale-huge", lambda w: ["demo", "-o", f"{w}/demo", "--duration-scale", "1e9"],
         ["--duration-scale"]),
        ("figures-o-existing-file", lambda w: ["figures", "brush", "-o", f"{w}/truth.csv"], ["-o", "truth.csv"]),
        ("figures-o-missing-parent", lambda w: ["figures", "brush", "-o", f"{w}/nowhere/f"], ["nowhere"]),
        ("figures-unknown", lambda w: ["figures", "tyres", "-o", f"{w}/f"], ["tyres"]),
    ]
    # --- robustness: the output is checked before the (long) run
    cases += [
        ("robustness-o-unwritable", lambda w: ["robustness", "-o", "/proc/r.md"], ["-o", "/proc"]),
        ("robustness-o-directory", lambda w: ["robustness", "-o", f"{w}/a_dir"], ["-o", "a_dir"]),
        ("robustness-o-missing-dir", lambda w: ["robustness", "-o", f"{w}/nowhere/r.md"], ["nowhere"]),
        ("robustness-unknown-fault", lambda w: ["robustness", "--faults", "gremlins"], ["gremlins"]),
        ("robustness-o-onto-config", lambda w: ["robustness", "--config", f"{w}/car.toml", "-o", f"{w}/car.toml"],
         ["-o", "car.toml", "input"]),
    ]
    for kind, name, words in _bad_config_cases():
        cases.append((f"robustness-config-{kind}",
                      lambda w, name=name: ["robustness", "--config", f"{w}/{name}", "-o", f"{w}/r.md"], words))
    # --- evaluate
    E = "evaluate"
    cases += [
        ("evaluate-swapped", lambda w: [E, f"{w}/truth.csv", f"{w}/results.csv"], ["RESULTS", "truth.csv", "swapped"]),
        ("evaluate-header-only", lambda w: [E, f"{w}/header_only.csv", f"{w}/truth.csv"],
         ["header_only.csv", "no rows"]),
        ("evaluate-directory", lambda w: [E, f"{w}/a_dir", f"{w}/truth.csv"], ["a_dir", "directory"]),
        ("evaluate-missing", lambda w: [E, f"{w}/results.csv", f"{w}/nope.csv"], ["TRUTH", "nope.csv"]),
        ("evaluate-empty", lambda w: [E, f"{w}/empty.log", f"{w}/truth.csv"], ["empty.log", "empty"]),
        ("evaluate-binary", lambda w: [E, f"{w}/binary.log", f"{w}/truth.csv"], ["binary.log"]),
        ("evaluate-not-truth", lambda w: [E, f"{w}/results.csv", f"{w}/sensors.csv"], ["TRUTH", "sensors.csv",
                                                                                       "mu_fl"]),
        ("evaluate-bad-tolerance", lambda w: [E, f"{w}/results.csv", f"{w}/truth.csv", "--follow-tolerance", "nan"],
         ["--follow-tolerance"]),
    ]
    # --- fleet: batch, fleet-report, friction-map (-o a_dir exists: batch makes OUT before it expands LOGS)
    cases += [
        ("batch-logs-match-nothing", lambda w: ["batch", f"{w}/nowhere/*.log", "--config", f"{w}/car.toml", "-o",
                                                f"{w}/a_dir"], ["LOGS", "nowhere", "matches no file"]),
        ("batch-config-missing", lambda w: ["batch", f"{w}/drive.log", "--config", f"{w}/nope.toml", "-o",
                                            f"{w}/a_dir"], ["nope.toml"]),
        ("fleet-report-no-results", lambda w: ["fleet-report", f"{w}/a_dir"], ["a_dir", "no batch results"]),
        ("friction-map-no-results", lambda w: ["friction-map", f"{w}/a_dir"], ["a_dir", "no batch results"]),
    ]
    # --- accuracy: the inputs and outputs are checked before the (long) run
    A = "accuracy"
    cases += [
        ("accuracy-tyres-missing", lambda w: [A, "--tyres", f"{w}/nope.tir", "-o", f"{w}/acc.md"],
         ["--tyres", "nope.tir", "no such file"]),
        ("accuracy-tyres-directory", lambda w: [A, "--tyres", f"{w}/a_dir", "-o", f"{w}/acc.md"],
         ["--tyres", "a_dir", "directory"]),
        ("accuracy-o-missing-dir", lambda w: [A, "-o", f"{w}/nowhere/acc.md"], ["-o", "nowhere", "does not exist"]),
        ("accuracy-o-directory", lambda w: [A, "-o", f"{w}/a_dir"], ["-o", "a_dir", "directory"]),
        ("accuracy-unknown-drive", lambda w: [A, "-o", f"{w}/acc.md", "--drives", "moon"], ["--drives", "moon"]),
    ]
    # --- sensor-chain: the same checks, and its own variant names
    C = "sensor-chain"
    cases += [
        ("sensor-chain-tyres-missing", lambda w: [C, "--tyres", f"{w}/nope.tir", "-o", f"{w}/sc.md"],
         ["--tyres", "nope.tir", "no such file"]),
        ("sensor-chain-o-missing-dir", lambda w: [C, "-o", f"{w}/nowhere/sc.md"], ["-o", "nowhere", "does not exist"]),
        ("sensor-chain-o-directory", lambda w: [C, "-o", f"{w}/a_dir"], ["-o", "a_dir", "directory"]),
        ("sensor-chain-unknown-variant", lambda w: [C, "-o", f"{w}/sc.md", "--variants", "moon"],
         ["--variants", "moon"]),
    ]
    return cases


CASES = _cases()


def _subcommand(case_id, names):
    """The subcommand a case id starts with (the longest: 'fleet-report-x' is fleet-report's)."""
    return max((n for n in names if case_id == n or case_id.startswith(n + "-")), key=len, default=None)


def test_the_table_covers_every_subcommand():
    parser = build_parser()
    sub = next(a for a in parser._subparsers._group_actions if a.dest == "command")  # noqa: SLF001
    covered = {_subcommand(argv_id, sub.choices) for argv_id, _, _ in CASES}
    assert covered == set(sub.choices)
    workflows = {c[0][len("calibrate-"):].split("-config-")[0] for c in CASES
                 if c[0].startswith("calibrate-") and c[0].endswith("-config-missing")}
    assert workflows == set(CALIBRATE_CASES)


def run_cli(argv, capsys):
    try:
        code = main(argv)
    except SystemExit as stop:  # argparse
        code = stop.code
    captured = capsys.readouterr()
    return code, captured.err


@pytest.mark.parametrize("case_id,build,words", CASES, ids=[c[0] for c in CASES])
def test_bad_input_gives_one_line(case_id, build, words, work, capsys):
    before = snapshot(work)
    argv = build(work)
    code, err = run_cli(argv, capsys)
    lines = [line for line in err.splitlines() if line.strip()]
    assert code not in (0, None), f"{case_id}: exit {code}"
    assert len(lines) == 1, f"{case_id}: stderr is not one line:\n{err}"
    assert "Traceback" not in err
    for word in words:
        assert word in lines[0], f"{case_id}: {word!r} not in {lines[0]!r}"
    assert snapshot(work) == before, f"{case_id}: the work folder changed"


# ------------------------------------------------------------------ tyrefric-ecu


def _ecu_cases():
    return [
        ("output-onto-log", lambda w: ["--config", f"{w}/car.toml", "--replay", f"{w}/drive.log", "--output",
                                       f"{w}/drive.log"], ["--output", "drive.log", "input"]),
        ("output-onto-config", lambda w: ["--config", f"{w}/car.toml", "--replay", f"{w}/drive.log", "--output",
                                          f"{w}/car.toml"], ["--output", "input"]),
        ("output-onto-hardlink", lambda w: ["--config", f"{w}/car.toml", "--replay", f"{w}/drive.log", "--output",
                                            f"{w}/drive_hardlink.log"], ["--output", "input"]),
        ("output-onto-symlink", lambda w: ["--config", f"{w}/car.toml", "--replay", f"{w}/drive.log", "--output",
                                           f"{w}/car_symlink.toml"], ["--output", "input"]),
        ("tx-log-onto-log", lambda w: ["--config", f"{w}/car.toml", "--replay", f"{w}/drive.log", "--tx-log",
                                       f"{w}/drive.log"], ["--tx-log", "input"]),
        ("tx-log-onto-config", lambda w: ["--config", f"{w}/car.toml", "--replay", f"{w}/drive.log", "--tx-log",
                                          f"{w}/car.toml"], ["--tx-log", "input"]),
        ("output-directory", lambda w: ["--config", f"{w}/car.toml", "--replay", f"{w}/drive.log", "--output",
                                        f"{w}/a_dir"], ["--output", "directory"]),
        ("output-missing-dir", lambda w: ["--config", f"{w}/car.toml", "--replay", f"{w}/drive.log", "--output",
                                          f"{w}/nowhere/o.csv"], ["--output", "nowhere"]),
        ("output-unwritable", lambda w: ["--config", f"{w}/car.toml", "--replay", f"{w}/drive.log", "--output",
                                         "/proc/o.csv"], ["--output", "/proc"]),
        ("replay-empty", lambda w: ["--config", f"{w}/car.toml", "--replay", f"{w}/empty.log", "--output",
                                    f"{w}/o.csv"], ["empty.log", "empty", "configured buses"]),
        ("replay-binary", lambda w: ["--config", f"{w}/car.toml", "--replay", f"{w}/binary.log", "--output",
                                     f"{w}/o.csv"], ["binary.log", "bad lines"]),
        ("replay-unknown-interfaces", lambda w: ["--config", f"{w}/car.toml", "--replay", f"{w}/unknown_iface.log",
                                                 "--output", f"{w}/o.csv"], ["can7", "vehicle (can0)"]),
        ("replay-directory", lambda w: ["--config", f"{w}/car.toml", "--replay", f"{w}/a_dir", "--output",
                                        f"{w}/o.csv"], ["--replay", "a_dir", "directory"]),
        ("replay-missing", lambda w: ["--config", f"{w}/car.toml", "--replay", f"{w}/nope.log"], ["nope.log"]),
        ("config-missing", lambda w: ["--config", f"{w}/nope.toml", "--replay", f"{w}/drive.log"], ["nope.toml"]),
        ("config-directory", lambda w: ["--config", f"{w}/a_dir", "--replay", f"{w}/drive.log"], ["a_dir"]),
        ("config-negative-mass", lambda w: ["--config", f"{w}/negative_mass.toml", "--replay", f"{w}/drive.log"],
         ["mass"]),
        ("config-malformed", lambda w: ["--config", f"{w}/malformed.toml", "--replay", f"{w}/drive.log"],
         ["malformed.toml"]),
        ("unknown-argument", lambda w: ["--frobnicate"], ["--frobnicate"]),
        ("missing-value", lambda w: ["--config"], ["--config"]),
        ("both-modes", lambda w: ["--config", f"{w}/car.toml", "--replay", f"{w}/drive.log", "--can",
                                  "vehicle=can0"], ["--can", "--replay"]),
        ("bad-bus-item", lambda w: ["--config", f"{w}/car.toml", "--replay", "vehicle="], ["--replay"]),
    ]


@pytest.mark.parametrize("case_id,build,words", _ecu_cases(), ids=[c[0] for c in _ecu_cases()])
def test_ecu_bad_input_gives_one_line(case_id, build, words, work):
    before = snapshot(work)
    run = subprocess.run([_ecu_program()] + build(work), capture_output=True, text=True, timeout=60)
    lines = [line for line in run.stderr.splitlines() if line.strip()]
    assert run.returncode != 0, f"{case_id}: exit 0\n{run.stderr}"
    assert len(lines) == 1, f"{case_id}: stderr is not one line:\n{run.stderr}"
    assert run.stdout == "", f"{case_id}: partial CSV on stdout"
    for word in words:
        assert word in lines[0], f"{case_id}: {word!r} not in {lines[0]!r}"
    assert snapshot(work) == before, f"{case_id}: the work folder changed"


def test_ecu_output_keeps_the_umask_and_appears_whole(work, tmp_path):
    out = tmp_path / "estimates.csv"
    old = os.umask(0o027)
    try:
        run = subprocess.run([_ecu_program(), "--config", str(work / "car.toml"), "--replay", str(work / "drive.log"),
                              "--output", str(out), "--tx-log", str(tmp_path / "tx.log")],
                             capture_output=True, text=True, timeout=60)
    finally:
        os.umask(old)
    assert run.returncode == 0, run.stderr
    assert stat.S_IMODE(out.stat().st_mode) == 0o640
    assert sorted(p.name for p in tmp_path.iterdir()) == ["estimates.csv", "tx.log"]
    assert len(out.read_text().splitlines()) > 50


def test_ecu_live_output_is_staged_so_a_failed_start_keeps_the_old_file(work, tmp_path):
    """Live --can wrote --output in place: the file was truncated before the reader even
    opened. Now it is a temporary file renamed over the target when the run ends (also on
    SIGINT); a run that cannot start (no PF_CAN here, or no such interface) leaves the old
    file byte-identical and no temporary file beside it."""
    if pathlib.Path("/sys/class/net/can0").exists():
        pytest.skip("this machine has a can0: the live run would start")
    out = tmp_path / "estimates.csv"
    out.write_text("t,mu_fl\n0.0,0.5\n")
    before = snapshot(tmp_path)
    run = subprocess.run([_ecu_program(), "--config", str(work / "car.toml"), "--can",
                          "vehicle=can0,optical=can1,tie_rod=can2", "--output", str(out), "--tx-log",
                          str(tmp_path / "tx.log")], capture_output=True, text=True, timeout=60)
    assert run.returncode == 3, run.stderr
    assert "CAN interface" in run.stderr
    assert snapshot(tmp_path) == before


# ------------------------------------------------------------------ file hygiene of good runs


def test_calibrate_output_keeps_the_umask_and_in_place_keeps_the_mode(work, tmp_path):
    record = str(BENCH_DIR / CALIBRATE_CASES["tie-rod"][0])
    old = os.umask(0o022)
    try:
        assert main(["calibrate", "tie-rod", record, "--config", str(CONFIG), "-o", str(tmp_path / "o.toml")]) == 0
        config = tmp_path / "in_place.toml"
        shutil.copy(CONFIG, config)
        os.chmod(config, 0o640)
        assert main(["calibrate", "tie-rod", record, "--config", str(config), "--in-place"]) == 0
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / "o.toml").stat().st_mode) == 0o644
    assert stat.S_IMODE(config.stat().st_mode) == 0o640
    assert sorted(p.name for p in tmp_path.iterdir()) == ["in_place.toml", "o.toml"]


def test_calibrate_refuses_an_output_the_estimator_would_not_load(tmp_path, capsys):
    """The written copy goes through tyrefric.load_config before it is renamed into place:
    a workflow edit that breaks the config leaves nothing on disk."""
    from tyrefric.calibration import _io

    def breaking_edit(document):
        document["vehicle"]["mass_kg"] = -5.0

    with pytest.raises(_io.ConfigWriteError, match=r"o\.toml: the estimator would refuse this config: .*mass"):
        _io.write_document(CONFIG, breaking_edit, tmp_path / "o.toml")
    assert list(tmp_path.iterdir()) == []


def test_a_failing_plot_leaves_no_config_behind(tmp_path, monkeypatch, capsys):
    from tyrefric.calibration import tie_rod

    def broken_plot(result, path):
        raise ValueError("plot failed on purpose")

    monkeypatch.setattr(tie_rod, "plot", broken_plot)
    code = main(["calibrate", "tie-rod", str(BENCH_DIR / CALIBRATE_CASES["tie-rod"][0]), "--config", str(CONFIG),
                 "-o", str(tmp_path / "o.toml"), "--plot", str(tmp_path / "p.png")])
    assert code == 2 and "plot failed on purpose" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []
