"""A robot's foot as legforce uses it: its Pinocchio frame, friction, leg joints and the beams
of its leg's segments (:class:`~legforce.robot.model.RobotModel` holds them)."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import NamedTuple

from legforce.robot.spec import SectionSpec
from legforce.sections.materials import Material
from legforce.sections.shapes import Section

__all__ = ["Foot", "SegmentBeam"]


@dataclass(frozen=True)
class Foot:
    """A foot: its Pinocchio frame, friction coefficient and the leg that carries it.

    Attributes
    ----------
    name
        Foot (leg) name, e.g. ``LF``.
    frame_id
        Pinocchio frame index of the foot point.
    mu
        Foot friction coefficient [-]; the contact uses ``min(foot mu, terrain mu)``.
    leg_joints
        Names of the leg's own joints, hip first (inter-module joints excluded).
    sections
        Beam sections of the leg segments, hip first (empty where the description gives none).
    sole_m
        Distance from the frame origin to the sole along the contact normal [m] (a ball foot's
        radius, or the sidecar's ``offset``): the sole, ``origin - sole_m n``, touches the
        terrain, not the origin. 0: the origin is the sole.
    wheel
        The foot is a wheel of radius ``sole_m`` centred at the frame origin, on the axle of the
        frame's joint (the leg's last, the wheel joint, taken as braked): placement keeps the
        axle perpendicular to the terrain normal, so that the ball-foot sole ``origin - sole_m
        n`` is the rim's contact point.
    """

    name: str
    frame_id: int
    mu: float
    leg_joints: tuple[str, ...]
    sections: tuple[SectionSpec, ...] = ()
    sole_m: float = 0.0
    wheel: bool = False

    @cached_property
    def beams(self) -> tuple[SegmentBeam, ...]:
        """Each segment's effective stiffnesses, section and material (from ``sections``),
        resolved once: every stance's structure asks for them."""
        out = []
        for spec in self.sections:
            stiff = spec.stiffness()
            EA = stiff["EA"]
            out.append(
                SegmentBeam(
                    float(stiff["EI_y"]),  # type: ignore[arg-type]
                    float(stiff["EI_z"]),  # type: ignore[arg-type]
                    float(stiff["GI_x"]),  # type: ignore[arg-type]
                    None if EA is None else float(EA),
                    spec.beam_section(),
                    spec.beam_material(),
                )
            )
        return tuple(out)


class SegmentBeam(NamedTuple):
    """A leg segment's beam: bending ``EI_y``, ``EI_z`` and torsional ``GI_x`` stiffness
    [N m^2], axial ``EA`` [N] (``None``: axially rigid), and the section and material when the
    description gives them by shape (else ``None``)."""

    EI_y: float
    EI_z: float
    GI_x: float
    EA: float | None
    section: Section | None
    material: Material | None
