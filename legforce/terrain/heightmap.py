"""Height-map terrain: z = f(x, y) from a grid of heights, bicubic spline interpolation.

The grid file (CSV or ``.npy``) holds heights [m] (times ``z_scale``): row ``i`` is
``y = y_min + i (y_max - y_min) / (ny - 1)``, column ``j`` is ``x = x_min + j (x_max - x_min) /
(nx - 1)``; so the first row is ``y_min`` and the first column ``x_min``. CSV lines starting with
``#`` and blank lines are skipped. The surface is the interpolating bicubic spline of
:class:`scipy.interpolate.RectBivariateSpline` (``s = 0``); its exact first and second
derivatives feed the Newton closest-point search of :mod:`legforce.terrain.graph`.

The surface exists only over the grid's xy extent: a query point outside it raises
:class:`~legforce.core.errors.TerrainInputError`, and so does a query whose closest point would lie
outside (near the border of the map).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np
from scipy.interpolate import RectBivariateSpline

from legforce.core import validation
from legforce.core.constants import HEIGHTMAP_MIN_POINTS
from legforce.core.description import FileName, real
from legforce.core.errors import DescriptionError, TerrainInputError
from legforce.core.limits import (
    HEIGHTMAP_MAX_BYTES,
    HEIGHTMAP_MAX_CELLS,
    SCALE_MAX,
    SCALE_MIN,
)
from legforce.core.reads import note_input, read_input_text
from legforce.core.text import is_number
from legforce.terrain.graph import graph_normal, graph_query
from legforce.terrain.spec import Interval, TerrainSpecBase, check_data_file, check_extent
from legforce.terrain.surface import Surface, SurfaceQuery, graph_projection

__all__ = ["HeightMap", "Spec", "build", "read_grid"]

#: What a height map's grid file is, in the output guard's messages (:mod:`legforce.core.reads`).
GRID_READ = "the height-map grid"


class Spec(TerrainSpecBase):
    """Keys of a ``heightmap`` terrain file."""

    kind: Literal["heightmap"]
    file: FileName = validation.Field(
        description="CSV or .npy grid of z, relative to the YAML's folder"
    )
    x: Interval = validation.Field(description="[min, max] x extent of the grid [m]")
    y: Interval = validation.Field(description="[min, max] y extent of the grid [m]")
    z_scale: real(ge=-SCALE_MAX, le=SCALE_MAX) = validation.Field(
        1.0, description="factor on z [-]"
    )

    @validation.field_validator("z_scale")
    @classmethod
    def _not_zero(cls, value: float) -> float:
        if value == 0.0:
            raise ValueError("z_scale must not be 0")
        if abs(value) < SCALE_MIN:
            raise ValueError(f"|z_scale| must be at least {SCALE_MIN:g}, got {value!r}")
        return value


@dataclass(frozen=True, kw_only=True)
class HeightMap(Surface):
    """Bicubic-spline height map over a rectangle of the xy plane.

    Attributes
    ----------
    x_range_m, y_range_m
        (min, max) extent of the grid [m].
    heights_m
        (ny, nx) grid heights [m] (already multiplied by ``z_scale``); row = y, column = x.
    """

    x_range_m: tuple[float, float]
    y_range_m: tuple[float, float]
    heights_m: np.ndarray
    _spline: RectBivariateSpline = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        ny, nx = self.heights_m.shape
        x = np.linspace(*self.x_range_m, nx)
        y = np.linspace(*self.y_range_m, ny)
        object.__setattr__(self, "_spline", RectBivariateSpline(x, y, self.heights_m.T, s=0))

    # -- the function and its derivatives ---------------------------------------------------
    def contains_xy(self, x: float, y: float) -> bool:
        """Whether ``(x, y)`` [m] lies within the grid's extent (borders included)."""
        (x0, x1), (y0, y1) = self.x_range_m, self.y_range_m
        return x0 <= x <= x1 and y0 <= y <= y1

    def _check_xy(self, x: float, y: float, what: str) -> None:
        if not self.contains_xy(x, y):
            raise TerrainInputError(
                f"terrain {self.name}: {what} x={x:.6g}, y={y:.6g} m lies outside the height "
                f"map's extent x in [{self.x_range_m[0]:g}, {self.x_range_m[1]:g}], "
                f"y in [{self.y_range_m[0]:g}, {self.y_range_m[1]:g}] m"
            )

    def evaluate(self, x: float, y: float) -> tuple[float, float, float, float, float, float]:
        """``(f, f_x, f_y, f_xx, f_xy, f_yy)`` of the spline at ``(x, y)`` [m].

        Raises
        ------
        TerrainInputError
            ``(x, y)`` is outside the grid's extent.
        """
        self._check_xy(x, y, "the closest point")
        spline = self._spline
        orders = ((0, 0), (1, 0), (0, 1), (2, 0), (1, 1), (0, 2))
        values = (float(spline.ev(x, y, dx=dx, dy=dy)) for dx, dy in orders)
        return tuple(values)  # type: ignore[return-value]

    # -- Surface protocol ---------------------------------------------------------------------
    def _query(self, point_world: np.ndarray) -> SurfaceQuery:
        self._check_xy(float(point_world[0]), float(point_world[1]), "the point")
        return graph_query(point_world, self.evaluate, self.name)

    def height(self, x: float, y: float) -> float:
        """Spline height z(x, y) [m]; raises :class:`TerrainInputError` outside the extent."""
        self._check_xy(x, y, "the point")
        return float(self._spline.ev(x, y))

    def normal_at_xy(self, x: float, y: float) -> np.ndarray:
        """(3,) outward unit normal of the surface point above ``(x, y)``."""
        self._check_xy(x, y, "the point")
        f = self.evaluate(x, y)
        return graph_normal(f[1], f[2])

    def project_vertical(self, point_world, max_travel_m: float = 50.0) -> np.ndarray:
        """``(x, y, z(x, y))``: the surface point on the vertical line (exact for a graph)."""
        return graph_projection(self, point_world, max_travel_m)


