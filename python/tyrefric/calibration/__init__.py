"""Bench calibration workflows (docs/method.md 7): measured data files in, config entries out.

Each workflow is one module with a pure function returning a :class:`CalibrationResult`
(parameters keyed by config path, residuals, confidence, warnings), a ``plot(result, path)``
that saves a PNG of data and fit, and ``register(subparsers)`` adding its
``tyrefric calibrate <name>`` subcommand. :data:`WORKFLOW_MODULES` is the registry: a new
workflow plugs in by adding its module name here.
"""

from __future__ import annotations

import argparse
import importlib
from types import ModuleType
from typing import List

from tyrefric.calibration._io import (
    CalibrationDataError,
    CalibrationResult,
    ConfigWriteError,
    Record,
    read_record,
    write_config_copy,
)

# Module names under tyrefric.calibration, in the order the CLI lists them.
WORKFLOW_MODULES = (
    "tie_rod",
    "arm_angle",
    "wheel_load",
    "contact_length",
    "lever_arm",
    "trail",
    "characteristic",
)


def workflow_modules() -> List[ModuleType]:
    return [importlib.import_module(f"tyrefric.calibration.{name}") for name in WORKFLOW_MODULES]


def register_all(subparsers: "argparse._SubParsersAction[argparse.ArgumentParser]") -> None:
    """Add every registered workflow's subcommand to ``subparsers``."""
    for module in workflow_modules():
        module.register(subparsers)


__all__ = [
    "CalibrationDataError",
    "CalibrationResult",
    "ConfigWriteError",
    "Record",
    "WORKFLOW_MODULES",
    "read_record",
    "register_all",
    "workflow_modules",
    "write_config_copy",
]
