"""Laws of time (hip motion, drive law): expressions of ``t`` or tables, with exact first and
second derivatives, and the time scaling of ``--speed``."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from legforce.leg.spec import TableLawSpec
from legforce.terrain.expr import Expression

__all__ = ["TimeLaw", "build_law"]


@dataclass(frozen=True)
class TimeLaw:
    """``q(t)`` with ``dq/dt`` and ``d2q/dt2``; ``time_scale k`` evaluates ``q(k t)``."""

    origin: str
    expression: Expression | None = None
    spline: object | None = None
    time_scale: float = 1.0

    def scaled(self, k: float) -> TimeLaw:
        return TimeLaw(self.origin, self.expression, self.spline, self.time_scale * k)

    def derivatives(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(value, first, second derivative) at the (n,) times ``t`` [s]."""
        t = np.asarray(t, dtype=float)
        k = self.time_scale
        tau = k * t
        if self.expression is not None:
            v, g, h = self.expression.derivatives(tau)
            q, dq, ddq = np.asarray(v), np.asarray(g)[0], np.asarray(h)[0, 0]
        else:
            s = self.spline
            q, dq, ddq = s(tau), s(tau, 1), s(tau, 2)  # type: ignore[operator]
        shape = t.shape
        return (
            np.broadcast_to(q, shape).astype(float),
            k * np.broadcast_to(dq, shape).astype(float),
            k * k * np.broadcast_to(ddq, shape).astype(float),
        )


def build_law(spec: object, source: str, key_path: str) -> TimeLaw:
    """A :class:`TimeLaw` from a description's expression, number or table."""
    if isinstance(spec, TableLawSpec):
        from scipy.interpolate import CubicSpline

        return TimeLaw(f"{source}: {key_path}", spline=CubicSpline(spec.t, spec.value))
    expression = Expression(spec, ("t",), source=source, key_path=key_path)  # type: ignore[arg-type]
    return TimeLaw(expression.origin, expression=expression)
