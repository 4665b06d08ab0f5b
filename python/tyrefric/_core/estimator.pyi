"""
Configuration and the friction estimator (docs/method.md 2-6)
"""
from __future__ import annotations
import numpy
import numpy.typing
import typing
__all__: list[str]
class ConfigError(ValueError):
    pass
class EstimatorConfig:
    """
    A validated estimator configuration (SI inside).
    """
    def __copy__(self) -> EstimatorConfig:
        ...
    def __deepcopy__(self, memo: dict) -> EstimatorConfig:
        ...
    def __getstate__(self) -> tuple[str, str]:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: tuple) -> None:
        ...
    def to_dict(self) -> dict:
        """
        The configuration as nested dicts of SI values.
        """
    @property
    def has_can(self) -> bool:
        """
        True if the file has a [can] section (needed by tyrefric.replay).
        """
    @property
    def source(self) -> str:
        ...
class FrictionEstimator:
    def __init__(self, config: EstimatorConfig) -> None:
        ...
    def copy(self) -> FrictionEstimator:
        """
        An independent estimator with a copy of this one's state.
        """
    def reset(self) -> None:
        ...
    def run(self, columns: dict, outputs: typing.Any = None) -> tuple:
        """
        Step through equal-length columns (dict of 1-D arrays). Returns (real column names, float64 block, flag column names, uint32 block); each block is (columns, rows), one contiguous row per output column, in OUTPUT_COLUMNS order. outputs: names of the columns to fill (default all). Calls from several threads on one estimator run one after the other.
        """
    def step(self, sample: dict) -> dict:
        ...
    @property
    def config(self) -> EstimatorConfig:
        ...
    @property
    def fault_flags(self) -> int:
        """
        The flags that make the estimate unknown with this configuration.
        """
def flag_names(mask: typing.SupportsInt | typing.SupportsIndex) -> list[str]:
    ...
def installed_default_config_path() -> str:
    ...
def load_config(path: str) -> EstimatorConfig:
    """
    Read and validate a configuration file (the estimator's sections; [can] is the pipeline's).
    """
def load_config_string(text: str, source_name: str = '<string>') -> EstimatorConfig:
    """
    Validate a configuration given as TOML text (the estimator's sections).
    """
def wheel_inversion_batch(config: EstimatorConfig, fy: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], mz: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], fz: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], half_length: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]) -> dict:
    ...
BLOCKING_FLAGS: int
FAULT_FLAGS: int
FLAGS: dict
FLAG_TABLE: list
INPUTS: list
OUTPUTS: list
OUTPUT_COLUMNS: list
SIGNALS: list
