"""tyrefric: each tyre's friction potential in real time from aligning torque and lateral force.

The numerics live in the C++ core (``tyrefric._core``); this package re-exports the
public names and adds what only Python does (calibration, simulation, plots, CLI).
"""

from tyrefric import brush, can, characteristic, geometry, magic_formula, vehicle
from tyrefric._core import __version__
from tyrefric.config import ConfigError, EstimatorConfig, config_from_mapping, default_config_path, load_config
from tyrefric.estimator import Estimator, Flag, decode_flags
from tyrefric.pipeline import UnusableLogError, iter_estimates, replay, replay_messages, replay_stream

__all__ = [
    "__version__", "brush", "can", "characteristic", "geometry", "magic_formula", "vehicle",
    "ConfigError", "EstimatorConfig", "config_from_mapping", "default_config_path", "load_config",
    "Estimator", "Flag", "decode_flags",
    "UnusableLogError", "iter_estimates", "replay", "replay_messages", "replay_stream",
]
