"""Static stability margins of a stance, side by side (seed 001, section 5).

The support polygon is the convex hull of the support feet projected along gravity onto the plane
through the centre of mass perpendicular to gravity (so on a slope the projection follows
gravity, not the surface normal). Margins, each with its critical edge:

* ``ssm``: the McGhee-Frank / Hirose static stability margin, the signed shortest distance from
  the projected centre of mass to the polygon's edges (positive inside) [m];
* ``longitudinal``: the distance from the projected centre of mass to the polygon boundary along
  the walking direction, the smaller of ahead and behind [m];
* ``energy``: the Messuri-Klein energy stability margin, the least work ``m g h`` that tips the
  robot over a support edge [J], and ``energy_normalized``: that height ``h`` [m]. For an edge
  through ``p`` with unit axis ``e`` and ``R`` the part of ``c - p`` perpendicular to ``e``:
  ``h = |R| cos(psi) - R . z`` with ``z`` up and ``psi`` the inclination of the edge;
* ``force_angle``: the Papadopoulos-Rey force-angle measure ``min_i theta_i |d_i| |f_r|`` with
  the net force ``f_r`` (weight and external loads) and moment ``n_r`` on the centre of mass [N m].

Geometry comes from scipy.spatial (ConvexHull).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from legforce.core.errors import AnalysisError, PlacementError
from legforce.core.vec import cross3

__all__ = [
    "Margin",
    "StabilityReport",
    "stability_margins",
    "stance_stability",
    "support_margins_batch",
]


@dataclass(frozen=True)
class Margin:
    """A margin's value [SI] and the support edge that decides it (foot names, in order)."""

    value: float
    critical_edge: tuple[str, str]
    unit: str

    def to_dict(self) -> dict[str, object]:
        return {"value": self.value, "unit": self.unit, "critical_edge": list(self.critical_edge)}


@dataclass(frozen=True)
class StabilityReport:
    """Support polygon (feet in counter-clockwise order seen from above) and the margins."""

    com: np.ndarray
    polygon_feet: tuple[str, ...]
    polygon_points: np.ndarray  # (k, 3) the feet, world [m]
    margins: dict[str, Margin]

    @property
    def stable(self) -> bool:
        """Statically stable: the centre of mass inside the support polygon (``ssm > 0``) and
        the whole load's force angle positive about every edge (the external load's force and
        moment included: a load can tip a stance whose centre of mass is inside)."""
        return self.margins["ssm"].value > 0 and self.margins["force_angle"].value > 0

    def to_dict(self) -> dict[str, object]:
        return {
            "com": self.com.tolist(),
            "support_polygon": [
                {"foot": f, "point": p.tolist()}
                for f, p in zip(self.polygon_feet, self.polygon_points, strict=True)
            ],
            "stable": self.stable,
            "margins": {name: m.to_dict() for name, m in self.margins.items()},
        }


def _frame(gravity: np.ndarray, heading: np.ndarray) -> np.ndarray:
    """Rows e1 (heading, horizontal), e2, z (up) of a gravity-aligned frame."""
    z = -np.asarray(gravity, dtype=float) / np.linalg.norm(gravity)
    e1 = heading - heading.dot(z) * z
    if np.linalg.norm(e1) < 1e-9:
        e1 = np.array([1.0, 0.0, 0.0]) - z[0] * z
    e1 /= np.linalg.norm(e1)
    return np.array([e1, cross3(z, e1), z])


