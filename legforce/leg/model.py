"""The leg mechanism built from its validated description, and its loading by name or path."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from legforce.core.description import load_yaml, validate
from legforce.core.errors import DescriptionError, InputError
from legforce.core.library import resolve
from legforce.leg.cam_spec import CamSpec, parse_cam
from legforce.leg.laws import TimeLaw, build_law
from legforce.leg.sole import Sole, build_sole
from legforce.leg.spec import LegMechanismSpec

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
    drive_joints
        The driven pins in the order A, B, C, each carrying an unknown drive moment: one
        without a hip load, two with one.
    hip_load_N
        The body's downward force on the hip [N] (the hip's force on AB has y component
        ``-hip_load_N``, its x component unknown), or None: the hip's force wholly unknown.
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
    drive_joints: tuple[str, ...]
    hip_load_N: float | None
    phi1_limits_rad: tuple[float, float]
    links: tuple[Body, Body, Body]
    sole: Sole
    lam_start: float
    duration: float
    instants: int
    spec: LegMechanismSpec = field(repr=False)
    cam: CamSpec | None = None

    @property
    def drive_joint(self) -> str:
        """The one driven joint (a one-drive leg; see :attr:`drive_joints`)."""
        if len(self.drive_joints) != 1:
            raise InputError(
                f"{self.source}: the leg has {len(self.drive_joints)} driven joints "
                f"({', '.join(self.drive_joints)}); use drive_joints"
            )
        return self.drive_joints[0]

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


def _drive_joints(spec: LegMechanismSpec, source: str) -> tuple[str, ...]:
    """The driven joints, as many as the statics needs: the rolling chain has no freedom, so
    the unknowns besides the drives are R01 (2, or 1 with a hip load), R12, R32, N, T; nine
    equations (3 bodies x 3) leave one drive, or two with a hip load."""
    drives = spec.drive.driven
    need = 1 if spec.hip_load is None else 2
    if len(drives) == need:
        return drives
    key = "drive.joints" if spec.drive.joints is not None else "drive.joint"
    given = ", ".join(drives)
    if need == 2:
        problem = (
            f"with hip_load the hip's vertical force is known, so exactly two joints are driven "
            f"(drive.joints: e.g. [A, C]); got {len(drives)} ({given})"
        )
    else:
        problem = (
            f"without hip_load the hip's force is wholly unknown, so exactly one joint is driven "
            f"(drive.joint: A, B or C); got {len(drives)} ({given})"
        )
    raise DescriptionError(source, key, problem)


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
    drives = _drive_joints(spec, source)
    return LegMechanism(
        name=spec.name,
        source=source,
        gravity=spec.gravity,
        mu=spec.mu,
        hip_x=build_law(spec.hip.x, source, "hip.x"),
        hip_y=build_law(spec.hip.y, source, "hip.y"),
        phi1=build_law(spec.drive.phi1, source, "drive.phi1"),
        drive_joints=drives,
        hip_load_N=None if spec.hip_load is None else spec.hip_load.vertical_N,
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
    return leg_from_dict(load_yaml(path, what="the leg mechanism"), source=str(path))
