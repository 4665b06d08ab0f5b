"""tyrefric: each tyre's friction potential in real time from aligning torque and lateral force.

The numerics live in the C++ core (``tyrefric._core``); this package re-exports the
public names and adds what only Python does (calibration, simulation, plots, CLI).

The public names are resolved on first use (PEP 562), so ``import tyrefric`` loads neither
NumPy nor the extension: the command line and the configuration tools start in a few
milliseconds, and ``tyrefric.Estimator`` costs what its module needs when it is first touched.
"""

from __future__ import annotations

import importlib
import importlib.util
from typing import TYPE_CHECKING

# Public name -> the module that defines it (a submodule when the name is the module itself).
_PUBLIC = {
    "__version__": "tyrefric._core",
    "brush": "tyrefric.brush", "can": "tyrefric.can", "characteristic": "tyrefric.characteristic",
    "geometry": "tyrefric.geometry", "magic_formula": "tyrefric.magic_formula", "vehicle": "tyrefric.vehicle",
    "ConfigError": "tyrefric.config", "EstimatorConfig": "tyrefric.config", "config_from_mapping": "tyrefric.config",
    "default_config_path": "tyrefric.config", "load_config": "tyrefric.config",
    "Estimator": "tyrefric.estimator", "Flag": "tyrefric.estimator", "decode_flags": "tyrefric.estimator",
    "UnusableLogError": "tyrefric.pipeline", "iter_estimates": "tyrefric.pipeline", "replay": "tyrefric.pipeline",
    "replay_messages": "tyrefric.pipeline", "replay_stream": "tyrefric.pipeline",
}

__all__ = list(_PUBLIC)


def __getattr__(name: str):
    module = _PUBLIC.get(name)
    if module is None:
        # Any other submodule too (``tyrefric._core``, ``tyrefric.sim``), as when the eager imports
        # had loaded it.
        if name.startswith("__") or importlib.util.find_spec(f"tyrefric.{name}") is None:
            raise AttributeError(f"module 'tyrefric' has no attribute {name!r}")
        module = f"tyrefric.{name}"
    value = importlib.import_module(module)
    if module != f"tyrefric.{name}":
        value = getattr(value, name)
    globals()[name] = value  # later look-ups are plain attribute reads
    return value


def __dir__():
    return sorted(set(globals()) | set(_PUBLIC))


if TYPE_CHECKING:  # the same names for type checkers and IDEs (tests/python/test_package_import.py checks)
    from tyrefric import brush as brush
    from tyrefric import can as can
    from tyrefric import characteristic as characteristic
    from tyrefric import geometry as geometry
    from tyrefric import magic_formula as magic_formula
    from tyrefric import vehicle as vehicle
    from tyrefric._core import __version__ as __version__
    from tyrefric.config import ConfigError as ConfigError
    from tyrefric.config import EstimatorConfig as EstimatorConfig
    from tyrefric.config import config_from_mapping as config_from_mapping
    from tyrefric.config import default_config_path as default_config_path
    from tyrefric.config import load_config as load_config
    from tyrefric.estimator import Estimator as Estimator
    from tyrefric.estimator import Flag as Flag
    from tyrefric.estimator import decode_flags as decode_flags
    from tyrefric.pipeline import UnusableLogError as UnusableLogError
    from tyrefric.pipeline import iter_estimates as iter_estimates
    from tyrefric.pipeline import replay as replay
    from tyrefric.pipeline import replay_messages as replay_messages
    from tyrefric.pipeline import replay_stream as replay_stream
