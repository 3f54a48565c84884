"""The shipped data libraries ``robots/`` and ``terrain/`` and name-or-path resolution.

After an installation the folders live inside the package (``legforce/_data``); in a source
checkout they are the top-level folders beside ``legforce/``.
"""

from __future__ import annotations

from pathlib import Path

from legforce.errors import UnknownNameError

__all__ = ["data_dir", "list_shipped", "resolve"]

_PACKAGE_DIR = Path(__file__).resolve().parent


def data_dir(kind: str) -> Path:
    """Folder of the shipped ``robots`` or ``terrain`` descriptions."""
    for candidate in (_PACKAGE_DIR / "_data" / kind, _PACKAGE_DIR.parent / kind):
        if candidate.is_dir():
            return candidate
    raise FileNotFoundError(f"shipped {kind}/ folder not found beside {_PACKAGE_DIR}")


def list_shipped(kind: str) -> list[str]:
    """Names (file stems) of the shipped YAML descriptions of ``kind``."""
    return sorted(p.stem for p in data_dir(kind).glob("*.yaml"))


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
    names = ", ".join(list_shipped(kind))
    noun = "robot" if kind == "robots" else "terrain"
    raise UnknownNameError(
        f"{name_or_path}: no such {noun} file or shipped {noun} name (shipped: {names})"
    )
