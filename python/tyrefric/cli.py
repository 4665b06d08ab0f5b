"""The ``tyrefric`` command line."""

from __future__ import annotations

import argparse
import math
import os
import pathlib
import sys
from typing import List, Optional, Sequence

from tyrefric import _files

# Longest simulated drive [s]: the simulator holds every sample in memory (a 1e9 s drive
# would need terabytes); longer campaigns are several drives.
MAX_DURATION_S = 600.0


class CommandError(ValueError):
    """A bad argument or file: printed as one line, exit 2."""


def _positive_duration(value: Optional[float], what: str, maximum: float = MAX_DURATION_S) -> None:
    if value is None:
        return
    if not math.isfinite(value) or value <= 0.0 or value > maximum:
        raise CommandError(f"{what} {value!r}: expected a number of seconds with 0 < {what.lstrip('-')} <= {maximum:g}")


def _cmd_demo(args: argparse.Namespace) -> int:
    from tyrefric.sim import demo
    from tyrefric.sim.scenarios import SCENARIOS

    scale = args.duration_scale
    if not math.isfinite(scale) or scale <= 0.0:
        raise CommandError(f"--duration-scale {scale!r}: expected a positive number")
    for drive in args.drives or demo.DRIVES:
        _positive_duration(SCENARIOS[drive].duration_s * scale, "--duration-scale x the drive's duration")
    _files.output_dir(args.output, "-o")
    demo.run_demo(pathlib.Path(args.output), args.drives or demo.DRIVES, duration_scale=args.duration_scale,
                  figures=not args.no_figures)
    return 0


def _cmd_simulate(args: argparse.Namespace) -> int:
    from tyrefric.progress import ProgressBar
    from tyrefric.sim.config import load_sim_config
    from tyrefric.sim.run import simulate

    _positive_duration(args.duration, "--duration")
    if args.config:
        _files.input_file(args.config, "--config")
    out = _files.output_dir(args.output, "-o")
    inputs = [("--config", args.config)] if args.config else []
    if out.is_dir():
        for name in ("sensors.csv", "truth.csv", "can.log"):
            _files.output_file(out / name, "-o", inputs)
    try:
        config = load_sim_config(args.config) if args.config else load_sim_config()
    except (OSError, ValueError, KeyError, TypeError) as err:
        raise CommandError(f"--config '{args.config}': {err}") from None
    with ProgressBar(f"simulate {args.scenario}") as bar:
        result = simulate(args.scenario, config, duration_s=args.duration, seed=args.seed, tyre_model=args.tyre,
                          progress=bar.sub(0.0, 0.9))
        paths = _write_into(out, result.write)
    for name, path in paths.items():
        print(f"{name}: {path}")
    return 0


def _write_into(out: pathlib.Path, write) -> dict:
    """``write(folder)`` into a temporary folder inside ``out``, then each file renamed into
    ``out``: a failure leaves neither partial files nor a new empty ``out``."""
    import shutil
    import tempfile

    created = not out.exists()
    out.mkdir(exist_ok=True)
    tmp = tempfile.mkdtemp(prefix=".tyrefric.", dir=str(out))
    try:
        paths = write(tmp)
        final = {}
        for name, path in paths.items():
            target = out / pathlib.Path(path).name
            os.replace(path, target)
            final[name] = target
        return final
    except BaseException:
        if created:
            shutil.rmtree(out, ignore_errors=True)
        raise
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def _read_table(path: str, what: str, needs: Sequence[str], other_kind: Sequence[str], other_name: str):
    """A CSV with rows and the columns ``needs``; a file with ``other_kind`` columns
    instead is named as the other argument (swapped arguments)."""
    import pandas as pd

    _files.input_file(path, what)
    try:
        frame = pd.read_csv(path)
    except pd.errors.EmptyDataError:
        raise CommandError(f"{what} '{path}': empty file, expected a CSV table") from None
    except (pd.errors.ParserError, UnicodeDecodeError, ValueError) as err:
        raise CommandError(f"{what} '{path}': not a readable CSV table: {str(err).splitlines()[0]}") from None
    missing = [c for c in needs if c not in frame.columns]
    if missing:
        if all(c in frame.columns for c in other_kind):
            raise CommandError(f"{what} '{path}': looks like a {other_name} file (has {', '.join(other_kind)}); "
                               "arguments swapped? usage: tyrefric evaluate RESULTS TRUTH")
        raise CommandError(f"{what} '{path}': missing column(s) {', '.join(missing)}")
    if len(frame) == 0:
        raise CommandError(f"{what} '{path}': no rows (only a header)")
    return frame


