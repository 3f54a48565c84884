"""The 3-D scene of a stance or a gait: what ``legforce view`` draws, as plain data.

A scene is a JSON-ready dictionary (format ``legforce-scene/1``, SI units: metres and newtons,
world frame, z up) that ``legforce/view/assets/viewer.js`` renders with three.js. It holds the
terrain patch once and one *frame* per stance (one for ``view``, one per instant for
``view --gait``). Each frame carries what the robot is and what holds it up:

* the robot as simple solids: the platform (the convex hull of its hips and body joints),
  a capsule per leg segment between consecutive joint origins, a sphere at each joint and at
  each sole (of the foot's ``radius``, or a small marker);
* every support contact: its point, contact frame (t1, t2, n), friction cone (``mu``), force
  (world, the terrain on the foot) and friction state;
* the support polygon, the centre of mass and its projection along gravity onto the polygon's
  plane, and the static stability margin;
* the equilibrium residual of the forces.

The arrow scale (metres per newton) is one for the whole scene, so arrows of different
instants compare; the viewer draws a scale bar of a round force on the screen, its length
recomputed at every zoom (an arrow standing in the scene would shrink to a dash far away).
"""

from __future__ import annotations

import itertools
import logging
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from legforce.core.errors import LegforceError
from legforce.robot.model import RobotModel
from legforce.stance.placement import Placement
from legforce.terrain.surface import Surface

__all__ = [
    "SCENE_FORMAT",
    "FrameInput",
    "build_scene",
    "camera_of",
    "frame_input_of_instant",
    "frame_input_of_solution",
    "robot_solids",
]

log = logging.getLogger(__name__)

SCENE_FORMAT = "legforce-scene/1"

#: Longest arrow, as a fraction of the scene's span (the feet's largest horizontal extent).
ARROW_SPAN_FRACTION = 0.35
#: Longest arrow, in foot radii at least (a wheel's or a large ball's arrows clear the foot).
ARROW_SOLE_RADII = 3.0
#: Friction-cone height and contact-frame axis length, as fractions of the span.
CONE_SPAN_FRACTION = 0.10
AXIS_SPAN_FRACTION = 0.06
#: Leg capsule radius as a fraction of the span where the leg has no section to size it.
CAPSULE_SPAN_FRACTION = 0.014
#: Platform thickness (half) as a fraction of the span, where the body joints lie in a plane.
PLATE_SPAN_FRACTION = 0.02
#: Segments shorter than this are not drawn (coincident joint origins) [m].
SHORTEST_SEGMENT_M = 1e-6
#: Decimals kept in the URDF meshes' vertices (10 um, far below their thinning cell) [m]
MESH_DECIMALS = 5
#: Significant digits kept in the page's numbers (a metre to 10 nm, a 100 N force to 1 uN).
DIGITS = 8


@dataclass(frozen=True)
class FrameInput:
    """One stance to draw: the placement, the forces on its support feet and what to say.

    Attributes
    ----------
    placement
        The placed robot (``None``: the instant could not be placed; only its message shows).
    forces_world_N
        Support foot name -> (3,) force of the terrain on the foot, world [N].
    states
        Foot name -> friction state shown beside it (``stick``, ``slip``, ``lift``, ...).
    label
        The frame's caption (method, time).
    time_s
        Gait time [s] (``None`` for a single stance).
    residual
        Equilibrium residual as a fraction of the weight (``None``: not solved).
    failure
        Why the instant has no forces (``None``: it has).
    notes
        Lines that explain a surprising answer (:func:`legforce.report.notes.force_notes`),
        shown under the frame's force table.
    """

    placement: Placement | None
    forces_world_N: Mapping[str, np.ndarray]
    states: Mapping[str, str] = field(default_factory=dict)
    label: str = ""
    time_s: float | None = None
    residual: float | None = None
    failure: str | None = None
    notes: Sequence[str] = ()


def frame_input_of_solution(
    placement: Placement, solution, label: str = "", notes: Sequence[str] = ()
) -> FrameInput:
    """The frame of one solved stance (a :class:`~legforce.forces.solution.ForceSolution`),
    with ``notes`` under its table."""
    from legforce.forces.solution import foot_state

    return FrameInput(
        placement=placement,
        forces_world_N=solution.forces_world_by_foot,
        states={f.name: foot_state(f) for f in solution.feet},
        label=label or f"{solution.method} method",
        residual=float(solution.residual.relative),
        notes=tuple(notes),
    )


