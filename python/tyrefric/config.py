"""The estimator configuration: one TOML schema (docs/config.md), validated in C++.

``load_config(path=None)`` reads a file (None: the bundled reference car). The C++ loader
reads the path itself, so Python and the ECU prototype see the same validation and the same
error messages (``ConfigError``, a ``ValueError`` with ``.key_path``). ``config_from_mapping``
takes an already parsed document (e.g. from ``tomllib``), writes it back as TOML and hands it
to the same loader.
"""

from __future__ import annotations

import math
import os
import pathlib
from typing import Any, Mapping, Optional, Union

from tyrefric import _core

ConfigError = _core.estimator.ConfigError
EstimatorConfig = _core.estimator.EstimatorConfig
# What load_config returns: an EstimatorConfig with its validated [can] section.
PipelineConfig = _core.pipeline.PipelineConfig

_DATA = pathlib.Path(__file__).resolve().parent / "data"
_BUNDLED_DBC = _DATA / "dbc"


def _dbc_directory(config_path: Optional[pathlib.Path]) -> str:
    """Where relative DBC names of [can] resolve: a dbc/ next to the file, else the bundled DBCs."""
    if config_path is not None and (config_path.parent / "dbc").is_dir():
        return str(config_path.parent / "dbc")
    return str(_BUNDLED_DBC)


def default_config_path() -> pathlib.Path:
    """The bundled reference car (VW Golf Variant Mk5 as instrumented in the thesis)."""
    return _DATA / "golf_mk5_variant.toml"


def load_config(path: Optional[Union[str, os.PathLike]] = None) -> PipelineConfig:
    """Read and validate a configuration file ([can] included); None gives the bundled default."""
    target = default_config_path() if path is None else pathlib.Path(path)
    if not target.is_file():
        raise FileNotFoundError(f"configuration file not found: {target}")
    return _core.pipeline.load_config(str(target), _dbc_directory(target))


def read_document(path: Optional[Union[str, os.PathLike]] = None) -> dict:
    """The parsed TOML document (tomllib), e.g. to edit a copy and pass it to config_from_mapping."""
    try:
        import tomllib  # Python >= 3.11
    except ModuleNotFoundError:  # pragma: no cover - exercised only on Python < 3.11
        import tomli as tomllib
    target = default_config_path() if path is None else pathlib.Path(path)
    with open(target, "rb") as f:
        return tomllib.load(f)


def config_from_mapping(document: Mapping[str, Any], source_name: str = "<mapping>") -> PipelineConfig:
    """Validate a parsed configuration (nested mappings as ``tomllib`` returns them)."""
    return _core.pipeline.load_config_string(to_toml(document), source_name, _dbc_directory(None))


def to_toml(document: Mapping[str, Any]) -> str:
    """TOML text for a nested mapping of tables, numbers, strings, booleans and arrays."""
    lines: list = []
    _write_table(document, [], lines)
    return "\n".join(lines) + "\n"


def _key(k: str) -> str:
    if k and all(c.isalnum() or c in "_-" for c in k):
        return k
    return _string(k)


def _string(s: str) -> str:
    escaped = s.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n").replace("\t", "\\t")
    return f'"{escaped}"'


def _value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return _string(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, Mapping):
        return "{" + ", ".join(f"{_key(k)} = {_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(f"cannot write {type(v).__name__} as TOML")


def _write_table(table: Mapping[str, Any], path: list, lines: list) -> None:
    scalars = {k: v for k, v in table.items() if not isinstance(v, Mapping)}
    tables = {k: v for k, v in table.items() if isinstance(v, Mapping)}
    if path and (scalars or not tables):
        lines.append("[" + ".".join(_key(p) for p in path) + "]")
    for k, v in scalars.items():
        lines.append(f"{_key(k)} = {_value(v)}")
    for k, v in tables.items():
        _write_table(v, path + [k], lines)