# -- reading the grid ------------------------------------------------------------------------
def read_grid(path: Path, source: str) -> np.ndarray:
    """Read a (ny, nx) grid of heights from a CSV or ``.npy`` file.

    Raises
    ------
    DescriptionError
        (key ``file``) the file is missing, unreadable, ragged, non-numeric, not finite or has
        fewer than ``HEIGHTMAP_MIN_POINTS`` points along an axis.
    """
    check_data_file(path, source, "height map file", HEIGHTMAP_MAX_BYTES)
    note_input(path, GRID_READ)
    grid = _read_npy(path, source) if path.suffix.lower() == ".npy" else _read_csv(path, source)
    if grid.ndim != 2 or min(grid.shape) < HEIGHTMAP_MIN_POINTS:
        raise DescriptionError(
            source,
            "file",
            f"height map {path.name} must be a 2-D grid of at least {HEIGHTMAP_MIN_POINTS} x "
            f"{HEIGHTMAP_MIN_POINTS} values for bicubic interpolation, got shape {grid.shape}",
        )
    _check_cells(grid.shape, path, source)
    if not np.all(np.isfinite(grid)):
        raise DescriptionError(source, "file", f"height map {path.name} has non-finite values")
    return grid


def _check_cells(shape: tuple[int, ...], path: Path, source: str) -> None:
    cells = int(np.prod(shape))
    if cells > HEIGHTMAP_MAX_CELLS:
        raise DescriptionError(
            source,
            "file",
            f"height map {path.name} has {cells} cells (shape {shape}); at most "
            f"{HEIGHTMAP_MAX_CELLS} are supported (load and query time grow with the grid)",
        )


def _read_npy(path: Path, source: str) -> np.ndarray:
    try:
        header = np.load(path, allow_pickle=False, mmap_mode="r")
        _check_cells(tuple(getattr(header, "shape", ())), path, source)
        grid = np.load(path, allow_pickle=False)
    except (OSError, ValueError) as exc:
        raise DescriptionError(source, "file", f"cannot read {path.name} as .npy ({exc})") from None
    if not np.issubdtype(grid.dtype, np.number) or np.iscomplexobj(grid):
        raise DescriptionError(source, "file", f"{path.name} holds {grid.dtype}, not real numbers")
    return np.asarray(grid, dtype=float)


def _read_csv(path: Path, source: str) -> np.ndarray:
    try:
        text = read_input_text(path, GRID_READ)
    except (OSError, UnicodeDecodeError) as exc:
        raise DescriptionError(source, "file", f"cannot read {path.name} ({exc})") from None
    rows: list[list[float]] = []
    for line_number, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        if not stripped or stripped.startswith("#"):
            continue
        cells = [cell.strip() for cell in stripped.split(",")]
        try:
            rows.append([float(cell) for cell in cells])
        except ValueError:
            bad = next(c for c in cells if not is_number(c))
            raise DescriptionError(
                source, "file", f"{path.name} line {line_number}: {bad!r} is not a number"
            ) from None
        if len(rows[-1]) != len(rows[0]):
            raise DescriptionError(
                source,
                "file",
                f"{path.name} line {line_number}: ragged grid, {len(rows[-1])} values where the "
                f"first row has {len(rows[0])}",
            )
        if len(rows) * len(rows[0]) > HEIGHTMAP_MAX_CELLS:  # refuse before reading it all
            raise DescriptionError(
                source,
                "file",
                f"height map {path.name} has more than {HEIGHTMAP_MAX_CELLS} cells by line "
                f"{line_number}; at most {HEIGHTMAP_MAX_CELLS} are supported (load and query "
                "time grow with the grid)",
            )
    if not rows:
        raise DescriptionError(source, "file", f"{path.name} holds no values")
    return np.array(rows, dtype=float)


def build(spec: Spec, source_dir: Path, default_name: str, source: str) -> HeightMap:
    """Build a :class:`HeightMap` from a validated ``heightmap`` spec."""
    grid = read_grid(source_dir / spec.file, source) * spec.z_scale
    check_extent(grid, source, "file", f"height map {spec.file} times z_scale reaches |z|")
    return HeightMap(
        **spec.common(default_name),
        x_range_m=(float(spec.x[0]), float(spec.x[1])),
        y_range_m=(float(spec.y[0]), float(spec.y[1])),
        heights_m=grid,
    )