RESULT_COLUMNS = ("t", "mu_potential_fl", "mu_potential_fr")
TRUTH_COLUMNS = ("t", "mu_fl", "mu_fr")


def _cmd_evaluate(args: argparse.Namespace) -> int:
    from tyrefric import evaluation

    if not math.isfinite(args.follow_tolerance) or args.follow_tolerance <= 0:
        raise CommandError(f"--follow-tolerance {args.follow_tolerance!r}: expected a positive number")
    results = _read_table(args.results, "RESULTS", RESULT_COLUMNS, TRUTH_COLUMNS[1:], "truth")
    truth = _read_table(args.truth, "TRUTH", TRUTH_COLUMNS, RESULT_COLUMNS[1:], "results")
    try:
        errors = evaluation.evaluate(results, truth, follow_tolerance=args.follow_tolerance)
    except KeyError as err:
        raise CommandError(f"RESULTS '{args.results}' / TRUTH '{args.truth}': {err.args[0]}") from None
    print(evaluation.format_table(evaluation.as_frame(errors)))
    return 0


def _cmd_accuracy(args: argparse.Namespace) -> int:
    import tempfile

    from tyrefric import accuracy
    from tyrefric.progress import ProgressBar

    given = [_files.input_file(t, "--tyres") for t in args.tyres] if args.tyres else []

    def outputs(inputs):
        # The report is regenerated in place (docs/accuracy.md): overwriting the previous one is its purpose.
        md = _files.output_file(args.output, "-o", inputs, overwrite=True)
        return md, _files.output_file(args.csv if args.csv else md.with_suffix(".csv"), "--csv", inputs, overwrite=True)

    outputs([("--tyres", t) for t in given])  # bad outputs are named before any search or work
    tyres = given or sorted(accuracy.default_tyre_dir().glob("*.tir"))
    markdown, csv = outputs([("--tyres", t) for t in tyres])
    if not tyres:
        raise ValueError("no truth tyres (.tir) given or found")
    seeds = tuple(args.seeds) if args.seeds else accuracy.SEEDS
    command = "tyrefric accuracy" + ("" if not args.argv_text else " " + args.argv_text)
    with tempfile.TemporaryDirectory(prefix="tyrefric-accuracy-") as work:
        with ProgressBar("accuracy") as bar:
            card = accuracy.run(tyres, pathlib.Path(work), drives=args.drives, seeds=seeds, workers=args.workers,
                                progress=bar)
        paths = accuracy.write_outputs(card, markdown, csv, command)
    print(accuracy.markdown_table(card.summary()))
    print(f"{len(card.rows)} rows from {len(card.tyres)} truth tyres x {len(card.drives)} drives x {len(seeds)} seeds "
          f"in {card.seconds:.0f} s; digest {accuracy.digest(card)}")
    for path in paths:
        print(f"wrote {path}")
    return 0


def _cmd_sensor_chain(args: argparse.Namespace) -> int:
    import tempfile

    from tyrefric import accuracy
    from tyrefric.progress import ProgressBar

    given = [_files.input_file(t, "--tyres") for t in args.tyres] if args.tyres else []

    def outputs(inputs):
        # Regenerated in place (docs/sensor_chain.md), like the scorecard.
        md = _files.output_file(args.output, "-o", inputs, overwrite=True)
        return md, _files.output_file(args.csv if args.csv else md.with_suffix(".csv"), "--csv", inputs, overwrite=True)

    outputs([("--tyres", t) for t in given])
    tyres = given or sorted(accuracy.default_tyre_dir().glob("*.tir"))
    markdown, csv = outputs([("--tyres", t) for t in tyres])
    if not tyres:
        raise ValueError("no truth tyres (.tir) given or found")
    variants = tuple(args.variants) if args.variants else tuple(v.name for v in accuracy.CHAIN_VARIANTS)
    seeds = tuple(args.seeds) if args.seeds else accuracy.CHAIN_SEEDS
    command = "tyrefric sensor-chain" + ("" if not args.argv_text else " " + args.argv_text)
    with tempfile.TemporaryDirectory(prefix="tyrefric-sensor-chain-") as work:
        with ProgressBar("sensor-chain") as bar:
            card = accuracy.run(tyres, pathlib.Path(work), drives=args.drives, seeds=seeds, workers=args.workers,
                                configs=(accuracy.CHAIN_CONFIG,), chains=variants, worn=False, progress=bar)
        paths = accuracy.write_chain_outputs(card, markdown, csv, command)
    print(accuracy.markdown_table(accuracy.chain_summary(card.rows)))
    print(f"{len(card.rows)} rows from {len(card.tyres)} truth tyres x {len(card.drives)} drives x {len(variants)} "
          f"variants in {card.seconds:.0f} s")
    for path in paths:
        print(f"wrote {path}")
    return 0