def frame_input_of_instant(instant, method: str) -> FrameInput:
    """The frame of one gait instant (a :class:`~legforce.gait.instant.GaitInstant`)."""
    states = {}
    for name in instant.support:
        if instant.slip.get(name):
            states[name] = "slip"
        elif instant.normal.get(name, 0.0) < 0:
            states[name] = "lift-off"
        else:
            states[name] = "ok"
    residual = None if instant.failure else float(instant.residual)
    return FrameInput(
        placement=instant.placement,
        forces_world_N={k: np.asarray(v, dtype=float) for k, v in instant.forces_world_N.items()},
        states=states,
        label=f"{method} method, t = {instant.time:.3f} s",
        time_s=float(instant.time),
        residual=residual,
        failure=instant.failure,
    )


# -- the robot as solids --------------------------------------------------------------------------


def _capsule_radius_m(robot: RobotModel, foot_name: str, span_m: float) -> float:
    """Drawn radius of a leg's segments: half the section's outer size where a section gives
    it, else a fraction of the scene span."""
    outer = []
    for section in robot.foot(foot_name).sections:
        shape = getattr(section, "section", None) or {}
        sizes = [float(shape[k]) for k in ("outer_diameter", "d", "b", "h") if k in shape]
        if sizes:
            outer.append(max(sizes))
    if outer:
        return 0.5 * float(np.median(outer))
    return CAPSULE_SPAN_FRACTION * span_m


def robot_solids(placement: Placement, span_m: float) -> dict[str, object]:
    """The robot at ``placement`` as solids, world frame [m].

    Returns
    -------
    dict
        ``body``: the platform's convex-hull vertices and triangles; ``capsules``: leg segments
        ``{"a", "b", "radius", "foot"}``; ``joints``: spheres ``{"center", "radius"}`` at the
        leg joints; ``soles``: spheres at the soles.
    """
    robot, q = placement.robot, placement.q
    model, data = robot.model, robot.model.createData()
    pin.framesForwardKinematics(model, data, q)
    leg_ids: set[int] = set()
    capsules, joints, soles = [], [], []
    hips = []
    for foot in robot.feet:
        chain = [model.getJointId(name) for name in foot.leg_joints]  # hip first
        leg_ids.update(chain)
        radius = _capsule_radius_m(robot, foot.name, span_m)
        points = [data.oMi[j].translation.copy() for j in chain]
        points.append(data.oMf[foot.frame_id].translation.copy())
        hips.append(points[0])
        for a, b in itertools.pairwise(points):
            if np.linalg.norm(b - a) > SHORTEST_SEGMENT_M:
                capsules.append({"a": a, "b": b, "radius": radius, "foot": foot.name})
        for p in points[:-1]:
            joints.append({"center": p, "radius": 1.35 * radius})
        sole_radius = foot.sole_m if foot.sole_m > 0 else 1.2 * radius
        sole_center = data.oMf[foot.frame_id].translation.copy()
        if foot.sole_m <= 0:  # a point foot: the marker's bottom is the sole
            n = _foot_normal(placement, foot.name)
            sole_center = sole_center + sole_radius * n
        soles.append({"center": sole_center, "radius": sole_radius, "foot": foot.name})
    body_points = [
        data.oMi[j].translation.copy() for j in range(1, model.njoints) if j not in leg_ids
    ]
    body = _platform(np.array(hips + body_points), placement.base_rotation, span_m)
    return {"body": body, "capsules": capsules, "joints": joints, "soles": soles}


def _foot_normal(placement: Placement, foot_name: str) -> np.ndarray:
    for f in placement.feet:
        if f.name == foot_name:
            return np.asarray(f.contact.normal, dtype=float)
    return np.array([0.0, 0.0, 1.0])  # pragma: no cover (every foot is placed)


def _platform(points_world: np.ndarray, base_rotation: np.ndarray, span_m: float) -> dict:
    """Convex hull of the hips and body joints, thickened along the base's z axis by
    :data:`PLATE_SPAN_FRACTION` of the span (the points usually lie in one plane)."""
    from scipy.spatial import ConvexHull, QhullError

    half = PLATE_SPAN_FRACTION * span_m
    z_axis = base_rotation[:, 2]
    y_axis = base_rotation[:, 1]
    x_axis = base_rotation[:, 0]
    offsets = [s * half * z_axis for s in (-1.0, 1.0)]
    # a small square around each point keeps the hull solid when the points lie on a line
    corners = [u * half * x_axis + v * half * y_axis for u in (-1, 1) for v in (-1, 1)]
    cloud = np.array([p + o + c for p in points_world for o in offsets for c in corners])
    try:
        hull = ConvexHull(cloud)
    except QhullError:  # pragma: no cover (the corners make the cloud solid)
        return {"vertices": [], "triangles": []}
    used = np.unique(hull.simplices)
    remap = {int(old): new for new, old in enumerate(used)}
    triangles = []
    centroid = cloud[used].mean(axis=0)
    for simplex in hull.simplices:
        a, b, c = (remap[int(i)] for i in simplex)
        # outward winding (three.js faces are front-facing counter-clockwise)
        pa, pb, pc = cloud[simplex]
        if np.dot(np.cross(pb - pa, pc - pa), pa - centroid) < 0:
            b, c = c, b
        triangles.append([a, b, c])
    return {"vertices": cloud[used], "triangles": triangles}


