"""Simulated test drives with a known truth (issue 5): the thesis car, its sensors and buses.

``simulate(name)`` runs one of ``SCENARIOS`` (the four drives of docs/method.md 9) and returns
the truth, the sensor-level DataFrame (docs/method.md 1 columns) and the CAN frames of the four
buses (``SimResult.write`` saves sensors.csv, truth.csv and a candump log). The chain is
described in ``docs/simulation.md``; every number is in ``data/sim_golf_mk5.toml``.
The steering-axis moments are the simulator's own (``sim.corner``), not the estimator's
geometry. ``load_sim_config().with_truth_tyre(path)`` selects a ``.tir`` as the truth,
``sim.truth_tyre.worn_property_text(text)`` makes its worn variant.
"""

from tyrefric.sim.config import SimConfig, load_sim_config
from tyrefric.sim.run import SENSOR_COLUMNS, SimResult, simulate
from tyrefric.sim.scenarios import SCENARIOS, Scenario
from tyrefric.sim.surface import Ring, Strip, SurfaceMap

__all__ = ["SCENARIOS", "SENSOR_COLUMNS", "Ring", "Scenario", "SimConfig", "SimResult", "Strip", "SurfaceMap",
           "load_sim_config", "simulate"]
