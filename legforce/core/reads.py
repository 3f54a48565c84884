"""The files a run read, so that no output of the run replaces one of them.

A *run* (one command of the CLI, or any code inside ``with reading():``) records every file
its loaders open: robot, terrain and other YAML descriptions, a URDF robot's URDF, the visual
meshes the 3-D view reads (Pinocchio opens them; they are noted from the URDF's list), terrain
meshes and the material files an OBJ names (noted through trimesh's resolver), height-map
grids, stances files and catalogues. A reader that opens files of a folder without naming them
would note the folder (:func:`note_input_folder`, with the suffixes of the files it reads
there); no loader of legforce needs that today.

The outputs are declared to the run (:func:`plan_output`, by the CLI before any work). A file
noted as read that is a declared output raises :class:`ReadFileOverwriteError` the moment it
is noted, so the refusal comes while the descriptions load, before the analysis; and
:func:`check_output`, which every atomic writer of :mod:`legforce.core.io` calls, refuses a write
whose target is a file the run read. Two paths are the same file when their resolved paths
are equal or they are one inode (``st_dev``, ``st_ino``): symbolic links, hard links and
``..`` are seen through.

Outside a run nothing is recorded and nothing is refused: the library works as it always
did. Loaders read through :func:`read_input_text` and :func:`read_input_bytes` (or call
:func:`note_input` just before a reader of another package opens the file), so that noting a
read cannot be forgotten where the file is opened.
"""

from __future__ import annotations

import contextlib
import fnmatch
import os
import stat
import threading
from collections.abc import Iterator, Sequence
from contextvars import ContextVar
from dataclasses import dataclass
from pathlib import Path

from legforce.core.errors import InputError

__all__ = [
    "Planned",
    "Read",
    "ReadFileOverwriteError",
    "Reads",
    "check_output",
    "current_reads",
    "folder_targets",
    "note_input",
    "note_input_folder",
    "plan_output",
    "read_input_bytes",
    "read_input_text",
    "reading",
    "same_file",
]

PathLike = str | os.PathLike[str]


class ReadFileOverwriteError(InputError):
    """An output would replace a file the run read (CLI exit code 2)."""


def _resolved(path: PathLike) -> Path:
    """``path`` absolute, every symbolic link and ``..`` resolved (as far as it exists)."""
    return Path(os.path.realpath(path))


def _identity(path: PathLike) -> tuple[int, int] | None:
    """``(st_dev, st_ino)`` of the regular file ``path`` (links followed), else None."""
    try:
        info = os.stat(path)
    except (OSError, ValueError):
        return None
    return (info.st_dev, info.st_ino) if stat.S_ISREG(info.st_mode) else None


def same_file(a: PathLike, b: PathLike) -> bool:
    """Whether ``a`` and ``b`` are one file: the same resolved path, or the same inode (a hard
    link, a symbolic link)."""
    if _resolved(a) == _resolved(b):
        return True
    first = _identity(a)
    return first is not None and first == _identity(b)


@dataclass(frozen=True)
class Read:
    """A file (or a folder) the run read.

    Attributes
    ----------
    path
        Resolved path.
    what
        What it is, for messages (``the robot's URDF``).
    identity
        ``(st_dev, st_ino)`` of the file when it was noted (None: a folder, or not a file).
    folder
        A folder read as a whole: its files with one of ``suffixes`` count as read.
    suffixes
        Lower-case suffixes (``.png``) of the files read in the folder; None: any file.
    """

    path: Path
    what: str
    identity: tuple[int, int] | None = None
    folder: bool = False
    suffixes: frozenset[str] | None = None

    def covers(self, target: Path) -> bool:
        """Whether writing the resolved ``target`` would replace this read (or a file of this
        folder)."""
        if not self.folder:
            identity = _identity(target) if self.identity is not None else None
            return target == self.path or (identity is not None and identity == self.identity)
        inside = target != self.path and target.is_relative_to(self.path)
        wanted = self.suffixes is None or target.suffix.lower() in self.suffixes
        return inside and wanted and target.is_file()


def folder_targets(folder: PathLike, names: Sequence[str]) -> list[Path]:
    """The resolved files a folder output writes: ``folder/NAME`` for each literal name, and
    each existing entry of the folder that matches a pattern (``*.png``); a name that is a
    symbolic link resolves to the file it names."""
    root = Path(folder)
    literal = [n for n in names if not any(c in n for c in "*?[")]
    patterns = [n for n in names if n not in literal]
    paths = [root / n for n in literal]
    if patterns and root.is_dir():
        with contextlib.suppress(OSError):
            paths += [
                p
                for p in sorted(root.iterdir())
                if any(fnmatch.fnmatch(p.name, n) for n in patterns)
            ]
    return [_resolved(p) for p in paths]


@dataclass(frozen=True)
class Planned:
    """An output the run will write: a file, or a folder and the names written into it.

    Attributes
    ----------
    option
        The option that names it (``-o``, ``--plot``).
    shown
        The path as the user gave it.
    path
        The resolved file, or folder.
    names
        For a folder output: the names it writes (``fnmatch`` patterns allowed); None: a file.
    """

    option: str
    shown: str
    path: Path
    names: tuple[str, ...] | None = None

    def targets(self) -> list[Path]:
        """The resolved files this output writes (those of a folder known so far)."""
        return [self.path] if self.names is None else folder_targets(self.path, self.names)