def stability_margins(
    feet: dict[str, np.ndarray],
    com: np.ndarray,
    mass: float,
    gravity: np.ndarray,
    heading: np.ndarray | None = None,
    external_force: np.ndarray | None = None,
    external_moment: np.ndarray | None = None,
) -> StabilityReport:
    """All margins of a stance.

    Parameters
    ----------
    feet
        Support foot name -> (3,) point, world [m].
    com
        (3,) centre of mass [m].
    mass
        Total mass [kg].
    gravity
        (3,) gravity vector [m/s^2].
    heading
        (3,) walking direction (default world x).
    external_force, external_moment
        Extra force [N] at the centre of mass and moment [N m] about it (force-angle measure).

    Raises
    ------
    PlacementError
        Fewer than 3 support feet: the margins are undefined.
    AnalysisError
        The support feet are collinear seen along gravity (a degenerate polygon).
    """
    if len(feet) < 3:
        raise PlacementError(
            f"stability margins need at least 3 support feet, got {len(feet)} "
            f"({', '.join(feet) or 'none'}): the support polygon is undefined"
        )
    names = list(feet)
    points = np.array([feet[n] for n in names], dtype=float)
    com = np.asarray(com, dtype=float)
    frame = _frame(
        gravity, np.array([1.0, 0.0, 0.0]) if heading is None else np.asarray(heading, float)
    )
    plan = (points - com) @ frame[:2].T  # (n, 2) plan coordinates relative to the com
    try:
        hull = ConvexHull(plan)
    except QhullError:
        raise AnalysisError(
            f"support feet {', '.join(names)} are collinear seen along gravity: no support polygon"
        ) from None
    order = list(hull.vertices)  # counter-clockwise in (e1, e2) = seen from above
    ring = plan[order]
    edges = [(order[k], order[(k + 1) % len(order)]) for k in range(len(order))]
    edge_names = [(names[a], names[b]) for a, b in edges]
    margins = {
        "ssm": _ssm(ring, edge_names),
        "longitudinal": _longitudinal(ring, edge_names),
    }
    z = frame[2]
    weight = mass * np.linalg.norm(gravity)
    inward = _edge_distances(ring)
    heights = []
    for (a, b), side in zip(edges, inward, strict=True):
        axis = points[b] - points[a]
        axis /= np.linalg.norm(axis)
        R = (com - points[a]) - (com - points[a]).dot(axis) * axis
        rise = np.linalg.norm(R) * np.sqrt(max(0.0, 1.0 - axis.dot(z) ** 2)) - R.dot(z)
        heights.append(rise if side >= 0 else -rise)  # beyond an edge the fall releases energy
    k = int(np.argmin(heights))
    margins["energy"] = Margin(float(weight * heights[k]), edge_names[k], "J")
    margins["energy_normalized"] = Margin(float(heights[k]), edge_names[k], "m")
    force = mass * np.asarray(gravity, dtype=float)
    if external_force is not None:
        force = force + external_force
    moment = np.zeros(3) if external_moment is None else np.asarray(external_moment, dtype=float)
    margins["force_angle"] = _force_angle(points, com, edges, edge_names, force, moment)
    return StabilityReport(com, tuple(names[i] for i in order), points[order], margins)


def _edge_distances(ring: np.ndarray) -> list[float]:
    """Signed distances of the origin (the projected com) from each edge, positive inside."""
    distances = []
    for k in range(len(ring)):
        a, b = ring[k], ring[(k + 1) % len(ring)]
        edge = b - a
        # inward normal of a counter-clockwise polygon: the edge turned left
        inward = np.array([-edge[1], edge[0]]) / np.linalg.norm(edge)
        distances.append(float(-a.dot(inward)))
    return distances


def _ssm(ring: np.ndarray, edge_names: list[tuple[str, str]]) -> Margin:
    """Signed distance from the projected com to the counter-clockwise polygon (edge nearest)."""
    distances = _edge_distances(ring)
    k = int(np.argmin(distances))
    return Margin(distances[k], edge_names[k], "m")


def _longitudinal(ring: np.ndarray, edge_names: list[tuple[str, str]]) -> Margin:
    """Distance along +-e1 from the origin to the boundary, the smaller one (negative outside)."""
    best: tuple[float, int] | None = None
    for k in range(len(ring)):
        a, b = ring[k], ring[(k + 1) % len(ring)]
        if abs(b[1] - a[1]) < 1e-15:
            continue
        t = -a[1] / (b[1] - a[1])
        if -1e-12 <= t <= 1 + 1e-12:
            x = a[0] + t * (b[0] - a[0])
            if best is None or abs(x) < abs(best[0]):
                best = (x, k)
    if best is None:
        return Margin(-np.inf, edge_names[0], "m")
    inside = _ssm(ring, edge_names).value > 0
    value = float(abs(best[0]) if inside else -abs(best[0]))
    return Margin(value, edge_names[best[1]], "m")


def _force_angle(
    points: np.ndarray,
    com: np.ndarray,
    edges: list[tuple[int, int]],
    edge_names: list[tuple[str, str]],
    force: np.ndarray,
    moment: np.ndarray,
) -> Margin:
    """Papadopoulos-Rey force-angle stability measure [N m], smallest over the tip-over axes."""
    values = []
    magnitude = np.linalg.norm(force)
    for a, b in edges:
        axis = points[b] - points[a]
        axis /= np.linalg.norm(axis)
        projector = np.eye(3) - np.outer(axis, axis)
        arm = projector @ (points[b] - com)  # from the com to the axis, perpendicular
        f_axis = projector @ force
        n_axis = np.outer(axis, axis) @ moment
        arm_unit = arm / np.linalg.norm(arm)
        effective = f_axis + cross3(arm_unit, n_axis) / np.linalg.norm(arm)
        f_unit = effective / np.linalg.norm(effective)
        theta = float(np.arccos(np.clip(f_unit.dot(arm_unit), -1.0, 1.0)))
        # positive while the effective force passes inside the axis (stable side)
        sign = 1.0 if cross3(f_unit, arm_unit).dot(axis) < 0 else -1.0
        d = -arm + arm.dot(f_unit) * f_unit
        values.append(sign * theta * np.linalg.norm(d) * magnitude)
    k = int(np.argmin(values))
    return Margin(float(values[k]), edge_names[k], "N m")


