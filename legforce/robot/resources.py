"""Where the files a URDF robot names are: ``package://`` URIs, ``file://`` URIs and relative paths.

``package://PKG/REST`` is looked up, in this order, in each directory of the sidecar's
``package_dirs`` (relative to the sidecar), then of the ROS conventions: ``ROS_PACKAGE_PATH``
(ROS 1, ``:``-separated directories holding packages) and ``AMENT_PREFIX_PATH`` (ROS 2,
prefixes whose ``share/PKG`` is the package). In a directory ``D`` the package is ``D/PKG`` or,
when ``D`` itself is named ``PKG``, ``D``. A relative path is relative to the file that names it
(the sidecar for ``urdf:``, the URDF for a mesh); ``file://`` is stripped.

A ``package://`` URI names a file inside its package: ``REST`` may not climb out of the package
folder with ``..`` (``package://pkg/../../etc/passwd``), nor be absolute, nor ``PKG`` be ``.``
or ``..``; such a URI is refused (:func:`check_package_uri`), as a mesh's is in the URDFs the
view reads (:func:`check_mesh_uris`). A plain or ``file://`` path is taken as written, ``..``
and absolute paths included: like a path on the command line, it is the description's author's
choice (``urdf: ../urdf/robot.urdf`` is usual), and it promises no folder.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from legforce.core.errors import DescriptionError
from legforce.core.reads import read_input_bytes

__all__ = [
    "MeshRef",
    "check_mesh_uris",
    "check_package_uri",
    "package_search_dirs",
    "resolve_resource",
    "urdf_meshes",
]

PACKAGE = "package://"


def package_search_dirs(package_dirs: list[str] | tuple[str, ...], base_dir: Path) -> list[Path]:
    """The directories searched for ``package://`` URIs, in order (see the module notes)."""
    dirs = [(base_dir / d) for d in package_dirs]
    for entry in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep):
        if entry:
            dirs.append(Path(entry))
    for entry in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep):
        if entry:
            dirs.append(Path(entry) / "share")
    return dirs


def _shorten(names: list[str], limit: int = 2) -> str:
    """``a, b and 3 more`` (at most ``limit`` names, each at most 40 characters)."""
    shown = ", ".join(n if len(n) <= 40 else "..." + n[-37:] for n in names[:limit])
    more = len(names) - limit
    return shown + (f" and {more} more" if more > 0 else "")


def _searched(search_dirs: list[Path], base_dir: Path) -> str:
    """What was searched, shortly: the package_dirs as written, then the environment's."""
    env = {str(Path(e)) for v in ("ROS_PACKAGE_PATH", "AMENT_PREFIX_PATH")
           for e in os.environ.get(v, "").split(os.pathsep) if e}  # fmt: skip
    env |= {
        str(Path(e) / "share")
        for e in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep)
        if e
    }
    given = [d for d in search_dirs if str(d) not in env]
    own = [os.path.relpath(d, base_dir) for d in given]
    parts = [f"package_dirs ({_shorten(own)})" if own else "package_dirs (none)"]
    n_env = len(search_dirs) - len(given)
    parts.append(f"ROS_PACKAGE_PATH or AMENT_PREFIX_PATH ({n_env} dirs)" if n_env
                 else "ROS_PACKAGE_PATH (unset)")  # fmt: skip
    return " or ".join(parts)


def check_package_uri(uri: str, source: str, key: str) -> tuple[str, str]:
    """The package and the path inside it of a ``package://PKG/REST`` URI.

    Raises
    ------
    DescriptionError
        (key ``key``) not ``package://PACKAGE/PATH``, or a path that leaves the package folder
        (``..`` climbing above it, an absolute path, a package named ``.`` or ``..``).
    """
    package, _, rest = uri.removeprefix(PACKAGE).partition("/")
    if not package or not rest:
        raise DescriptionError(source, key, f"{uri!r}: expected package://PACKAGE/PATH")
    depth, climbs = 0, package in (".", "..") or rest.startswith("/")
    for part in rest.split("/"):
        depth += -1 if part == ".." else 0 if part in ("", ".") else 1
        climbs = climbs or depth < 0
    if climbs:
        raise DescriptionError(
            source,
            key,
            f"{uri}: climbs out of package {package!r} (expected a path inside the package, "
            "without '..' above it)",
        )
    return package, rest


def check_mesh_uris(urdf_text: str, urdf_name: str, source: str) -> None:
    """Refuse a URDF (its text) whose ``<mesh filename>`` is a ``package://`` URI leaving its
    package (:func:`check_package_uri`; the key names the URDF and the link)."""
    from xml.etree import ElementTree  # URDF robots only

    try:
        root = ElementTree.fromstring(urdf_text)
    except ElementTree.ParseError:
        return  # the URDF reader reports it
    for link in root.iter("link"):
        for mesh in link.iterfind("./*/geometry/mesh"):
            uri = mesh.get("filename", "")
            if uri.startswith(PACKAGE):
                check_package_uri(uri, source, f"urdf {urdf_name}: link {link.get('name')}")


def resolve_resource(
    uri: str, base_dir: Path, search_dirs: list[Path], source: str, key: str
) -> Path:
    """The existing file ``uri`` names (``package://``, ``file://`` or a path).

    Raises
    ------
    DescriptionError
        (key ``key``) no such file: the URI and the directories searched, shortened; or a
        ``package://`` URI that leaves its package (:func:`check_package_uri`).
    """
    if uri.startswith("file://"):
        uri = uri.removeprefix("file://")
    if not uri.startswith(PACKAGE):
        path = base_dir / uri
        if not path.is_file():
            raise DescriptionError(source, key, f"file {uri} not found (relative to {base_dir})")
        return path
    package, rest = check_package_uri(uri, source, key)
    for d in search_dirs:
        for root in (d / package, d) if d.name == package else (d / package,):
            if (root / rest).is_file():
                return root / rest
    raise DescriptionError(
        source,
        key,
        f"{uri} not found: no package {package!r} in {_searched(search_dirs, base_dir)}",
    )


@dataclass(frozen=True)
class MeshRef:
    """A mesh of a URDF link: the link, visual or collision, the file and its scale."""

    link: str
    role: str
    uri: str
    path: Path | None
    scale: tuple[float, float, float]


def urdf_meshes(
    urdf_path: Path, search_dirs: list[Path], source: str, strict: bool = False
) -> list[MeshRef]:
    """Every ``<mesh filename>`` of the URDF, resolved (``path`` None where not found).

    Raises
    ------
    DescriptionError
        ``strict`` and a mesh cannot be found (one line, as :func:`resolve_resource`).
    """
    from xml.etree import ElementTree

    from legforce.robot.urdf_check import URDF_READ

    out = []
    root = ElementTree.fromstring(read_input_bytes(urdf_path, URDF_READ))
    for link in root.findall("link"):
        for role in ("visual", "collision"):
            for element in link.findall(role):
                mesh = element.find("geometry/mesh")
                if mesh is None or not mesh.get("filename"):
                    continue
                uri = mesh.get("filename", "")
                try:
                    path: Path | None = resolve_resource(
                        uri, urdf_path.parent, search_dirs, source, f"urdf link {link.get('name')}"
                    )
                except DescriptionError:
                    if strict:
                        raise
                    path = None
                scale = tuple(float(v) for v in (mesh.get("scale") or "1 1 1").split())
                out.append(MeshRef(link.get("name", ""), role, uri, path, scale))  # type: ignore[arg-type]
    return out
