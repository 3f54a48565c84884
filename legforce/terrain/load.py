"""Load a terrain description (YAML) into a :class:`~legforce.terrain.surface.Surface`.

Each kind lives in its own module ``legforce.terrain.<module>`` that exposes ``Spec`` (a
:class:`~legforce.terrain.spec.TerrainSpecBase` subclass) and ``build(spec, source_dir,
default_name, source) -> Surface`` (``source`` is the file name for error messages). Modules
are imported on demand, so a plane does not pay for trimesh.
"""

from __future__ import annotations

import importlib
from pathlib import Path
from types import ModuleType

from legforce.core.description import check_kind, load_yaml, validate
from legforce.core.errors import DescriptionError
from legforce.core.library import resolve
from legforce.terrain.surface import Surface

__all__ = ["KINDS", "kind_module", "load_terrain", "terrain_from_dict"]

#: terrain kind -> module implementing it
KINDS: dict[str, str] = {
    "plane": "legforce.terrain.plane",
    "explicit": "legforce.terrain.explicit",
    "parametric": "legforce.terrain.parametric",
    "implicit": "legforce.terrain.implicit",
    "stairs": "legforce.terrain.stairs",
    "heightmap": "legforce.terrain.heightmap",
    "mesh": "legforce.terrain.mesh",
}


def kind_module(kind: str) -> ModuleType:
    """The module implementing terrain ``kind``."""
    return importlib.import_module(KINDS[kind])


def terrain_from_dict(
    data: object, source: str = "<terrain>", source_dir: Path | None = None
) -> Surface:
    """Validate a parsed terrain description and build its surface.

    Parameters
    ----------
    data
        The parsed YAML mapping.
    source
        File name for error messages.
    source_dir
        Folder against which relative file names (grids, meshes) are resolved.
    """
    if not isinstance(data, dict):
        raise DescriptionError(source, "", "expected a mapping of keys at the top level")
    kind = check_kind(data, KINDS, source, "terrain")
    module = kind_module(kind)
    spec = validate(module.Spec, data, source)
    default_name = Path(source).stem if source_dir is not None else str(kind)
    return module.build(spec, source_dir or Path.cwd(), default_name, source)


def load_terrain(name_or_path: str | Path) -> Surface:
    """Load a shipped terrain by name (``slope-10deg``) or a terrain file by path."""
    path = resolve(str(name_or_path), "terrain")
    return terrain_from_dict(
        load_yaml(path, what="a terrain description"), source=str(path), source_dir=path.parent
    )
