"""Sole curves of the foot, ``S(lam) = (x3(lam), y3(lam))`` in the foot frame [m] (origin at
the pin C, x3 forward), with exact derivatives up to the third and the arc length.

Families (seed 001 8.3 names the flat area and the front and rear parts; the seed gives no
dimensions): ``circular``, ``flat_with_arcs``, ``polynomial``; or two expressions of ``lam``.
The families are parametrised by arc length (``circular``, ``flat_with_arcs``) or by x3
(``polynomial``); the arc length of the others is integrated (composite Gauss-Legendre, 10
nodes per panel, accurate to rounding for smooth curves). ``lam`` grows from heel to toe.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import sympy

from legforce.core.errors import DescriptionError
from legforce.leg.spec import (
    CircularSoleSpec,
    ExpressionSoleSpec,
    FlatWithArcsSoleSpec,
    PolynomialSoleSpec,
)
from legforce.terrain.expr import Expression

__all__ = ["Sole", "build_sole", "check_sole"]

_GL_X, _GL_W = np.polynomial.legendre.leggauss(10)
#: Panels of the arc-length table over the extended range.
_PANELS = 256
#: Samples of the checks (vanishing tangent, self-intersection).
_CHECK_SAMPLES = 401


@dataclass(frozen=True)
class Sole:
    """A sole curve; ``lam_range`` is the part that exists (beyond it the foot has tipped).

    ``curve(lam)`` returns ``(S, S', S'', S''')``, each of shape (2, n), derivatives with
    respect to ``lam``.
    """

    family: str
    lam_range: tuple[float, float]
    curve_fn: object = field(repr=False)
    arc_length_param: bool = False
    _table: tuple[np.ndarray, np.ndarray] | None = field(default=None, repr=False)

    def curve(self, lam: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        lam = np.atleast_1d(np.asarray(lam, dtype=float))
        return self.curve_fn(lam)  # type: ignore[operator]

    @property
    def extended_range(self) -> tuple[float, float]:
        """The range searched for the contact: the sole plus half its length at each end."""
        lo, hi = self.lam_range
        ext = 0.5 * (hi - lo)
        return lo - ext, hi + ext

    def speed(self, lam: np.ndarray) -> np.ndarray:
        """``dsigma/dlam = |S'(lam)|``."""
        d1 = self.curve(lam)[1]
        return np.hypot(d1[0], d1[1])

    def arc_length(self, lam: np.ndarray) -> np.ndarray:
        """Arc length ``sigma(lam)`` [m] from the heel end ``lam_range[0]``."""
        lam = np.atleast_1d(np.asarray(lam, dtype=float))
        if self.arc_length_param:
            return lam - self.lam_range[0]
        table = self._table if self._table is not None else self._build_table()
        nodes, cumulative = table
        k = np.clip(np.searchsorted(nodes, lam) - 1, 0, len(nodes) - 2)
        a = nodes[k]
        half = 0.5 * (lam - a)
        x = a[:, None] + half[:, None] * (_GL_X[None, :] + 1.0)
        partial = half * (self.speed(x.ravel()).reshape(x.shape) @ _GL_W)
        return cumulative[k] + partial - self._sigma0(table)

    def _sigma0(self, table: tuple[np.ndarray, np.ndarray]) -> float:
        nodes, cumulative = table
        lo = self.lam_range[0]
        k = int(np.clip(np.searchsorted(nodes, lo) - 1, 0, len(nodes) - 2))
        half = 0.5 * (lo - nodes[k])
        x = nodes[k] + half * (_GL_X + 1.0)
        return float(cumulative[k] + half * (self.speed(x) @ _GL_W))

    def _build_table(self) -> tuple[np.ndarray, np.ndarray]:
        lo, hi = self.extended_range
        nodes = np.linspace(lo, hi, _PANELS + 1)
        half = 0.5 * np.diff(nodes)
        x = nodes[:-1, None] + half[:, None] * (_GL_X[None, :] + 1.0)
        pieces = half * (self.speed(x.ravel()).reshape(x.shape) @ _GL_W)
        table = (nodes, np.concatenate([[0.0], np.cumsum(pieces)]))
        object.__setattr__(self, "_table", table)
        return table


def _arc(lam: np.ndarray, radius: float, x0: float, y0: float, lam0: float):
    """A circular arc tangent to +x at ``(x0, y0)`` (lam = lam0), centre above, by arc length."""
    th = (lam - lam0) / radius
    s, c = np.sin(th), np.cos(th)
    S = np.stack([x0 + radius * s, y0 + radius * (1.0 - c)])
    return S, np.stack([c, s]), np.stack([-s, c]) / radius, np.stack([-c, -s]) / radius**2


def _circular(spec: CircularSoleSpec) -> Sole:
    R, h = spec.radius, spec.pin_height
    return Sole("circular", (-spec.heel, spec.toe), lambda lam: _arc(lam, R, 0.0, -h, 0.0), True)


