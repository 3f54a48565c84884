"""Elements of a planar quasi-static equilibrium problem: bodies, loads, pins, contacts.

Conventions: SI units, x to the right, y up, moments counter-clockwise positive. Every element
is a frozen dataclass checked once on construction; cross-references between elements (body
names) are checked by :class:`legforce.planar.PlanarSystem`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

from legforce.core.constants import PLANAR_UNIT_TOL, STANDARD_GRAVITY
from legforce.core.errors import InputError

__all__ = ["FRICTION_LAWS", "Body", "Contact", "FrictionLaw", "Load", "Pin", "Vector2"]

Vector2 = tuple[float, float]
FrictionLaw = Literal["unknown", "coulomb", "frictionless", "free-rolling", "fixed"]
#: The friction laws a :class:`Contact` accepts.
FRICTION_LAWS: tuple[str, ...] = ("unknown", "coulomb", "frictionless", "free-rolling", "fixed")

_Number = float | int


def _name(value: object, what: str) -> str:
    if not isinstance(value, str) or not value:
        raise InputError(f"{what} must be a non-empty string, got {value!r}")
    return value


def _scalar(value: object, what: str) -> float:
    try:
        number = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise InputError(f"{what} must be a number, got {value!r}") from None
    if not math.isfinite(number):
        raise InputError(f"{what} must be finite, got {value!r}")
    return number


def _vector(value: object, what: str) -> Vector2:
    try:
        x, y = value  # type: ignore[misc]
    except (TypeError, ValueError):
        raise InputError(f"{what} must be a pair (x, y), got {value!r}") from None
    return (_scalar(x, what), _scalar(y, what))


def _unit(value: object, what: str) -> Vector2:
    v = _vector(value, what)
    norm = math.hypot(*v)
    if abs(norm - 1.0) > PLANAR_UNIT_TOL:
        raise InputError(f"{what} must be a unit vector, got {v!r} of length {norm:.12g}")
    return v


@dataclass(frozen=True)
class Body:
    """A rigid body: three equilibrium equations ``name.Fx``, ``name.Fy``, ``name.M``.

    Parameters
    ----------
    name
        Unique body name.
    moment_point
        (x, y) point [m] about which the moment equation ``name.M`` is written. It changes the
        coefficients of that row (not the solution); choose it to match a hand derivation, e.g.
        the pin P of link 1 in seed 000 eq. (3).
    """

    name: str
    moment_point: Vector2 = (0.0, 0.0)

    def __post_init__(self) -> None:
        _name(self.name, "Body name")
        object.__setattr__(
            self, "moment_point", _vector(self.moment_point, f"body {self.name}: moment_point")
        )

    @property
    def equations(self) -> tuple[str, str, str]:
        """The names of the body's three equations, in their default order."""
        return (f"{self.name}.Fx", f"{self.name}.Fy", f"{self.name}.M")


@dataclass(frozen=True)
class Load:
    """A known load on a body: a force [N] through ``point`` [m] plus a couple [N m].

    Weights are ``force=(0, -m g)`` at the centre of mass (see :meth:`weight`); d'Alembert
    inertia loads are ``force=-m a_G`` at the centre of mass and ``moment=-I_G alpha``
    (see :meth:`inertia`, seed 001 sect. 8).
    """

    body: str
    point: Vector2
    force: Vector2 = (0.0, 0.0)
    moment: float = 0.0
    name: str = ""

    def __post_init__(self) -> None:
        label = f"load {self.name or '<unnamed>'} on {self.body!r}"
        _name(self.body, f"{label}: body")
        object.__setattr__(self, "point", _vector(self.point, f"{label}: point"))
        object.__setattr__(self, "force", _vector(self.force, f"{label}: force"))
        object.__setattr__(self, "moment", _scalar(self.moment, f"{label}: moment"))

    @classmethod
    def weight(
        cls, body: str, point: Vector2, mass: _Number, g: _Number = STANDARD_GRAVITY, name: str = ""
    ) -> Load:
        """The weight ``(0, -mass g)`` [N] of a mass [kg] at ``point``, y up."""
        return cls(body, point, (0.0, -float(mass) * float(g)), 0.0, name)

    @classmethod
    def inertia(
        cls,
        body: str,
        point: Vector2,
        mass: _Number,
        acceleration: Vector2,
        inertia: _Number = 0.0,
        angular_acceleration: _Number = 0.0,
        name: str = "",
    ) -> Load:
        """The d'Alembert load of a body: ``-mass a_G`` [N] at the centre of mass ``point`` and
        the couple ``-inertia alpha`` [N m] (inertia about the centre of mass [kg m^2])."""
        ax, ay = _vector(acceleration, f"inertia load on {body!r}: acceleration")
        force = (-float(mass) * ax, -float(mass) * ay)
        return cls(body, point, force, -float(inertia) * float(angular_acceleration), name)