def stance_stability(placement, load=None) -> StabilityReport:
    """The margins of a placed stance: its support feet, Pinocchio centre of mass and mass, the
    terrain's gravity, the base's heading, and an optional external load for the force angle."""
    robot = placement.robot
    com = robot.center_of_mass(placement.q)
    feet = {f.name: f.position for f in placement.support_contacts}
    force = moment = None
    if load is not None:
        force = load.force
        moment = cross3(load.point - com, load.force) + load.moment
    return stability_margins(
        feet,
        com,
        robot.mass,
        placement.surface.gravity,
        heading=placement.base_rotation[:, 0],
        external_force=force,
        external_moment=moment,
    )


def support_margins_batch(
    points: np.ndarray,
    com: np.ndarray,
    gravity: np.ndarray,
    heading: np.ndarray,
    tie_m: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The ``ssm`` and ``energy_normalized`` margins of N stances with n support feet at once.

    The same definitions as :func:`stability_margins`. The convex hull comes from testing every
    ordered pair of feet ``(a, b)``: a counter-clockwise hull edge has every other foot strictly
    on its left in plan. Where a foot lies within ``tie_m`` of the line of two others (three
    feet of one side of a hexapod in a row, say), that test and Qhull may disagree on the hull,
    so those stances take Qhull's hull as :func:`stability_margins` does.

    Parameters
    ----------
    points
        (N, n, 3) support feet, world [m].
    com
        (N, 3) centres of mass [m].
    gravity
        (3,) gravity vector [m/s^2].
    heading
        (N, 3) walking directions.
    tie_m
        Plan distance below which a foot counts as on the line of two others [m].

    Returns
    -------
    ssm
        (N,) signed distance from the projected centre of mass to the polygon [m].
    energy_normalized
        (N,) the energy stability margin divided by the weight [m].
    undecided
        (N,) stances without a support polygon (collinear or coincident feet: Qhull fails).
    """
    n = points.shape[1]
    z = -np.asarray(gravity, dtype=float) / np.linalg.norm(gravity)
    e1 = heading - (heading @ z)[:, None] * z
    vertical = np.linalg.norm(e1, axis=1) < 1e-9
    e1[vertical] = np.array([1.0, 0.0, 0.0]) - z[0] * z
    e1 /= np.linalg.norm(e1, axis=1, keepdims=True)
    e2 = np.cross(z, e1)
    relative = points - com[:, None, :]
    plan = np.stack([np.einsum("nfi,ni->nf", relative, e) for e in (e1, e2)], axis=-1)
    pairs = np.array([(i, j) for i in range(n) for j in range(n) if i != j])
    a, b = pairs[:, 0], pairs[:, 1]
    edge = plan[:, b] - plan[:, a]  # (N, P, 2)
    length = np.linalg.norm(edge, axis=-1)
    offsets = plan[:, None, :, :] - plan[:, a, None, :]  # (N, P, n, 2) every foot from a
    with np.errstate(divide="ignore", invalid="ignore"):
        left = (edge[..., None, 0] * offsets[..., 1] - edge[..., None, 1] * offsets[..., 0]) / (
            length[..., None]
        )
        distance = (plan[:, a, 0] * edge[..., 1] - plan[:, a, 1] * edge[..., 0]) / length
    others = np.ones((len(a), n), dtype=bool)
    others[np.arange(len(a)), a] = others[np.arange(len(a)), b] = False
    hull = np.all((left > 0) | ~others, axis=-1)  # (N, P)
    tied = (
        np.any((np.abs(left) < tie_m) & others, axis=(1, 2))
        | np.any(length < tie_m, axis=1)
        | (hull.sum(axis=1) < 3)
    )
    undecided = np.zeros(len(points), dtype=bool)
    pair_index = np.full((n, n), -1)
    pair_index[a, b] = np.arange(len(a))
    for k in np.flatnonzero(tied):
        try:
            order = ConvexHull(plan[k]).vertices
        except QhullError:
            undecided[k] = True
            continue
        hull[k] = False
        hull[k, pair_index[order, np.roll(order, -1)]] = True
    axis = points[:, b] - points[:, a]
    axis /= np.linalg.norm(axis, axis=-1, keepdims=True)
    arm = com[:, None, :] - points[:, a]
    R = arm - np.einsum("npi,npi->np", arm, axis)[..., None] * axis
    rise = np.linalg.norm(R, axis=-1) * np.sqrt(np.maximum(0.0, 1.0 - (axis @ z) ** 2)) - R @ z
    height = np.where(distance >= 0, rise, -rise)
    ssm = np.where(hull, distance, np.inf).min(axis=1)
    energy_normalized = np.where(hull, height, np.inf).min(axis=1)
    return ssm, energy_normalized, undecided