def _flat_with_arcs(spec: FlatWithArcsSoleSpec) -> Sole:
    a, h = 0.5 * spec.flat_length, spec.pin_height
    rf, rr = spec.front_radius, spec.rear_radius

    def curve(lam: np.ndarray):
        front = _arc(lam, rf, a, -h, a)
        rear = _arc(lam, rr, -a, -h, -a)
        n = lam.shape[0]
        flat = (
            np.stack([lam, np.full(n, -h)]),
            np.stack([np.ones(n), np.zeros(n)]),
            np.zeros((2, n)),
            np.zeros((2, n)),
        )
        out = []
        for f, r, m in zip(front, rear, flat, strict=True):
            out.append(np.where(lam > a, f, np.where(lam < -a, r, m)))
        return tuple(out)

    lo = -a - rr * np.radians(spec.rear_angle_deg)
    hi = a + rf * np.radians(spec.front_angle_deg)
    return Sole("flat_with_arcs", (float(lo), float(hi)), curve, True)


def _polynomial(spec: PolynomialSoleSpec, source: str) -> Sole:
    c = np.polynomial.Polynomial(spec.coefficients)
    d1, d2, d3 = c.deriv(1), c.deriv(2), c.deriv(3)

    def curve(lam: np.ndarray):
        n = lam.shape[0]
        return (
            np.stack([lam, c(lam)]),
            np.stack([np.ones(n), d1(lam)]),
            np.stack([np.zeros(n), d2(lam)]),
            np.stack([np.zeros(n), d3(lam)]),
        )

    return Sole("polynomial", (float(spec.range[0]), float(spec.range[1])), curve)


def _expression(spec: ExpressionSoleSpec, source: str) -> Sole:
    path = "foot.sole"
    ex = Expression(spec.x, ("lam",), source=source, key_path=f"{path}.x")
    ey = Expression(spec.y, ("lam",), source=source, key_path=f"{path}.y")
    sym = sympy.Symbol("lam", real=True)
    third = [
        sympy.lambdify(sym, sympy.diff(e.symbolic_hessian[0][0], sym), modules="numpy")
        for e in (ex, ey)
    ]

    def curve(lam: np.ndarray):
        out = [np.empty((2, lam.shape[0])) for _ in range(4)]
        for i, e in enumerate((ex, ey)):
            v, g, hss = e.derivatives(lam)
            out[0][i], out[1][i], out[2][i] = v, g[0], hss[0, 0]
            with np.errstate(all="ignore"):
                out[3][i] = np.broadcast_to(np.asarray(third[i](lam), dtype=float), lam.shape)
        return tuple(out)

    return Sole("expression", (float(spec.range[0]), float(spec.range[1])), curve)


def build_sole(spec: object, source: str) -> Sole:
    """The :class:`Sole` of a description's ``foot.sole``, checked by :func:`check_sole`."""
    if isinstance(spec, CircularSoleSpec):
        sole = _circular(spec)
    elif isinstance(spec, FlatWithArcsSoleSpec):
        sole = _flat_with_arcs(spec)
    elif isinstance(spec, PolynomialSoleSpec):
        sole = _polynomial(spec, source)
    else:
        assert isinstance(spec, ExpressionSoleSpec)
        sole = _expression(spec, source)
    check_sole(sole, source)
    return sole


def _segments_cross(p: np.ndarray) -> tuple[int, int] | None:
    """The first pair of non-adjacent segments of the polyline ``p`` (m, 2) that cross."""
    a, b = p[:-1], p[1:]
    d = b - a
    m = len(a)
    i, j = np.triu_indices(m, k=2)
    r, s = d[i], d[j]
    qp = a[j] - a[i]
    denom = r[:, 0] * s[:, 1] - r[:, 1] * s[:, 0]
    with np.errstate(all="ignore"):
        t = (qp[:, 0] * s[:, 1] - qp[:, 1] * s[:, 0]) / denom
        u = (qp[:, 0] * r[:, 1] - qp[:, 1] * r[:, 0]) / denom
    hit = (np.abs(denom) > 0) & (t > 0) & (t < 1) & (u > 0) & (u < 1)
    if not np.any(hit):
        return None
    k = int(np.argmax(hit))
    return int(i[k]), int(j[k])


def check_sole(sole: Sole, source: str) -> None:
    """Refuse a sole with a non-finite point, a vanishing tangent or a self-intersection.

    Raises
    ------
    DescriptionError
        (key ``foot.sole``) naming the parameter ``lam`` where it happens.
    """
    lo, hi = sole.lam_range
    if not hi > lo:
        raise DescriptionError(source, "foot.sole.range", f"need low < high, got [{lo}, {hi}]")
    lam = np.linspace(lo, hi, _CHECK_SAMPLES)
    S, d1, d2, _ = sole.curve(lam)
    for name, arr in (("x3, y3", S), ("the first derivative", d1), ("the second", d2)):
        bad = ~np.all(np.isfinite(arr), axis=0)
        if np.any(bad):
            raise DescriptionError(
                source, "foot.sole", f"{name} is not finite at lam = {lam[np.argmax(bad)]:.6g}"
            )
    size = float(np.max(np.ptp(S, axis=1))) or 1.0
    speed = np.hypot(d1[0], d1[1])
    k = int(np.argmin(speed))
    if speed[k] <= 1e-9 * size / max(hi - lo, 1e-300):
        raise DescriptionError(
            source,
            "foot.sole",
            f"the tangent vanishes at lam = {lam[k]:.6g} (|dS/dlam| = {speed[k]:.3g}); expected "
            "a regular curve",
        )
    cross = _segments_cross(S.T)
    if cross is not None:
        raise DescriptionError(
            source,
            "foot.sole",
            f"the sole curve intersects itself (near lam = {lam[cross[0]]:.6g} and "
            f"lam = {lam[cross[1]]:.6g}); expected a simple curve",
        )
