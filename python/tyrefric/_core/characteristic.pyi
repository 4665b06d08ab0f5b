"""
Tyre characteristic t_app(u): brush or calibrated table
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import typing
__all__: list[str]
class CharacteristicCurve:
    def __init__(self, load: typing.SupportsFloat | typing.SupportsIndex, mu: typing.SupportsFloat | typing.SupportsIndex, fy_sign: typing.SupportsInt | typing.SupportsIndex, utilisation: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], apparent_trail: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex]) -> None:
        ...
    @property
    def apparent_trail(self) -> list[float]:
        ...
    @property
    def fy_sign(self) -> int:
        ...
    @property
    def load(self) -> float:
        ...
    @property
    def mu(self) -> float:
        ...
    @property
    def utilisation(self) -> list[float]:
        ...
class TyreCharacteristic:
    @staticmethod
    def brush() -> TyreCharacteristic:
        ...
    @staticmethod
    def table(curves: collections.abc.Sequence[CharacteristicCurve], name: str, min_slope: typing.SupportsFloat | typing.SupportsIndex = 0.0001, required_load_min: typing.SupportsFloat | typing.SupportsIndex = 0.0, required_load_max: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> TyreCharacteristic:
        ...
    def apparent_trail_batch(self, utilisation: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], fz: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], mu: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], fy_sign: typing.SupportsInt | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    def invert_batch(self, fy: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], mz: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], fz: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], a: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], fx: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], sigma_fy: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], sigma_mz: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], sigma_fz: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], sigma_a: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], adhesion_min: typing.SupportsFloat | typing.SupportsIndex, adhesion_max: typing.SupportsFloat | typing.SupportsIndex, min_lateral_force: typing.SupportsFloat | typing.SupportsIndex) -> dict:
        ...
    def max_mu_points(self) -> int:
        ...
    def observable_utilisation(self, fz: typing.SupportsFloat | typing.SupportsIndex, mu: typing.SupportsFloat | typing.SupportsIndex, fy_sign: typing.SupportsInt | typing.SupportsIndex) -> tuple[float, float]:
        ...
    @property
    def kind(self) -> str:
        ...
