"""A bracketed scalar root (Brent's method), for the placement's hot path.

``scipy.optimize.brentq`` does the same, but importing ``scipy.optimize`` costs about 0.35 s,
more than the whole stance that ``legforce solve`` computes; placing a ball foot or projecting a
point onto a terrain needs one root of a smooth scalar function in a known bracket. This is
Brent's algorithm (R. P. Brent, *Algorithms for Minimization without Derivatives*, 1973, ch. 4:
inverse quadratic interpolation or the secant step when it stays inside the bracket and shrinks
it fast enough, bisection otherwise), checked against ``brentq`` in ``tests/test_roots.py``.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Callable

from legforce.core.errors import AnalysisError

__all__ = ["EPS", "bracketed_root"]

EPS = sys.float_info.epsilon  # double precision machine epsilon
MAX_ITERATIONS = 200  # Brent's method needs at most ~(log2(bracket/xtol))^2 steps


def bracketed_root(
    f: Callable[[float], float],
    a: float,
    b: float,
    xtol: float = 1e-15,
    rtol: float = 4 * EPS,
) -> float:
    """A root of ``f`` in ``[a, b]`` where ``f(a)`` and ``f(b)`` differ in sign (or one is 0),
    to within ``xtol + rtol |x|``.

    Raises
    ------
    AnalysisError
        ``f(a)`` and ``f(b)`` have the same sign, a value is not finite, or no convergence.
    """
    fa, fb = float(f(a)), float(f(b))
    if fa == 0.0:
        return a
    if fb == 0.0:
        return b
    if not (math.isfinite(fa) and math.isfinite(fb)) or (fa > 0) == (fb > 0):
        raise AnalysisError(f"root: f({a:g}) = {fa:g} and f({b:g}) = {fb:g} do not bracket a root")
    c, fc = a, fa  # c: the previous iterate, b the best, [b, c] brackets the root
    d = e = b - a
    for _ in range(MAX_ITERATIONS):
        if (fb > 0) == (fc > 0):  # keep the root between b and c
            c, fc = a, fa
            d = e = b - a
        if abs(fc) < abs(fb):  # b is the best estimate
            a, b, c = b, c, b
            fa, fb, fc = fb, fc, fb
        tol = 0.5 * (xtol + rtol * abs(b))
        m = 0.5 * (c - b)
        if abs(m) <= tol or fb == 0.0:
            return b
        if abs(e) >= tol and abs(fa) > abs(fb):  # try interpolation
            s = fb / fa
            if a == c:  # secant
                p, q = 2.0 * m * s, 1.0 - s
            else:  # inverse quadratic interpolation
                q, r = fa / fc, fb / fc
                p = s * (2.0 * m * q * (q - r) - (b - a) * (r - 1.0))
                q = (q - 1.0) * (r - 1.0) * (s - 1.0)
            if p > 0:
                q = -q
            p = abs(p)
            if 2.0 * p < min(3.0 * m * q - abs(tol * q), abs(e * q)):
                e, d = d, p / q  # accept the interpolation
            else:
                d = e = m  # bisection
        else:
            d = e = m
        a, fa = b, fb
        b += d if abs(d) > tol else math.copysign(tol, m)
        fb = float(f(b))
        if not math.isfinite(fb):
            raise AnalysisError(f"root: f({b:g}) = {fb:g} is not finite")
    raise AnalysisError(f"root: no convergence in {MAX_ITERATIONS} steps")
