"""The ``tyrefric`` command line."""

from __future__ import annotations

import argparse
import pathlib
import sys
from typing import Optional, Sequence


def _cmd_demo(args: argparse.Namespace) -> int:
    from tyrefric.sim import demo

    demo.run_demo(pathlib.Path(args.output), args.drives or demo.DRIVES, duration_scale=args.duration_scale,
                  figures=not args.no_figures)
    return 0


def _cmd_simulate(args: argparse.Namespace) -> int:
    from tyrefric.progress import ProgressBar
    from tyrefric.sim.config import load_sim_config
    from tyrefric.sim.run import simulate

    config = load_sim_config(args.config) if args.config else load_sim_config()
    with ProgressBar(f"simulate {args.scenario}") as bar:
        result = simulate(args.scenario, config, duration_s=args.duration, seed=args.seed, tyre_model=args.tyre,
                          progress=bar.sub(0.0, 0.9))
        paths = result.write(args.output)
    for name, path in paths.items():
        print(f"{name}: {path}")
    return 0


def _cmd_evaluate(args: argparse.Namespace) -> int:
    import pandas as pd

    from tyrefric import evaluation

    results = pd.read_csv(args.results)
    truth = pd.read_csv(args.truth)
    errors = evaluation.evaluate(results, truth, follow_tolerance=args.follow_tolerance)
    print(evaluation.format_table(evaluation.as_frame(errors)))
    return 0


def _cmd_accuracy(args: argparse.Namespace) -> int:
    import tempfile

    from tyrefric import accuracy
    from tyrefric.progress import ProgressBar

    markdown = pathlib.Path(args.output)
    csv = pathlib.Path(args.csv) if args.csv else markdown.with_suffix(".csv")
    for path in (markdown, csv):
        if not path.parent.is_dir():
            raise ValueError(f"--output/--csv {path}: folder {path.parent} does not exist")
    tyres = [pathlib.Path(t) for t in args.tyres] if args.tyres else sorted(accuracy.default_tyre_dir().glob("*.tir"))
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


def _cmd_figures(args: argparse.Namespace) -> int:
    from tyrefric import plots

    for path in plots.brush_figures(pathlib.Path(args.output)):
        print(path)
    return 0


def _cmd_robustness(args: argparse.Namespace) -> int:
    from tyrefric import robustness

    drives = args.drives or list(robustness.DRIVES)
    results = robustness.run_all(drives=drives, faults=args.faults or list(robustness.FAULTS),
                                 progress=lambda s: print(s, file=sys.stderr))
    text = robustness.report(results)
    if args.output == "-":
        sys.stdout.write(text)
    else:
        pathlib.Path(args.output).write_text(text, encoding="utf-8")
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


def _cmd_replay(args: argparse.Namespace) -> int:
    import pathlib

    from tyrefric.pipeline import replay

    log = _parse_log_argument(args.log)
    results = replay(log, args.config)
    out = pathlib.Path(args.output)
    results.to_csv(out, index=False, float_format="%.17g")
    stats = results.attrs["stats"]
    per_bus = ", ".join(f"{bus} {n}" for bus, n in stats["frames_per_bus"].items())
    print(f"{len(results)} estimates at {stats['rate_hz']:g} Hz from {stats['frames']} frames ({per_bus}) -> {out}")
    print(f"decode errors {stats['decode_errors']}, checksum failures {stats['checksum_failures']}, "
          f"counter gaps {stats['counter_gaps']}, kernel drops {stats.get('kernel_drops', 0)}, "
          f"bad log lines {stats.get('bad_lines', 0)}, stale periods {stats['stale_periods']}")
    if args.plot:
        from tyrefric import plots

        plots.replay_figure(results, pathlib.Path(args.plot), config=str(args.config))
        print(f"plot -> {args.plot}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    from tyrefric.sim.scenarios import SCENARIOS

    parser = argparse.ArgumentParser(prog="tyrefric", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)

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
    rep.add_argument("log", metavar="LOG", help="candump log with every bus, or BUS=PATH[,BUS=PATH...] one file per bus")
    rep.add_argument("--config", required=True, help="TOML configuration with a [can] section")
    rep.add_argument("-o", "--output", required=True, help="CSV file for the estimates")
    rep.add_argument("--plot", help="also write a PNG of the estimates")
    rep.set_defaults(func=_cmd_replay)
    calibrate = sub.add_parser(
        "calibrate",
        help="bench calibration: data file -> config entries (METHOD.md 7)",
        description="Calibrate a sensor or model from a bench record; writes a copy of the config "
        "(never overwrites without --in-place) and optionally a PNG of data and fit.",
    )
    from tyrefric.calibration import register_all

    workflows = calibrate.add_subparsers(dest="workflow", required=True, metavar="WORKFLOW")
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
                         description="Simulate every truth tyre (and its worn variant) on every drive with several "
                         "noise seeds, run each configuration, and write a Markdown report, its CSV and figures.")
    acc.add_argument("-o", "--output", default="docs/accuracy.md", help="Markdown report (default docs/accuracy.md)")
    acc.add_argument("--csv", help="CSV of every metric row (default: the report's name with .csv)")
    acc.add_argument("--tyres", nargs="+", metavar="FILE.tir", help="truth tyres (default: tests/data/tyres/*.tir)")
    acc.add_argument("--drives", nargs="+", choices=sorted(SCENARIOS), help="subset of the drives (default: all)")
    acc.add_argument("--seeds", nargs="+", type=int, help="noise seeds (default 1 2 3)")
    acc.add_argument("--workers", type=int, help="processes (default: one per core)")
    acc.set_defaults(func=_cmd_accuracy, argv_text="")

    figures = sub.add_parser("figures", help="figures of the thesis")
    figures.add_argument("which", choices=("brush",), help="brush: Figs. 68-74 from the brush model")
    figures.add_argument("-o", "--output", default="tyrefric-figures", help="output folder")
    figures.set_defaults(func=_cmd_figures)

    from tyrefric import robustness as _rb  # noqa: F401  (names for the choices)
    rob = sub.add_parser("robustness", help="fault-injection drives: table of time to flag, worst valid error, recovery")
    rob.add_argument("-o", "--output", default="-", help="Markdown file (default: stdout), e.g. docs/robustness.md")
    rob.add_argument("--drives", nargs="+", choices=list(_rb.DRIVES), help="subset of the drives")
    rob.add_argument("--faults", nargs="+", choices=list(_rb.FAULTS), help="subset of the faults")
    rob.set_defaults(func=_cmd_robustness)
    return parser


def _errors_as_messages(args: argparse.Namespace) -> int:
    """Calibration errors are user errors (a bad file, an existing output): print, exit 2."""
    from tyrefric.calibration import CalibrationDataError, ConfigWriteError

    try:
        return int(args.func(args))
    except (CalibrationDataError, ConfigWriteError, ValueError) as err:
        print(f"tyrefric calibrate {args.workflow}: error: {err}", file=sys.stderr)
        return 2


def main(argv: Optional[Sequence[str]] = None) -> int:
    import shlex

    argv = list(sys.argv[1:] if argv is None else argv)
    args = build_parser().parse_args(argv)
    if args.command == "accuracy":
        args.argv_text = shlex.join(argv[1:])
    if args.command == "calibrate":
        return _errors_as_messages(args)
    try:
        return int(args.func(args))
    except (ValueError, FileNotFoundError) as exc:
        print(f"tyrefric {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
