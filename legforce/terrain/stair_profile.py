"""The stair profile as 2-D geometry: treads, risers, nosing arcs, exact closest points.

Pure 2-D geometry in the (s, z) plane of the climbing direction (``s`` along, ``z`` up, both
[m]), with no dependence on the 3-D terrain protocol, so that planar mechanisms (the
stair-climbing wheeled robot of seed 000) can use it directly.
:class:`legforce.terrain.stairs.Stairs` extrudes it into a terrain surface; the geometry and
the normal conventions are described in :mod:`legforce.terrain.stairs`.

The closest point is exact: every face (segment), arc and corner is tested with its Voronoi
condition and the nearest admissible one wins; faces are tested first and win exact ties, so
normals on faces are exact.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from typing import Literal

import numpy as np

from legforce.core.constants import EDGE_NORMAL_TOL_M
from legforce.core.errors import InputError

__all__ = ["FeatureKind", "ProfileQuery", "StairProfile"]

FeatureKind = Literal["tread", "riser", "nosing", "edge", "corner", "end"]

_UP_2D = np.array([0.0, 1.0])
_RISER_NORMAL_2D = np.array([-1.0, 0.0])
_BISECTOR_2D = np.array([-1.0, 1.0]) / np.sqrt(2.0)


@dataclass(frozen=True)
class ProfileQuery:
    """Closest point of the stair profile to a point of the (s, z) plane.

    Attributes
    ----------
    point
        (2,) closest profile point ``(s, z)`` [m].
    normal
        (2,) outward unit normal ``(n_s, n_z)`` there (see the module notes at edges).
    signed_distance
        Distance [m], positive in the air.
    feature
        ``"tread"``, ``"riser"``, ``"nosing"`` (arc), ``"edge"`` (sharp convex edge),
        ``"corner"`` (concave corner at the foot of a riser) or ``"end"`` (the foot of riser 0
        when the floor is left out, see :meth:`StairProfile.query_2d`).
    index
        Index of the tread (0 = lower floor, ``steps`` = top landing) or of the riser, nosing,
        edge or corner (that of the riser it belongs to).
    """

    point: np.ndarray
    normal: np.ndarray
    signed_distance: float
    feature: FeatureKind
    index: int


@dataclass(frozen=True)
class StairProfile:
    """The stair profile as 2-D geometry in the (s, z) plane; see the module notes.

    Attributes
    ----------
    riser_height_m, tread_length_m
        ``h`` and ``t`` [m].
    steps
        Number of risers ``N``.
    start_m
        ``s`` of the first riser [m].
    nosing_radius_m
        ``r`` [m], 0 for sharp edges.
    """

    riser_height_m: float
    tread_length_m: float
    steps: int
    start_m: float = 0.0
    nosing_radius_m: float = 0.0

    def __post_init__(self) -> None:
        h, t, r = self.riser_height_m, self.tread_length_m, self.nosing_radius_m
        if not (np.isfinite([h, t, r, self.start_m]).all() and h > 0 and t > 0):
            raise InputError(f"stair profile: riser {h!r} and tread {t!r} must be finite and > 0")
        if self.steps < 1:
            raise InputError(f"stair profile: steps must be >= 1, got {self.steps!r}")
        if not 0.0 <= r < min(h, t):
            raise InputError(
                f"stair profile: nosing radius {r!r} m must be in [0, min(riser, tread)) = "
                f"[0, {min(h, t):g}) m"
            )

    # -- faces by index -----------------------------------------------------------------------
    def riser_s(self, k: int) -> float:
        """``s`` of riser ``k`` [m]."""
        self._check_index(k, self.steps - 1, "riser")
        return self.start_m + k * self.tread_length_m

    def riser(self, k: int) -> tuple[np.ndarray, np.ndarray]:
        """(2,) bottom and (2,) top corner points ``(s, z)`` of the flat part of riser ``k``.

        The top is the sharp edge (``r = 0``) or where the nosing arc begins.
        """
        s_k = self.riser_s(k)
        h, r = self.riser_height_m, self.nosing_radius_m
        return np.array([s_k, k * h]), np.array([s_k, (k + 1) * h - r])

    def tread(self, k: int) -> tuple[np.ndarray, np.ndarray]:
        """(2,) start and (2,) end points ``(s, z)`` of the flat part of tread ``k``.

        Tread 0 (the floor) starts at ``s = -inf``; tread ``steps`` (the landing) ends at
        ``s = +inf``. The start of treads ``k >= 1`` is where the nosing arc ends.
        """
        self._check_index(k, self.steps, "tread")
        z = k * self.riser_height_m
        s_from = -np.inf if k == 0 else self.riser_s(k - 1) + self.nosing_radius_m
        s_to = np.inf if k == self.steps else self.riser_s(k)
        return np.array([s_from, z]), np.array([s_to, z])

    def nosing_center(self, k: int) -> np.ndarray:
        """(2,) centre ``(s, z)`` of the nosing arc of riser ``k`` (the edge itself if r = 0)."""
        r = self.nosing_radius_m
        return np.array([self.riser_s(k) + r, (k + 1) * self.riser_height_m - r])

    def profile_segments(self) -> list[tuple[str, int, np.ndarray, np.ndarray, np.ndarray]]:
        """The flat faces in order along the profile.

        Returns
        -------
        list of ``(feature, index, start (2,), end (2,), outward normal (2,))``; the floor starts
        and the landing ends at infinity. Nosing arcs (if any) join each riser's top to the next
        tread's start: see :meth:`profile_arcs`.
        """
        out: list[tuple[str, int, np.ndarray, np.ndarray, np.ndarray]] = []
        for k in range(self.steps + 1):
            a, b = self.tread(k)
            out.append(("tread", k, a, b, _UP_2D.copy()))
            if k < self.steps:
                a, b = self.riser(k)
                out.append(("riser", k, a, b, _RISER_NORMAL_2D.copy()))
        return out

    def profile_arcs(self) -> list[tuple[int, np.ndarray, float]]:
        """Nosing arcs as ``(riser index, centre (2,), radius [m])``; quarter circles from angle
        pi (on the riser) to pi/2 (on the tread). Empty for sharp edges."""
        if self.nosing_radius_m == 0.0:
            return []
        return [(k, self.nosing_center(k), self.nosing_radius_m) for k in range(self.steps)]

    def tread_height(self, s: float) -> float:
        """Step function: height of the tread above ``s`` [m]; at a riser ``s`` the upper tread."""
        risers_s = [self.riser_s(k) for k in range(self.steps)]
        return int(np.searchsorted(risers_s, s, side="right")) * self.riser_height_m

    def surface_height(self, s: float) -> float:
        """Top of the profile above ``s`` [m] (the tread, or the nosing arc near an edge).

        At a riser ``s`` the vertical line contains the riser; this returns its top: the upper
        tread height for a sharp edge, the start of the nosing arc (``(k+1) h - r``) otherwise.
        """
        z = self.tread_height(s)
        r = self.nosing_radius_m
        if r > 0.0 and s >= self.start_m:
            k = round(z / self.riser_height_m) - 1
            ahead = s - self.riser_s(k)  # 0 <= ahead; on the arc while ahead < r
            if ahead < r:
                # r^2 - (ahead - r)^2 = ahead (2 r - ahead): exact at the riser (ahead = 0)
                z = float(self.nosing_center(k)[1] + np.sqrt(ahead * (2.0 * r - ahead)))
        return z

    # -- closest point ---------------------------------------------------------------------------
    def query_2d(self, s: float, z: float, include_floor: bool = True) -> ProfileQuery:
        """Closest profile point, outward normal and signed distance of ``(s, z)`` [m].

        With ``include_floor=False`` the floor (tread 0) is left out and the foot of riser 0 is
        a free end (feature ``"end"``); the distance is then unsigned in effect (used for the
        stair block of a finite-width stair).
        """
        return self._closest(float(s), float(z), include_floor)

    def signed_distance_2d(self, s: float, z: float) -> float:
        """Signed distance [m] of ``(s, z)`` from the profile, positive in the air."""
        return self.query_2d(s, z).signed_distance

    def _closest(self, s: float, z: float, include_floor: bool) -> ProfileQuery:
        """Nearest admissible feature (Voronoi test per feature; faces first on exact ties).

        A point within ``EDGE_NORMAL_TOL_M`` of a sharp edge or a concave corner is reported on
        that edge or corner, with the bisector normal ``(-1, 1) / sqrt(2)``.
        """
        best: ProfileQuery | None = None
        for candidate in self._candidates(s, z, include_floor):
            on_vertex = (
                candidate.feature in ("edge", "corner")
                and abs(candidate.signed_distance) <= EDGE_NORMAL_TOL_M
            )
            if on_vertex:
                best = candidate
                break
            if best is None or abs(candidate.signed_distance) < abs(best.signed_distance):
                best = candidate
        assert best is not None  # the features cover the whole plane
        return ProfileQuery(
            best.point, best.normal, float(best.signed_distance), best.feature, best.index
        )

    def _candidates(self, s: float, z: float, include_floor: bool) -> Iterator[ProfileQuery]:
        h, r = self.riser_height_m, self.nosing_radius_m
        p = np.array([s, z])
        # faces: treads (horizontal) and risers (vertical), exact closest points
        for k in range(0 if include_floor else 1, self.steps + 1):
            a, b = self.tread(k)
            if a[0] <= s <= b[0]:
                yield ProfileQuery(np.array([s, a[1]]), _UP_2D.copy(), z - a[1], "tread", k)
        for k in range(self.steps):
            a, b = self.riser(k)
            if a[1] <= z <= b[1]:
                yield ProfileQuery(
                    np.array([a[0], z]), _RISER_NORMAL_2D.copy(), a[0] - s, "riser", k
                )
        # nosing arcs, or sharp convex edges
        for k in range(self.steps):
            c = self.nosing_center(k)
            v = p - c
            dist = float(np.hypot(v[0], v[1]))
            if v[0] > 0.0 or v[1] < 0.0:
                continue  # outside the quarter's angular range [pi/2, pi]
            if r > 0.0:
                n = v / dist if dist > 0.0 else _BISECTOR_2D.copy()
                yield ProfileQuery(c + r * n, n, dist - r, "nosing", k)
            else:
                n = v / dist if dist > EDGE_NORMAL_TOL_M else _BISECTOR_2D.copy()
                yield ProfileQuery(c.copy(), n, dist, "edge", k)
        # concave corners at the feet of the risers (closest only from inside the solid)
        for k in range(0 if include_floor else 1, self.steps):
            c = np.array([self.riser_s(k), k * h])
            v = p - c
            if v[0] >= 0.0 and v[1] <= 0.0:
                dist = float(np.hypot(v[0], v[1]))
                n = -v / dist if dist > EDGE_NORMAL_TOL_M else _BISECTOR_2D.copy()
                yield ProfileQuery(c, n, -dist, "corner", k)
        if not include_floor:
            c = np.array([self.start_m, 0.0])
            v = p - c
            if v[1] <= 0.0:
                dist = float(np.hypot(v[0], v[1]))
                n = v / dist if dist > EDGE_NORMAL_TOL_M else _BISECTOR_2D.copy()
                yield ProfileQuery(c, n, dist, "end", 0)

    def _check_index(self, k: int, k_max: int, what: str) -> None:
        if not 0 <= k <= k_max:
            raise IndexError(f"{what} index {k} out of range 0..{k_max}")
