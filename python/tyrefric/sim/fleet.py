"""A simulated fleet for the friction map (docs/fleet.md): several cars, several runs each
over the same circular road with one low-mu patch (``scenarios.FleetTrack``), each log with
the GNSS position on its vehicle bus, written as a batch input tree
``<dir>/car=<car>/<date>/run<k>.log``."""

from __future__ import annotations

import dataclasses
import pathlib
from typing import List, Optional, Union

from tyrefric.sim.config import SimConfig, load_sim_config
from tyrefric.sim.run import simulate
from tyrefric.sim.scenarios import FleetTrack, fleet_drives

#: The trimming run of fleet drives [s]: shorter than the thesis drives' (they start on their circle anyway).
FLEET_PREROLL_S = 1.0


def simulate_fleet(directory: Union[str, pathlib.Path], track: Optional[FleetTrack] = None, cars: int = 3,
                   runs_per_car: int = 2, duration_s: float = 4.0, seed: int = 100,
                   config: Optional[SimConfig] = None, date: str = "2026-12-01") -> List[pathlib.Path]:
    """Simulate the fleet; the candump logs' paths (truth.csv beside each log)."""
    track = track if track is not None else FleetTrack()
    config = dataclasses.replace(config or load_sim_config(), preroll_s=FLEET_PREROLL_S)
    paths = []
    for car, run, scenario, gnss in fleet_drives(track, cars, runs_per_car, duration_s, config.preroll_s, seed):
        folder = pathlib.Path(directory) / f"car={car}" / date
        folder.mkdir(parents=True, exist_ok=True)
        result = simulate(scenario, config, gnss=gnss)
        paths.append(result.write_candump(folder / f"run{run}.log"))
        result.truth.to_csv(folder / f"run{run}.truth.csv", index=False, float_format="%.9g")
    return paths
