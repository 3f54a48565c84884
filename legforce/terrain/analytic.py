"""Pieces shared by the analytic terrain kinds (explicit, parametric, implicit).

Description types for expressions, parameters and ``[min, max]`` ranges, and the domain check
that turns a query outside a terrain's declared domain into a
:class:`~legforce.errors.TerrainInputError`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Annotated

import numpy as np
import pydantic

from legforce.errors import TerrainInputError

__all__ = ["ExpressionText", "Interval", "Params", "check_in_box", "params_field"]


def _check_interval(value: tuple[float, float]) -> tuple[float, float]:
    low, high = value
    if not (math.isfinite(low) and math.isfinite(high)):
        raise ValueError(f"the bounds must be finite, got [{low}, {high}]")
    if not low < high:
        raise ValueError(f"expected [min, max] with min < max, got [{low}, {high}]")
    return value


#: ``[min, max]`` with finite bounds and ``min < max``.
Interval = Annotated[tuple[float, float], pydantic.AfterValidator(_check_interval)]

#: An expression string; a bare YAML number (``zeta: 0``) is accepted too.
ExpressionText = Annotated[str | float, pydantic.Field(union_mode="left_to_right")]

#: User parameters of the expressions, name -> value.
Params = dict[str, Annotated[float, pydantic.Field(allow_inf_nan=False)]]


def params_field() -> object:
    """The ``params:`` field of an analytic terrain description."""
    return pydantic.Field(
        default_factory=dict, description="named numbers usable in the expressions"
    )


def check_in_box(
    name: str,
    point_world: np.ndarray,
    bounds: Sequence[tuple[float, float] | None],
    what: str,
) -> None:
    """Raise if ``point_world`` lies outside the axis-aligned box ``bounds``.

    Parameters
    ----------
    name
        Terrain name, for the message.
    point_world
        (k,) coordinates [m], x, y (, z).
    bounds
        ``(min, max)`` or ``None`` (unbounded) for the first ``len(bounds)`` coordinates.
    what
        What the point is ("the query point", "the closest point"), for the message.

    Raises
    ------
    TerrainInputError
        A coordinate lies outside its bounds.
    """
    for axis, (interval, value) in enumerate(zip(bounds, point_world, strict=False)):
        if interval is not None and not (interval[0] <= value <= interval[1]):
            label = "xyz"[axis]
            raise TerrainInputError(
                f"terrain {name}: {what} {np.array2string(np.asarray(point_world), precision=6)}"
                f" lies outside the domain ({label} = {value:.6g} m is not in "
                f"[{interval[0]:g}, {interval[1]:g}] m)"
            )
