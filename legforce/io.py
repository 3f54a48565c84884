"""Atomic output files and JSON encoding of results."""

from __future__ import annotations

import json
import math
import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from legforce.errors import InputError, NonFiniteResultError

__all__ = [
    "OutputError",
    "finite_or_none",
    "first_non_finite",
    "save_figure_atomic",
    "to_json",
    "write_atomic",
]


class OutputError(InputError):
    """An output file cannot be written (its folder is a file, no permission, a folder in the
    way, ...): the user's path is wrong (CLI exit code 2)."""

    def __init__(self, path: Path, error: OSError) -> None:
        self.path = path
        reason = error.strerror or type(error).__name__
        super().__init__(f"cannot write {path}: {reason}")


def _output_folder(target: Path) -> None:
    """Create the folder of ``target``; :class:`OutputError` naming ``target`` if impossible."""
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
    except OSError as e:  # a regular file where a folder should be, no permission
        raise OutputError(target, e) from e
    if target.is_dir():
        raise OutputError(target, IsADirectoryError(21, "is a folder, expected a file"))


def _default(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(f"cannot encode {type(value).__name__} as JSON")


def _key(path: str, part: object) -> str:
    if isinstance(part, int):
        return f"{path}[{part}]"
    return f"{path}.{part}" if path else str(part)


def finite_or_none(value: float | None) -> float | None:
    """``value`` as a float, or ``None`` where it is absent or not finite: how a number JSON
    cannot hold (NaN, infinity) is written."""
    return None if value is None or not math.isfinite(value) else float(value)


def first_non_finite(data: Any) -> tuple[str, float] | None:
    """Key path (``feet[2].force[1]``) and value of the first NaN or infinity in ``data``
    (dicts, lists, tuples, numpy arrays and scalars, walked depth first in order), or ``None``.
    """
    stack: list[tuple[str, Any]] = [("", data)]
    while stack:
        path, value = stack.pop()
        if isinstance(value, bool | int | str) or value is None:
            continue
        if isinstance(value, float | np.floating):
            if not math.isfinite(value):
                return path, float(value)
        elif isinstance(value, np.ndarray) and value.dtype.kind in "fc":
            bad = np.argwhere(~np.isfinite(value))
            if len(bad):
                index = tuple(int(i) for i in bad[0])
                return path + "".join(f"[{i}]" for i in index), complex(value[index]).real
        elif isinstance(value, np.ndarray):
            stack.append((path, value.tolist()))
        elif isinstance(value, dict):
            stack.extend((_key(path, k), v) for k, v in reversed(list(value.items())))
        elif isinstance(value, list | tuple):
            stack.extend((_key(path, i), v) for i, v in reversed(list(enumerate(value))))
    return None


def to_json(data: Any) -> str:
    """JSON text (indented, numpy arrays as lists, full float precision).

    Raises
    ------
    NonFiniteResultError
        ``data`` holds a NaN or an infinity (JSON has none); the message names its key path.
        Documents that mean "no value" write ``null`` (``None``) instead.
    """
    try:
        return json.dumps(data, indent=2, default=_default, allow_nan=False) + "\n"
    except ValueError:  # "Out of range float values are not JSON compliant": find where
        bad = first_non_finite(data)
        if bad is None:
            raise
        path, value = bad
        raise NonFiniteResultError(
            f"the result holds the non-finite number {value} at {path or 'the top level'}; "
            "refusing to write it (expected finite numbers)"
        ) from None


def _umask() -> int:
    """The process umask, read without changing it where the OS allows (Linux ``/proc``);
    elsewhere by setting and restoring it."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("Umask:"):
                return int(line.split()[1], 8)
    except OSError:
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _publish(tmp: str, target: Path) -> None:
    """Give the temporary file the mode an ordinary ``open`` would (``mkstemp`` makes it
    owner-only: ``0o666`` less the umask), then rename it onto ``target``."""
    os.chmod(tmp, 0o666 & ~_umask())
    os.replace(tmp, target)


def write_atomic(path: Path | str, text: str) -> None:
    """Write ``text`` to ``path`` atomically: a temporary file in the same folder, then rename.

    A reader sees either the old file or the complete new one, never a partial write.
    A folder that cannot hold the file raises :class:`OutputError` naming ``path``.
    """
    target = Path(path)
    _output_folder(target)
    try:
        fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp")
    except OSError as e:
        raise OutputError(target, e) from e
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as handle:
            handle.write(text)
            handle.flush()
            os.fsync(handle.fileno())
        _publish(tmp, target)
    except OSError as e:
        Path(tmp).unlink(missing_ok=True)
        raise OutputError(target, e) from e
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def save_figure_atomic(fig: Any, path: Path | str, dpi: int = 110) -> None:
    """Save a matplotlib figure as PNG atomically (temporary file, then rename) and close it.

    A path that cannot be written raises :class:`OutputError` naming it (the figure is closed).
    """
    import matplotlib.pyplot as plt

    target = Path(path)
    tmp = None
    try:
        _output_folder(target)
        fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp.png")
        os.close(fd)
        fig.savefig(tmp, dpi=dpi, bbox_inches="tight")
        _publish(tmp, target)
    except OSError as e:
        raise OutputError(target, e) from e
    finally:
        if tmp is not None:
            Path(tmp).unlink(missing_ok=True)
        plt.close(fig)