def _cmd_figures(args: argparse.Namespace) -> int:
    from tyrefric import plots

    _files.output_dir(args.output, "-o")
    for path in plots.brush_figures(pathlib.Path(args.output)):
        print(path)
    return 0


def _cmd_robustness(args: argparse.Namespace) -> int:
    from tyrefric import robustness

    # The configuration and the output are checked before the (long) run, not after it.
    config = _load_config_arg(args.config) if args.config else None
    if args.output != "-":
        _files.output_file(args.output, "-o", [("--config", args.config)] if args.config else [])
    drives = args.drives or list(robustness.DRIVES)
    results = robustness.run_all(drives=drives, faults=args.faults or list(robustness.FAULTS), estimator_config=config,
                                 progress=lambda s: print(s, file=sys.stderr))
    command = " ".join(["tyrefric robustness"] + (["--config", args.config] if args.config else []) +
                       (["--drives", *args.drives] if args.drives else []) +
                       (["--faults", *args.faults] if args.faults else []) +
                       (["-o", args.output] if args.output != "-" else []))
    text = robustness.report(results, command=command,
                             configuration=f"the configuration `{args.config}`" if args.config else None)
    if args.output == "-":
        sys.stdout.write(text)
    else:
        _files.write_text_atomic(args.output, text, "-o")
        print(f"wrote {args.output}")
    return 0


def _parse_log_argument(text: str):
    """``LOG`` or ``BUS=LOG[,BUS=LOG...]`` (one candump file per bus)."""
    if "=" not in text:
        return text
    logs = {}
    for item in text.split(","):
        bus, sep, path = item.partition("=")
        if not sep or not bus or not path:
            raise ValueError(f"LOG '{text}': expected a path or BUS=PATH items separated by commas, got '{item}'")
        if bus in logs:
            raise ValueError(f"LOG '{text}': bus '{bus}' given twice")
        logs[bus] = path
    return logs


def _load_config_arg(path: str, what: str = "--config"):
    """The estimator config at ``path``, its errors named with the argument and the file."""
    from tyrefric.config import load_config

    _files.input_file(path, what)
    try:
        return load_config(path)
    except ValueError as err:
        text = str(err)
        raise CommandError(text if path in text else f"{what} '{path}': {text}") from None


def _replay_inputs(args: argparse.Namespace, log) -> List:
    """(argument, path) of every file replay reads: none of them may be an output."""
    paths = list(log.values()) if isinstance(log, dict) else [log]
    for p in paths:
        _files.input_file(p, "LOG")
    _files.input_file(args.config, "--config")
    return [("LOG", p) for p in paths] + [("--config", args.config)]


