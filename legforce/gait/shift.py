"""Centre-of-mass motion of the statically stable gaits (seed 001, section 5; seed-math 2.5).

Two remedies keep the vertical projection of the centre of mass inside the support polygon of
the feet that hold the robot while a leg swings:

* the **waved gait** moves the platform horizontally, away from the leg about to lift
  (:func:`minimal_shift` gives the displacement, :func:`schedule` blends it in time);
* the **swinging gait** tilts the platform instead: the lifting leg is extended and the
  diagonally opposite leg compressed, so the platform rocks about a horizontal axis through the
  ground point below the centre of mass, and the centre of mass, at height ``H`` above that
  point, moves ``H sin(theta)`` sideways (:func:`tilt_vector`).

Both change only during the phases where every foot supports (before a lift-off) and stay
constant while a leg swings, so the projected centre of mass follows the seed's zig-zag. The
functions here are plain array maths on plan-plane coordinates (the plane perpendicular to
gravity); :func:`legforce.gait.plan.plan_gait` applies them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from legforce.core.errors import InputError

__all__ = [
    "Swing",
    "check_all_support_phases",
    "critical_direction",
    "minimal_shift",
    "schedule",
    "swings",
    "tilt_vector",
]

#: slack of the half-plane tests of :func:`minimal_shift` [m]
_SHIFT_TOL_M = 1e-12


@dataclass(frozen=True)
class Swing:
    """One swing of a group of feet that lift off together: lift-off and touchdown times [s]."""

    start_s: float
    end_s: float
    feet: tuple[str, ...]


def _groups(phases: dict[str, float]) -> list[tuple[float, tuple[str, ...]]]:
    """Lift-off phases in increasing order, with the feet that lift off at each."""
    groups: dict[float, list[str]] = {}
    for foot, phase in phases.items():
        groups.setdefault(round(phase % 1.0, 12), []).append(foot)
    return [(phase, tuple(feet)) for phase, feet in sorted(groups.items())]


def check_all_support_phases(
    gait: str, phases: dict[str, float], duty: float, what: str, remedy: str
) -> None:
    """Raise unless every swing ends before the next lift-off (a phase with all feet down).

    Raises
    ------
    InputError
        The duty factor leaves no all-support phase between two swings; quotes the duty factor
        the gait needs and ``remedy``.
    """
    lift_offs = [phase for phase, _ in _groups(phases)]
    gaps = np.diff([*lift_offs, lift_offs[0] + 1.0])
    needed = 1.0 - float(gaps.min())
    if not duty > needed + 1e-9:
        raise InputError(
            f"gait {gait}: the {what} needs phases with every foot on the ground, i.e. a duty "
            f"factor above {needed:.4g} for this gait, got {duty:.4g} ({remedy})"
        )


def swings(phases: dict[str, float], duty: float, period_s: float, span_s: float) -> list[Swing]:
    """Every swing that overlaps ``[-period_s, span_s + period_s]``, in time order.

    A swing of the feet lifting off at phase ``phi`` lasts ``(1 - duty) period_s`` from
    ``(c + phi) period_s``, cycle ``c``. One cycle of margin either side lets a schedule blend
    into the first instant and out of the last.
    """
    swing_s = (1.0 - duty) * period_s
    out = []
    for cycle in range(-1, int(np.ceil(span_s / period_s)) + 2):
        for phase, feet in _groups(phases):
            start = (cycle + phase) * period_s
            out.append(Swing(start, start + swing_s, feet))
    return out


def minimal_shift(
    polygon_xy: np.ndarray,
    path_xy: np.ndarray,
    margin_m: float,
    axis_xy: np.ndarray | None = None,
) -> np.ndarray:
    """Smallest displacement that puts a centre-of-mass path ``margin_m`` inside a polygon.

    Minimises ``|d|`` subject to ``dist(c + d) >= margin_m`` for every point ``c`` of the path
    and every edge of the convex hull of ``polygon_xy``, with ``dist`` the signed distance to the
    edge's line (positive inside). The polygon and the margin being convex, the end points of a
    straight path suffice. With ``axis_xy`` the displacement is ``s axis_xy`` and the problem an
    interval of ``s``; without it, the minimum of the norm over a convex polygon lies at the
    origin, at the foot of the perpendicular on an edge or at a vertex, and all are tried.

    Parameters
    ----------
    polygon_xy
        (k, 2) support feet in plan coordinates [m], k >= 3.
    path_xy
        (m, 2) centre-of-mass points in plan coordinates [m] (the path's end points).
    margin_m
        Required distance inside every edge [m].
    axis_xy
        (2,) unit direction the displacement must follow (default: any).

    Returns
    -------
    (2,) float
        The displacement [m].

    Raises
    ------
    InputError
        The support polygon is degenerate, or too small to hold the path with that margin.
    """
    normals, bounds = _half_planes(polygon_xy, path_xy, margin_m)
    if axis_xy is not None:
        return _shift_along(normals, bounds, np.asarray(axis_xy, dtype=float), margin_m)
    candidates = [np.zeros(2)]
    candidates += [b * n for n, b in zip(normals, bounds, strict=True)]
    for i in range(len(normals)):
        for j in range(i + 1, len(normals)):
            pair = np.array([normals[i], normals[j]])
            if abs(np.linalg.det(pair)) > 1e-12:
                candidates.append(np.linalg.solve(pair, bounds[[i, j]]))
    feasible = [d for d in candidates if np.all(normals @ d <= bounds + _SHIFT_TOL_M)]
    if not feasible:
        raise _too_small(margin_m, "")
    return min(feasible, key=lambda d: float(np.linalg.norm(d)))


def _shift_along(
    normals: np.ndarray, bounds: np.ndarray, axis: np.ndarray, margin_m: float
) -> np.ndarray:
    """``s axis`` with the smallest ``|s|`` such that ``(n . axis) s <= b`` for every edge."""
    rate = normals @ axis
    lower = max((b / r for r, b in zip(rate, bounds, strict=True) if r < -1e-15), default=-np.inf)
    upper = min((b / r for r, b in zip(rate, bounds, strict=True) if r > 1e-15), default=np.inf)
    if lower > upper + _SHIFT_TOL_M or np.any(bounds[np.abs(rate) <= 1e-15] < -_SHIFT_TOL_M):
        raise _too_small(margin_m, f" along {np.round(axis, 4).tolist()}")
    return float(np.clip(0.0, lower, upper)) * axis


def _too_small(margin_m: float, along: str) -> InputError:
    return InputError(
        f"the support polygon is too small to hold the centre of mass {margin_m:g} m inside it "
        f"for a whole swing by a shift{along} (lower the shift margin or the stride)"
    )


def critical_direction(polygon_xy: np.ndarray, path_xy: np.ndarray) -> np.ndarray:
    """(2,) inward unit normal of the polygon edge nearest to the path (the tipping edge)."""
    normals, bounds = _half_planes(polygon_xy, path_xy, 0.0)
    return -normals[int(np.argmin(bounds))]


def _half_planes(
    polygon_xy: np.ndarray, path_xy: np.ndarray, margin_m: float
) -> tuple[np.ndarray, np.ndarray]:
    """Outward unit normals ``n`` and bounds ``b`` of the constraints ``n . d <= b`` on a shift."""
    try:
        hull = ConvexHull(np.asarray(polygon_xy, dtype=float))
    except QhullError:
        raise InputError("the support feet of a swing are collinear: no support polygon") from None
    normals, offsets = hull.equations[:, :2], hull.equations[:, 2]  # n . x + offset <= 0 inside
    bounds = np.min(-margin_m - offsets[:, None] - normals @ np.asarray(path_xy).T, axis=1)
    return normals, bounds


def schedule(times_s: np.ndarray, plan: list[Swing], values: np.ndarray) -> np.ndarray:
    """A quantity held at ``values[i]`` during swing ``i`` and blended between swings.

    Between the touchdown of swing ``i`` and the lift-off of swing ``i + 1`` (every foot down)
    the value moves from ``values[i]`` to ``values[i + 1]`` along ``(1 - cos(pi s)) / 2``,
    ``s`` from 0 to 1: continuous with a continuous rate, still at both ends.

    Parameters
    ----------
    times_s
        (n,) instants [s], within the span of ``plan``.
    plan
        Swings in time order (:func:`swings`), each ending before the next starts.
    values
        (len(plan), ...) the value held during each swing.

    Returns
    -------
    (n, ...) float
    """
    starts = np.array([s.start_s for s in plan])
    ends = np.array([s.end_s for s in plan])
    out = np.empty((len(times_s), *values.shape[1:]))
    for k, t in enumerate(times_s):
        i = int(np.searchsorted(starts, t, side="right")) - 1
        if t < ends[i]:
            out[k] = values[i]
            continue
        s = (t - ends[i]) / (starts[i + 1] - ends[i])
        w = 0.5 * (1.0 - np.cos(np.pi * s))
        out[k] = (1.0 - w) * values[i] + w * values[i + 1]
    return out


def tilt_vector(
    shift_xy: np.ndarray, direction_xy: np.ndarray, com_height_m: float, tilt_rad: float | None
) -> np.ndarray:
    """(3,) rotation vector, in the plan frame (x, y horizontal, z up), of the swinging gait.

    The platform rocks about the horizontal axis ``z x u`` (``u`` the unit direction the centre
    of mass must move) through the ground point below the centre of mass; at height ``H`` above
    that point the centre of mass moves ``H sin(theta)`` along ``u``. Without ``tilt_rad`` the
    angle is ``asin(|shift| / H)``, the tilt that realises ``shift_xy``; with it, that angle
    along ``direction_xy``. The side of the platform over the lifting leg rises (the leg
    extends), the opposite side sinks (the diagonal leg compresses).

    Raises
    ------
    InputError
        The shift is not smaller than the height of the centre of mass.
    """
    norm = float(np.linalg.norm(shift_xy))
    if tilt_rad is None:
        if norm >= com_height_m:
            raise InputError(
                f"swinging gait: a {norm:.3g} m shift of the centre of mass needs more tilt than "
                f"a centre of mass {com_height_m:.3g} m above the ground allows"
            )
        theta = float(np.arcsin(norm / com_height_m))
        u = shift_xy / norm if norm else np.asarray(direction_xy, dtype=float)
    else:
        theta, u = tilt_rad, np.asarray(direction_xy, dtype=float)
    return theta * np.array([-u[1], u[0], 0.0])  # theta (z x u)