# -- contacts, polygon, centre of mass ------------------------------------------------------------


def _contacts(frame: FrameInput) -> list[dict[str, object]]:
    placement = frame.placement
    assert placement is not None
    out = []
    for foot in placement.feet:
        if not foot.support:
            continue
        c = foot.contact
        force = frame.forces_world_N.get(foot.name)
        out.append(
            {
                "foot": foot.name,
                "point": np.asarray(foot.position, dtype=float),
                "t1": c.t1,
                "t2": c.t2,
                "normal": c.normal,
                "mu": float(foot.mu),
                "force_N": None if force is None else np.asarray(force, dtype=float),
                "state": frame.states.get(foot.name, ""),
            }
        )
    return out


def _support(frame: FrameInput) -> dict[str, object]:
    """Support polygon (counter-clockwise seen from above), centre of mass, its projection along
    gravity onto the polygon's mean plane, and the static stability margin [m]."""
    from legforce.stability.margins import stance_stability

    placement = frame.placement
    assert placement is not None
    com = placement.robot.center_of_mass(placement.q)
    gravity = np.asarray(placement.surface.gravity, dtype=float)
    down = gravity / np.linalg.norm(gravity)
    if len(placement.support) < 3:
        ground = np.array([f.position for f in placement.support_contacts])
        level = ground.mean(axis=0) if len(ground) else com
        projection = com + down * float(np.dot(level - com, down))
        return {"polygon": [], "com": com, "com_projection": projection, "ssm_m": None}
    report = stance_stability(placement)
    polygon = np.asarray(report.polygon_points, dtype=float)
    level = polygon.mean(axis=0)
    projection = com + down * float(np.dot(level - com, down))
    return {
        "polygon": polygon,
        "com": com,
        "com_projection": projection,
        "ssm_m": float(report.margins["ssm"].value),
    }


def _frame(frame: FrameInput, span_m: float, meshes=None) -> dict[str, object]:
    out: dict[str, object] = {
        "label": frame.label,
        "time_s": frame.time_s,
        "residual": frame.residual,
        "failure": frame.failure,
        "notes": list(frame.notes),
    }
    if frame.placement is None:
        return out
    if meshes:  # the URDF's visuals stand for the robot: only their poses change per frame
        from legforce.view.meshes import visual_poses

        placement = frame.placement
        out["robot"] = {"mesh_poses": visual_poses(placement.robot, placement.q, meshes)}
    else:
        out["robot"] = robot_solids(frame.placement, span_m)
    out["contacts"] = _contacts(frame)
    out.update(_support(frame))
    return out


# -- the whole scene ------------------------------------------------------------------------------


def _span_m(frames: Sequence[FrameInput]) -> float:
    """Largest horizontal extent of the feet over every placed frame [m] (at least 0.1)."""
    points = [f.position for fr in frames if fr.placement for f in fr.placement.feet]
    if not points:
        return 1.0
    xy = np.asarray(points)[:, :2]
    return max(float(np.ptp(xy, axis=0).max()), 0.1)


def longest_arrow_m(robot: RobotModel, span_m: float) -> float:
    """Length of the scene's longest force arrow [m]: :data:`ARROW_SPAN_FRACTION` of the span,
    or :data:`ARROW_SOLE_RADII` foot radii where that is longer."""
    return max(ARROW_SPAN_FRACTION * span_m, ARROW_SOLE_RADII * float(robot.sole_offsets.max()))


def _largest_force_N(frames: Sequence[FrameInput]) -> float:
    norms = [
        float(np.linalg.norm(v))
        for fr in frames
        for v in fr.forces_world_N.values()
        if v is not None
    ]
    finite = [n for n in norms if np.isfinite(n)]
    return max(finite, default=0.0)