def _cmd_replay(args: argparse.Namespace) -> int:
    from tyrefric.pipeline import replay

    log = _parse_log_argument(args.log)
    inputs = _replay_inputs(args, log)
    out = _files.output_file(args.output, "-o", inputs)
    if args.plot:
        _files.output_file(args.plot, "--plot", inputs + [("-o", args.output)])
        if os.path.abspath(args.plot) == os.path.abspath(args.output):
            raise CommandError(f"--plot '{args.plot}': is also -o")
    results = replay(log, _load_config_arg(args.config))
    stats = results.attrs["stats"]
    # Both outputs appear together or not at all.
    with _files.StagedOutputs() as staged:
        results.to_csv(staged.stage(out, "-o"), index=False, float_format="%.17g")
        if args.plot:
            _plot_replay(results, pathlib.Path(staged.stage(args.plot, "--plot")), str(args.config))
        staged.commit()
    per_bus = ", ".join(f"{bus} {n}" for bus, n in stats["frames_per_bus"].items())
    print(f"{len(results)} estimates at {stats['rate_hz']:g} Hz from {stats['frames']} frames ({per_bus}) -> {out}")
    print(f"decode errors {stats['decode_errors']}, checksum failures {stats['checksum_failures']}, "
          f"counter gaps {stats['counter_gaps']}, kernel drops {stats.get('kernel_drops', 0)}, "
          f"bad log lines {stats.get('bad_lines', 0)}, stale periods {stats['stale_periods']}")
    if args.plot:
        print(f"plot -> {args.plot}")
    return 0


def _cmd_batch(args: argparse.Namespace) -> int:
    try:
        import distributed  # noqa: F401
    except ModuleNotFoundError:
        raise ValueError("needs dask and distributed (pip install 'tyrefric[fleet]')") from None
    from tyrefric import batch

    summary = batch.run(args.logs, args.config, args.output, scheduler=args.scheduler, workers=args.workers,
                        processes=not args.threads, force=args.force,
                        position=None if args.no_position else batch.PositionSource(),
                        car_pattern=args.car_pattern)
    print(f"batch: {summary.text()}")
    if summary.failed:
        print(f"batch: {len(summary.failed)} failed, see {pathlib.Path(args.output) / 'failures.csv'}")
    return summary.exit_status


def _cmd_fleet_report(args: argparse.Namespace) -> int:
    from tyrefric.fleet.report import write_report

    for name, path in write_report(args.out, args.output).items():
        print(f"{name}: {path}")
    return 0


def _cmd_friction_map(args: argparse.Namespace) -> int:
    from tyrefric.fleet import friction_map as fm

    grid = fm.H3Grid(args.h3) if args.h3 is not None else fm.MetricGrid(args.cell)
    for name, path in fm.build(args.out, args.output, grid=grid, half_life_s=args.half_life).items():
        print(f"{name}: {path}")
    return 0


def _register_fleet(sub) -> None:
    from tyrefric.batch import DEFAULT_CAR_PATTERN, MAX_EXIT_STATUS

    b = sub.add_parser(
        "batch", help="every CAN log through the estimator on a Dask cluster -> Parquet dataset",
        description="One task per log on a Dask distributed cluster (a LocalCluster of one worker per core unless "
        "--scheduler names one); one Parquet file per log under OUT/car=<car>/date=<day>/. Logs already done with "
        "the same configuration and tyrefric version are skipped. Failed logs (retried once) go to "
        f"OUT/failures.csv; the exit status is their number (at most {MAX_EXIT_STATUS}).")
    b.add_argument("logs", nargs="+", metavar="LOGS", help="candump logs, directories, globs or fsspec URLs")
    b.add_argument("--config", required=True, help="TOML configuration with a [can] section")
    b.add_argument("-o", "--output", required=True, help="output directory (the dataset)")
    b.add_argument("--scheduler", help="address of an existing Dask scheduler, e.g. tcp://host:8786")
    b.add_argument("--workers", type=int, help="LocalCluster workers (default: one per core)")
    b.add_argument("--threads", action="store_true", help="LocalCluster workers as threads of this process")
    b.add_argument("--force", action="store_true", help="redo logs already done with the same configuration")
    b.add_argument("--no-position", action="store_true", help="do not look for GNSS_Position frames")
    b.add_argument("--car-pattern", default=DEFAULT_CAR_PATTERN,
                   help="regular expression with a group 'car' matched against each log's path "
                   f"(default: {DEFAULT_CAR_PATTERN!r}, a car=NAME directory)")
    b.set_defaults(func=_cmd_batch)
    r = sub.add_parser("fleet-report", help="per car and day: valid mu distribution, valid share, high utilisation, faults")
    r.add_argument("out", metavar="OUT", help="batch output directory")
    r.add_argument("-o", "--output", help="report folder (default: OUT/_report)")
    r.set_defaults(func=_cmd_fleet_report)
    m = sub.add_parser("friction-map", help="valid mu of the batch results aggregated into road cells")
    m.add_argument("out", metavar="OUT", help="batch output directory")
    m.add_argument("-o", "--output", help="map folder (default: OUT/_map)")
    m.add_argument("--cell", type=float, default=10.0, help="metric cell size [m] (default 10)")
    m.add_argument("--h3", type=int, metavar="RES", help="H3 cells of this resolution instead (needs the h3 package)")
    m.add_argument("--half-life", type=float, help="freshness: weight halves every this many seconds [s]")
    m.set_defaults(func=_cmd_friction_map)


