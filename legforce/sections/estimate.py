"""Beam sections estimated from a URDF link's mass properties (``legs: {estimate: ...}``).

A URDF gives each link's mass, centre of mass and inertia, not its beam section. When a sidecar
gives no sections, each leg segment is modelled as a round tube of a chosen material whose
mass and axial inertia equal the link's:

* the segment's axis ``u`` and length ``L`` run from its joint origin to the next joint origin
  (the last one to the foot frame's origin), in the joint's frame, as the structure uses them;
* the link's mass ``m`` [kg] and inertia ``I_c`` about its centre of mass [kg m^2] are the
  body Pinocchio carries on that joint (the URDF link with every link fixed to it);
* the area is ``A = m / (rho L)`` (mass per length ``mu = m / L`` of that material);
* the axial inertia ``I_a = u^T I_c u`` gives the axial radius of gyration ``g^2 = I_a / m``.
  A thick-walled tube of outer and inner radii ``R, R_i`` has ``A = pi (R^2 - R_i^2)`` and
  ``g^2 = (R^2 + R_i^2) / 2``, so ``R^2 = g^2 + A / (2 pi)``, ``R_i^2 = g^2 - A / (2 pi)``:
  exact, no thin-wall approximation;
* if ``R_i^2 <= 0`` (the link is more compact than a solid bar of that area) the segment is a
  solid round bar of area ``A``, ``d = 2 sqrt(A / pi)`` (mass kept, axial inertia not);
* if ``2 R > L`` (a short link carrying a motor) the outer diameter is capped at ``L``
  (legforce's choice of the largest plausible diameter-to-length ratio, 1) and the inner radius
  follows from the area, ``R_i^2 = R^2 - A / pi``; a solid bar of area ``A`` if that is not
  positive.

The axial inertia is used, not the transverse one: the transverse inertia of a slender link,
``m L^2 / 12 + m (R^2 + R_i^2) / 4``, is dominated by ``m L^2 / 12`` and by where the motors
sit along the link, so the section term is the small difference of two large numbers. URDF link
masses include motors, gears and electronics: the tube carries that mass as if it were the
material, so an estimated tube is stiffer than the real structure. The sections are estimates.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from legforce.sections.materials import Material

__all__ = ["MAX_DIAMETER_TO_LENGTH", "EstimatedTube", "estimate_tube", "link_axial_inertia"]

#: largest outer diameter of an estimated tube per unit segment length (legforce's choice)
MAX_DIAMETER_TO_LENGTH = 1.0


@dataclass(frozen=True)
class EstimatedTube:
    """The round section estimated for one segment.

    Attributes
    ----------
    outer_diameter_m
        Outer diameter ``2 R`` [m].
    wall_m
        Wall ``R - R_i`` [m]; equal to the radius for a solid bar.
    area_m2
        Area ``m / (rho L)`` [m^2].
    rule
        ``tube`` (mass and axial inertia matched), ``solid`` (``R_i^2 <= 0``: solid bar) or
        ``capped`` (outer diameter capped at ``MAX_DIAMETER_TO_LENGTH L``).
    """

    outer_diameter_m: float
    wall_m: float
    area_m2: float
    rule: str

    @property
    def solid(self) -> bool:
        return self.wall_m >= self.outer_diameter_m / 2

    def shape(self) -> dict[str, float | str]:
        """The section as a description's ``section`` mapping (``tube`` or ``round``)."""
        if self.solid:
            return {"shape": "round", "d": self.outer_diameter_m}
        return {"shape": "tube", "outer_diameter": self.outer_diameter_m, "wall": self.wall_m}


def link_axial_inertia(inertia_kg_m2: np.ndarray, axis: np.ndarray) -> float:
    """``u^T I_c u`` [kg m^2]: the inertia about the centre of mass along the unit ``axis``."""
    u = np.asarray(axis, dtype=float) / float(np.linalg.norm(axis))
    return float(u @ np.asarray(inertia_kg_m2, dtype=float) @ u)


def estimate_tube(
    mass_kg: float, length_m: float, axial_inertia_kg_m2: float, material: Material
) -> EstimatedTube:
    """The round tube of ``material`` with the link's mass and axial inertia (module notes).

    Parameters
    ----------
    mass_kg
        Link mass ``m`` [kg], positive.
    length_m
        Segment length ``L`` [m], positive.
    axial_inertia_kg_m2
        ``u^T I_c u`` [kg m^2], non-negative.
    material
        The tube's material (its density ``rho``).

    Raises
    ------
    ValueError
        A mass or length that is not positive.
    """
    if not (mass_kg > 0 and math.isfinite(mass_kg)):
        raise ValueError(f"the link has no mass ({mass_kg!r} kg): nothing to estimate from")
    if not (length_m > 0 and math.isfinite(length_m)):
        raise ValueError(f"segment length must be positive, got {length_m!r} m")
    area = mass_kg / (material.density_kg_m3 * length_m)
    g2 = max(float(axial_inertia_kg_m2), 0.0) / mass_kg
    half = area / (2 * math.pi)
    r_outer, r_inner2, rule = math.sqrt(g2 + half), g2 - half, "tube"
    r_max = MAX_DIAMETER_TO_LENGTH * length_m / 2
    if r_inner2 > 0 and r_outer > r_max:
        r_outer, r_inner2, rule = r_max, r_max**2 - area / math.pi, "capped"
    if r_inner2 <= 0:
        r_solid = math.sqrt(area / math.pi)
        return EstimatedTube(2 * r_solid, r_solid, area, "solid")
    return EstimatedTube(2 * r_outer, r_outer - math.sqrt(r_inner2), area, rule)