def _drawn_points(frames: list[dict], visuals) -> list[np.ndarray]:
    """Points of the drawn robot that the opening view must hold: the platform's hull and the
    capsule ends of every frame, and each URDF mesh's vertices at the first frame."""
    out = []
    for frame in frames:
        solids = frame.get("robot")
        if not solids or "body" not in solids:
            continue
        if len(solids["body"]["vertices"]):
            out.append(np.asarray(solids["body"]["vertices"]))
        out += [np.array([c["a"], c["b"]]) for c in solids["capsules"]]
    first = next((f for f in frames if f.get("robot") and "mesh_poses" in f["robot"]), None)
    if first is not None and visuals:
        for mesh, pose in zip(visuals, first["robot"]["mesh_poses"], strict=True):
            rotation = pin.Quaternion(np.asarray(pose[3:])).toRotationMatrix()
            out.append(mesh.vertices_m @ rotation.T + pose[:3])
    return out


def camera_of(points_world: np.ndarray, span_m: float) -> dict[str, object]:
    """The opening view: from the front right, above, at a distance that frames ``points``.

    Returns ``position``, ``target`` [m], ``up`` and the vertical field of view ``fov_deg``:
    a three.js ``PerspectiveCamera`` looking at ``target`` (the tests project points with the
    same numbers to find them in a screenshot)."""
    lo, hi = points_world.min(axis=0), points_world.max(axis=0)
    target = 0.5 * (lo + hi)
    radius = max(0.5 * float(np.linalg.norm(hi - lo)), 0.5 * span_m)
    direction = np.array([1.0, -1.35, 0.95])
    direction /= np.linalg.norm(direction)
    fov_deg = 40.0
    distance = 1.15 * radius / np.tan(np.radians(0.5 * fov_deg))
    return {
        "position": target + distance * direction,
        "target": target,
        "up": np.array([0.0, 0.0, 1.0]),
        "fov_deg": fov_deg,
    }


def build_scene(
    robot: RobotModel,
    surface: Surface,
    frames: Sequence[FrameInput],
    title: str,
    terrain_cells: int = 110,
    meshes: bool = True,
) -> dict[str, object]:
    """The scene of ``frames`` (one stance, or the instants of a gait) on ``surface``.

    Parameters
    ----------
    robot, surface
        What stands where (every frame's placement is of this robot on this surface).
    frames
        The stances, in order.
    title
        Caption of the page.
    terrain_cells
        Grid cells along the longer side of the sampled terrain patch.
    meshes
        Draw a URDF robot's visual meshes (:mod:`legforce.view.meshes`) where they can be read;
        ``False``, or a robot without them: capsules.

    Returns
    -------
    dict
        JSON-ready (after :func:`legforce.view.html.scene_json`): ``format``, ``title``,
        ``units``, ``scale`` (``m_per_N``, the cone's and the axes' lengths), ``camera``,
        ``terrain`` (``positions``, ``triangles``), ``meshes`` (the URDF visuals in their
        own frames, or empty), ``frames``.
    """
    from legforce.view.meshes import visual_meshes
    from legforce.view.terrain_patch import terrain_patch

    if not frames:
        raise ValueError("a scene needs at least one frame")
    span = _span_m(frames)
    largest = _largest_force_N(frames)
    m_per_N = longest_arrow_m(robot, span) / largest if largest > 0 else 0.0
    visuals = visual_meshes(robot, span) if meshes else None
    built = [_frame(f, span, visuals) for f in frames]
    placed = [f for f in frames if f.placement is not None]
    feet = np.array([ft.position for f in placed for ft in f.placement.feet])  # type: ignore[union-attr]
    bodies = np.array([f.placement.q[:3] for f in placed])  # type: ignore[union-attr]
    cloud = (
        np.vstack([feet, bodies, *_drawn_points(built, visuals)])
        if len(placed)
        else np.zeros((1, 3))
    )
    margin = 0.45 * span
    lo = cloud[:, :2].min(axis=0) - margin
    hi = cloud[:, :2].max(axis=0) + margin
    try:
        patch = terrain_patch(surface, lo, hi, terrain_cells)
    except LegforceError as exc:  # pragma: no cover (a terrain that cannot be sampled at all)
        log.warning("terrain %s not drawn: %s", surface.name, exc)
        patch = {"positions": np.zeros((0, 3)), "triangles": []}
    return {
        "format": SCENE_FORMAT,
        "title": title,
        "robot": robot.name,
        "terrain_name": surface.name,
        "units": {"length": "m", "force": "N", "frame": "world, z up"},
        "span_m": span,
        "scale": {
            "m_per_N": m_per_N,
            "cone_height_m": CONE_SPAN_FRACTION * span,
            "axis_length_m": AXIS_SPAN_FRACTION * span,
        },
        "camera": camera_of(cloud, span),
        "terrain": patch,
        "meshes": [
            {
                "name": m.name,
                "vertices": np.round(m.vertices_m, MESH_DECIMALS),
                "triangles": m.triangles,
                "color": m.color,
            }
            for m in visuals or []
        ],
        "frames": built,
    }
