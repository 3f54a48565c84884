"""The URDF's visual geometry of a robot, for the 3-D view.

Pinocchio reads the ``<visual>`` elements of the robot's URDF (the same text legforce's model
was built from, so joint ids agree) and its mesh loader (assimp, inside coal) reads every mesh
format a URDF uses (STL, DAE, OBJ, ...). Each mesh is thinned by vertex clustering on a grid
of :data:`CELL_SPAN_FRACTION` of the robot's span (shipped meshes carry up to a few hundred
thousand triangles; a view needs a few thousand) and sent once, in its joint's frame; every
frame of the scene then carries only each mesh's world pose.

A robot without a URDF (the modular ones) or whose visuals cannot be read is drawn as capsules
(:func:`legforce.view.scene.robot_solids`); the reason is logged. A mesh whose vertices are not
finite or lie farther than :data:`VISUAL_EXTENT_MAX_M` from their frame (a broken file, a
``<mesh scale>`` of 1e30) counts as unreadable. What the C++ readers (urdfdom, assimp) print on
the process's stderr is captured: logged at debug level when the visuals are read, the first
line joined to the warning when they are not.
"""

from __future__ import annotations

import logging
import re
from dataclasses import dataclass
from pathlib import Path
from xml.etree import ElementTree

import numpy as np
import pinocchio as pin

from legforce.core.errors import LegforceError
from legforce.core.limits import ROBOT_LENGTH_MAX_M
from legforce.core.reads import ReadFileOverwriteError, note_input
from legforce.robot.model import RobotModel
from legforce.robot.resources import check_mesh_uris
from legforce.robot.urdf_check import captured_stderr

__all__ = [
    "CELL_SPAN_FRACTION",
    "VisualMesh",
    "cluster_decimate",
    "note_visual_meshes",
    "visual_meshes",
    "visual_poses",
]

log = logging.getLogger(__name__)

#: Vertex-clustering cell, as a fraction of the robot's span.
CELL_SPAN_FRACTION = 1.0 / 150.0
#: Most triangles of all the meshes of a robot (the cell grows until they fit).
MAX_TRIANGLES = 40_000
#: Farthest a visual's vertex may lie from its frame [m]: a robot's lengths are within
#: ROBOT_LENGTH_MAX_M (legforce.core.limits); beyond, the mesh file or its URDF scale is wrong.
VISUAL_EXTENT_MAX_M = ROBOT_LENGTH_MAX_M


@dataclass(frozen=True)
class VisualMesh:
    """One visual of the URDF, as triangles in its parent joint's frame.

    Attributes
    ----------
    name
        Pinocchio's geometry object name (the link's name and an index).
    joint_id
        Pinocchio joint that carries it.
    joint_from_mesh
        Placement of the mesh in the joint frame (the URDF's visual ``origin``, composed with the
        link's placement).
    vertices_m
        (V, 3) vertices in the mesh's frame [m] (scale applied).
    triangles
        (T, 3) vertex indices.
    color
        (4,) RGBA of the URDF material (Pinocchio's default grey where none).
    """

    name: str
    joint_id: int
    joint_from_mesh: pin.SE3
    vertices_m: np.ndarray
    triangles: np.ndarray
    color: np.ndarray


def cluster_decimate(
    vertices: np.ndarray, triangles: np.ndarray, cell_m: float
) -> tuple[np.ndarray, np.ndarray]:
    """Thin a triangle mesh by vertex clustering: the vertices in each cubic cell of side
    ``cell_m`` merge into their mean; triangles that collapse, and repeats, are dropped.

    Returns the new ``(vertices, triangles)``; every new vertex lies within ``sqrt(3) cell_m``
    of the vertices it replaces."""
    vertices = np.asarray(vertices, dtype=float)
    triangles = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    if len(vertices) == 0 or len(triangles) == 0:
        return vertices.reshape(-1, 3), triangles
    keys = np.floor(vertices / cell_m).astype(np.int64)
    keys -= keys.min(axis=0)
    cell_index = np.ravel_multi_index(keys.T, keys.max(axis=0) + 1)  # one integer per cell
    _, inverse, counts = np.unique(cell_index, return_inverse=True, return_counts=True)
    merged = np.zeros((len(counts), 3))
    np.add.at(merged, inverse, vertices)
    merged /= counts[:, None]
    faces = inverse[triangles]
    alive = (
        (faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2]) & (faces[:, 0] != faces[:, 2])
    )
    faces = faces[alive]
    ordered = np.sort(faces, axis=1)
    n = len(merged)
    face_key = (ordered[:, 0] * n + ordered[:, 1]) * n + ordered[:, 2]  # n < 2e6: no overflow
    _, first = np.unique(face_key, return_index=True)
    faces = faces[np.sort(first)]
    used = np.unique(faces)
    remap = np.full(len(merged), -1, dtype=np.int64)
    remap[used] = np.arange(len(used))
    return merged[used], remap[faces]


