"""
Brush tyre model and its inversion (docs/method.md 5-6)
"""
from __future__ import annotations
import numpy
import numpy.typing
import typing
__all__: list[str]
class BrushRegime:
    """
    Members:
    
      invalid_input
    
      full_adhesion
    
      partial_sliding
    
      full_sliding
    
      inconsistent_sign
    
      trail_above_adhesion_limit
    """
    __members__: typing.ClassVar[dict[str, BrushRegime]]
    full_adhesion: typing.ClassVar[BrushRegime]
    full_sliding: typing.ClassVar[BrushRegime]
    inconsistent_sign: typing.ClassVar[BrushRegime]
    invalid_input: typing.ClassVar[BrushRegime]
    partial_sliding: typing.ClassVar[BrushRegime]
    trail_above_adhesion_limit: typing.ClassVar[BrushRegime]
    @typing.overload
    def __eq__(self, other: BrushRegime) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: BrushRegime) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
def adhesion_from_trail_batch(trail_over_a: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
    ...
def forward_batch(mu: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], fz: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], a: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], alpha: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], cornering_stiffness: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]) -> dict:
    """
    Brush forward model over equal-length float64 arrays.
    """
def invert_batch(fy: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], mz: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], fz: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], a: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], fx: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], sigma_fy: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], sigma_mz: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], sigma_fz: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], sigma_a: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], adhesion_min: typing.SupportsFloat | typing.SupportsIndex, adhesion_max: typing.SupportsFloat | typing.SupportsIndex, min_lateral_force: typing.SupportsFloat | typing.SupportsIndex) -> dict:
    """
    Brush inversion over equal-length float64 arrays.
    """
def sensitivity_batch(adhesion_fraction: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]) -> dict:
    ...
def trail_over_length_batch(adhesion_fraction: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
    ...
