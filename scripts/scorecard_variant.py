"""The accuracy scorecard with configuration keys changed: the measurements of docs/method.md
that are not kept as settings (the t0 learner switched on, a calibrated table's trail error set
back, the reset state told), so that each can be rerun.

    # docs/method.md 4, "Why the bundled config leaves it off"
    python scripts/scorecard_variant.py --configs default --set estimator.trail_learner.enabled=true
    # docs/method.md 8, the bound of a trail-scale learner (oracles)
    python scripts/scorecard_variant.py --configs calibrated --seeds 1 --no-worn \\
        --set-calibrated estimator.model_error.trail_relative=0.05 --chains realistic
    python scripts/scorecard_variant.py --configs calibrated --seeds 1 --no-worn \\
        --set-calibrated estimator.model_error.trail_relative=0.05 --chains reset_told

--set changes the bundled configuration before anything is calibrated from it (so every
configuration of the matrix inherits it); --set-calibrated changes only the tables
`calibrate characteristic` wrote. Prints the scorecard's summary per configuration, wear and
chain. About 100 s per seed for one configuration on two cores.
"""
from __future__ import annotations

import argparse
import pathlib
import sys
import tempfile

import tomlkit

import tyrefric.config as tc
from tyrefric import accuracy


def _value(text: str):
    if text in ("true", "false"):
        return text == "true"
    try:
        return float(text) if any(ch in text for ch in ".eE") else int(text)
    except ValueError:
        return text


def _assignments(items):
    """KEY.PATH=VALUE pairs; a malformed one raises ValueError with the one line to print."""
    out = []
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise ValueError(f"--set {item!r}: expected KEY.PATH=VALUE")
        out.append((key.split("."), _value(value)))
    return out


def _apply(path: pathlib.Path, assignments) -> None:
    doc = tomlkit.parse(path.read_text(encoding="utf-8"))
    for keys, value in assignments:
        node = doc
        for k in keys[:-1]:
            if k not in node:
                raise ValueError(f"{path}: no table [{'.'.join(keys[:-1])}] to set {keys[-1]} in")
            node = node[k]
        node[keys[-1]] = value
    path.write_text(tomlkit.dumps(doc), encoding="utf-8")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--configs", default="default,calibrated", help="comma-separated scorecard configurations")
    p.add_argument("--seeds", default="1,2,3")
    p.add_argument("--chains", default=None, help="comma-separated accuracy.CHAIN_VARIANTS names (default: none)")
    p.add_argument("--no-worn", action="store_true", help="the tyres as calibrated only")
    p.add_argument("--set", action="append", default=[], metavar="KEY.PATH=VALUE")
    p.add_argument("--set-calibrated", action="append", default=[], metavar="KEY.PATH=VALUE")
    a = p.parse_args(argv)
    try:
        base_sets, calibrated_sets = _assignments(a.set), _assignments(a.set_calibrated)
        seeds = [int(s) for s in a.seeds.split(",")]
    except ValueError as e:
        print(f"scorecard_variant: {e}", file=sys.stderr)
        return 2
    work = pathlib.Path(tempfile.mkdtemp(prefix="scorecard_variant_"))
    base = work / tc.default_config_path().name
    base.write_text(tc.default_config_path().read_text(encoding="utf-8"), encoding="utf-8")
    try:
        _apply(base, base_sets)
    except ValueError as e:
        print(f"scorecard_variant: {e}", file=sys.stderr)
        return 2
    tc.default_config_path = lambda: base  # the matrix's configurations all start from it
    calibrate = accuracy.estimator_configs

    def configs(tyre_file, out_dir):
        paths = calibrate(tyre_file, out_dir)
        _apply(paths["calibrated"], calibrated_sets)
        return paths

    accuracy.estimator_configs = configs
    tyres = sorted(accuracy.default_tyre_dir().glob("*.tir"))
    try:
        card = accuracy.run(tyres, work, seeds=seeds, configs=a.configs.split(","), worn=not a.no_worn,
                            chains=a.chains.split(",") if a.chains else None)
    except ValueError as e:  # a key the loader refuses, an unknown configuration or chain
        print(f"scorecard_variant: {str(e).splitlines()[-1]}", file=sys.stderr)
        return 2
    by = [c for c in ("config", "wear", "chain") if c in card.rows.columns]
    summary = accuracy.summarise(card.rows, by)
    cols = by + ["coverage", "median_of_medians", "worst_p95", "worst_valid_error", "worst_valid_error_any_u",
                 "confidently_wrong", "confidently_wrong_any_u", "within_2sigma", "followed_share", "unknown_share"]
    print("set:", " ".join(a.set) or "-", "| set in calibrated tables:", " ".join(a.set_calibrated) or "-")
    print(summary[cols].to_string(index=False, float_format=lambda v: f"{v:.3f}"))
    print(f"rows: {work / 'rows.csv'}")
    card.rows.to_csv(work / "rows.csv", index=False)
    return 0


if __name__ == "__main__":
    sys.exit(main())
