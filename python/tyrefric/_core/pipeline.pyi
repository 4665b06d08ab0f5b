"""
CAN frames -> supervision -> estimator, as in tyrefric-ecu
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import typing
import tyrefric._core.estimator
__all__: list[str]
class PipelineConfig(tyrefric._core.estimator.EstimatorConfig):
    """
    A validated configuration with its [can] section (what tyrefric.load_config returns).
    """
    def __copy__(self) -> PipelineConfig:
        ...
    def __deepcopy__(self, memo: dict) -> PipelineConfig:
        ...
    def __getstate__(self) -> tuple[str, str, str]:
        ...
    def __setstate__(self, arg0: tuple) -> None:
        ...
    def can_signals(self) -> dict:
        """
        The [can.signals] mapping as validated: input -> bus, message, signal, ...
        """
    @property
    def dbc_directory(self) -> str:
        ...
    @property
    def has_can(self) -> bool:
        """
        True if the file has a [can] section (needed by tyrefric.replay).
        """
class FrameStream:
    """
    The pipeline fed frame by frame (streaming replay).
    """
    def __init__(self, config: PipelineConfig) -> None:
        ...
    def finish(self) -> list:
        """
        Run the ticks up to the last time stamp; returns their rows.
        """
    def push(self, t_ns: typing.SupportsInt | typing.SupportsIndex, bus: typing.SupportsInt | typing.SupportsIndex, id: typing.SupportsInt | typing.SupportsIndex, extended: bool, kind: typing.SupportsInt | typing.SupportsIndex, fd: bool, data: bytes) -> list:
        """
        Feed one frame (bus = configured bus index, -1 = none); returns the estimate rows it completed.
        """
    def stats(self) -> dict:
        ...
def can_buses(config: PipelineConfig) -> list:
    """
    [(bus name, interface)] of [can.buses], in bus-index order.
    """
def load_config(path: str, dbc_directory: str = '') -> PipelineConfig:
    """
    Read and validate a configuration file, [can] included (DBC names resolve in dbc_directory).
    """
def load_config_string(text: str, source_name: str = '<string>', dbc_directory: str = '') -> PipelineConfig:
    """
    Validate a configuration given as TOML text, [can] included.
    """
def replay_logs(config: PipelineConfig, paths: collections.abc.Sequence[str], buses: collections.abc.Sequence[str]) -> dict:
    """
    candump logs through the C++ pipeline; buses[i] = configured bus of paths[i] or "" (by interface name).
    """
def run_frames(config: PipelineConfig, t_ns: typing.Annotated[numpy.typing.ArrayLike, numpy.int64], bus: typing.Annotated[numpy.typing.ArrayLike, numpy.uint8], bus_names: collections.abc.Sequence[str], ids: typing.Annotated[numpy.typing.ArrayLike, numpy.uint32], extended: typing.Annotated[numpy.typing.ArrayLike, numpy.uint8], kind: typing.Annotated[numpy.typing.ArrayLike, numpy.uint8], fd: typing.Annotated[numpy.typing.ArrayLike, numpy.uint8], data: typing.Annotated[numpy.typing.ArrayLike, numpy.uint8], lengths: typing.Annotated[numpy.typing.ArrayLike, numpy.uint8]) -> dict:
    """
    Frame arrays (e.g. from python-can messages) through the C++ pipeline.
    """
OUTPUT_COLUMNS: list
