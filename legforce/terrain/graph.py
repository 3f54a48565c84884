"""Closest point on a graph surface z = f(x, y) (explicit terrains and height maps).

The closest point of ``p`` minimises ``phi(x, y) = |(x, y, f(x, y)) - p|^2 / 2``; it is found by
Newton's method on ``grad phi = 0`` with the exact Hessian (second derivatives of ``f``), falling
back to the Gauss-Newton Hessian (always positive definite) where the exact one is not, with a
backtracking line search. The outward normal of the graph is ``(-f_x, -f_y, 1) / norm``.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from legforce.constants import MAX_NEWTON_ITER, SURFACE_TOL_M
from legforce.errors import TerrainError
from legforce.terrain.surface import SurfaceQuery

__all__ = ["GraphDerivatives", "graph_normal", "graph_query"]

#: evaluate(x, y) -> (f, f_x, f_y, f_xx, f_xy, f_yy), all floats
GraphDerivatives = Callable[[float, float], tuple[float, float, float, float, float, float]]


def graph_normal(fx: float, fy: float) -> np.ndarray:
    """Outward (upward) unit normal of z = f(x, y) from its slopes."""
    n = np.array([-fx, -fy, 1.0])
    return n / np.linalg.norm(n)


def graph_query(point_world: np.ndarray, evaluate: GraphDerivatives, name: str) -> SurfaceQuery:
    """Closest point, outward normal and signed distance of ``point_world`` to z = f(x, y).

    Parameters
    ----------
    point_world
        (3,) query point [m].
    evaluate
        Returns f and its first and second derivatives at (x, y); may raise
        :class:`~legforce.errors.TerrainInputError` outside its domain.
    name
        Terrain name for error messages.
    """
    px, py, pz = point_world
    x, y = float(px), float(py)

    def phi(x: float, y: float) -> float:
        f = evaluate(x, y)[0]
        return 0.5 * ((x - px) ** 2 + (y - py) ** 2 + (f - pz) ** 2)

    for _ in range(MAX_NEWTON_ITER):
        f, fx, fy, fxx, fxy, fyy = evaluate(x, y)
        r = f - pz
        grad = np.array([x - px + r * fx, y - py + r * fy])
        gauss_newton = np.array([[1.0 + fx * fx, fx * fy], [fx * fy, 1.0 + fy * fy]])
        hessian = gauss_newton + r * np.array([[fxx, fxy], [fxy, fyy]])
        if np.linalg.det(hessian) <= 0.0 or hessian[0, 0] <= 0.0:
            hessian = gauss_newton
        step = -np.linalg.solve(hessian, grad)
        t, phi0 = 1.0, phi(x, y)
        while t > 1e-8 and phi(x + t * step[0], y + t * step[1]) > phi0 + 1e-4 * t * grad.dot(step):
            t *= 0.5
        x, y = x + t * step[0], y + t * step[1]
        if t * np.linalg.norm(step) < SURFACE_TOL_M:
            break
    else:
        raise TerrainError(f"terrain {name}: closest point did not converge near {point_world!r}")
    f, fx, fy = evaluate(x, y)[:3]
    closest = np.array([x, y, f])
    normal = graph_normal(fx, fy)
    return SurfaceQuery(closest, normal, float(normal.dot(point_world - closest)))
