"""Parametric terrain patch xi(u, v), eta(u, v), zeta(u, v) (seed 001 section 3, seed-math 2.3).

The surface is the patch ``r(u, v) = (xi, eta, zeta)`` over the rectangle ``u in [u0, u1]``,
``v in [v0, v1]``; the three coordinates are whitelisted expressions
(:mod:`legforce.terrain.expr`). Its normal direction is seed-math 2.3's

* ``A = D(eta, zeta)/D(u, v) = eta_u zeta_v - eta_v zeta_u``
* ``B = D(zeta, xi)/D(u, v) = zeta_u xi_v - zeta_v xi_u``
* ``C = D(xi, eta)/D(u, v) = xi_u eta_v - xi_v eta_u``

i.e. ``(A, B, C) = r_u x r_v``; the outward normal is ``(A, B, C) / sqrt(A^2 + B^2 + C^2)``, or its
opposite with ``flip_normal: true``. Where A = B = C = 0 the surface is singular and no contact
frame exists; a query whose closest point lies there raises
:class:`~legforce.core.errors.TerrainInputError`.

Closest point: the best points of a coarse grid over the rectangle start a projected Newton
method on ``phi(u, v) = |r(u, v) - p|^2 / 2`` with the exact Hessian (second derivatives of the
expressions), falling back to the Gauss-Newton Hessian where the exact one is not positive
definite; the parameters are clamped to the rectangle, so the answer may lie on an edge.

Example
-------
.. code-block:: yaml

    kind: parametric
    xi: "u"
    eta: "v"
    zeta: "k*(u**2 - v**2)"
    params: {k: 0.02}
    u: [-3, 3]
    v: [-3, 3]
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Annotated, Literal

import numpy as np

from legforce.core import validation
from legforce.core.constants import (
    MAX_NEWTON_ITER,
    NORMAL_VANISH_TOL,
    PARAMETER_BOUND_TOL,
    PARAMETRIC_START_GRID,
    PARAMETRIC_STARTS,
    SURFACE_TOL_M,
)
from legforce.core.errors import DescriptionError, TerrainError, TerrainInputError
from legforce.terrain.analytic import ExpressionText, Interval, Params, params_field
from legforce.terrain.expr import Expression
from legforce.terrain.spec import TerrainSpecBase
from legforce.terrain.surface import Surface, SurfaceQuery

__all__ = ["ParametricSurface", "Spec", "build", "normal_direction"]

_COORDINATES = ("xi", "eta", "zeta")


class Spec(TerrainSpecBase):
    """A patch ``(xi, eta, zeta)(u, v)`` over ``u x v``."""

    kind: Literal["parametric"]
    xi: ExpressionText = validation.Field(description="world x [m] as an expression of u and v")
    eta: ExpressionText = validation.Field(description="world y [m] as an expression of u and v")
    zeta: ExpressionText = validation.Field(description="world z [m] as an expression of u and v")
    u: Interval = validation.Field(description="[min, max] of the parameter u")
    v: Interval = validation.Field(description="[min, max] of the parameter v")
    params: Params = params_field()
    flip_normal: Annotated[bool, validation.Field(strict=True)] = validation.Field(
        False, description="the air is on the side of -(A, B, C) instead of +(A, B, C)"
    )


def normal_direction(r_u: np.ndarray, r_v: np.ndarray) -> np.ndarray:
    """Unnormalised normal ``(A, B, C)`` of seed-math 2.3 from the tangents.

    Parameters
    ----------
    r_u, r_v
        (3,) partial derivatives ``(xi_u, eta_u, zeta_u)`` and ``(xi_v, eta_v, zeta_v)`` [m].

    Returns
    -------
    (3,) ``(A, B, C)`` with ``A = eta_u zeta_v - eta_v zeta_u``, ``B = zeta_u xi_v - zeta_v xi_u``,
    ``C = xi_u eta_v - xi_v eta_u`` (equal to ``r_u x r_v``) [m^2].
    """
    xi_u, eta_u, zeta_u = r_u
    xi_v, eta_v, zeta_v = r_v
    return np.array(
        [
            eta_u * zeta_v - eta_v * zeta_u,
            zeta_u * xi_v - zeta_v * xi_u,
            xi_u * eta_v - xi_v * eta_u,
        ]
    )


@dataclass(frozen=True, kw_only=True)
class ParametricSurface(Surface):
    """Patch ``r(u, v) = (xi, eta, zeta)`` [m] over ``u_range x v_range``.

    Attributes
    ----------
    coordinate_expressions
        ``(xi, eta, zeta)`` as :class:`~legforce.terrain.expr.Expression` of ``(u, v)`` [m].
    u_range, v_range
        ``(min, max)`` of the parameters.
    flip_normal
        ``False``: the air is on the side of ``(A, B, C) = r_u x r_v``; ``True``: the other side.
    """

    coordinate_expressions: tuple[Expression, Expression, Expression]
    u_range: tuple[float, float]
    v_range: tuple[float, float]
    flip_normal: bool = False

    # -- evaluation ---------------------------------------------------------------------------
    @property
    def _lower(self) -> np.ndarray:
        return np.array([self.u_range[0], self.v_range[0]])

    @property
    def _upper(self) -> np.ndarray:
        return np.array([self.u_range[1], self.v_range[1]])

    def evaluate(self, u: float, v: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Position and its first and second derivatives at one ``(u, v)``.

        Returns
        -------
        (r, jacobian, hessians)
            ``r`` (3,) [m]; ``jacobian`` (3, 2) with columns ``r_u, r_v``; ``hessians`` (3, 2, 2)
            with ``hessians[k]`` the Hessian of coordinate ``k`` in ``(u, v)``.

        Raises
        ------
        TerrainInputError
            An expression or a derivative is not finite there.
        """
        r, jacobian, hessians = np.empty(3), np.empty((3, 2)), np.empty((3, 2, 2))
        for k, expression in enumerate(self.coordinate_expressions):
            r[k], jacobian[k], hessians[k] = expression.derivatives(u, v)
        finite = np.isfinite(r) & np.all(np.isfinite(jacobian), axis=1)
        if not np.all(finite):
            bad = self.coordinate_expressions[int(np.argmin(finite))]
            raise TerrainInputError(
                f"terrain {self.name}: {bad.origin}: {bad.text} or its tangents are not finite "
                f"(or not real) at u = {u:.6g}, v = {v:.6g}"
            )
        return r, jacobian, hessians

    def positions(self, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        """``(*S, 3)`` positions [m] for parameter arrays of broadcast shape ``S``."""
        return np.stack([np.asarray(e.value(u, v)) for e in self.coordinate_expressions], axis=-1)

    def _abc(self, jacobian: np.ndarray) -> np.ndarray:
        abc = normal_direction(jacobian[:, 0], jacobian[:, 1])
        return -abc if self.flip_normal else abc

    @cached_property
    def _start_grid(self) -> tuple[np.ndarray, np.ndarray]:
        """Coarse grid: ``(m, 2)`` parameters and ``(m, 3)`` positions [m]."""
        u = np.linspace(*self.u_range, PARAMETRIC_START_GRID)
        v = np.linspace(*self.v_range, PARAMETRIC_START_GRID)
        uu, vv = np.meshgrid(u, v, indexing="ij")
        uv = np.column_stack([uu.ravel(), vv.ravel()])
        return uv, self.positions(uv[:, 0], uv[:, 1])

    # -- closest point ------------------------------------------------------------------------
    def _active_bounds(self, uv: np.ndarray, gradient: np.ndarray) -> np.ndarray:
        """(2,) bool: parameters held at a bound because the gradient pushes them outwards."""
        tol = PARAMETER_BOUND_TOL * (self._upper - self._lower)
        at_lower = (uv <= self._lower + tol) & (gradient > 0.0)
        at_upper = (uv >= self._upper - tol) & (gradient < 0.0)
        return at_lower | at_upper

    def _newton_step(self, point_world: np.ndarray, uv: np.ndarray) -> tuple[np.ndarray, bool]:
        """Projected Newton direction in ``(u, v)`` and whether a bound is active."""
        r, jacobian, hessians = self.evaluate(*uv)
        residual = r - point_world
        gradient = jacobian.T @ residual
        gauss_newton = jacobian.T @ jacobian
        exact = gauss_newton + np.einsum("k,kij->ij", residual, hessians)
        active = self._active_bounds(uv, gradient)
        free = ~active
        step = np.zeros(2)
        if not free.any() or not np.any(gradient[free]):
            return step, bool(active.any())
        g_free = gradient[free]
        for hessian in (exact, gauss_newton):
            h_free = hessian[np.ix_(free, free)]
            try:
                np.linalg.cholesky(h_free)
            except np.linalg.LinAlgError:
                continue
            step[free] = -np.linalg.solve(h_free, g_free)
            return step, bool(active.any())
        h_free = gauss_newton[np.ix_(free, free)]
        damping = 1e-12 * max(1.0, float(np.trace(h_free)))
        step[free] = -np.linalg.solve(h_free + damping * np.eye(int(free.sum())), g_free)
        return step, bool(active.any())

    def _phi(self, point_world: np.ndarray, uv: np.ndarray) -> float:
        r = np.array([float(e.value(*uv)) for e in self.coordinate_expressions])
        return 0.5 * float(np.sum((r - point_world) ** 2))

    def _newton(self, point_world: np.ndarray, uv_start: np.ndarray) -> tuple[np.ndarray, bool]:
        """Minimise ``|r(u, v) - p|^2 / 2`` over the rectangle from ``uv_start``.

        Returns
        -------
        (uv, on_edge)
            (2,) parameters of the closest point and whether a bound is active there.
        """
        uv = np.clip(np.asarray(uv_start, dtype=float), self._lower, self._upper)
        on_edge = False
        for _ in range(MAX_NEWTON_ITER):
            step, on_edge = self._newton_step(point_world, uv)
            if not step.any():
                return uv, on_edge
            phi0, t = self._phi(point_world, uv), 1.0
            while True:
                trial = np.clip(uv + t * step, self._lower, self._upper)
                if self._phi(point_world, trial) <= phi0 or t < 1e-10:
                    break
                t *= 0.5
            jacobian = self.evaluate(*uv)[1]
            moved_m = float(np.linalg.norm(jacobian @ (trial - uv)))
            if t < 1e-10 or np.array_equal(trial, uv):
                return uv, on_edge
            uv = trial
            if moved_m < SURFACE_TOL_M:
                return uv, self._newton_step(point_world, uv)[1]
        raise TerrainError(
            f"terrain {self.name}: closest point did not converge near {point_world!r}"
        )

    def closest_parameters(self, point_world: np.ndarray) -> tuple[np.ndarray, bool]:
        """(2,) parameters ``(u, v)`` of the closest point and whether it lies on an edge.

        Starts :data:`~legforce.core.constants.PARAMETRIC_STARTS` Newton runs from the nearest
        points
        of a coarse grid and keeps the nearest result.
        """
        grid_uv, grid_r = self._start_grid
        squared = np.sum((grid_r - point_world) ** 2, axis=1)
        best: tuple[float, np.ndarray, bool] | None = None
        for index in np.argsort(squared)[:PARAMETRIC_STARTS]:
            uv, on_edge = self._newton(point_world, grid_uv[index])
            phi = self._phi(point_world, uv)
            if best is None or phi < best[0]:
                best = (phi, uv, on_edge)
        assert best is not None
        return best[1], best[2]

    def _query(self, point_world: np.ndarray) -> SurfaceQuery:
        uv, on_edge = self.closest_parameters(point_world)
        closest, jacobian, _ = self.evaluate(*uv)
        abc = self._abc(jacobian)
        length = float(np.linalg.norm(abc))
        if length < NORMAL_VANISH_TOL:
            raise TerrainInputError(
                f"terrain {self.name}: at the closest point (u, v) = ({uv[0]:.6g}, {uv[1]:.6g}), "
                f"{np.array2string(closest, precision=6)} m, of the point "
                f"{np.array2string(point_world, precision=6)} m the normal vanishes "
                "(A = B = C = 0): the surface is singular there"
            )
        normal = abc / length
        offset = point_world - closest
        along_normal = float(normal.dot(offset))
        if on_edge:
            signed = math.copysign(float(np.linalg.norm(offset)), along_normal)
        else:
            signed = along_normal
        return SurfaceQuery(closest, normal, signed)

    # -- vertical -----------------------------------------------------------------------------
    def _vertical_candidates(self, x: float, y: float) -> list[np.ndarray]:
        """Patch points with ``(xi, eta) = (x, y)``: Newton on the 2x2 system from the grid
        points nearest in plan view (the patch may fold, so several may exist)."""
        grid_uv, grid_r = self._start_grid
        squared = (grid_r[:, 0] - x) ** 2 + (grid_r[:, 1] - y) ** 2
        found: list[np.ndarray] = []
        for index in np.argsort(squared)[: 2 * PARAMETRIC_STARTS]:
            uv = grid_uv[index].copy()
            for _ in range(MAX_NEWTON_ITER):
                r, jacobian, _ = self.evaluate(*uv)
                residual = r[:2] - (x, y)
                if np.max(np.abs(residual)) < SURFACE_TOL_M:
                    found.append(r)
                    break
                plan = jacobian[:2]
                if abs(np.linalg.det(plan)) < NORMAL_VANISH_TOL:
                    break
                uv = np.clip(uv - np.linalg.solve(plan, residual), self._lower, self._upper)
        return found

    def project_vertical(
        self, point_world: Sequence[float] | np.ndarray, max_travel_m: float = 50.0
    ) -> np.ndarray:
        """First patch point below ``point_world`` on its vertical line (above it, if the point
        is under the patch), by Newton on ``(xi, eta)(u, v) = (x, y)``; the generic search of
        :class:`Surface` where that fails (vertical parts of the patch)."""
        p = np.asarray(point_world, dtype=float)
        candidates = self._vertical_candidates(float(p[0]), float(p[1]))
        below = [c for c in candidates if c[2] <= p[2] and p[2] - c[2] <= max_travel_m]
        above = [c for c in candidates if c[2] > p[2] and c[2] - p[2] <= max_travel_m]
        if below and self.signed_distance(p) >= 0.0:
            return np.array([p[0], p[1], max(c[2] for c in below)])
        if above and self.signed_distance(p) < 0.0:
            return np.array([p[0], p[1], min(c[2] for c in above)])
        return super().project_vertical(p, max_travel_m)

    def height(self, x: float, y: float) -> float:
        """Height [m] where the vertical line through ``(x, y)`` [m] first meets the patch from
        above (1 m above the highest point of the coarse grid)."""
        z_grid = self._start_grid[1][:, 2]
        top = float(z_grid.max()) + 1.0
        travel = top - float(z_grid.min()) + 1.0
        return float(self.project_vertical(np.array([x, y, top]), max_travel_m=travel)[2])


def build(spec: Spec, source_dir: Path, default_name: str, source: str) -> ParametricSurface:
    """Build a :class:`ParametricSurface` from its validated description.

    Raises
    ------
    DescriptionError
        An expression is invalid or not finite somewhere on the coarse grid of the rectangle.
    """
    expressions = tuple(
        Expression(getattr(spec, key), ("u", "v"), spec.params, source=source, key_path=key)
        for key in _COORDINATES
    )
    surface = ParametricSurface(
        **spec.common(default_name),
        coordinate_expressions=expressions,  # type: ignore[arg-type]
        u_range=spec.u,
        v_range=spec.v,
        flip_normal=spec.flip_normal,
    )
    grid_uv, grid_r = surface._start_grid
    for k, key in enumerate(_COORDINATES):
        bad = ~np.isfinite(grid_r[:, k])
        if bad.any():
            u, v = grid_uv[np.argmax(bad)]
            raise DescriptionError(
                source, key, f"the expression is not finite at u = {u:.6g}, v = {v:.6g}"
            )
    return surface