def _urdf_and_dirs(robot: RobotModel) -> tuple[Path, list[Path]] | None:
    """The URDF file legforce built ``robot`` from and the folders its meshes resolve in
    (``package://`` and relative paths; ``None``: not a URDF robot)."""
    from legforce.robot.model import urdf_location

    if getattr(robot.spec, "kind", None) != "urdf":
        return None
    source_dir = Path(robot.source).parent if robot.source not in ("", "-") else Path.cwd()
    path, search = urdf_location(robot.spec, robot.source, source_dir)
    return path, [*search, path.parent]


def _urdf_text_and_dirs(robot: RobotModel) -> tuple[str, list[str], Path] | None:
    """The URDF text legforce built ``robot`` from, the folders ``package://`` resolves in and
    the URDF file (``None``: not a URDF robot)."""
    from legforce.robot.model import urdf_model_text

    found = _urdf_and_dirs(robot)
    if found is None:
        return None
    path, dirs = found
    return urdf_model_text(path).decode("utf-8"), [str(d) for d in dirs], path


def note_visual_meshes(robot: RobotModel) -> None:
    """Note every visual mesh file of the robot's URDF as read by the run
    (:mod:`legforce.core.reads`): the view reads them, through Pinocchio, which opens them itself.
    A URDF that cannot be read notes nothing (:func:`visual_meshes` logs why).

    Raises
    ------
    legforce.core.reads.ReadFileOverwriteError
        An output of the run is one of the meshes.
    """
    from legforce.robot.resources import urdf_meshes

    try:
        found = _urdf_and_dirs(robot)
        refs = urdf_meshes(*found, robot.source) if found is not None else []
    except ReadFileOverwriteError:
        raise
    except (LegforceError, OSError, ValueError, ElementTree.ParseError):
        return
    for ref in refs:
        if ref.role == "visual" and ref.path is not None:
            note_input(ref.path, "a visual mesh of the robot's URDF")


def _triangles_of(geometry) -> tuple[np.ndarray, np.ndarray] | None:
    """Vertices and triangles of a coal geometry (mesh or primitive), in its own frame."""
    import trimesh

    kind = type(geometry).__name__
    if hasattr(geometry, "num_tris"):
        vertices = np.asarray(geometry.vertices(), dtype=float).reshape(-1, 3)
        index = geometry.tri_indices
        faces = np.array(
            [(t[0], t[1], t[2]) for t in map(index, range(geometry.num_tris))], dtype=np.int64
        )
        return vertices, faces.reshape(-1, 3)
    if kind == "Box":
        solid = trimesh.creation.box(extents=2 * np.asarray(geometry.halfSide))
    elif kind == "Sphere":
        solid = trimesh.creation.icosphere(subdivisions=2, radius=geometry.radius)
    elif kind == "Cylinder":
        solid = trimesh.creation.cylinder(geometry.radius, 2 * geometry.halfLength, sections=24)
    elif kind == "Capsule":
        solid = trimesh.creation.capsule(2 * geometry.halfLength, geometry.radius, count=[12, 12])
    else:
        return None
    return np.asarray(solid.vertices, dtype=float), np.asarray(solid.faces, dtype=np.int64)


#: Visuals read, by URDF text and search folders: (geometry object, (vertices, triangles)).
#: Reading a robot's meshes takes seconds (go1: 7 s for 680,000 triangles); a gait or a
#: report in the same process reads them once.
_READ: dict[tuple[str, tuple[str, ...]], list] = {}
_READ_KEEP = 4
#: The thinned visuals, by URDF text, search folders and cell.
_THINNED: dict[tuple[str, tuple[str, ...], float], list] = {}


def _remember(cache: dict, key, value):
    """``cache[key] = value``, the oldest entries dropped beyond :data:`_READ_KEEP`."""
    while len(cache) >= _READ_KEEP:
        cache.pop(next(iter(cache)))
    cache[key] = value
    return value


def _build_geometry(robot: RobotModel, text: str, dirs: list[str]):
    """Pinocchio's visual geometry of the URDF text, the C++ readers' stderr captured: logged
    (debug) on success, its first line in the ``RuntimeError`` on failure."""
    failure = None
    with captured_stderr() as printed:
        try:
            geometry = pin.buildGeomFromUrdfString(
                robot.model, text, pin.GeometryType.VISUAL, None, dirs
            )
        except (RuntimeError, ValueError) as exc:
            failure = exc
    for line in printed:
        log.debug("robot %s: URDF visuals reader: %s", robot.name, line)
    if failure is not None:
        said = f"; {_cpp_message(printed[0])}" if printed else ""
        raise RuntimeError(f"{_cpp_message(str(failure))}{said}") from None
    return geometry


