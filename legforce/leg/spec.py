"""The leg-mechanism description (``kind: leg_mechanism``, seed 001 sect. 8), validated once.

A planar leg: link 1 (AB) pinned at the hip point A, link 2 (BC), foot 3 pinned at C whose
curved sole rolls on the ground at P. Angles ``phi1, phi2, phi3`` are absolute (from the world
+x axis, counter-clockwise positive) [rad]; x is the walking direction, y is up.

The file gives the hip motion ``X_A(t), Y_A(t)`` [m] and the drive law ``phi1(t)`` [rad] as
expressions of ``t`` [s] (exact derivatives, :mod:`legforce.terrain.expr`) or as tables (a
cubic spline), the links' lengths, masses, centres of mass in link coordinates and inertias
about the centre of mass, the foot's sole (a named family or expressions of ``lam``, the sole
parameter: ``lambda`` is a Python keyword), the friction coefficient and the driven joint(s).
An optional ``hip_load`` gives the body's share of weight pressing on the hip (the known
vertical component of the hip's force on AB); with it two joints are driven, without it one.
An optional top-level ``cam:`` mapping is kept unparsed (the gravity-compensation cam of
seed-math 2.8 is described there by another module).
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from legforce.core import validation
from legforce.core.description import (
    Angle,
    Mass,
    Mu,
    Name,
    PositiveRobotLength,
    RobotLength,
    Strict,
    real,
)
from legforce.core.limits import INERTIA_MAX_KG_M2

__all__ = [
    "CircularSoleSpec",
    "DriveSpec",
    "ExpressionSoleSpec",
    "FlatWithArcsSoleSpec",
    "FootSpec",
    "HipLoadSpec",
    "HipSpec",
    "LegMechanismSpec",
    "LinkSpec",
    "PolynomialSoleSpec",
    "SoleDesignSpec",
    "SoleSpec",
    "TableLawSpec",
    "TimeLaw",
]

Inertia = real(ge=0.0, le=INERTIA_MAX_KG_M2, description="inertia about the centre of mass")
Time = real(ge=0.0, le=1e6)
Point2 = tuple[RobotLength, RobotLength]


class TableLawSpec(Strict):
    """A law given as a table: ``t`` [s] strictly increasing, ``value`` at each ``t``; a cubic
    spline (not-a-knot) through them gives the value and its first two derivatives."""

    t: list[Time] = validation.Field(min_length=4, max_length=10000)
    value: list[real(ge=-1e3, le=1e3)] = validation.Field(min_length=4, max_length=10000)

    @validation.model_validator(mode="after")
    def _check(self) -> TableLawSpec:
        if len(self.t) != len(self.value):
            raise ValueError(
                f"t has {len(self.t)} entries and value {len(self.value)}; expected as many"
            )
        for i in range(1, len(self.t)):
            if not self.t[i] > self.t[i - 1]:
                raise ValueError(
                    f"t must increase strictly (t[{i}] = {self.t[i]} after "
                    f"t[{i - 1}] = {self.t[i - 1]})"
                )
        return self


#: A law of time: an expression of ``t`` (text or number) or a table.
TimeLaw = Annotated[
    str | real(ge=-1e3, le=1e3) | TableLawSpec,
    validation.Field(
        description="an expression of t [s] (text), a number, or {t: [...], value: [...]}"
    ),
]


class HipSpec(Strict):
    """The hip point A's motion in the world [m]."""

    x: TimeLaw = validation.Field(description="X_A(t) [m]")
    y: TimeLaw = validation.Field(description="Y_A(t) [m]")


Joint = Literal["A", "B", "C"]


class DriveSpec(Strict):
    """The drive law and the driven joint(s): ``joint`` (one drive, the default ``A``) or
    ``joints`` (two drives, with a ``hip_load``); not both."""

    phi1: TimeLaw = validation.Field(description="phi1(t), absolute angle of link AB [rad]")
    joint: Joint | None = validation.Field(
        None,
        description="the one driven joint (A: M01 between hip and AB; B: M12; C: M23 between BC "
        "and the foot); the other pins carry no moment. Default A when joints is not given",
    )
    joints: list[Joint] | None = validation.Field(
        None,
        min_length=1,
        max_length=3,
        description="the driven joints, two of A, B, C when the description has a hip_load "
        "(e.g. [A, C]: M01 at the hip and M23 at the foot)",
    )
    limits_deg: tuple[Angle, Angle] = validation.Field(
        (-180.0, 180.0), description="joint limits of phi1 [deg]"
    )

    @validation.model_validator(mode="after")
    def _check(self) -> DriveSpec:
        if not self.limits_deg[0] < self.limits_deg[1]:
            raise ValueError(
                f"limits_deg must be [low, high] with low < high, got {list(self.limits_deg)}"
            )
        if self.joint is not None and self.joints is not None:
            raise ValueError("give either joint (one drive) or joints (a list), not both")
        if self.joints is not None and len(set(self.joints)) != len(self.joints):
            raise ValueError(f"joints must be distinct, got {list(self.joints)}")
        return self

    @property
    def driven(self) -> tuple[str, ...]:
        """The driven joints in the order A, B, C."""
        given = self.joints if self.joints is not None else [self.joint or "A"]
        return tuple(j for j in "ABC" if j in given)


class HipLoadSpec(Strict):
    """The body's share carried by this leg, pressing on the hip A: the hip's force on AB has
    the known vertical component ``-vertical_N`` (the body presses down with ``vertical_N``);
    its horizontal component stays unknown (the body and the other legs supply it). E.g. a
    robot of mass m on k supporting legs, evenly shared: ``vertical_N = m g / k``."""

    vertical_N: real(ge=0.0, le=1e5) = validation.Field(
        description="the body's downward force on the hip A [N] (R01_y = -vertical_N)"
    )


