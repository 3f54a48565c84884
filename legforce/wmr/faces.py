"""A wheel against the faces of a stair profile: treads, risers and nosing arcs.

Every face of a :class:`~legforce.terrain.stair_profile.StairProfile` is a *feature* a wheel of
radius ``R`` can touch: the flat part of tread ``k`` (``k = 0`` the lower floor, ``k = steps`` the
landing), the flat part of riser ``k``, and nosing ``k`` (the arc of radius ``r`` rounding the top
of riser ``k``; for a sharp stair, ``r = 0``, the edge itself). A wheel touches a feature when its
axle is at distance ``R`` from it *and* its contact point lies on that feature's extent (the
flat-face rule: a wheel over a nosing touches the arc, with an inclined normal through the arc's
centre, not the extension of the tread). The gaps of all features are computed together, so that
a wheel's clearance from *every* face is checked at every pose.

Coordinates are those of the profile: ``x`` along the climbing direction [m], ``y`` up [m].
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

from legforce.terrain.stair_profile import StairProfile

__all__ = ["Face", "FaceKind", "StairFaces"]

FaceKind = Literal["tread", "riser", "nosing"]

#: a contact point this close to the end of its feature's extent still counts as on it [m]
EXTENT_TOL_M = 1e-12


@dataclass(frozen=True, order=True)
class Face:
    """One feature of the stair profile: ``kind`` and ``index`` (see the module notes)."""

    kind: FaceKind
    index: int

    def __str__(self) -> str:
        return f"{self.kind} {self.index}"


class StairFaces:
    """The features of ``profile`` as arrays, for gaps and normals of wheels of radius ``R``.

    Parameters
    ----------
    profile
        The stair.
    wheel_radius_m
        ``R`` [m].
    """

    def __init__(self, profile: StairProfile, wheel_radius_m: float) -> None:
        self.profile = profile
        self.R = float(wheel_radius_m)
        n, h, t = profile.steps, profile.riser_height_m, profile.tread_length_m
        r = profile.nosing_radius_m
        self.riser_x = profile.start_m + t * np.arange(n)  # riser k at x_k
        self.tread_y = h * np.arange(n + 1)  # tread k at y = k h
        self.tread_from = np.concatenate(([-np.inf], self.riser_x + r))
        self.tread_to = np.concatenate((self.riser_x, [np.inf]))
        self.riser_low = h * np.arange(n)
        self.riser_high = h * np.arange(1, n + 1) - r
        self.nosing_centre = np.stack((self.riser_x + r, self.riser_high), axis=1)
        self.nosing_radius = r
        self.faces: tuple[Face, ...] = (
            *(Face("tread", k) for k in range(n + 1)),
            *(Face("riser", k) for k in range(n)),
            *(Face("nosing", k) for k in range(n)),
        )
        self._slot = {face: i for i, face in enumerate(self.faces)}
        # the same as Python floats, for :meth:`gap_normal` and :meth:`gaps`
        self._tread_y = self.tread_y.tolist()
        self._riser_x = self.riser_x.tolist()
        self._nosing_centre = self.nosing_centre.tolist()
        self._tread_from, self._tread_to = self.tread_from.tolist(), self.tread_to.tolist()
        self._riser_low, self._riser_high = self.riser_low.tolist(), self.riser_high.tolist()

    # -- one face --------------------------------------------------------------------------------
    def slot(self, face: Face) -> int:
        """Position of ``face`` in :attr:`faces` (and in the arrays of :meth:`gaps`)."""
        return self._slot[face]

    def normal(self, face: Face, axle: np.ndarray) -> np.ndarray:
        """(2,) outward unit normal of ``face`` at the contact with a wheel whose axle is at
        ``axle`` (through the arc's centre on a nosing)."""
        return np.array(self.gap_normal(face, float(axle[0]), float(axle[1]))[1:])

    def gap_normal(self, face: Face, x: float, y: float) -> tuple[float, float, float]:
        """Signed gap [m] between the rim of a wheel whose axle is at ``(x, y)`` [m] and
        ``face``'s supporting line or circle (negative: penetration; the face's extent is
        ignored, so the gap is smooth, for Newton's method), and the face's outward unit normal
        ``(n_x, n_y)`` there (through the arc's centre on a nosing), as floats."""
        if face.kind == "tread":
            return y - self._tread_y[face.index] - self.R, 0.0, 1.0
        if face.kind == "riser":
            return self._riser_x[face.index] - x - self.R, -1.0, 0.0
        cx, cy = self._nosing_centre[face.index]
        dx, dy = x - cx, y - cy
        distance = (dx * dx + dy * dy) ** 0.5
        return distance - self.nosing_radius - self.R, dx / distance, dy / distance

    def extent(self, face: Face, axle: np.ndarray) -> float:
        """How far the contact point lies inside ``face``'s extent [m or rad]: >= 0 on the face,
        < 0 past one of its ends (the contact has moved onto a neighbouring feature)."""
        x, y = float(axle[0]), float(axle[1])
        k = face.index
        if face.kind == "tread":
            return min(x - self.tread_from[k], self.tread_to[k] - x)
        if face.kind == "riser":
            return min(y - self.riser_low[k], self.riser_high[k] - y)
        cx, cy = self.nosing_centre[k]
        return min(cx - x, y - cy)  # normal between the riser's (-1, 0) and the tread's (0, 1)

    def neighbour(self, face: Face, axle: np.ndarray) -> Face | None:
        """The feature a contact moves onto when it leaves ``face``'s extent at ``axle`` (by
        the nearer end; ``None`` at a concave corner or the end of the stair)."""
        x, y = float(axle[0]), float(axle[1])
        k, n = face.index, self.profile.steps
        if face.kind == "tread":
            near_start = x - self.tread_from[k] < self.tread_to[k] - x
            return Face("nosing", k - 1) if near_start and k > 0 else None
        if face.kind == "riser":
            near_top = self.riser_high[k] - y < y - self.riser_low[k]
            return Face("nosing", k) if near_top else None
        cx, cy = self.nosing_centre[k]
        if cx - x < y - cy:
            return Face("tread", k + 1) if k + 1 <= n else None
        return Face("riser", k)

    def adjacent(self, face: Face) -> tuple[Face, ...]:
        """The features that join ``face`` smoothly (riser k - nosing k - tread k + 1)."""
        k, n = face.index, self.profile.steps
        if face.kind == "riser":
            return (Face("nosing", k),)
        if face.kind == "nosing":
            return (Face("riser", k), *((Face("tread", k + 1),) if k + 1 <= n else ()))
        return (Face("nosing", k - 1),) if k > 0 else ()

    # -- every face ------------------------------------------------------------------------------
    def gaps(self, axle: np.ndarray) -> np.ndarray:
        """(n_faces,) gap [m] from the wheel rim to every feature, ``+inf`` where the closest
        point of the feature's supporting line or circle is off the feature's extent (then the
        neighbouring feature is the one the wheel would touch), or the feature is farther
        than the wheel's diameter plus a tread (not computed)."""
        return np.array(self._gap_list(float(axle[0]), float(axle[1])))

    def gaps_of(self, axles: np.ndarray) -> np.ndarray:
        """(k, n_faces) :meth:`gaps` of the axles ``(k, 2)`` [m]."""
        return np.array([self._gap_list(x, y) for x, y in axles.tolist()])

    def _gap_list(self, x: float, y: float) -> list[float]:
        """:meth:`gaps` as a list, in Python floats (a dozen faces: no numpy call pays)."""
        out = [math.inf] * len(self.faces)
        n, R, r = self.profile.steps, self.R, self.nosing_radius
        reach = 2 * R + r + 1e-6
        riser_x = self._riser_x
        # the risers within reach of the axle in x
        first = bisect.bisect_left(riser_x, x - reach)
        last = bisect.bisect_left(riser_x, x + reach)
        tol = EXTENT_TOL_M
        tread_from, tread_to, tread_y = self._tread_from, self._tread_to, self._tread_y
        for k in range(max(first - 1, 0), min(last + 1, n + 1)):  # treads k (ends at riser k)
            if tread_from[k] - tol <= x <= tread_to[k] + tol:
                out[k] = y - tread_y[k] - R
        for k in range(first, min(last, n)):
            if self._riser_low[k] - tol <= y <= self._riser_high[k] + tol:
                out[n + 1 + k] = riser_x[k] - x - R
            cx, cy = self._nosing_centre[k]
            dx, dy = x - cx, y - cy
            if dx <= tol and dy >= -tol:
                out[2 * n + 1 + k] = (dx * dx + dy * dy) ** 0.5 - r - R
        if first == last:  # between risers: only the tread under the axle
            k = min(first, n)
            if tread_from[k] - tol <= x <= tread_to[k] + tol:
                out[k] = y - tread_y[k] - R
        return out