def _plot_replay(results, path, config: str = "") -> None:
    from tyrefric import plots

    plots.replay_figure(results, path, config=config)


class _Parser(argparse.ArgumentParser):
    """argparse with its usage errors on one line (the usage itself is --help's job)."""

    def error(self, message: str):  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    from tyrefric.sim.scenarios import SCENARIOS

    parser = _Parser(prog="tyrefric", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    demo = sub.add_parser("demo", help="main job: the thesis' four drives simulated, estimated and evaluated")
    demo.add_argument("-o", "--output", default="tyrefric-demo", help="output folder (default: ./tyrefric-demo)")
    demo.add_argument("--drives", nargs="+", choices=sorted(SCENARIOS), help="subset of the drives")
    demo.add_argument("--duration-scale", type=float, default=1.0, help="scale every drive's duration (e.g. 0.5)")
    demo.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    demo.set_defaults(func=_cmd_demo)
    rep = sub.add_parser(
        "replay",
        help="run the estimator over a candump log (as tyrefric-ecu --replay does)",
        description="Read, decode, supervise and estimate in C++; write Estimator.run's columns as CSV.",
    )
    rep.add_argument("log", metavar="LOG", help="CAN log with every bus (candump .log/.gz; .asc, .blf, .trc, .mf4 "
                     "through python-can), or BUS=PATH[,BUS=PATH...] one candump file per bus")
    rep.add_argument("--config", required=True, help="TOML configuration with a [can] section")
    rep.add_argument("-o", "--output", required=True, help="CSV file for the estimates")
    rep.add_argument("--plot", help="also write a PNG of the estimates")
    rep.set_defaults(func=_cmd_replay)
    calibrate = sub.add_parser(
        "calibrate",
        help="bench calibration: data file -> config entries (docs/method.md 7)",
        description="Calibrate a sensor or model from a bench record; writes a copy of the config "
        "(never overwrites without --in-place) and optionally a PNG of data and fit.",
    )
    from tyrefric.calibration import register_all

    workflows = calibrate.add_subparsers(dest="workflow", required=True, metavar="WORKFLOW", parser_class=_Parser)
    register_all(workflows)

    simulate = sub.add_parser("simulate", help="simulate one drive: sensors.csv, truth.csv, can.log")
    simulate.add_argument("scenario", choices=sorted(SCENARIOS))
    simulate.add_argument("-o", "--output", required=True, help="output folder")
    simulate.add_argument("--config", help="simulation config TOML (default: bundled sim_golf_mk5.toml)")
    simulate.add_argument("--duration", type=float, help="duration [s] (default: the scenario's)")
    simulate.add_argument("--seed", type=int, help="random seed (default: the scenario's)")
    simulate.add_argument("--tyre", choices=("magic_formula", "brush"), help="truth tyre (default: from the config)")
    simulate.set_defaults(func=_cmd_simulate)

    evaluate = sub.add_parser("evaluate", help="estimator results CSV against a simulation truth CSV")
    evaluate.add_argument("results")
    evaluate.add_argument("truth")
    evaluate.add_argument("--follow-tolerance", type=float, default=0.15,
                          help="|estimate - truth| that counts as following a surface change (default 0.15)")
    evaluate.set_defaults(func=_cmd_evaluate)

    acc = sub.add_parser("accuracy", help="the accuracy scorecard: truth tyres x drives x seeds x configurations",
                         description="Simulate every truth tyre (and its two worn variants) on every drive with several "
                         "noise seeds, run each configuration, and write a Markdown report, its CSV and figures.")
    acc.add_argument("-o", "--output", default="docs/accuracy.md", help="Markdown report (default docs/accuracy.md)")
    acc.add_argument("--csv", help="CSV of every metric row (default: the report's name with .csv)")
    acc.add_argument("--tyres", nargs="+", metavar="FILE.tir", help="truth tyres (default: tests/data/tyres/*.tir)")
    acc.add_argument("--drives", nargs="+", choices=sorted(SCENARIOS), help="subset of the drives (default: all)")
    acc.add_argument("--seeds", nargs="+", type=int, help="noise seeds (default 1 2 3)")
    acc.add_argument("--workers", type=int, help="processes (default: one per core)")
    acc.set_defaults(func=_cmd_accuracy, argv_text="")

    from tyrefric.accuracy import CHAIN_VARIANTS
    chain = sub.add_parser("sensor-chain", help="the scorecard with the simulated car changed one deviation at a time",
                           description="Run the scorecard's drives on the unworn truth tyres with the calibrated "
                           "configuration, once per variant of the car (no toe, no ratio error, no bias, ...), and "
                           "write a Markdown report and its CSV.")
    chain.add_argument("-o", "--output", default="docs/sensor_chain.md",
                       help="Markdown report (default docs/sensor_chain.md)")
    chain.add_argument("--csv", help="CSV of every metric row (default: the report's name with .csv)")
    chain.add_argument("--tyres", nargs="+", metavar="FILE.tir", help="truth tyres (default: tests/data/tyres/*.tir)")
    chain.add_argument("--drives", nargs="+", choices=sorted(SCENARIOS), help="subset of the drives (default: all)")
    chain.add_argument("--variants", nargs="+", choices=[v.name for v in CHAIN_VARIANTS],
                       help="subset of the variants (default: all)")
    chain.add_argument("--seeds", nargs="+", type=int, help="noise seeds (default 1)")
    chain.add_argument("--workers", type=int, help="processes (default: one per core)")
    chain.set_defaults(func=_cmd_sensor_chain, argv_text="")

    figures = sub.add_parser("figures", help="figures of the thesis")
    figures.add_argument("which", choices=("brush",), help="brush: Figs. 68-74 from the brush model")
    figures.add_argument("-o", "--output", default="tyrefric-figures", help="output folder")
    figures.set_defaults(func=_cmd_figures)

    from tyrefric import robustness as _rb  # noqa: F401  (names for the choices)
    rob = sub.add_parser("robustness", help="fault-injection drives: table of time to flag, worst valid error, recovery")
    rob.add_argument("-o", "--output", default="-", help="Markdown file (default: stdout), e.g. docs/robustness.md")
    rob.add_argument("--drives", nargs="+", choices=list(_rb.DRIVES), help="subset of the drives")
    rob.add_argument("--faults", nargs="+", choices=list(_rb.FAULTS), help="subset of the faults")
    rob.add_argument("--config", help="estimator configuration for the drives (default: the bundled car's), e.g. "
                                      "python/tyrefric/data/golf_mk5_variant_calibrated.toml")
    rob.set_defaults(func=_cmd_robustness)
    _register_fleet(sub)
    return parser


def _calibrate(args: argparse.Namespace) -> int:
    """Calibration: --config must load in the estimator and the outputs be writable before
    the bench record is even read."""
    from tyrefric.calibration._io import check_command_files

    check_command_files(args)
    return int(args.func(args))


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


def main(argv: Optional[Sequence[str]] = None) -> int:
    import shlex

    argv = list(sys.argv[1:] if argv is None else argv)
    args = build_parser().parse_args(argv)
    if args.command in ("accuracy", "sensor-chain"):
        args.argv_text = shlex.join(argv[1:])
    name = f"tyrefric {args.command}" + (f" {args.workflow}" if args.command == "calibrate" else "")
    try:
        if args.command == "calibrate":
            return _calibrate(args)
        return int(args.func(args))
    except (ValueError, OSError) as err:
        # Bad arguments, files and data: one line, exit 2 (set TYREFRIC_TRACEBACK=1 to debug).
        if os.environ.get("TYREFRIC_TRACEBACK"):
            raise
        message = err.strerror + (f": '{err.filename}'" if err.filename else "") \
            if isinstance(err, OSError) and err.strerror else str(err)
        print(f"{name}: error: {_one_line(message)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"{name}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
