"""Pieces shared by the analytic terrain kinds (explicit, parametric, implicit).

Description types for expressions, parameters and ``[min, max]`` ranges, and the domain check
that turns a query outside a terrain's declared domain into a
:class:`~legforce.core.errors.TerrainInputError`.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Annotated

import numpy as np

from legforce.core import validation
from legforce.core.description import real
from legforce.core.errors import TerrainInputError
from legforce.core.limits import EXPRESSION_PARAM_MAX
from legforce.terrain.spec import Coordinate, Interval

__all__ = ["ExpressionText", "Interval", "Params", "check_in_box", "params_field"]

#: An expression string; a bare YAML number (``zeta: 0``) is accepted too (not a boolean).
ExpressionText = Annotated[
    Annotated[str, validation.Field(strict=True)] | Coordinate,
    validation.Field(union_mode="left_to_right"),
]

#: User parameters of the expressions, name -> value.
Params = dict[str, real(ge=-EXPRESSION_PARAM_MAX, le=EXPRESSION_PARAM_MAX)]


def params_field() -> object:
    """The ``params:`` field of an analytic terrain description."""
    return validation.Field(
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
