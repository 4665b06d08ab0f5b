"""
Steering axis, tie rod and moments about the axis (docs/method.md 3)
"""
from __future__ import annotations
import numpy
import numpy.typing
import typing
import tyrefric._core.estimator
__all__: list[str]
def contact_point(config: tyrefric._core.estimator.EstimatorConfig, side: str, arm_angle: typing.SupportsFloat | typing.SupportsIndex, wheel_steer_angle: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
    ...
def corner_moments_batch(config: tyrefric._core.estimator.EstimatorConfig, side: str, tie_rod_force: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], fy: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], fz: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], wheel_steer_angle: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], arm_angle: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]) -> dict:
    ...
def moment_about_axis(config: tyrefric._core.estimator.EstimatorConfig, side: str, arm_angle: typing.SupportsFloat | typing.SupportsIndex, point: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"], force: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> float:
    ...
def steering_axis(config: tyrefric._core.estimator.EstimatorConfig, side: str, arm_angle: typing.SupportsFloat | typing.SupportsIndex) -> dict:
    ...
def tie_rod_force_batch(config: tyrefric._core.estimator.EstimatorConfig, side: str, fy: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], mz: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], fz: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], wheel_steer_angle: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], arm_angle: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
    ...
def tie_rod_pose(config: tyrefric._core.estimator.EstimatorConfig, side: str, arm_angle: typing.SupportsFloat | typing.SupportsIndex, wheel_steer_angle: typing.SupportsFloat | typing.SupportsIndex) -> dict:
    ...
