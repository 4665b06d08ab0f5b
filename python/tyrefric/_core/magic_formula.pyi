"""
Magic Formula tyre, pure lateral slip (Pacejka ch. 4)
"""
from __future__ import annotations
import numpy
import numpy.typing
import typing
__all__: list[str]
class MagicFormulaTyre:
    @staticmethod
    def from_tir_file(path: str) -> MagicFormulaTyre:
        ...
    @staticmethod
    def from_tir_text(text: str, source: str) -> MagicFormulaTyre:
        ...
    def coefficients(self) -> dict:
        ...
    def evaluate_batch(self, alpha: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], fz: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], friction_scaling: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]) -> dict:
        """
        Pure lateral Fy, Mz, trails and truth mu over equal-length float64 arrays (docs/method.md 0 signs).
        """
    def friction_coefficient(self, fz: typing.SupportsFloat | typing.SupportsIndex, friction_scaling: typing.SupportsFloat | typing.SupportsIndex = 1.0) -> float:
        ...
    def mounted_on(self, side: str) -> MagicFormulaTyre:
        """
        The tyre mounted on `side` ('left'/'right'): itself or its mirror image (TYRESIDE).
        """
