"""The shipped data libraries ``robots/`` and ``terrain/`` and name-or-path resolution.

After an installation the folders live inside the package (``legforce/_data``); in a source
checkout they are the top-level folders beside ``legforce/``.
"""

from __future__ import annotations

from pathlib import Path

from legforce.core.errors import InputError, UnknownNameError
from legforce.core.text import did_you_mean

__all__ = [
    "DATA_PACKAGES",
    "LIBRARY_FOLDER",
    "MissingExtraError",
    "data_dir",
    "data_package_available",
    "data_package_dir",
    "list_library",
    "list_shipped",
    "resolve",
]

LIBRARY_FOLDER = "library"  # robots/library/: sidecars of robots whose URDFs another package ships

# Data packages a library sidecar may name (``data_package:``): distribution name -> the folder,
# inside the installed distribution, searched for ``package://`` URIs. example-robot-data is a
# cmeel wheel (versions 4 to 6): its files live under ``cmeel.prefix/share/example-robot-data``
# and its URDFs name their meshes ``package://example-robot-data/robots/...``.
DATA_PACKAGES = {"example-robot-data": "cmeel.prefix/share"}
EXTRA = "robots"  # the optional extra that installs them: pip install legforce[robots]


class MissingExtraError(InputError):
    """A library robot's data package is not installed (CLI exit code 2)."""


_PACKAGE_DIR = Path(__file__).resolve().parent.parent  # legforce/, beside core/


def data_dir(kind: str) -> Path:
    """Folder of the shipped ``robots`` or ``terrain`` descriptions."""
    for candidate in (_PACKAGE_DIR / "_data" / kind, _PACKAGE_DIR.parent / kind):
        if candidate.is_dir():
            return candidate
    raise FileNotFoundError(f"shipped {kind}/ folder not found beside {_PACKAGE_DIR}")


def list_shipped(kind: str) -> list[str]:
    """Names (file stems) of the shipped YAML descriptions of ``kind``."""
    return sorted(p.stem for p in data_dir(kind).glob("*.yaml"))


def list_library() -> list[str]:
    """Names of the library robots (``robots/library/*.yaml``), installed or not."""
    folder = data_dir("robots") / LIBRARY_FOLDER
    return sorted(p.stem for p in folder.glob("*.yaml")) if folder.is_dir() else []


def data_package_dir(distribution: str, robot: str = "") -> Path:
    """The folder of the installed ``distribution`` (:data:`DATA_PACKAGES`) searched for
    ``package://`` URIs.

    Raises
    ------
    MissingExtraError
        The distribution is not installed: the message says ``pip install legforce[robots]``.
    """
    if distribution not in DATA_PACKAGES:
        known = ", ".join(sorted(DATA_PACKAGES))
        raise InputError(f"data_package {distribution!r}: unknown (known: {known})")
    from importlib import metadata  # lazy: a fifth of the import time of a shipped robot's run

    who = f"robot {robot} needs" if robot else "needs"
    try:
        installed = metadata.distribution(distribution)
        folder = Path(str(installed.locate_file(DATA_PACKAGES[distribution])))
    except metadata.PackageNotFoundError:
        folder = None
    if folder is None or not (folder / distribution).is_dir():
        raise MissingExtraError(
            f"{who} the {distribution} package, which is not installed: "
            f"pip install legforce[{EXTRA}]"
        )
    return folder


def data_package_available(distribution: str) -> bool:
    """Whether :func:`data_package_dir` finds ``distribution``."""
    try:
        data_package_dir(distribution)
    except InputError:
        return False
    return True


def resolve(name_or_path: str, kind: str) -> Path:
    """Turn a shipped name (``hexapod``) or a path (``robots/hexapod.yaml``) into a file path.

    Raises
    ------
    UnknownNameError
        Neither an existing file nor a shipped name; the message lists the shipped names.
    """
    path = Path(name_or_path)
    if path.is_file():
        return path
    shipped = data_dir(kind) / f"{name_or_path}.yaml"
    if path.suffix == "" and shipped.is_file():
        return shipped
    library = data_dir(kind) / LIBRARY_FOLDER / f"{name_or_path}.yaml"
    if kind == "robots" and path.suffix == "" and library.is_file():
        return library
    known = list_shipped(kind) + (list_library() if kind == "robots" else [])
    noun = "robot" if kind == "robots" else "terrain"
    raise UnknownNameError(
        f"{name_or_path}: no such {noun} file or shipped {noun} name (shipped: "
        f"{', '.join(known)}){did_you_mean(name_or_path, known)}"
    )
