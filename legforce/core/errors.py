"""Exception and warning hierarchy of legforce.

Every error the library raises on purpose derives from :class:`LegforceError`. The CLI turns
:class:`InputError` (bad input: exit code 2) and :class:`AnalysisError` (the analysis says no:
exit code 1) into one line on stderr without a traceback.
"""

from __future__ import annotations

import re

#: Control characters (newline, tab, ...): escaped in error texts, refused in names.
CONTROL_CHARACTERS = re.compile(r"[\x00-\x1f\x7f]")


def one_line(text: str) -> str:
    """``text`` with every control character (newline, tab, ...) written as an escape, ``\\n``."""
    return CONTROL_CHARACTERS.sub(lambda m: repr(m.group())[1:-1], text)


class LegforceError(Exception):
    """Root of every error legforce raises on purpose.

    Its text is always one line: control characters (a newline in a name or a file name, say)
    are shown as escapes, so that the CLI's one-line error stays one line.
    """

    def __str__(self) -> str:
        return one_line(super().__str__())


class InputError(LegforceError):
    """The user's input is wrong (CLI exit code 2)."""


class DescriptionError(InputError):
    """A robot or terrain description is invalid.

    Parameters
    ----------
    source
        The file (or a label such as ``<stdin>``) the description came from.
    key_path
        Where in the file, e.g. ``legs[2].segments[1].EI_y``; empty for the whole file.
    problem
        What is wrong and what is expected.
    """

    def __init__(self, source: str, key_path: str, problem: str) -> None:
        self.source = source
        self.key_path = key_path
        self.problem = problem
        where = f"{source}: {key_path}" if key_path else source
        super().__init__(f"{where}: {problem}")


class UnknownNameError(InputError):
    """A shipped robot, terrain, foot, solver or similar name does not exist."""


class TerrainError(LegforceError):
    """A terrain query cannot be answered (outside a height map, degenerate normal, ...)."""


class TerrainInputError(TerrainError, InputError):
    """A terrain query failed because of what the user asked (CLI exit code 2)."""


class PlacementError(InputError):
    """A stance cannot be placed as asked (fewer than 3 support feet, unknown foot, ...)."""


class ReachError(PlacementError):
    """A support foot cannot reach the terrain or its foothold.

    Attributes
    ----------
    foot
        Name of the foot that cannot reach.
    gap_m
        Remaining distance between the foot and its target [m].
    """

    def __init__(self, foot: str, gap_m: float, detail: str = "") -> None:
        self.foot = foot
        self.gap_m = float(gap_m)
        text = f"foot {foot} cannot reach its foothold: gap {gap_m:.4g} m"
        super().__init__(f"{text} ({detail})" if detail else text)


class AnalysisError(LegforceError):
    """The analysis itself says no (infeasible, unstable; CLI exit code 1)."""


class MechanismError(AnalysisError):
    """The support set cannot hold the platform in every direction (e.g. collinear feet)."""


class PlanarMechanismError(MechanismError):
    """A planar equilibrium matrix is rank-deficient: a mechanism (a free motion no unknown
    resists) and, the system being square, as many undetermined unknown combinations.

    Attributes
    ----------
    rank, size
        Numerical rank and order of the square equilibrium matrix.
    motion
        One free motion per missing rank, by equation name: the weight of each equilibrium
        equation in a combination that no unknown enters. Read per body as the virtual velocity
        ``(vx, vy)`` of its moment point and its angular velocity ``omega`` (from the ``.Fx``,
        ``.Fy`` and ``.M`` rows), under which no unknown force does work.
    undetermined
        One combination of unknowns per missing rank, by unknown name, that can be added to any
        solution without disturbing equilibrium (a self-stress).
    """

    def __init__(
        self,
        message: str,
        rank: int,
        size: int,
        motion: list[dict[str, float]],
        undetermined: list[dict[str, float]],
    ) -> None:
        self.rank = rank
        self.size = size
        self.motion = motion
        self.undetermined = undetermined
        super().__init__(message)


class SingularFlexibilityError(InputError):
    """The flexibility (or stiffness) matrix is singular: the structure needs more compliance
    data (typically axial stiffness ``EA`` of legs that would otherwise be axially rigid)."""


class InfeasibleError(AnalysisError):
    """No force distribution satisfies the constraints (friction cones, bounds, torque limits).

    Attributes
    ----------
    friction_scale
        ``(low, high)``: the common factor on every friction coefficient proved infeasible
        (``low``) and proved feasible (``high``; ``inf`` where none is), when the QP computed
        it; else None.
    """

    def __init__(self, message: str, *, friction_scale: tuple[float, float] | None = None) -> None:
        super().__init__(message)
        self.friction_scale = friction_scale


class NonFiniteResultError(LegforceError):
    """A result to be written holds a NaN or an infinity (CLI exit code 1): a bug or a case the
    input checks missed, never written as an answer."""


class LegforceWarning(UserWarning):
    """Root of the warnings legforce emits."""
