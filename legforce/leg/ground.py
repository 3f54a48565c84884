"""The ground under the leg: the terrain's 2-D profile in the leg's plane (world x forward,
y = world z up), as a C1 curve ``G(s)`` of its arc length ``s`` made of lines and arcs.

``plane``: its line of intersection with the plane y_world = 0. ``stairs`` (climbing along +x):
the first riser's top, its nosing arc and the tread above ("over a step edge"). Other kinds have
no exact profile in the leg's plane and are refused. The hip's path follows the ground's
``base`` line (``y = b0 + b1 x``): the slope for a plane, the tread's height for stairs.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from legforce.core.errors import TerrainInputError

__all__ = ["Ground", "ground_of_terrain"]


@dataclass(frozen=True)
class _Piece:
    """A line (``curvature == 0``) or an arc of the path, from arc length ``s0`` on."""

    s0: float
    start: np.ndarray
    angle0: float  # tangent angle at the start [rad]
    curvature: float  # signed [1/m], CCW turn positive


@dataclass(frozen=True)
class Ground:
    """A ground path; the first and last pieces extend as straight lines beyond their ends.

    Attributes
    ----------
    name
        Terrain name.
    mu
        The terrain's friction coefficient (the leg's own ``mu`` is used for margins).
    base
        ``(b0, b1)``: the line ``y = b0 + b1 x`` the hip path is referred to.
    target_s
        Arc length of the intended first contact [m].
    """

    name: str
    pieces: tuple[_Piece, ...]
    base: tuple[float, float]
    target_s: float
    mu: float | None = None

    def evaluate(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``G(s)`` (2, n) [m], unit tangent ``tau`` (2, n) and signed curvature (n,) [1/m]."""
        s = np.atleast_1d(np.asarray(s, dtype=float))
        starts = np.array([p.s0 for p in self.pieces])
        k = np.clip(np.searchsorted(starts, s, side="right") - 1, 0, len(self.pieces) - 1)
        out_G = np.empty((2, s.size))
        out_t = np.empty((2, s.size))
        out_k = np.empty(s.size)
        for i, p in enumerate(self.pieces):
            sel = k == i
            if not np.any(sel):
                continue
            ds = s[sel] - p.s0
            last = i == len(self.pieces) - 1
            kap = p.curvature
            if kap != 0.0 and last:
                kap = 0.0  # (the path never ends on an arc)
            th = p.angle0 + kap * ds
            out_t[:, sel] = np.stack([np.cos(th), np.sin(th)])
            out_k[sel] = kap
            if kap == 0.0:
                out_G[:, sel] = p.start[:, None] + np.stack([np.cos(th), np.sin(th)]) * ds
            else:
                c0 = p.start + np.array([-np.sin(p.angle0), np.cos(p.angle0)]) / kap
                out_G[:, sel] = c0[:, None] + np.stack([np.sin(th), -np.cos(th)]) / kap
        return out_G, out_t, out_k


def _plane(terrain) -> Ground:
    n = np.asarray(terrain.unit_normal, dtype=float)
    p0 = np.asarray(terrain.point, dtype=float)
    if n[2] <= 1e-9:
        raise TerrainInputError(
            f"terrain {terrain.name}: the plane has no ground line in the leg's plane (its "
            f"normal {n.round(6).tolist()} must point up, n_z > 0)"
        )
    c = float(n @ p0)
    b0, b1 = c / n[2], -n[0] / n[2]
    angle = float(np.arctan(b1))
    piece = _Piece(0.0, np.array([0.0, b0]), angle, 0.0)
    return Ground(terrain.name, (piece,), (b0, b1), 0.0, getattr(terrain, "mu", None))


def _stairs(terrain) -> Ground:
    profile = terrain.profile
    d = np.asarray(terrain.along_unit, dtype=float)
    azimuth = float(np.degrees(np.arctan2(d[1], d[0])))
    if abs(azimuth) > 1e-9:
        raise TerrainInputError(
            f"terrain {terrain.name}: the stairs climb at azimuth {azimuth:g} deg; the leg's "
            "plane is x-z, so they must climb along +x (uphill_azimuth_deg: 0)"
        )
    ox, oz = float(terrain.origin[0]), float(terrain.origin[2])
    h, r = profile.riser_height_m, max(profile.nosing_radius_m, 0.0)
    x_riser = ox + profile.riser_s(0)
    riser = _Piece(-(h - r), np.array([x_riser, oz]), 0.5 * np.pi, 0.0)
    pieces = [riser]
    if r > 0.0:
        pieces.append(_Piece(0.0, np.array([x_riser, oz + h - r]), 0.5 * np.pi, -1.0 / r))
        tread_s0 = 0.5 * np.pi * r
    else:
        tread_s0 = 0.0
    pieces.append(_Piece(tread_s0, np.array([x_riser + r, oz + h]), 0.0, 0.0))
    # the intended first contact: on the nosing where its tangent is 30 degrees up
    target = (np.pi / 3.0) * r if r > 0.0 else 0.0
    return Ground(terrain.name, tuple(pieces), (oz + h, 0.0), target, getattr(terrain, "mu", None))


def ground_of_terrain(terrain) -> Ground:
    """The :class:`Ground` of a loaded terrain.

    Raises
    ------
    TerrainInputError
        The terrain has no profile in the leg's plane (kinds other than plane and stairs, a
        vertical plane, stairs not climbing along +x).
    """
    from legforce.terrain.plane import Plane
    from legforce.terrain.stairs import Stairs

    if isinstance(terrain, Plane):
        return _plane(terrain)
    if isinstance(terrain, Stairs):
        return _stairs(terrain)
    raise TerrainInputError(
        f"terrain {getattr(terrain, 'name', terrain)} ({type(terrain).__name__}) has no 2-D "
        "profile in the leg's plane; expected a plane or stairs climbing along +x"
    )
