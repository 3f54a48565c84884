"""The leg mechanism built from its validated description, and its loading by name or path."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from legforce.description import load_yaml, validate
from legforce.errors import DescriptionError
from legforce.leg.cam import CamSpec, parse_cam
from legforce.leg.laws import TimeLaw, build_law
from legforce.leg.sole import Sole, build_sole
from legforce.leg.spec import LegMechanismSpec
from legforce.library import resolve

__all__ = ["Body", "LegMechanism", "leg_from_dict", "load_leg"]


@dataclass(frozen=True)
class Body:
    """A rigid body of the leg: length [m] (pin to pin), mass [kg], centre of mass in body
    coordinates (2,) [m], inertia about the centre of mass [kg m^2]."""

    name: str
    length: float
    mass: float
    com: np.ndarray
    inertia: float


@dataclass(frozen=True)
class LegMechanism:
    """The planar leg of seed 001 sect. 8 (see :mod:`legforce.leg.spec` for the conventions).

    Attributes
    ----------
    hip_x, hip_y, phi1
        Laws of time: ``X_A(t)``, ``Y_A(t)`` [m] relative to the ground's base line, ``phi1(t)``
        [rad].
    links
        ``(AB, BC, foot)`` bodies.
    sole, lam_start
        The foot's sole and the sole parameter of the first contact.
    drive_joint
        ``"A"``, ``"B"`` or ``"C"``: the one pin carrying an unknown drive moment.
    phi1_limits_rad
        Joint limits of phi1.
    cam
        The gravity-compensation cam of the description's ``cam:`` block, validated at load
        (:func:`legforce.leg.cam.parse_cam`), or None.
    """

    name: str
    source: str
    gravity: float
    mu: float
    hip_x: TimeLaw
    hip_y: TimeLaw
    phi1: TimeLaw
    drive_joint: str
    phi1_limits_rad: tuple[float, float]
    links: tuple[Body, Body, Body]
    sole: Sole
    lam_start: float
    duration: float
    instants: int
    spec: LegMechanismSpec = field(repr=False)
    cam: CamSpec | None = None

    @property
    def AB(self) -> float:
        return self.links[0].length

    @property
    def BC(self) -> float:
        return self.links[1].length

    def with_sole(self, sole: Sole, lam_start: float | None = None) -> LegMechanism:
        """The same leg with another sole (sole design)."""
        from dataclasses import replace

        return replace(
            self, sole=sole, lam_start=self.lam_start if lam_start is None else lam_start
        )


def _body(name: str, spec, length: float) -> Body:
    return Body(name, float(length), float(spec.mass), np.asarray(spec.com, float), spec.inertia)


def leg_from_dict(data: object, source: str = "<leg>") -> LegMechanism:
    """Validate a parsed ``kind: leg_mechanism`` description and build the leg."""
    if not isinstance(data, dict) or data.get("kind") != "leg_mechanism":
        raise DescriptionError(source, "kind", "expected kind: leg_mechanism (a planar leg)")
    spec = validate(LegMechanismSpec, data, source)
    sole = build_sole(spec.foot.sole, source)
    lo, hi = sole.lam_range
    if not lo <= spec.foot.start <= hi:
        raise DescriptionError(
            source, "foot.start", f"lam = {spec.foot.start} is outside the sole's [{lo:g}, {hi:g}]"
        )
    return LegMechanism(
        name=spec.name,
        source=source,
        gravity=spec.gravity,
        mu=spec.mu,
        hip_x=build_law(spec.hip.x, source, "hip.x"),
        hip_y=build_law(spec.hip.y, source, "hip.y"),
        phi1=build_law(spec.drive.phi1, source, "drive.phi1"),
        drive_joint=spec.drive.joint,
        phi1_limits_rad=tuple(np.radians(spec.drive.limits_deg)),  # type: ignore[arg-type]
        links=(
            _body("AB", spec.AB, spec.AB.length),
            _body("BC", spec.BC, spec.BC.length),
            _body("foot", spec.foot, 0.0),
        ),
        sole=sole,
        lam_start=spec.foot.start,
        duration=spec.step.duration,
        instants=spec.step.instants,
        spec=spec,
        cam=parse_cam(spec.cam, source) if spec.cam is not None else None,
    )


def load_leg(name_or_path: str | Path) -> LegMechanism:
    """Load a leg mechanism by shipped name (``leg_mechanism``) or path."""
    path = resolve(str(name_or_path), "robots")
    return leg_from_dict(load_yaml(path), source=str(path))
