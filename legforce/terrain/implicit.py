"""Implicit terrain F(x, y, z) = 0 (seed 001 section 3, seed-math 2.3).

The surface is the zero set of a whitelisted expression ``F`` (:mod:`legforce.terrain.expr`);
the air is where ``F > 0`` (``air: positive``, the default) or ``F < 0`` (``air: negative``).
With ``G = +F`` or ``-F`` accordingly (``G > 0`` in the air), the outward normal is
``grad G / |grad G|``; where ``grad F`` vanishes on the surface no contact frame exists and the
query raises :class:`~legforce.core.errors.TerrainInputError`.

Closest point of ``p``, in three stages:

1. Newton projection of ``p`` onto ``G = 0`` along the gradient,
   ``c <- c - G(c) grad G(c) / |grad G(c)|^2``;
2. tangent-plane iteration: project ``p`` onto the tangent plane at ``c`` and back onto the
   surface, until the tangential part of ``p - c`` is below
   :data:`~legforce.core.constants.IMPLICIT_HANDOVER_TOL_M`;
3. Newton on the Lagrange conditions ``c - p + lambda grad G(c) = 0``, ``G(c) = 0`` with the
   exact Hessian of ``G``: ``[[I + lambda H, grad G], [grad G^T, 0]] [dc, dlambda] = -residual``.

The signed distance is ``|p - c|`` with the sign of ``G(p)``.

An optional box ``x, y, z: [min, max]`` bounds the terrain: a query point or a closest point
outside it raises :class:`~legforce.core.errors.TerrainInputError` (the box keeps out other sheets
of
``F = 0``, such as the ceiling of a spherical bowl).

Example
-------
.. code-block:: yaml

    kind: implicit
    F: "(R**2 - x**2 - y**2 - (z - R)**2) / (2*R)"   # inside of a sphere touching z = 0
    air: positive
    params: {R: 4}
    z: [-1, 3]
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np

from legforce.core import validation
from legforce.core.constants import (
    IMPLICIT_HANDOVER_TOL_M,
    MAX_NEWTON_ITER,
    NORMAL_VANISH_TOL,
    SURFACE_TOL_M,
)
from legforce.core.errors import TerrainError, TerrainInputError
from legforce.terrain.analytic import (
    ExpressionText,
    Interval,
    Params,
    check_in_box,
    params_field,
)
from legforce.terrain.expr import Expression
from legforce.terrain.spec import TerrainSpecBase
from legforce.terrain.surface import Surface, SurfaceQuery

__all__ = ["ImplicitSurface", "Spec", "build"]

#: Lagrange-Newton iterations after the tangent-plane stage (quadratic convergence).
_LAGRANGE_ITER = 20


class Spec(TerrainSpecBase):
    """The zero set of ``F(x, y, z)`` with the air on the side given by ``air``."""

    kind: Literal["implicit"]
    F: ExpressionText = validation.Field(description="F(x, y, z), zero on the surface")
    air: Literal["positive", "negative"] = validation.Field(
        "positive", description="sign of F on the air side"
    )
    params: Params = params_field()
    x: Interval | None = validation.Field(
        None, description="[min, max] x bounds of the terrain [m]"
    )
    y: Interval | None = validation.Field(
        None, description="[min, max] y bounds of the terrain [m]"
    )
    z: Interval | None = validation.Field(
        None, description="[min, max] z bounds of the terrain [m]"
    )


@dataclass(frozen=True, kw_only=True)
class ImplicitSurface(Surface):
    """Zero set of ``F(x, y, z)``, air where ``air_sign * F > 0``.

    Attributes
    ----------
    function_expression
        ``F`` as an :class:`~legforce.terrain.expr.Expression` of ``(x, y, z)``.
    air_sign
        ``+1`` if the air is where ``F > 0``, ``-1`` if it is where ``F < 0``.
    box_m
        ``(x, y, z)`` bounds ``(min, max)`` [m] of the terrain, each possibly ``None``.
    """

    function_expression: Expression
    air_sign: int = 1
    box_m: tuple[tuple[float, float] | None, ...] = (None, None, None)

    # -- evaluation ---------------------------------------------------------------------------
    def air_function(self, point_world: np.ndarray) -> float:
        """``G(p) = air_sign * F(p)``: positive in the air, zero on the surface."""
        return self.air_sign * float(self.function_expression.value(*point_world))

    def _derivatives(self, point_world: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
        """``G``, ``grad G`` (3,) and Hessian (3, 3) at ``point_world`` [m]."""
        value, gradient, hessian = self.function_expression.derivatives(*point_world)
        g = self.air_sign * float(value)
        if not (math.isfinite(g) and np.all(np.isfinite(gradient))):
            raise TerrainInputError(
                f"terrain {self.name}: {self.function_expression.origin}: F = "
                f"{self.function_expression.text} or its gradient is not finite (or not real) "
                f"at {np.array2string(point_world, precision=6)} m"
            )
        return g, self.air_sign * gradient, self.air_sign * hessian

    def _unit_gradient(self, point_world: np.ndarray, what: str) -> np.ndarray:
        gradient = self._derivatives(point_world)[1]
        length = float(np.linalg.norm(gradient))
        if length < NORMAL_VANISH_TOL:
            raise TerrainInputError(
                f"terrain {self.name}: grad F vanishes at {what} "
                f"{np.array2string(point_world, precision=6)} m: the surface is singular there"
            )
        return gradient / length

    # -- closest point ------------------------------------------------------------------------
    def _project(self, start_world: np.ndarray) -> np.ndarray:
        """Stage 1: Newton projection of ``start_world`` onto ``G = 0`` (with step halving)."""
        c = start_world.copy()
        for _ in range(MAX_NEWTON_ITER):
            g, gradient, _ = self._derivatives(c)
            squared = float(gradient.dot(gradient))
            if squared < NORMAL_VANISH_TOL**2:
                raise TerrainInputError(
                    f"terrain {self.name}: grad F vanishes at "
                    f"{np.array2string(c, precision=6)} m while projecting onto the surface"
                )
            step = -g / squared * gradient
            t = 1.0
            while t > 1e-10 and abs(self.air_function(c + t * step)) > abs(g):
                t *= 0.5
            c = c + t * step
            if t * float(np.linalg.norm(step)) < SURFACE_TOL_M:
                return c
        raise TerrainError(
            f"terrain {self.name}: projection onto F = 0 did not converge from {start_world!r}"
        )

    def _tangent_iteration(self, point_world: np.ndarray, c: np.ndarray) -> np.ndarray:
        """Stage 2: alternate tangent-plane projection of ``p`` and projection onto the surface."""
        for _ in range(MAX_NEWTON_ITER):
            n = self._unit_gradient(c, "the surface point")
            offset = point_world - c
            tangential = offset - n.dot(offset) * n
            if float(np.linalg.norm(tangential)) < IMPLICIT_HANDOVER_TOL_M:
                return c
            candidate = self._project(c + tangential)
            if np.linalg.norm(point_world - candidate) > np.linalg.norm(offset):
                return c
            c = candidate
        return c

    def _lagrange_newton(self, point_world: np.ndarray, c: np.ndarray) -> np.ndarray | None:
        """Stage 3: Newton on ``c - p + lambda grad G = 0, G = 0``; ``None`` if it fails."""
        gradient = self._derivatives(c)[1]
        lam = float(gradient.dot(point_world - c) / gradient.dot(gradient))
        for _ in range(_LAGRANGE_ITER):
            g, gradient, hessian = self._derivatives(c)
            residual = np.concatenate([c - point_world + lam * gradient, [g]])
            kkt = np.zeros((4, 4))
            kkt[:3, :3] = np.eye(3) + lam * hessian
            kkt[:3, 3] = gradient
            kkt[3, :3] = gradient
            try:
                delta = np.linalg.solve(kkt, -residual)
            except np.linalg.LinAlgError:
                return None
            c, lam = c + delta[:3], lam + float(delta[3])
            if float(np.linalg.norm(delta[:3])) < SURFACE_TOL_M:
                return c
        return None

    def _closest(self, point_world: np.ndarray) -> np.ndarray:
        if self.air_function(point_world) == 0.0:
            return point_world.copy()
        c = self._tangent_iteration(point_world, self._project(point_world))
        refined = self._lagrange_newton(point_world, c)
        if refined is None:
            return c
        # Newton on the Lagrange system may land on another stationary point: keep it only if
        # it is on the surface and no farther than the tangent-plane result.
        on_surface = abs(self.air_function(refined)) <= abs(self.air_function(c)) + SURFACE_TOL_M
        nearer = np.linalg.norm(point_world - refined) <= np.linalg.norm(point_world - c) + 1e-12
        return refined if (on_surface and nearer) else c

    def _query(self, point_world: np.ndarray) -> SurfaceQuery:
        check_in_box(self.name, point_world, self.box_m, "the query point")
        closest = self._closest(point_world)
        check_in_box(self.name, closest, self.box_m, "the closest point")
        normal = self._unit_gradient(closest, "the closest point")
        side = self.air_function(point_world)
        distance = float(np.linalg.norm(point_world - closest))
        signed = math.copysign(distance, side) if side != 0.0 else 0.0
        return SurfaceQuery(closest, normal, signed)

    # -- vertical -----------------------------------------------------------------------------
    def _vertical_function(self) -> Callable[[np.ndarray], float]:
        def air_side(point_world: np.ndarray) -> float:
            check_in_box(self.name, point_world, self.box_m[:2], "the vertical line through")
            return self.air_function(point_world)

        return air_side

    def height(self, x: float, y: float) -> float:
        """Height [m] where the vertical line through ``(x, y)`` [m] first meets the surface.

        The search starts at the top of the box if ``z`` bounds are given (marching down), else
        at ``z = 0`` (marching down from the air or up from the solid, up to 1 km).
        """
        z_bounds = self.box_m[2]
        if z_bounds is not None:
            start, travel = z_bounds[1], z_bounds[1] - z_bounds[0]
        else:
            start, travel = 0.0, 1e3
        return float(self.project_vertical(np.array([x, y, start]), max_travel_m=travel)[2])


def build(spec: Spec, source_dir: Path, default_name: str, source: str) -> ImplicitSurface:
    """Build an :class:`ImplicitSurface` from its validated description."""
    expression = Expression(spec.F, ("x", "y", "z"), spec.params, source=source, key_path="F")
    return ImplicitSurface(
        **spec.common(default_name),
        function_expression=expression,
        air_sign=1 if spec.air == "positive" else -1,
        box_m=(spec.x, spec.y, spec.z),
    )
