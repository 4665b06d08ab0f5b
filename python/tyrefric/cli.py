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


def _cmd_figures(args: argparse.Namespace) -> int:
    from tyrefric import plots

    _files.output_dir(args.output, "-o")
    for path in plots.brush_figures(pathlib.Path(args.output)):
        print(path)
    return 0


def _cmd_robustness(args: argparse.Namespace) -> int:
    from tyrefric import robustness

    if args.output != "-":
        _files.output_file(args.output, "-o")  # before the run, not after it
    drives = args.drives or list(robustness.DRIVES)
    results = robustness.run_all(drives=drives, faults=args.faults or list(robustness.FAULTS),
                                 progress=lambda s: print(s, file=sys.stderr))
    text = robustness.report(results)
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
            _plot_replay(results, pathlib.Path(staged.stage(args.plot, "--plot")))
        staged.commit()
    per_bus = ", ".join(f"{bus} {n}" for bus, n in stats["frames_per_bus"].items())
    print(f"{len(results)} estimates at {stats['rate_hz']:g} Hz from {stats['frames']} frames ({per_bus}) -> {out}")
    print(f"decode errors {stats['decode_errors']}, checksum failures {stats['checksum_failures']}, "
          f"counter gaps {stats['counter_gaps']}, kernel drops {stats.get('kernel_drops', 0)}, "
          f"bad log lines {stats.get('bad_lines', 0)}, stale periods {stats['stale_periods']}")
    if args.plot:
        print(f"plot -> {args.plot}")
    return 0


def _plot_replay(results, path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from tyrefric.estimator import Flag

    t = results["t"].to_numpy() - (results["t"].iloc[0] if len(results) else 0.0)
    fig, axes = plt.subplots(2, 1, sharex=True, figsize=(9, 6))
    for wheel, colour in (("fl", "tab:blue"), ("fr", "tab:orange")):
        mu = results[f"mu_potential_{wheel}"].to_numpy()
        std = results[f"mu_potential_std_{wheel}"].to_numpy()
        axes[0].plot(t, mu, color=colour, label=f"mu potential {wheel.upper()}")
        axes[0].fill_between(t, mu - std, mu + std, color=colour, alpha=0.2)
        axes[0].plot(t, results[f"mu_used_{wheel}"], color=colour, linestyle=":", label=f"mu used {wheel.upper()}")
    axes[0].set_ylabel("friction coefficient [-]")
    axes[0].legend(loc="best")
    stale = (results["vehicle_flags"].to_numpy().astype(int) & int(Flag.stale_input)) != 0
    accepted = (results["flags_fl"].to_numpy().astype(int) & int(Flag.measurement_accepted)) != 0
    axes[1].step(t, stale.astype(int), where="post", label="stale input")
    axes[1].step(t, accepted.astype(int) * 0.5, where="post", label="FL measurement accepted (0.5)")
    axes[1].set_ylabel("flag")
    axes[1].set_xlabel("time since start of log [s]")
    axes[1].legend(loc="best")
    fig.tight_layout()
    fig.savefig(path, dpi=100, format="png")
    plt.close(fig)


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
        help="bench calibration: data file -> config entries (METHOD.md 7)",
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


def _calibrate(args: argparse.Namespace) -> int:
    """Calibration: --config must load in the estimator and the outputs be writable before
    the bench record is even read."""
    from tyrefric.calibration._io import check_command_files

    check_command_files(args)
    return int(args.func(args))


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


def main(argv: Optional[Sequence[str]] = None) -> int:
    args = build_parser().parse_args(argv)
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
