"""Checks of a URDF file before and after Pinocchio reads it.

Pinocchio's URDF parser (urdfdom, C++) writes its complaints to the process's stderr, several
lines each, and carries on with a default where a number does not parse (``<mass value="abc">``
becomes a warning and a model). So legforce reads the XML itself first (:mod:`xml.parsers.expat`,
which reports the line of each element): well-formed XML, a ``<robot>`` root, names without
control characters, every numeric attribute a finite number within the physical ranges of
:mod:`legforce.core.limits`, masses >= 0, and at most ``ROBOT_MAX_JOINTS`` moving joints. Pinocchio
then runs with the C-level stderr captured (:func:`captured_stderr`), and the model it built is
checked again (total mass > 0, inertias finite and positive semidefinite).
"""

from __future__ import annotations

import contextlib
import math
import os
import sys
import tempfile
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

if TYPE_CHECKING:
    from xml.parsers import expat

from legforce.core.errors import CONTROL_CHARACTERS, DescriptionError
from legforce.core.limits import (
    ANGLE_MAX,
    EFFORT_MAX_NM,
    INERTIA_MAX_KG_M2,
    MASS_MAX_KG,
    NAME_MAX_CHARS,
    ROBOT_LENGTH_MAX_M,
    ROBOT_MAX_JOINTS,
    URDF_MAX_BYTES,
)
from legforce.core.reads import read_input_bytes

#: What a robot's URDF is, in the output guard's messages (:mod:`legforce.core.reads`).
URDF_READ = "the robot's URDF"

__all__ = ["URDF_READ", "captured_stderr", "check_urdf_file", "check_urdf_model"]

_INERTIA = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
#: element -> attribute -> (number count, lowest, highest)
_NUMBERS: dict[str, dict[str, tuple[int, float, float]]] = {
    "mass": {"value": (1, 0.0, MASS_MAX_KG)},
    "inertia": {k: (1, -INERTIA_MAX_KG_M2, INERTIA_MAX_KG_M2) for k in _INERTIA},
    "origin": {
        "xyz": (3, -ROBOT_LENGTH_MAX_M, ROBOT_LENGTH_MAX_M),
        "rpy": (3, -ANGLE_MAX, ANGLE_MAX),
    },
    "axis": {"xyz": (3, -math.inf, math.inf)},
    "limit": {
        "lower": (1, -ANGLE_MAX, ANGLE_MAX),
        "upper": (1, -ANGLE_MAX, ANGLE_MAX),
        "effort": (1, 0.0, EFFORT_MAX_NM),
        "velocity": (1, 0.0, math.inf),
    },
    "box": {"size": (3, 0.0, ROBOT_LENGTH_MAX_M)},
    "cylinder": {"radius": (1, 0.0, ROBOT_LENGTH_MAX_M), "length": (1, 0.0, ROBOT_LENGTH_MAX_M)},
    "sphere": {"radius": (1, 0.0, ROBOT_LENGTH_MAX_M)},
}
_NAMED = ("robot", "link", "joint")
#: Link and joint names the model has besides the URDF's own (Pinocchio's world, legforce's
#: free-flyer): a link or joint of the URDF so named would silently resolve to them.
_RESERVED = ("universe", "root_joint")
_FIXED_TYPES = ("fixed",)


@dataclass
class _Reader:
    """Expat handlers: the first problem found, with its line, and the joint count."""

    label: str
    problem: str | None = None
    moving_joints: int = 0
    owner: list[str] = field(default_factory=list)
    parser: expat.XMLParserType | None = None
    root_seen: bool = False
    in_fixed_joint: bool = False  # inside a fixed <joint>: its <axis>, if any, is not used

    def fail(self, element: str, expected: str) -> None:
        """Keep the first problem: ``element`` (as written) and what is ``expected`` instead."""
        if self.problem is None:
            line = self.parser.CurrentLineNumber if self.parser else 0
            where = f" of {self.owner[-1]}" if self.owner else ""
            self.problem = f"{self.label} line {line}: {element}{where}: expected {expected}"

    def start(self, tag: str, attrs: dict[str, str]) -> None:
        if not self.root_seen:
            self.root_seen = True
            if tag != "robot":
                self.fail(f"the root element <{tag}>", "<robot>")
        if tag in _NAMED:
            name = attrs.get("name", "")
            if CONTROL_CHARACTERS.search(name) or len(name) > NAME_MAX_CHARS:
                self.fail(
                    f"<{tag} name={name!r}>",
                    f"a name of at most {NAME_MAX_CHARS} characters without control characters",
                )
            if tag in ("link", "joint") and name in _RESERVED:
                self.fail(
                    f"<{tag} name={name!r}>",
                    f"a name other than {' or '.join(_RESERVED)} (the model's world and "
                    "free-flyer have those names)",
                )
            self.owner.append(f"{tag} {name}")
        if tag == "joint" and attrs.get("type") not in _FIXED_TYPES and "type" in attrs:
            self.moving_joints += 1
        if tag == "joint":
            self.in_fixed_joint = attrs.get("type") in _FIXED_TYPES
        for attr, (count, low, high) in _NUMBERS.get(tag, {}).items():
            if attr in attrs:
                self._number(tag, attr, attrs[attr], count, low, high)

    def end(self, tag: str) -> None:
        if tag == "joint":
            self.in_fixed_joint = False
        if tag in _NAMED and self.owner:
            self.owner.pop()

    def _number(self, tag: str, attr: str, text: str, count: int, low: float, high: float) -> None:
        parts = text.split()
        try:
            values = [float(p) for p in parts]
        except ValueError:
            values = []
        if len(values) != count or not all(math.isfinite(v) for v in values):
            what = "a finite number" if count == 1 else f"{count} finite numbers"
            self.fail(f"<{tag} {attr}={text!r}>", what)
        elif not all(low <= v <= high for v in values):
            self.fail(f"<{tag} {attr}={text!r}>", f"values in [{low:g}, {high:g}]")
        elif tag == "axis" and not any(values) and not self.in_fixed_joint:  # Go2's foot joints
            self.fail(f"<axis xyz={text!r}>", "a non-zero axis")


