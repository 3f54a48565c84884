"""Generate the shipped terrain data ``terrain/heightmap_grid.csv`` and ``terrain/rubble.stl``.

Deterministic: every random number comes from ``numpy.random.default_rng`` with the fixed seeds
below, and the files are written with fixed formats (CSV with 6 decimals, binary STL of float32
with a fixed header), so running this again reproduces the committed files byte for byte
(``tests/test_terrain_heightmap.py`` and ``tests/test_terrain_mesh.py`` check it).

The numbers are chosen by legforce to be plausible test terrain for a hexapod about 0.6 m wide;
they do not come from the seed papers.

* Height map: 41 x 41 grid over x, y in [-2, 2] m (0.1 m spacing), a sum of 8 Gaussian bumps of
  amplitude within +-3 cm and width (sigma) 0.35-0.7 m.
* Rubble: a 41 x 41 grid of vertices (3,200 triangles) over the same square, the interior
  vertices jittered in x and y by up to +-0.02 m (an irregular triangulation, as from a scan,
  whose edges do not fall on round coordinates such as x = 0), triangulated as a height field.
  Heights: a gentle +-1 cm undulation plus 30 random rectangular blocks 2-6 cm high and
  0.15-0.5 m long per side; the blocks' edges become slanted over one ~0.1 m cell.

Usage::

    python tools/make_terrain_data.py [OUTPUT_DIR]   # default: the repository's terrain/
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

HEIGHTMAP_SEED = 20070101
RUBBLE_SEED = 20070102
GRID_POINTS = 41
EXTENT_M = (-2.0, 2.0)
HEIGHTMAP_FILE = "heightmap_grid.csv"
RUBBLE_FILE = "rubble.stl"
STL_HEADER = b"legforce rubble field (tools/make_terrain_data.py), units m, z up"
RUBBLE_JITTER_M = 0.02


def grid_axes() -> tuple[np.ndarray, np.ndarray]:
    """(n,) x and (n,) y grid coordinates [m]."""
    axis = np.linspace(EXTENT_M[0], EXTENT_M[1], GRID_POINTS)
    return axis.copy(), axis.copy()


def heightmap_heights() -> np.ndarray:
    """(ny, nx) heights [m] of the gentle-bumps height map; row i is y[i], column j is x[j]."""
    rng = np.random.default_rng(HEIGHTMAP_SEED)
    x, y = grid_axes()
    xx, yy = np.meshgrid(x, y)
    z = np.zeros_like(xx)
    for _ in range(8):
        cx, cy = rng.uniform(-2.0, 2.0, 2)
        amplitude = rng.uniform(-0.03, 0.03)
        sigma = rng.uniform(0.35, 0.7)
        z += amplitude * np.exp(-((xx - cx) ** 2 + (yy - cy) ** 2) / (2 * sigma**2))
    return np.round(z, 6)


def rubble_vertices() -> np.ndarray:
    """(ny, nx, 3) vertex positions [m] of the rubble field; row i ~ y[i], column j ~ x[j]."""
    rng = np.random.default_rng(RUBBLE_SEED)
    x, y = grid_axes()
    xx, yy = np.meshgrid(x, y)
    jitter = rng.uniform(-RUBBLE_JITTER_M, RUBBLE_JITTER_M, (2, *xx.shape))
    xx[1:-1, 1:-1] += jitter[0, 1:-1, 1:-1]  # the border stays on the square
    yy[1:-1, 1:-1] += jitter[1, 1:-1, 1:-1]
    phase = rng.uniform(0.0, 2 * np.pi, 2)
    z = 0.01 * np.sin(1.3 * xx + phase[0]) * np.cos(1.1 * yy + phase[1])
    for _ in range(30):
        cx, cy = rng.uniform(-1.9, 1.9, 2)
        half_x, half_y = rng.uniform(0.075, 0.25, 2)
        top = rng.uniform(0.02, 0.06)
        block = (np.abs(xx - cx) <= half_x) & (np.abs(yy - cy) <= half_y)
        z = np.where(block, np.maximum(z, top), z)
    return np.stack([xx, yy, z], axis=-1)


def write_heightmap_csv(path: Path) -> None:
    """Write the height map grid as CSV (one row per y, comma-separated z [m], 6 decimals)."""
    x, y = grid_axes()
    z = heightmap_heights()
    header = (
        f"# legforce height map (tools/make_terrain_data.py, seed {HEIGHTMAP_SEED}): "
        f"rows = y from {y[0]:g} to {y[-1]:g} m, columns = x from {x[0]:g} to {x[-1]:g} m, z [m]"
    )
    lines = [header] + [",".join(f"{value:.6f}" for value in row) for row in z]
    path.write_text("\n".join(lines) + "\n", encoding="ascii", newline="\n")


def height_field_triangles(vertices: np.ndarray) -> np.ndarray:
    """(2 (nx-1) (ny-1), 3, 3) triangles of a (ny, nx, 3) vertex grid, counter-clockwise from
    above (checked: a jitter that folded a triangle over raises ``ValueError``)."""
    v00, v10 = vertices[:-1, :-1], vertices[:-1, 1:]
    v01, v11 = vertices[1:, :-1], vertices[1:, 1:]
    lower = np.stack([v00, v10, v11], axis=-2).reshape(-1, 3, 3)
    upper = np.stack([v00, v11, v01], axis=-2).reshape(-1, 3, 3)
    triangles = np.concatenate([lower, upper])
    e1, e2 = triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0]
    if np.any(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0] <= 0.0):
        raise ValueError("a triangle is not counter-clockwise seen from above")
    return triangles


def write_binary_stl(path: Path, triangles: np.ndarray) -> None:
    """Write (m, 3, 3) triangles [m] as a binary STL with unit face normals (float32)."""
    tri32 = triangles.astype(np.float32)
    normals = np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    record = np.dtype([("normal", "<f4", (3,)), ("vertices", "<f4", (3, 3)), ("attribute", "<u2")])
    data = np.zeros(len(triangles), dtype=record)
    data["normal"] = normals.astype(np.float32)
    data["vertices"] = tri32
    with path.open("wb") as stream:
        stream.write(STL_HEADER.ljust(80, b" "))
        stream.write(np.uint32(len(triangles)).astype("<u4").tobytes())
        stream.write(data.tobytes())


def write_rubble_stl(path: Path) -> None:
    """Write the rubble field as a binary STL."""
    write_binary_stl(path, height_field_triangles(rubble_vertices()))


def main(output_dir: Path) -> list[Path]:
    """Write both files into ``output_dir``; returns their paths."""
    output_dir.mkdir(parents=True, exist_ok=True)
    heightmap, rubble = output_dir / HEIGHTMAP_FILE, output_dir / RUBBLE_FILE
    write_heightmap_csv(heightmap)
    write_rubble_stl(rubble)
    return [heightmap, rubble]


if __name__ == "__main__":
    default = Path(__file__).resolve().parent.parent / "terrain"
    for written in main(Path(sys.argv[1]) if len(sys.argv) > 1 else default):
        sys.stdout.write(f"wrote {written} ({written.stat().st_size} bytes)\n")