@dataclass(frozen=True)
class Pin:
    """A pin joint between ``body`` and ``other`` (or the fixed ground when ``other`` is None).

    Unknowns ``name.x`` and ``name.y`` [N] are the force ON ``body`` FROM ``other``; ``other``
    receives the opposite force (Newton's third law). With ``torque=True`` the pin also carries
    an unknown couple ``name.M`` [N m] on ``body`` from ``other`` (a motor, or the joint moment
    ``M23`` of seed 001 eq. (30)).

    ``known_x`` / ``known_y`` [N], when given, make that component of the pin force a known
    value instead of an unknown (e.g. the body's weight share pressing on a walking leg's hip,
    its horizontal component left unknown): the component is a known load on ``body`` (and its
    opposite on ``other``), and ``name.x`` / ``name.y`` leaves the unknowns.
    """

    name: str
    body: str
    other: str | None
    point: Vector2
    torque: bool = False
    known_x: float | None = None
    known_y: float | None = None

    def __post_init__(self) -> None:
        _name(self.name, "Pin name")
        _name(self.body, f"pin {self.name}: body")
        if self.other is not None:
            _name(self.other, f"pin {self.name}: other")
            if self.other == self.body:
                raise InputError(f"pin {self.name} joins body {self.body!r} to itself")
        object.__setattr__(self, "point", _vector(self.point, f"pin {self.name}: point"))
        for axis in ("known_x", "known_y"):
            value = getattr(self, axis)
            if value is not None:
                object.__setattr__(self, axis, _scalar(value, f"pin {self.name}: {axis}"))

    @property
    def unknowns(self) -> tuple[str, ...]:
        """``(name.x, name.y)`` (less a known component), plus ``name.M`` for a pin with an
        unknown torque."""
        base = tuple(
            f"{self.name}.{axis}"
            for axis, known in (("x", self.known_x), ("y", self.known_y))
            if known is None
        )
        return (*base, f"{self.name}.M") if self.torque else base


@dataclass(frozen=True)
class Contact:
    """A contact of ``body`` with the fixed environment (ground, wall, stair).

    The contact force on the body is ``N normal + F tangent``.

    Parameters
    ----------
    name
        Contact name; its unknowns are ``N_<name>`` and (law ``"unknown"``) ``F_<name>``.
    body
        The body touched.
    point
        (x, y) contact point [m].
    normal
        Unit direction of the normal force ``N`` on the body (away from the surface).
    tangent
        Unit direction of positive friction ``F``, perpendicular to ``normal``. Default: the
        normal turned 90 degrees clockwise, ``(n_y, -n_x)`` (floor normal +y gives +x, wall
        normal -x gives +y: the directions of F_W2 and F_W1 in seed 000).
    law
        ``"unknown"``: N and F unknown (friction not at its limit, e.g. C1 of seed 000 state 1);
        ``"coulomb"``: ``F = mu N`` along ``tangent`` (a wheel at its Coulomb limit, eq. (14));
        ``"frictionless"`` or ``"free-rolling"``: ``F = 0``; ``"fixed"``: ``F = friction``, known.
    mu
        Friction coefficient [-]; required by ``"coulomb"``, used by the Coulomb margins of
        ``"unknown"`` contacts.
    friction
        The known friction force [N] of law ``"fixed"``.
    """

    name: str
    body: str
    point: Vector2
    normal: Vector2
    tangent: Vector2 | None = None
    law: FrictionLaw = "unknown"
    mu: float | None = None
    friction: float | None = None

    def __post_init__(self) -> None:
        label = f"contact {self.name}"
        _name(self.name, "Contact name")
        _name(self.body, f"{label}: body")
        object.__setattr__(self, "point", _vector(self.point, f"{label}: point"))
        n = _unit(self.normal, f"{label}: normal")
        object.__setattr__(self, "normal", n)
        t = (n[1], -n[0]) if self.tangent is None else _unit(self.tangent, f"{label}: tangent")
        if abs(n[0] * t[0] + n[1] * t[1]) > PLANAR_UNIT_TOL:
            raise InputError(f"{label}: tangent {t!r} is not perpendicular to normal {n!r}")
        object.__setattr__(self, "tangent", t)
        if self.law not in FRICTION_LAWS:
            raise InputError(f"{label}: law {self.law!r} is not one of {', '.join(FRICTION_LAWS)}")
        if self.mu is not None:
            mu = _scalar(self.mu, f"{label}: mu")
            if mu < 0.0:
                raise InputError(f"{label}: mu must be >= 0, got {mu!r}")
            object.__setattr__(self, "mu", mu)
        elif self.law == "coulomb":
            raise InputError(f"{label}: law 'coulomb' needs mu")
        if self.law == "fixed":
            if self.friction is None:
                raise InputError(f"{label}: law 'fixed' needs the known friction force")
            object.__setattr__(self, "friction", _scalar(self.friction, f"{label}: friction"))
        elif self.friction is not None:
            raise InputError(f"{label}: friction is given only with law 'fixed', not {self.law!r}")

    @property
    def normal_unknown(self) -> str:
        return f"N_{self.name}"

    @property
    def friction_unknown(self) -> str:
        return f"F_{self.name}"

    @property
    def unknowns(self) -> tuple[str, ...]:
        """``(F_<name>, N_<name>)`` for law ``"unknown"`` (the order of seed 000 eq. (15)),
        else ``(N_<name>,)``."""
        if self.law == "unknown":
            return (self.friction_unknown, self.normal_unknown)
        return (self.normal_unknown,)

    def friction_value(self, N: float, F: float | None = None) -> float:
        """The friction force [N] given the normal force ``N`` (and ``F`` for law unknown)."""
        if self.law == "unknown":
            if F is None:
                raise InputError(f"contact {self.name}: law 'unknown' needs F")
            return float(F)
        if self.law == "coulomb":
            return float(self.mu) * float(N)  # type: ignore[arg-type]
        if self.law == "fixed":
            return float(self.friction)  # type: ignore[arg-type]
        return 0.0
