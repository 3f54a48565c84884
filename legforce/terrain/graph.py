"""Closest point on a graph surface z = f(x, y) (explicit terrains and height maps).

The closest point of ``p`` minimises ``phi(x, y) = |(x, y, f(x, y)) - p|^2 / 2``; it is found by
Newton's method on ``grad phi = 0`` with the exact Hessian (second derivatives of ``f``), falling
back to the Gauss-Newton Hessian (always positive definite) where the exact one is not, with a
backtracking line search. The outward normal of the graph is ``(-f_x, -f_y, 1) / norm``.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from legforce.core.constants import MAX_NEWTON_ITER, SURFACE_TOL_M
from legforce.core.errors import TerrainError
from legforce.terrain.surface import SurfaceQuery

__all__ = [
    "GraphDerivatives",
    "GraphDerivativesMany",
    "graph_normal",
    "graph_query",
    "graph_query_many",
]

#: evaluate(x, y) -> (f, f_x, f_y, f_xx, f_xy, f_yy), all floats
GraphDerivatives = Callable[[float, float], tuple[float, float, float, float, float, float]]
#: the same on (m,) arrays of x and y, six (m,) arrays
GraphDerivativesMany = Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, ...]]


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
        :class:`~legforce.core.errors.TerrainInputError` outside its domain.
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


def graph_query_many(
    points_world: np.ndarray, evaluate: GraphDerivativesMany, name: str
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`graph_query` of (m, 3) points at once: the same Newton iteration with the same
    line search, run on the points that have not converged yet.

    Returns
    -------
    closest, normals, signed_distances
        (m, 3), (m, 3) and (m,).
    """
    px, py, pz = (np.array(c, dtype=float) for c in np.asarray(points_world, dtype=float).T)
    x, y = px.copy(), py.copy()

    def phi(x: np.ndarray, y: np.ndarray, at: np.ndarray) -> np.ndarray:
        f = evaluate(x, y)[0]
        return 0.5 * ((x - px[at]) ** 2 + (y - py[at]) ** 2 + (f - pz[at]) ** 2)

    active = np.arange(len(px))
    for _ in range(MAX_NEWTON_ITER):
        if not len(active):
            break
        xa, ya = x[active], y[active]
        f, fx, fy, fxx, fxy, fyy = evaluate(xa, ya)
        r = f - pz[active]
        g0, g1 = xa - px[active] + r * fx, ya - py[active] + r * fy
        gn00, gn01, gn11 = 1.0 + fx * fx, fx * fy, 1.0 + fy * fy
        h00, h01, h11 = gn00 + r * fxx, gn01 + r * fxy, gn11 + r * fyy
        indefinite = (h00 * h11 - h01 * h01 <= 0.0) | (h00 <= 0.0)  # then Gauss-Newton
        h00, h01, h11 = (
            np.where(indefinite, gn, h)
            for gn, h in zip((gn00, gn01, gn11), (h00, h01, h11), strict=True)
        )
        det = h00 * h11 - h01 * h01
        s0, s1 = -(h11 * g0 - h01 * g1) / det, -(h00 * g1 - h01 * g0) / det
        slope = g0 * s0 + g1 * s1
        phi0 = 0.5 * ((xa - px[active]) ** 2 + (ya - py[active]) ** 2 + r**2)
        t = np.ones(len(active))
        trying = np.arange(len(active))
        while len(trying):
            at = active[trying]
            xt, yt = xa[trying] + t[trying] * s0[trying], ya[trying] + t[trying] * s1[trying]
            worse = phi(xt, yt, at) > phi0[trying] + 1e-4 * t[trying] * slope[trying]
            trying = trying[worse & (t[trying] > 1e-8)]
            t[trying] *= 0.5
        x[active], y[active] = xa + t * s0, ya + t * s1
        active = active[t * np.hypot(s0, s1) >= SURFACE_TOL_M]
    else:
        if len(active):
            point = np.array([px[active[0]], py[active[0]], pz[active[0]]])
            raise TerrainError(f"terrain {name}: closest point did not converge near {point!r}")
    f, fx, fy = evaluate(x, y)[:3]
    closest = np.stack([x, y, f], axis=1)
    normals = np.stack([-fx, -fy, np.ones_like(fx)], axis=1)
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    signed = np.einsum("mi,mi->m", normals, np.stack([px, py, pz], axis=1) - closest)
    return closest, normals, signed