class LinkSpec(Strict):
    """A link: length, mass, centre of mass in link coordinates (x along the link), inertia."""

    length: PositiveRobotLength = validation.Field(description="pin-to-pin length [m]")
    mass: Mass = validation.Field(description="[kg]")
    com: Point2 = validation.Field(description="(x_jGj, y_jGj) in link coordinates [m]")
    inertia: Inertia = validation.Field(description="I_Gj about the centre of mass [kg m^2]")


class _SoleBase(Strict):
    pass


class CircularSoleSpec(_SoleBase):
    """A circular sole of ``radius``; ``lam`` is the arc length from its lowest point (foot
    frame), the pin C ``pin_height`` above that point; the sole spans ``[-heel, toe]``."""

    family: Literal["circular"]
    radius: PositiveRobotLength
    pin_height: PositiveRobotLength
    heel: PositiveRobotLength
    toe: PositiveRobotLength


class FlatWithArcsSoleSpec(_SoleBase):
    """A flat of ``flat_length`` centred under C (``pin_height`` below it), a rear and a front
    arc tangent to it, spanning ``rear_angle_deg`` and ``front_angle_deg``; ``lam`` is the arc
    length from the flat's middle."""

    family: Literal["flat_with_arcs"]
    flat_length: real(ge=0.0, le=10.0)
    front_radius: PositiveRobotLength
    rear_radius: PositiveRobotLength
    pin_height: PositiveRobotLength
    front_angle_deg: real(gt=0.0, le=170.0) = 60.0
    rear_angle_deg: real(gt=0.0, le=170.0) = 60.0


class PolynomialSoleSpec(_SoleBase):
    """``y3 = sum_k coefficients[k] x3^k`` over ``x3`` in ``range``; ``lam = x3``."""

    family: Literal["polynomial"]
    coefficients: list[real(ge=-1e6, le=1e6)] = validation.Field(min_length=1, max_length=12)
    range: tuple[RobotLength, RobotLength]


class ExpressionSoleSpec(_SoleBase):
    """``x3(lam), y3(lam)`` in the foot frame [m] as expressions of ``lam`` over ``range``."""

    family: Literal["expression"]
    x: str | real(ge=-1e3, le=1e3)
    y: str | real(ge=-1e3, le=1e3)
    range: tuple[real(ge=-1e3, le=1e3), real(ge=-1e3, le=1e3)]


SoleSpec = Annotated[
    CircularSoleSpec | FlatWithArcsSoleSpec | PolynomialSoleSpec | ExpressionSoleSpec,
    validation.Field(discriminator="family"),
]


class FootSpec(LinkSpec):
    """Foot 3: pinned at C (its frame's origin, x3 forward along ``phi3``), the sole below."""

    length: PositiveRobotLength | None = None  # type: ignore[assignment]
    sole: SoleSpec
    start: real(ge=-1e3, le=1e3) = validation.Field(
        0.0, description="sole parameter lam of the contact point P at the first instant"
    )


class StepSpec(Strict):
    """The stance phase analysed by ``leg step``."""

    duration: real(gt=0.0, le=1e4) = validation.Field(description="[s]")
    instants: int = validation.Field(101, ge=2, le=100000, strict=True)


class SoleDesignSpec(Strict):
    """``leg sole-design``: the family varied and the bounds of each of its parameters."""

    family: Literal["circular", "flat_with_arcs", "polynomial"]
    bounds: dict[str, tuple[real(ge=-1e3, le=1e3), real(ge=-1e3, le=1e3)]]
    terrains: list[Name] = validation.Field(
        default_factory=lambda: ["flat", "slope-10deg", "stairs"], min_length=1, max_length=10
    )
    candidates: int = validation.Field(12, ge=2, le=200, strict=True)

    @validation.field_validator("terrains")
    @classmethod
    def _distinct(cls, terrains: list[str]) -> list[str]:
        for k, terrain in enumerate(terrains):
            if terrain in terrains[:k]:
                raise ValueError(f"terrain {terrain!r} is listed twice (each terrain once)")
        return terrains


class LegMechanismSpec(Strict):
    """``robots/leg_mechanism.yaml``: the planar leg of seed 001 sect. 8."""

    kind: Literal["leg_mechanism"]
    name: Name = "leg_mechanism"
    description: str = ""
    provenance: str = ""
    gravity: real(gt=0.0, le=100.0) = 9.81
    mu: real(le=10.0) = validation.Field(description="friction coefficient foot/ground [-]")
    hip: HipSpec
    hip_load: HipLoadSpec | None = validation.Field(
        None,
        description="the body's load on the hip (then two driven joints, drive.joints); "
        "without it the hip's force is wholly unknown and one joint is driven",
    )
    drive: DriveSpec
    step: StepSpec
    AB: LinkSpec
    BC: LinkSpec
    foot: FootSpec
    sole_design: SoleDesignSpec | None = None
    cam: dict[str, Any] | None = validation.Field(
        None, description="the gravity-compensation cam (seed-math 2.8), parsed elsewhere"
    )

    @validation.field_validator("mu")
    @classmethod
    def _mu(cls, mu: float) -> float:
        if not mu > 0.0:
            raise ValueError(f"the friction coefficient must be > 0, got {mu}")
        return mu


_ = Mu  # the shared type bounds mu to (0, MU_MAX]; mu is checked here to name the problem