def _refusal(plan: Planned | None, read: Read, target: Path, shown: str) -> str:
    """The one line refusing to write ``target``, which would replace ``read``."""
    if read.folder:
        what = f"a file of {read.path}, {read.what}"
        victim = target
    else:
        what, victim = read.what, read.path
    if plan is None:
        return f"cannot write {shown}: it is the input file {victim} ({what}, read by this run)"
    if plan.names is None:
        return (
            f"{plan.option} {plan.shown}: refusing to overwrite the input file {victim} "
            f"({what}, read by this run)"
        )
    return (
        f"{plan.option} {plan.shown}: would overwrite the input file {victim} ({what}, read by "
        f"this run; the command writes {', '.join(plan.names)})"
    )


class Reads:
    """The record of one run: the files read and the outputs planned (thread-safe)."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._reads: dict[tuple[Path, bool], Read] = {}
        self._planned: list[Planned] = []

    @property
    def reads(self) -> tuple[Read, ...]:
        """Every file and folder read so far, in the order first noted."""
        with self._lock:
            return tuple(self._reads.values())

    @property
    def planned(self) -> tuple[Planned, ...]:
        """Every output planned so far."""
        with self._lock:
            return tuple(self._planned)

    def note(self, read: Read) -> None:
        """Record ``read``; refuse at once if a planned output would replace it.

        Raises
        ------
        ReadFileOverwriteError
            A planned output is the file read (or lies in the folder read).
        """
        with self._lock:
            key = (read.path, read.folder)
            if key in self._reads:
                return
            self._reads[key] = read
            planned = list(self._planned)
        for plan in planned:
            self._refuse(plan, [read])

    def plan(self, plan: Planned) -> None:
        """Record the output ``plan``; refuse at once if it would replace a file read so far.

        Raises
        ------
        ReadFileOverwriteError
            The output would replace a file the run read.
        """
        with self._lock:
            self._planned.append(plan)
            reads = list(self._reads.values())
        self._refuse(plan, reads)

    def check(self, target: PathLike, shown: PathLike | None = None) -> None:
        """Refuse writing ``target`` (``shown``: the path as given) if it is a file the run read.

        Raises
        ------
        ReadFileOverwriteError
            ``target`` resolves to a file the run read, or to a file of a folder it read.
        """
        resolved = _resolved(target)
        read = next((r for r in self.reads if r.covers(resolved)), None)
        if read is None:
            return
        plan = next((p for p in self.planned if resolved in p.targets()), None)
        raise ReadFileOverwriteError(_refusal(plan, read, resolved, str(shown or target)))

    @staticmethod
    def _refuse(plan: Planned, reads: Sequence[Read]) -> None:
        for target in plan.targets():
            for read in reads:
                if read.covers(target):
                    raise ReadFileOverwriteError(_refusal(plan, read, target, plan.shown))


_RUN: ContextVar[Reads | None] = ContextVar("legforce_reads", default=None)


@contextlib.contextmanager
def reading() -> Iterator[Reads]:
    """A run: a fresh record of the files read and the outputs planned, for this thread (or
    task) until the block ends; the CLI opens one per command."""
    record = Reads()
    token = _RUN.set(record)
    try:
        yield record
    finally:
        _RUN.reset(token)


def current_reads() -> Reads | None:
    """The record of the run in progress, or None outside a run."""
    return _RUN.get()


def note_input(path: PathLike, what: str) -> None:
    """Record that the run reads the file ``path`` (``what``: what it is, for messages); no-op
    outside a run.

    Raises
    ------
    ReadFileOverwriteError
        A planned output of the run is this file.
    """
    record = _RUN.get()
    if record is not None:
        record.note(Read(_resolved(path), what, _identity(path)))


def note_input_folder(path: PathLike, what: str, suffixes: Sequence[str] | None = None) -> None:
    """Record that the run may read any file of the folder ``path`` with one of ``suffixes``
    (``.png``; None: any file), as a package reading a mesh's textures does; no-op outside a
    run.

    Raises
    ------
    ReadFileOverwriteError
        A planned output of the run would replace such a file.
    """
    record = _RUN.get()
    if record is not None:
        wanted = None if suffixes is None else frozenset(s.lower() for s in suffixes)
        record.note(Read(_resolved(path), what, None, folder=True, suffixes=wanted))


def read_input_text(path: PathLike, what: str, encoding: str = "utf-8") -> str:
    """The text of the file ``path``, noted as read by the run (:func:`note_input`)."""
    note_input(path, what)
    return Path(path).read_text(encoding=encoding)


def read_input_bytes(path: PathLike, what: str) -> bytes:
    """The bytes of the file ``path``, noted as read by the run (:func:`note_input`)."""
    note_input(path, what)
    return Path(path).read_bytes()


def plan_output(
    option: str, shown: str, path: PathLike, names: Sequence[str] | None = None
) -> None:
    """Declare an output of the run: the file ``path`` (or, with ``names``, the folder ``path``
    and the names written into it); ``option`` and ``shown`` (the path as given) name it in
    messages. No-op outside a run.

    Raises
    ------
    ReadFileOverwriteError
        The output would replace a file the run read so far (later reads are checked as they
        are noted).
    """
    record = _RUN.get()
    if record is not None:
        record.plan(
            Planned(option, shown, _resolved(path), None if names is None else tuple(names))
        )


def check_output(target: PathLike, shown: PathLike | None = None) -> None:
    """Refuse writing ``target`` when it is a file the run read (no-op outside a run); the
    atomic writers call it just before they write.

    Raises
    ------
    ReadFileOverwriteError
        ``target`` resolves to a file the run read.
    """
    record = _RUN.get()
    if record is not None:
        record.check(target, shown)
