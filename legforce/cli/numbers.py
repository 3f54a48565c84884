"""The numbers of the command line: every numeric option's argparse ``type`` and its bound.

Every option that takes a number, or numbers inside a text (``--at X,Y``,
``--load FX,FY,FZ@X,Y,Z``, ``--theta1 START:STOP:STEP``, ``--joints NAME=DEG,...``), gets its
``type`` from this module. The type refuses, before any work, a value that is not a finite
number within the option's bound, in one line naming the option (argparse adds it), the bound
and the value (exit code 2). Each type carries a :class:`Numeric` as its ``numeric`` attribute:
the value's template, a legal example and each number's bound; ``tests/test_cli_numbers.py``
walks the parser tree with it (0, -1, tiny, huge, infinite and NaN in every number), and fails
on an option that holds numbers without one.

The bounds are physical and far from where the computations overflow. Each is a named constant
below, or one of :mod:`legforce.core.limits` (the descriptions' ranges, used where an option gives
the
same quantity), with its reason; the README's "Command-line limits" lists them. A text option's
type checks the text and keeps it as typed: the command parses it again with the same function
where it uses it (:func:`usage_error` names the option there).
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TypeVar

from legforce.core.errors import InputError
from legforce.core.limits import (
    ANGLE_MAX,
    FOOTHOLD_ERROR_MAX_M,
    LOAD_MAX_N,
    MU_MAX,
    ROBOT_LENGTH_MAX_M,
    TERRAIN_EXTENT_MAX_M,
    TERRAIN_STIFFNESS_MAX_N_M,
    TERRAIN_STIFFNESS_MIN_N_M,
)

T = TypeVar("T")

# -- bounds of the command line's physical numbers (README, "Command-line limits") --------------
#: Largest stride, swing height, body shift margin and overturning step [m]: the longest legs of
#: walking machines are about 3 m (Timberjack's walking harvester, Mantis), so no step or swing
#: of one reaches 10 m.
GAIT_LENGTH_MAX_M = 10.0
#: Largest speed of a walking robot or a leg's hip [m/s]: cheetahs run at about 30 m/s and the
#: fastest legged robots at about 6 m/s; the quasi-static analyses mean nothing near 100 m/s.
SPEED_MAX_M_S = 100.0
#: Largest safety factor of ``size`` [-]: structural codes ask for 1.5 to 4; beyond 100 every
#: tube is at the largest diameter anyway.
SAFETY_MAX = 100.0
#: Smallest and largest outer diameter of a sized tube (``--diameter-range``) [m]. A 1 mm tube
#: at D/t 100 of the softest shipped material (PA12) still has EI above the descriptions'
#: STIFFNESS_MIN (1e-6 N m^2); a 1 m tube's area stays within SECTION_MAX (1 m^2).
DIAMETER_MIN_M = 1e-3
DIAMETER_MAX_M = 1.0
#: Largest outer diameter over wall (``--wall-ratio``) [-]: thinner tubes fail by local (shell)
#: buckling long before they yield, which the sizing does not check (D/t 100 is a beer can's 3).
WALL_RATIO_MAX = 100.0
#: Thinnest fixed wall (``--wall``) [m]: 10 um, thinner than any drawn tube's; the thickest is
#: half the largest diameter (a solid rod).
WALL_MIN_M = 1e-5
#: Largest random seed (``wmr optimize --seed``): numpy's legacy seeds are 32-bit.
SEED_MAX = 2**32 - 1


@dataclass(frozen=True)
class Bound:
    """The interval a number of the command line must lie in (finite ends: see the tests).

    ``low_open`` / ``high_open``: the end itself is excluded.
    """

    low: float
    high: float
    low_open: bool = False
    high_open: bool = False
    unit: str = ""

    def holds(self, value: float) -> bool:
        """``value`` is finite and within the bound."""
        if not math.isfinite(value):
            return False
        above = value > self.low if self.low_open else value >= self.low
        below = value < self.high if self.high_open else value <= self.high
        return above and below

    def __str__(self) -> str:
        """``> 0 and <= 100 m/s``, ``in [-720, 720] deg``."""
        if self.low == -self.high and not (self.low_open or self.high_open):
            text = f"in [{self.low:g}, {self.high:g}]"
            return f"{text} {self.unit}" if self.unit else text
        parts = []
        if math.isfinite(self.low):
            parts.append(f"{'>' if self.low_open else '>='} {self.low:g}")
        if math.isfinite(self.high):
            parts.append(f"{'<' if self.high_open else '<='} {self.high:g}")
        text = " and ".join(parts)
        return f"{text} {self.unit}" if self.unit else text


def symmetric(limit: float, unit: str = "") -> Bound:
    """``[-limit, limit]``."""
    return Bound(-limit, limit, unit=unit)


@dataclass(frozen=True)
class Numeric:
    """What a numeric option's argparse type reads (its ``numeric`` attribute).

    Attributes
    ----------
    template
        The value with a ``{}`` per number (``{}``, ``{},{}``, ``FOOT={},{},{}``); ``FOOT`` and
        ``JOINT`` stand for a foot's and a joint's name.
    example
        A legal text for each ``{}`` (for the tests and the help).
    bounds
        Each number's bound.
    integer, angle
        The numbers are integers; angles (degrees, or with a ``deg`` / ``rad`` suffix).
    """

    template: str
    example: tuple[str, ...]
    bounds: tuple[Bound, ...]
    integer: bool = False
    angle: bool = False


def _tagged(convert: Callable[[str], T], numeric: Numeric, name: str) -> Callable[[str], T]:
    convert.numeric = numeric  # type: ignore[attr-defined]
    convert.__name__ = name  # argparse names the type in "invalid <name> value" messages
    return convert


# -- one number ----------------------------------------------------------------------------------
def number(
    bound: Bound, example: str = "1", expected: str = "expected a finite number"
) -> Callable[[str], float]:
    """An argparse ``type``: a finite number within ``bound`` (refused: ``expected``, the bound
    and the text)."""

    def convert(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            value = math.nan
        if not bound.holds(value):
            raise argparse.ArgumentTypeError(f"{expected} {bound}, got {text!r}")
        return value

    return _tagged(convert, Numeric("{}", (example,), (bound,)), "finite_float")


def finite_float(
    low: float | None = None,
    high: float | None = None,
    *,
    low_inclusive: bool = False,
    high_inclusive: bool = False,
    unit: str = "",
    example: str | None = None,
) -> Callable[[str], float]:
    """An argparse ``type``: a finite number within ``low``..``high`` (exclusive ends unless
    ``low_inclusive`` / ``high_inclusive``; a missing end is infinite, which the tests refuse
    for an option). argparse reports a refused value as ``argument --OPTION: ...`` (exit 2)."""
    bound = Bound(
        -math.inf if low is None else low,
        math.inf if high is None else high,
        low_open=not low_inclusive,
        high_open=not high_inclusive,
        unit=unit,
    )
    if example is None:
        inside = [v for v in (1.0, high, low) if v is not None and bound.holds(v)]
        example = repr(inside[0]) if inside else repr(0.5 * (bound.low + bound.high))
    return number(bound, example)


def _parsed_within(parse: Callable[[str], T], bound: Bound, expected: str) -> Callable[[str], T]:
    """An argparse ``type``: ``parse(text)`` within ``bound``; a text ``parse`` refuses
    (``ValueError``) or a value outside ``bound``: ``expected {expected}, got 'TEXT'``."""

    def convert(text: str) -> T:
        try:
            value = parse(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected {expected}, got {text!r}") from None
        if not bound.holds(value):
            raise argparse.ArgumentTypeError(f"expected {expected}, got {text!r}")
        return value

    return convert


def bounded_int(low: int, high: int | None = None) -> Callable[[str], int]:
    """An argparse ``type``: an integer in ``low``..``high`` (both included)."""
    expected = f"an integer >= {low}" + (f" and <= {high}" if high is not None else "")
    bound = Bound(low, math.inf if high is None else high)
    convert = _parsed_within(int, bound, expected)
    return _tagged(convert, Numeric("{}", (str(low),), (bound,), integer=True), "bounded_int")


#: The unit suffixes an angle may carry on the command line; a bare number is degrees.
ANGLE_UNITS = {"deg": 1.0, "rad": 180.0 / math.pi}


def to_degrees(text: str) -> float:
    """An angle as a person types it -> degrees: ``35`` and ``35deg`` are degrees, ``0.6rad``
    radians (every angle option of the command line reads this way). ``ValueError`` if it is
    not a finite number with an optional unit."""
    body = text.strip()
    scale = 1.0
    for unit, factor in ANGLE_UNITS.items():
        if body.endswith(unit):
            body, scale = body[: -len(unit)].strip(), factor
            break
    value = float(body) * scale
    if not math.isfinite(value):
        raise ValueError(text)
    return value


def angle_deg(
    low: float = -ANGLE_MAX,
    high: float = ANGLE_MAX,
    *,
    low_inclusive: bool = False,
    high_inclusive: bool = False,
) -> Callable[[str], float]:
    """An argparse ``type``: an angle in degrees (bare, ``deg`` or ``rad`` suffix, see
    :func:`to_degrees`) within ``low``..``high`` degrees (exclusive ends unless inclusive)."""
    bound = Bound(low, high, low_open=not low_inclusive, high_open=not high_inclusive, unit="deg")
    expected = f"an angle (degrees, or with a unit: 10deg, 0.17rad) {bound}"
    convert = _parsed_within(to_degrees, bound, expected)
    example = "0" if bound.holds(0.0) else repr(0.5 * (low + high))
    return _tagged(convert, Numeric("{}", (example,), (bound,), angle=True), "angle")


#: Any heading or joint angle: within the descriptions' ANGLE_MAX (two turns).
ANGLE = angle_deg(-ANGLE_MAX, ANGLE_MAX, low_inclusive=True, high_inclusive=True)


# -- numbers inside a text -----------------------------------------------------------------------
def parse_numbers(
    text: str, names: Sequence[str], bounds: Sequence[Bound], sep: str = ","
) -> tuple[float, ...]:
    """``text`` as ``len(names)`` numbers separated by ``sep``, each within its bound.

    Raises ``ValueError`` whose message says what is expected (without the option's name).
    """
    parts = text.split(sep)
    if len(parts) != len(names):
        separated = {",": "comma", ":": "colon"}.get(sep, repr(sep))
        raise ValueError(
            f"expected {len(names)} {separated}-separated numbers {sep.join(names)}, got {text!r}"
        )
    values = []
    for name, part, bound in zip(names, parts, bounds, strict=True):
        try:
            value = float(part)
        except ValueError:
            value = math.nan
        if not bound.holds(value):
            raise ValueError(f"{name} = {part.strip()!r}: expected a finite number {bound}")
        values.append(value)
    return tuple(values)


def parse_angle(text: str, name: str, bound: Bound) -> float:
    """One angle of a text [deg] (see :func:`to_degrees`) within ``bound``; ``ValueError``."""
    try:
        value = to_degrees(text)
    except ValueError:
        value = math.nan
    if not bound.holds(value):
        raise ValueError(
            f"{name} = {text.strip()!r}: expected an angle (degrees, or 0.6rad) {bound}"
        )
    return value


def checked_text(parse: Callable[[str], object], numeric: Numeric) -> Callable[[str], str]:
    """An argparse ``type`` that checks a text with ``parse`` (which raises ``ValueError``
    saying what is expected) and keeps it as typed."""

    def convert(text: str) -> str:
        try:
            parse(text)
        except ValueError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None
        return text

    return _tagged(convert, numeric, "numbers")


def usage_error(parse: Callable[[str], T], option: str, text: str) -> T:
    """``parse(text)``, its ``ValueError`` as an :class:`~legforce.core.errors.InputError` naming
    ``option`` (a command parsing a checked text, or a value from a file)."""
    try:
        return parse(text)
    except ValueError as exc:
        raise InputError(f"{option}: {exc}") from None


#: Where a point of the world lies [m]: within the terrains' extent.
POSITION = symmetric(TERRAIN_EXTENT_MAX_M, "m")
#: A component of an external force [N].
FORCE = symmetric(LOAD_MAX_N, "N")
#: A terrain spring's stiffness [N/m].
STIFFNESS = Bound(TERRAIN_STIFFNESS_MIN_N_M, TERRAIN_STIFFNESS_MAX_N_M, unit="N/m")
#: A component of a foothold's displacement [m]: the linear model's (legforce.core.limits).
FOOTHOLD_ERROR = symmetric(FOOTHOLD_ERROR_MAX_M, "m")
#: A heading or joint angle [deg].
ANGLE_BOUND = symmetric(ANGLE_MAX, "deg")


def parse_xy(text: str) -> tuple[float, float]:
    """``X,Y`` [m] (``--at``)."""
    x, y = parse_numbers(text, ("X", "Y"), (POSITION, POSITION))
    return x, y


def parse_load_text(text: str) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """``FX,FY,FZ@X,Y,Z`` [N @ m] (``--load``): the force and the point."""
    force, sep, point = text.partition("@")
    if not sep or len(force.split(",")) != 3 or len(point.split(",")) != 3:
        raise ValueError(f"expected FX,FY,FZ@X,Y,Z (newtons at metres), got {text!r}")
    return (
        parse_numbers(force, ("FX", "FY", "FZ"), (FORCE,) * 3),
        parse_numbers(point, ("X", "Y", "Z"), (POSITION,) * 3),
    )


def parse_stiffness(text: str) -> tuple[float, float]:
    """``KN,KT`` [N/m] (``--terrain-stiffness``)."""
    parts = text.split(",")
    try:
        k_n, k_t = parse_numbers(text, ("KN", "KT"), (STIFFNESS, STIFFNESS))
    except ValueError as exc:
        if len(parts) != 2:
            raise
        raise ValueError(f"terrain stiffness must be positive: {exc}") from None
    return k_n, k_t


def parse_foothold_error(text: str) -> tuple[str, tuple[float, ...]]:
    """``FOOT=T1,T2,N`` [m] (one ``--foothold-error``): the foot and its displacement."""
    foot, sep, numbers = text.partition("=")
    if not sep or not foot.strip():
        raise ValueError(f"expected FOOT=T1,T2,N [m], got {text!r}")
    try:
        return foot, parse_numbers(numbers, ("T1", "T2", "N"), (FOOTHOLD_ERROR,) * 3)
    except ValueError as exc:
        if len(numbers.split(",")) != 3:
            raise
        raise ValueError(
            f"{exc} (the linear model takes at most {FOOTHOLD_ERROR_MAX_M:g} m)"
        ) from None


def parse_joints(text: str) -> list[tuple[str, float]]:
    """``NAME=ANGLE,...`` (``--joints``): (name, degrees) pairs, names not checked here."""
    pairs = []
    for item in text.split(","):
        name, sep, value = item.partition("=")
        if not sep or not name.strip():
            raise ValueError(f"expected NAME=ANGLE pairs (degrees, or 0.6rad), got {item!r}")
        pairs.append((name.strip(), parse_angle(value, name.strip(), ANGLE_BOUND)))
    return pairs


def list_type(bound: Bound, example: tuple[str, ...], most: int = 20) -> Callable[[str], str]:
    """An argparse ``type``: 1 to ``most`` comma-separated numbers within ``bound``."""
    numeric = Numeric(",".join("{}" for _ in example), example, (bound,) * len(example))
    return checked_text(lambda text: parse_list(text, bound, most), numeric)


def parse_list(text: str, bound: Bound, most: int = 20) -> tuple[float, ...]:
    """1 to ``most`` comma-separated numbers, each within ``bound``."""
    parts = text.split(",")
    if len(parts) > most:
        raise ValueError(f"expected at most {most} comma-separated numbers, got {len(parts)}")
    names = [f"number {k + 1}" for k in range(len(parts))]
    return parse_numbers(text, names, (bound,) * len(parts))


def parse_xyz(text: str) -> tuple[float, float, float]:
    """``X,Y,Z`` [m] (``capacity --payload-at``)."""
    x, y, z = parse_numbers(text, ("X", "Y", "Z"), (POSITION,) * 3)
    return x, y, z


#: A component of a direction (normalised by its user; not all zero).
DIRECTION_COMPONENT = symmetric(1e6)


def parse_direction(text: str) -> tuple[float, float, float]:
    """``DX,DY,DZ`` (``capacity --direction``): a direction, not all zero."""
    values = parse_numbers(text, ("DX", "DY", "DZ"), (DIRECTION_COMPONENT,) * 3)
    if not any(values):
        raise ValueError(f"expected a direction DX,DY,DZ, not all zero, got {text!r}")
    return values[0], values[1], values[2]


#: ``--payload-at X,Y,Z``.
XYZ = checked_text(parse_xyz, Numeric("{},{},{}", ("0", "0", "0.1"), (POSITION,) * 3))
#: ``--direction DX,DY,DZ``.
DIRECTION = checked_text(
    parse_direction, Numeric("{},{},{}", ("1", "0", "0"), (DIRECTION_COMPONENT,) * 3)
)
#: ``--at X,Y``.
XY = checked_text(parse_xy, Numeric("{},{}", ("0", "0"), (POSITION, POSITION)))
#: ``--load FX,FY,FZ@X,Y,Z``.
LOAD = checked_text(
    parse_load_text,
    Numeric("{},{},{}@{},{},{}", ("0", "0", "-10", "0", "0", "0"), (FORCE,) * 3 + (POSITION,) * 3),
)
#: ``--terrain-stiffness KN,KT``.
TERRAIN_STIFFNESS = checked_text(
    parse_stiffness, Numeric("{},{}", ("1e6", "1e6"), (STIFFNESS, STIFFNESS))
)
#: ``--foothold-error FOOT=T1,T2,N``.
FOOTHOLD = checked_text(
    parse_foothold_error, Numeric("FOOT={},{},{}", ("0", "0", "-0.002"), (FOOTHOLD_ERROR,) * 3)
)
#: ``--joints NAME=ANGLE,...``.
JOINTS = checked_text(parse_joints, Numeric("JOINT={}", ("10",), (ANGLE_BOUND,), angle=True))
#: A length of a robot [m] (``--base-height``, ``--max-deflection``).
ROBOT_LENGTH = finite_float(0.0, ROBOT_LENGTH_MAX_M, high_inclusive=True, unit="m")
#: A stride, swing height or overturning step [m].
GAIT_LENGTH = finite_float(0.0, GAIT_LENGTH_MAX_M, high_inclusive=True, unit="m")
#: A speed [m/s].
SPEED = finite_float(0.0, SPEED_MAX_M_S, high_inclusive=True, unit="m/s")
#: A Coulomb friction coefficient [-]: the descriptions' range.
MU = number(Bound(0.0, MU_MAX, low_open=True), "0.6", "the friction coefficient must be")