def _cpp_message(text: str) -> str:
    """A C++ library's message without its build location (coal's ``From file: ...; in
    function: ...; at line: ...; message: WHAT``, urdfdom's ``Error: WHAT at line N in FILE``),
    on one line."""
    text = " ".join(text.split())
    found = re.search(r"\bmessage: (.*)", text)
    text = found.group(1) if found else text
    text = re.sub(r"\s*at line \d+ in \S+", "", text)
    return text.removeprefix("Error:").strip(" ;")


def _unusable(obj, vertices: np.ndarray) -> str | None:
    """Why a visual's vertices cannot be drawn (None: they can)."""
    scale = " ".join(f"{v:g}" for v in np.asarray(obj.meshScale, dtype=float))
    mesh = Path(obj.meshPath).name if getattr(obj, "meshPath", "") else "a primitive"
    if not np.all(np.isfinite(vertices)):
        return f"visual {obj.name} ({mesh}, scale {scale}): non-finite vertex coordinates"
    far = float(np.abs(vertices).max(initial=0.0))
    if far > VISUAL_EXTENT_MAX_M:
        return (
            f"visual {obj.name} ({mesh}, scale {scale}): a vertex {far:.3g} m from its frame, "
            f"at most {VISUAL_EXTENT_MAX_M:g} m expected (the mesh's units or its scale)"
        )
    return None


def _read_visuals(robot: RobotModel, text: str, dirs: list[str]) -> list:
    """Every drawable visual: (geometry object, (vertices, triangles)); ``ValueError`` for a
    visual whose vertices are not finite or too far (:func:`_unusable`)."""
    key = (text, tuple(dirs))
    if key in _READ:
        return _READ[key]
    geometry = _build_geometry(robot, text, dirs)
    raw = []
    for obj in geometry.geometryObjects:
        shape = _triangles_of(obj.geometry)
        if shape is None or len(shape[1]) == 0:
            log.info("robot %s: visual %s (%s) not drawn", robot.name, obj.name, type(obj.geometry))
            continue
        why = _unusable(obj, shape[0])
        if why is not None:
            raise ValueError(why)
        raw.append((obj.copy(), shape))
    return _remember(_READ, key, raw)


def visual_meshes(robot: RobotModel, span_m: float) -> list[VisualMesh] | None:
    """The robot's URDF visuals, thinned for the view (``None``: the robot has no URDF, or its
    visuals cannot be read; the reason is logged).

    Raises
    ------
    DescriptionError
        A mesh's ``package://`` URI leaves its package (``package://pkg/../../x``): refused,
        not read (:func:`legforce.robot.resources.check_mesh_uris`).
    """
    try:
        found = _urdf_text_and_dirs(robot)
    except (LegforceError, OSError, ValueError) as exc:
        log.info("robot %s: URDF visuals not read (%s); drawn as capsules", robot.name, exc)
        return None
    if found is None:
        return None
    text, dirs, path = found
    check_mesh_uris(text, path.name, robot.source)
    note_visual_meshes(robot)
    try:
        raw = _read_visuals(robot, text, dirs)
    except (RuntimeError, ValueError) as exc:
        log.warning("robot %s: URDF visuals not read (%s); drawn as capsules", robot.name, exc)
        return None
    if not raw:
        return None
    cell = CELL_SPAN_FRACTION * span_m
    key = (text, tuple(dirs), cell)
    if key not in _THINNED:
        _remember(_THINNED, key, _thinned(raw, cell))
    return _THINNED[key]


def _thinned(raw: list, cell: float) -> list[VisualMesh]:
    """The visuals thinned on a grid of ``cell`` [m], coarser until :data:`MAX_TRIANGLES`."""
    while True:  # primitives (a few hundred triangles each) are kept as built
        thinned = [
            cluster_decimate(v, f, cell) if hasattr(obj.geometry, "num_tris") else (v, f)
            for obj, (v, f) in raw
        ]
        if sum(len(f) for _, f in thinned) <= MAX_TRIANGLES:
            break
        cell *= 1.5
    return [
        VisualMesh(
            obj.name,
            int(obj.parentJoint),
            pin.SE3(obj.placement),
            v,
            f,
            np.asarray(obj.meshColor, dtype=float),
        )
        for (obj, _), (v, f) in zip(raw, thinned, strict=True)
        if len(f)
    ]


def visual_poses(robot: RobotModel, q: np.ndarray, meshes: list[VisualMesh]) -> np.ndarray:
    """(n, 7) world pose of each mesh at configuration ``q``: position [m] and quaternion
    ``x, y, z, w`` (three.js's and Pinocchio's order)."""
    data = robot.model.createData()
    pin.forwardKinematics(robot.model, data, q)
    out = np.empty((len(meshes), 7))
    for k, mesh in enumerate(meshes):
        pose = data.oMi[mesh.joint_id] * mesh.joint_from_mesh
        out[k, :3] = pose.translation
        out[k, 3:] = pin.Quaternion(pose.rotation).coeffs()
    return out
