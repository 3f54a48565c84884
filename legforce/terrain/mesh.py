"""Triangle-mesh terrain (STL, OBJ, PLY) read through trimesh.

Terrain meshes are usually open patches (a scanned or generated piece of ground, not a closed
solid), so inside/outside does not come from a containment test: it comes from the closest
triangle's face normal. Faces are taken with the file's winding, flipped as a whole if their
area-weighted mean normal points down, so that the ground's faces point up into the air.

Closest point, normal and sign
------------------------------
The closest point ``c`` of a query point ``p`` is exact: :func:`trimesh.triangles.closest_point`
on the candidate triangles that a k-d tree of the triangle centroids cannot rule out (every
triangle whose centroid lies within ``d0 + r_max`` of ``p``, with ``d0`` the distance to the
triangle of the nearest centroid and ``r_max`` the largest centroid-to-vertex distance).
The normal is the face normal of the closest triangle and the signed distance is
``sign((p - c) . n_face) |p - c|``.

When ``c`` is on an edge or a vertex several triangles are equally close (within
``MESH_TIE_TOL_M``). The choice between them:

* ``p`` off the surface: the tied face whose normal is most aligned with ``p - c`` (largest
  ``|(p - c) . n| / |p - c|``); its sign is the sign of the distance. Above a convex ridge this
  face has a positive dot product, so the sign is right whenever the two faces' normals make an
  angle below 180 degrees (not a folded-over sheet).
* ``p`` on the surface: the tied face with the most upward normal (largest ``n_z``; the lowest
  face index on a further tie), the natural support face for a foot resting on an edge.

The reported normal is therefore always a face normal, not the distance-field gradient
``(p - c) / |p - c|`` (which differs from it at edges and vertices); a contact on an edge gets the
normal of one of its faces.

Vertical projection casts a vertical ray: the triangles whose xy projection contains the query's
``(x, y)`` (a k-d tree of the centroids' xy, then barycentric coordinates in xy) give the heights
where the vertical line meets the mesh. (trimesh's own ray casters need ``rtree``, which
legforce does not depend on.)
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np
from scipy.spatial import cKDTree

from legforce.core import validation
from legforce.core.constants import MESH_BARYCENTRIC_TOL, MESH_TIE_TOL_M
from legforce.core.description import FileName, real
from legforce.core.errors import DescriptionError, TerrainInputError
from legforce.core.limits import (
    MESH_MAX_BYTES,
    MESH_MAX_FACES,
    SCALE_MAX,
    SCALE_MIN,
    TERRAIN_EXTENT_MAX_M,
)
from legforce.core.reads import ReadFileOverwriteError, note_input
from legforce.terrain.spec import TerrainSpecBase, Vec3, check_data_file, check_extent
from legforce.terrain.surface import Surface, SurfaceQuery

__all__ = ["MESH_SUFFIXES", "Spec", "TriangleMesh", "build", "read_mesh"]

#: file suffixes accepted for ``file``
MESH_SUFFIXES = (".stl", ".obj", ".ply")


class Spec(TerrainSpecBase):
    """Keys of a ``mesh`` terrain file."""

    kind: Literal["mesh"]
    file: FileName = validation.Field(
        description="STL, OBJ or PLY file, relative to the YAML's folder"
    )
    scale: real(ge=SCALE_MIN, le=SCALE_MAX) = validation.Field(
        1.0, description="factor on the vertex coordinates [-]"
    )
    translate: Vec3 = validation.Field(
        (0.0, 0.0, 0.0), description="offset added after scaling [m]"
    )


@dataclass(frozen=True, kw_only=True)
class TriangleMesh(Surface):
    """Triangle-mesh surface, outward normals from the face winding (see the module notes).

    Attributes
    ----------
    vertices_m
        (V, 3) vertex positions, world [m].
    faces
        (F, 3) vertex indices of each triangle, counter-clockwise seen from the air.
    """

    vertices_m: np.ndarray
    faces: np.ndarray
    triangles_m: np.ndarray = field(init=False, repr=False, compare=False)
    face_normals: np.ndarray = field(init=False, repr=False, compare=False)
    _centroid_tree: cKDTree = field(init=False, repr=False, compare=False)
    _centroid_xy_tree: cKDTree = field(init=False, repr=False, compare=False)
    _max_radius_m: float = field(init=False, repr=False, compare=False)
    _max_radius_xy_m: float = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        triangles = self.vertices_m[self.faces]
        cross = np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
        centroids = triangles.mean(axis=1)
        offsets = triangles - centroids[:, None, :]
        for name, value in (
            ("triangles_m", triangles),
            ("face_normals", cross / np.linalg.norm(cross, axis=1, keepdims=True)),
            ("_centroid_tree", cKDTree(centroids)),
            ("_centroid_xy_tree", cKDTree(centroids[:, :2])),
            ("_max_radius_m", float(np.linalg.norm(offsets, axis=2).max())),
            ("_max_radius_xy_m", float(np.linalg.norm(offsets[:, :, :2], axis=2).max())),
        ):
            object.__setattr__(self, name, value)

    # -- closest point ---------------------------------------------------------------------------
    def closest_face(self, point_world: np.ndarray) -> tuple[int, np.ndarray, float]:
        """Index of the chosen closest triangle, the (3,) closest point and the signed distance.

        The tie rule on edges and vertices is the one of the module notes.
        """
        import trimesh  # lazy: ~0.9 s to import

        p = np.asarray(point_world, dtype=float)
        _, nearest = self._centroid_tree.query(p)
        first = trimesh.triangles.closest_point(self.triangles_m[[nearest]], p[None, :])[0]
        radius = float(np.linalg.norm(p - first)) + self._max_radius_m + MESH_TIE_TOL_M
        candidates = np.array(self._centroid_tree.query_ball_point(p, radius), dtype=int)
        points = trimesh.triangles.closest_point(
            self.triangles_m[candidates], np.repeat(p[None, :], len(candidates), axis=0)
        )
        offsets = p - points
        distances = np.linalg.norm(offsets, axis=1)
        tied = np.flatnonzero(distances <= distances.min() + MESH_TIE_TOL_M)
        normals = self.face_normals[candidates[tied]]
        dots = np.einsum("ij,ij->i", offsets[tied], normals)
        if distances[tied].min() > MESH_TIE_TOL_M:
            scores = np.abs(dots) / distances[tied]
        else:
            scores = normals[:, 2]
        order = np.lexsort((candidates[tied], -scores))  # best score, then lowest face index
        chosen = tied[order[0]]
        sign = -1.0 if dots[order[0]] < 0.0 else 1.0
        return int(candidates[chosen]), points[chosen], sign * float(distances[chosen])

    def _query(self, point_world: np.ndarray) -> SurfaceQuery:
        face, point, signed_distance = self.closest_face(point_world)
        return SurfaceQuery(point, self.face_normals[face].copy(), signed_distance)

    # -- vertical ray -----------------------------------------------------------------------------
    def vertical_hits(self, x: float, y: float) -> np.ndarray:
        """(k,) sorted heights [m] where the vertical line through ``(x, y)`` meets the mesh.

        Triangles seen edge-on from above (vertical faces) are skipped.
        """
        q = np.array([x, y], dtype=float)
        radius = self._max_radius_xy_m + MESH_BARYCENTRIC_TOL
        candidates = np.array(self._centroid_xy_tree.query_ball_point(q, radius), dtype=int)
        if candidates.size == 0:
            return np.empty(0)
        tri = self.triangles_m[candidates]
        a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
        e1, e2, rel = b[:, :2] - a[:, :2], c[:, :2] - a[:, :2], q - a[:, :2]
        det = e1[:, 0] * e2[:, 1] - e2[:, 0] * e1[:, 1]
        usable = np.abs(det) > 0.0
        det = np.where(usable, det, 1.0)
        l1 = (rel[:, 0] * e2[:, 1] - e2[:, 0] * rel[:, 1]) / det
        l2 = (e1[:, 0] * rel[:, 1] - rel[:, 0] * e1[:, 1]) / det
        l0 = 1.0 - l1 - l2
        tol = -MESH_BARYCENTRIC_TOL
        hit = usable & (l0 >= tol) & (l1 >= tol) & (l2 >= tol)
        z = l0 * a[:, 2] + l1 * b[:, 2] + l2 * c[:, 2]
        return np.sort(z[hit])

    def height(self, x: float, y: float) -> float:
        """Highest point of the mesh above ``(x, y)`` [m].

        Raises
        ------
        TerrainInputError
            The vertical line misses the mesh (outside its xy footprint).
        """
        hits = self.vertical_hits(x, y)
        if hits.size == 0:
            raise TerrainInputError(
                f"terrain {self.name}: the vertical line through x={x:.4g}, y={y:.4g} m misses "
                f"the mesh (xy bounds {self._xy_bounds()})"
            )
        return float(hits[-1])

    def project_vertical(self, point_world, max_travel_m: float = 50.0) -> np.ndarray:
        """First mesh point below (from the air) or above (from the solid) ``point_world``.

        Raises
        ------
        TerrainInputError
            No such point within ``max_travel_m``.
        """
        p = np.asarray(point_world, dtype=float)
        hits = self.vertical_hits(float(p[0]), float(p[1]))
        if self.signed_distance(p) >= 0.0:
            ahead = hits[hits <= p[2] + MESH_TIE_TOL_M]
            z = ahead[-1] if ahead.size else None
        else:
            ahead = hits[hits >= p[2] - MESH_TIE_TOL_M]
            z = ahead[0] if ahead.size else None
        if z is None or abs(z - p[2]) > max_travel_m:
            raise TerrainInputError(
                f"terrain {self.name}: the vertical line through x={p[0]:.4g}, y={p[1]:.4g} m "
                f"does not meet the mesh within {max_travel_m:g} m "
                f"(xy bounds {self._xy_bounds()})"
            )
        return np.array([p[0], p[1], float(z)])

    def _xy_bounds(self) -> str:
        lo, hi = self.vertices_m[:, :2].min(axis=0), self.vertices_m[:, :2].max(axis=0)
        return f"x in [{lo[0]:.4g}, {hi[0]:.4g}], y in [{lo[1]:.4g}, {hi[1]:.4g}] m"


# -- reading ------------------------------------------------------------------------------------
def _noting_resolver(path: Path):
    """trimesh's resolver of the files a mesh names (an OBJ's materials and their textures),
    each file it opens noted as read by the run (:mod:`legforce.core.reads`)."""
    from trimesh.resolvers import FilePathResolver

    class NotingResolver(FilePathResolver):
        def absolute(self, name: str) -> Path:
            found = Path(super().absolute(name))
            if found.is_file():  # trimesh reads the first candidate name that exists
                note_input(found, "a file the terrain mesh names")
            return found

    return NotingResolver(str(path))


def read_mesh(path: Path, source: str) -> tuple[np.ndarray, np.ndarray]:
    """(V, 3) vertices and (F, 3) faces of a mesh file, degenerate faces removed.

    Raises
    ------
    DescriptionError
        (key ``file``) missing file, unsupported suffix, or not a triangle mesh.
    """
    if path.suffix.lower() not in MESH_SUFFIXES:
        raise DescriptionError(
            source, "file", f"{path.name}: expected one of {', '.join(MESH_SUFFIXES)} files"
        )
    check_data_file(path, source, "mesh file", MESH_MAX_BYTES)
    import trimesh  # lazy: ~0.9 s to import

    def not_a_mesh(why: str) -> DescriptionError:
        return DescriptionError(source, "file", f"{path.name} is not a triangle mesh ({why})")

    note_input(path, "the terrain mesh")
    try:  # processed (vertices merged) once checked: trimesh drops non-finite ones silently
        loaded = trimesh.load(path, force="mesh", process=False, resolver=_noting_resolver(path))
    except ReadFileOverwriteError:  # a material or texture file the mesh names is an output
        raise
    except Exception as exc:  # trimesh's loaders raise many unrelated types on a bad file
        raise not_a_mesh(f"{type(exc).__name__}: {exc}") from None
    if not isinstance(loaded, trimesh.Trimesh):
        raise not_a_mesh(f"trimesh read a {type(loaded).__name__}")
    if len(loaded.faces) == 0:
        raise not_a_mesh("no faces")
    if len(loaded.faces) > MESH_MAX_FACES:
        raise DescriptionError(
            source,
            "file",
            f"{path.name} has {len(loaded.faces)} triangles; at most {MESH_MAX_FACES} are "
            "supported (load time and memory grow with the triangles)",
        )
    _check_raw_vertices(np.asarray(loaded.vertices, dtype=float), path, source)
    loaded.process()
    vertices = np.asarray(loaded.vertices, dtype=float)
    faces = np.asarray(loaded.faces, dtype=np.int64)
    faces = _non_degenerate(vertices, faces)
    if len(faces) == 0:
        raise not_a_mesh("every face is degenerate")
    return vertices, faces


#: Largest |coordinate| of a mesh file's vertices [file units]: those the smallest ``scale``
#: (SCALE_MIN) brings within TERRAIN_EXTENT_MAX_M; larger ones (a float overflow of the
#: exporter) are refused before trimesh merges them (it rounds them to integers).
RAW_EXTENT_MAX = TERRAIN_EXTENT_MAX_M / SCALE_MIN


def _check_raw_vertices(vertices: np.ndarray, path: Path, source: str) -> None:
    """Refuse (key ``file``) a mesh file with non-finite vertices or beyond RAW_EXTENT_MAX."""
    if not np.all(np.isfinite(vertices)):
        raise DescriptionError(
            source, "file", f"{path.name} is not a triangle mesh (non-finite vertex coordinates)"
        )
    highest = float(np.abs(vertices).max(initial=0.0))
    if highest > RAW_EXTENT_MAX:
        raise DescriptionError(
            source,
            "file",
            f"{path.name}: a vertex reaches |coordinate| = {highest:.6g}; at most "
            f"{RAW_EXTENT_MAX:g} expected (the terrain extent {TERRAIN_EXTENT_MAX_M:g} m at the "
            f"smallest scale {SCALE_MIN:g})",
        )


def _non_degenerate(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """The faces of non-zero area (whose unit normal exists)."""
    triangles = vertices[faces]
    cross = np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
    return faces[np.linalg.norm(cross, axis=1) > 0.0]


def orient_up(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """(F, 3) faces, winding reversed if their area-weighted mean normal points down."""
    triangles = vertices[faces]
    cross = np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
    return faces[:, ::-1].copy() if cross[:, 2].sum() < 0.0 else faces


def build(spec: Spec, source_dir: Path, default_name: str, source: str) -> TriangleMesh:
    """Build a :class:`TriangleMesh` from a validated ``mesh`` spec."""
    vertices, faces = read_mesh(source_dir / spec.file, source)
    vertices = vertices * spec.scale + np.asarray(spec.translate, dtype=float)
    reached = f"the scaled and translated vertices of {spec.file} reach |coordinate|"
    check_extent(vertices, source, "scale", reached)
    faces = _non_degenerate(vertices, faces)  # again: scaling can flush tiny faces to zero area
    if len(faces) == 0:
        raise DescriptionError(source, "scale", f"every face of {spec.file} is degenerate")
    return TriangleMesh(
        **spec.common(default_name), vertices_m=vertices, faces=orient_up(vertices, faces)
    )