def check_urdf_file(path: Path, source: str) -> None:
    """Refuse a URDF file that Pinocchio would read wrongly or noisily (see the module notes).

    Raises
    ------
    DescriptionError
        (key ``urdf``) too large, not well-formed XML, not a ``<robot>``, a bad name or number,
        or more than ``ROBOT_MAX_JOINTS`` moving joints.
    """
    size = path.stat().st_size
    if size > URDF_MAX_BYTES:
        raise DescriptionError(
            source, "urdf", f"{path.name}: {size} bytes; at most {URDF_MAX_BYTES} expected"
        )
    from xml.parsers import expat  # URDF robots only: not imported for modular ones

    reader = _Reader(path.name)
    parser = expat.ParserCreate()
    reader.parser = parser
    parser.StartElementHandler = reader.start
    parser.EndElementHandler = reader.end
    try:
        parser.Parse(read_input_bytes(path, URDF_READ), True)
    except expat.ExpatError as exc:
        raise DescriptionError(
            source, "urdf", f"{path.name} is not well-formed XML ({exc})"
        ) from None
    if reader.problem is not None:
        raise DescriptionError(source, "urdf", reader.problem)
    if reader.moving_joints > ROBOT_MAX_JOINTS:
        raise DescriptionError(
            source,
            "urdf",
            f"{path.name} has {reader.moving_joints} moving joints; at most {ROBOT_MAX_JOINTS} "
            "are supported (time and memory of an analysis grow with the cube of the joints)",
        )


@contextlib.contextmanager
def captured_stderr() -> Iterator[list[str]]:
    """Send the process's stderr (file descriptor 2, where C++ libraries write) to a temporary
    file for the duration; the yielded list receives its non-empty lines on exit."""
    lines: list[str] = []
    sys.stderr.flush()
    saved = os.dup(2)
    with tempfile.TemporaryFile() as sink:
        os.dup2(sink.fileno(), 2)
        try:
            yield lines
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            sink.seek(0)
            text = sink.read().decode("utf-8", errors="replace")
            lines.extend(line.strip() for line in text.splitlines() if line.strip())


def check_urdf_model(model: pin.Model, source: str, urdf_name: str) -> None:
    """Refuse a built URDF model without mass or with a non-physical body.

    Raises
    ------
    DescriptionError
        (key ``urdf``) total mass 0, or a body whose mass, centre of mass or inertia is not
        finite, whose mass is negative, or whose inertia is not positive semidefinite.
    """
    total = 0.0
    for jid in range(model.njoints):
        body = model.inertias[jid]
        mass, lever, inertia = float(body.mass), np.asarray(body.lever), np.asarray(body.inertia)
        name = model.names[jid]
        if not (
            math.isfinite(mass) and np.all(np.isfinite(lever)) and np.all(np.isfinite(inertia))
        ):
            raise DescriptionError(
                source, "urdf", f"{urdf_name}: the body of joint {name} has non-finite mass data"
            )
        if mass < 0.0:
            raise DescriptionError(
                source, "urdf", f"{urdf_name}: the body of joint {name} has mass {mass:g} kg < 0"
            )
        eig = np.linalg.eigvalsh(0.5 * (inertia + inertia.T))
        if eig.min() < -1e-9 * float(np.abs(eig).max()):  # relative: rounding of merged bodies
            raise DescriptionError(
                source,
                "urdf",
                f"{urdf_name}: the inertia of the body of joint {name} is not positive "
                f"semidefinite (eigenvalues {eig.round(12).tolist()} kg m^2)",
            )
        total += mass
    if not total > 0.0:
        raise DescriptionError(
            source, "urdf", f"{urdf_name}: the links' masses add up to {total:g} kg; expected > 0"
        )
