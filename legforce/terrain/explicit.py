"""Explicit terrain z = f(x, y) given as an expression (seed 001 section 3, seed-math 2.3).

The surface is the graph ``z = f(x, y)`` of a whitelisted expression (:mod:`legforce.terrain.expr`)
with the air above it. The closest point comes from :func:`~legforce.terrain.graph.graph_query`
(Newton with the exact Hessian of ``f``); the outward normal is ``(-f_x, -f_y, 1) / norm``, which
is seed-math 2.3's ``(A, B, C)`` for the parametrisation ``xi = u, eta = v, zeta = f(u, v)``.

Example
-------
.. code-block:: yaml

    kind: explicit
    z: "a*sin(2*pi*x/L)*cos(2*pi*y/L)"
    params: {a: 0.04, L: 1.2}
    x: [-5, 5]        # optional domain [m]; queries outside raise TerrainInputError
    y: [-5, 5]
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np

from legforce.core import validation
from legforce.core.errors import TerrainInputError
from legforce.terrain.analytic import ExpressionText, Interval, Params, check_in_box, params_field
from legforce.terrain.expr import Expression
from legforce.terrain.graph import graph_query, graph_query_many
from legforce.terrain.spec import TerrainSpecBase
from legforce.terrain.surface import Surface, SurfaceQuery

__all__ = ["ExplicitSurface", "Spec", "build"]


class Spec(TerrainSpecBase):
    """A graph ``z = f(x, y)`` over an optional rectangular domain."""

    kind: Literal["explicit"]
    z: ExpressionText = validation.Field(description="height f(x, y) [m], an expression of x and y")
    params: Params = params_field()
    x: Interval | None = validation.Field(None, description="[min, max] x domain [m]")
    y: Interval | None = validation.Field(None, description="[min, max] y domain [m]")


@dataclass(frozen=True, kw_only=True)
class ExplicitSurface(Surface):
    """Graph ``z = f(x, y)``, air above.

    Attributes
    ----------
    height_expression
        ``f`` as an :class:`~legforce.terrain.expr.Expression` of ``(x, y)`` [m].
    x_range_m, y_range_m
        ``(min, max)`` domain bounds [m], or ``None`` for unbounded.
    """

    height_expression: Expression
    x_range_m: tuple[float, float] | None = None
    y_range_m: tuple[float, float] | None = None

    def _check_domain(self, point_world: np.ndarray, what: str) -> None:
        check_in_box(self.name, point_world, (self.x_range_m, self.y_range_m), what)

    def _graph_derivatives(
        self, x_m: float, y_m: float
    ) -> tuple[float, float, float, float, float, float]:
        """``(f, f_x, f_y, f_xx, f_xy, f_yy)`` at ``(x, y)`` [m]; raises where f is not finite."""
        value, gradient, hessian = self.height_expression.derivatives(x_m, y_m)
        out = (
            float(value),
            float(gradient[0]),
            float(gradient[1]),
            float(hessian[0, 0]),
            float(hessian[0, 1]),
            float(hessian[1, 1]),
        )
        if not np.all(np.isfinite(out)):
            raise TerrainInputError(
                f"terrain {self.name}: {self.height_expression.origin}: z = "
                f"{self.height_expression.text} or its derivatives are not finite (or not real) "
                f"at x = {x_m:.6g}, y = {y_m:.6g} m"
            )
        return out

    def _query(self, point_world: np.ndarray) -> SurfaceQuery:
        self._check_domain(point_world, "the query point")
        result = graph_query(point_world, self._graph_derivatives, self.name)
        self._check_domain(result.point, "the closest point")
        return result

    def _graph_derivatives_many(self, x_m: np.ndarray, y_m: np.ndarray) -> tuple[np.ndarray, ...]:
        """:meth:`_graph_derivatives` on (m,) arrays: six (m,) arrays."""
        value, gradient, hessian = self.height_expression.derivatives(x_m, y_m)
        out = (value, gradient[0], gradient[1], hessian[0, 0], hessian[0, 1], hessian[1, 1])
        finite = np.all(np.isfinite(np.stack(out)), axis=0)
        if not np.all(finite):
            k = int(np.argmin(finite))
            self._graph_derivatives(float(x_m[k]), float(y_m[k]))  # raises, naming the point
        return out

    def _check_domain_many(self, points_world: np.ndarray, what: str) -> None:
        box = (self.x_range_m, self.y_range_m)
        for axis, interval in enumerate(box):
            if interval is None:
                continue
            outside = (points_world[:, axis] < interval[0]) | (points_world[:, axis] > interval[1])
            if np.any(outside):
                self._check_domain(points_world[int(np.argmax(outside))], what)

    def query_many(self, points_world: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`_query` of (m, 3) points by the vectorised graph Newton iteration."""
        points = np.asarray(points_world, dtype=float)
        if not np.all(np.isfinite(points)) or not len(points):
            return super().query_many(points)  # the per-point check names the bad point
        self._check_domain_many(points, "the query point")
        closest, normals, signed = graph_query_many(points, self._graph_derivatives_many, self.name)
        self._check_domain_many(closest, "the closest point")
        return closest, normals, signed

    def _vertical_function(self) -> Callable[[np.ndarray], float]:
        def above(point_world: np.ndarray) -> float:
            return float(point_world[2]) - self.height(point_world[0], point_world[1])

        return above

    def height(self, x: float, y: float) -> float:
        """Exact surface height ``f(x, y)`` [m] at ``x, y`` [m]."""
        self._check_domain(np.array([x, y]), "the point")
        z = self.height_expression.value(float(x), float(y))
        if not np.isfinite(z):
            raise TerrainInputError(
                f"terrain {self.name}: {self.height_expression.origin}: z = "
                f"{self.height_expression.text} is not finite (or not real) at "
                f"x = {x:.6g}, y = {y:.6g} m"
            )
        return float(z)


def build(spec: Spec, source_dir: Path, default_name: str, source: str) -> ExplicitSurface:
    """Build an :class:`ExplicitSurface` from its validated description."""
    expression = Expression(spec.z, ("x", "y"), spec.params, source=source, key_path="z")
    return ExplicitSurface(
        **spec.common(default_name),
        height_expression=expression,
        x_range_m=spec.x,
        y_range_m=spec.y,
    )
