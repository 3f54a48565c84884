"""Atomic output files and JSON encoding of results.

Every output is written atomically (a temporary file beside the target, then a rename) and
never over a file the run read (:func:`legforce.core.reads.check_output`). An output path that is a
symbolic link is written through: the file it points to is replaced, the link kept (as
``open(path, "w")`` or a shell's ``>`` would), and the guard against the run's inputs applies
to that file; a link that points nowhere or into a loop is refused (:func:`output_target`).
"""

from __future__ import annotations

import errno
import json
import math
import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from legforce.core.errors import InputError, NonFiniteResultError
from legforce.core.reads import check_output

__all__ = [
    "OutputError",
    "finite_or_none",
    "first_non_finite",
    "output_target",
    "save_figure_atomic",
    "to_json",
    "write_atomic",
]


class OutputError(InputError):
    """An output file cannot be written (its folder is a file, no permission, a folder in the
    way, ...): the user's path is wrong (CLI exit code 2)."""

    def __init__(self, path: Path, error: OSError) -> None:
        self.path = path
        self.reason = error.strerror or type(error).__name__
        super().__init__(f"cannot write {path}: {self.reason}")


def _broken(link: Path, last: bool) -> OSError | None:
    """Why the symbolic link ``link`` (the output itself when ``last``, else a folder on its
    path) leads nowhere, or None."""
    try:
        os.stat(link)
    except OSError as e:
        which = "" if last else f"its folder {link} is "
        if e.errno == errno.ELOOP:
            return OSError(errno.ELOOP, f"{which}a loop of symbolic links")
        why = "which does not exist" if e.errno == errno.ENOENT else f"unreachable ({e.strerror})"
        return OSError(e.errno, f"{which}a symbolic link to {os.readlink(link)}, {why}")
    return None


def output_target(path: Path | str) -> Path:
    """The file an output ``path`` replaces: ``path`` made absolute, each symbolic link on it
    followed as it is met (a link is written through, the link itself kept) and ``..`` taken
    as the parent of what precedes it.

    Raises
    ------
    OutputError
        ``path``, or a folder on it, is a symbolic link that points nowhere or into a loop.
    """
    given = Path(path)
    current = Path(given.anchor) if given.is_absolute() else Path.cwd()
    parts = given.parts[1:] if given.is_absolute() else given.parts
    for k, part in enumerate(parts):
        if part == "..":
            current = current.parent
            continue
        current = current / part
        if os.path.islink(current):
            broken = _broken(current, k == len(parts) - 1)
            if broken is not None:
                raise OutputError(given, broken)
            current = Path(os.path.realpath(current))
    return current


def _output_folder(target: Path, shown: Path) -> None:
    """Create the folder of ``target``; :class:`OutputError` naming ``shown`` if impossible."""
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
    except OSError as e:  # a regular file where a folder should be, no permission
        raise OutputError(shown, e) from e
    if target.is_dir():
        raise OutputError(shown, IsADirectoryError(21, "is a folder, expected a file"))


def _prepare(path: Path | str) -> tuple[Path, Path]:
    """``(target, shown)`` of an output ``path``: the file to replace (links followed), checked
    against the run's inputs, its folder created; ``shown``, the path as given."""
    shown = Path(path)
    target = output_target(shown)
    check_output(target, shown)
    _output_folder(target, shown)
    return target, shown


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


def write_atomic(path: Path | str, data: str | bytes) -> None:
    """Write ``data`` (text, as UTF-8, or bytes) to ``path`` atomically: a temporary file in the
    same folder, then rename.

    A reader sees either the old file or the complete new one, never a partial write. A
    symbolic link is written through (module notes).

    Raises
    ------
    OutputError
        A folder that cannot hold the file, a link to nowhere or a loop (naming ``path``).
    legforce.core.reads.ReadFileOverwriteError
        ``path`` is a file the run read (nothing is written).
    """
    target, shown = _prepare(path)
    try:
        fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp")
    except OSError as e:
        raise OutputError(shown, e) from e
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data.encode("utf-8") if isinstance(data, str) else data)
            handle.flush()
            os.fsync(handle.fileno())
        _publish(tmp, target)
    except OSError as e:
        Path(tmp).unlink(missing_ok=True)
        raise OutputError(shown, e) from e
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def save_figure_atomic(fig: Any, path: Path | str, dpi: int = 110) -> None:
    """Save a matplotlib figure as PNG atomically (temporary file, then rename) and close it.

    A path that cannot be written raises :class:`OutputError` naming it, a file the run read
    :class:`~legforce.core.reads.ReadFileOverwriteError` (the figure is closed either way). A
    symbolic link is written through (module notes).
    """
    import matplotlib.pyplot as plt

    shown = Path(path)
    tmp = None
    try:
        target, shown = _prepare(path)
        fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp.png")
        os.close(fd)
        fig.savefig(tmp, dpi=dpi, bbox_inches="tight")
        _publish(tmp, target)
    except OSError as e:
        raise OutputError(shown, e) from e
    finally:
        if tmp is not None:
            Path(tmp).unlink(missing_ok=True)
        plt.close(fig)
