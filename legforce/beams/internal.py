"""Internal forces and stresses of the leg segments of a stance (issue 11, deliverable 2).

Once the foot forces are known (by any method), each support leg is a cantilever from its hip
loaded by its foot force ``f`` (the terrain's force on the foot, world axes) at the foot point
``p``: at a section point ``s`` of a segment, the distal part of the leg transmits to the
proximal part the force ``f`` and the moment ``(p - s) x f`` (the structure's moment diagram,
:mod:`legforce.beams.structure`; the legs' own weight is not in the structural model and not here).
In the segment's local axes (x along it, hip to foot; y the proximal joint's axis made
perpendicular; z = x cross y) these are the axial force ``N = x . f`` (tension positive), the
shear forces ``V_y, V_z``, the torsion ``T`` and the bending moments ``M_y, M_z``.

Stresses at the critical fibre, for a segment with a section and material
(:mod:`legforce.sections.shapes`): the normal stress ``|N| / A`` plus bending, on a circular
section ``sqrt(M_y^2 + M_z^2) c / I`` (one fibre), else ``|M_y| c_z / I_y + |M_z| c_y / I_z``
(the corner); the torsional shear ``|T| / W_t``; von Mises ``sqrt(sigma^2 + 3 tau^2)`` (on a
rectangle the largest torsional shear is at mid-side, not at the corner: combining them is
conservative); the transverse shear of ``V`` is left out (slender segments, as in the
Euler-Bernoulli model). The safety factor is the material's allowable stress over von Mises.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from legforce.beams.structure import LegStructure, Segment, StanceStructure
from legforce.core.io import finite_or_none
from legforce.sections.shapes import Section

__all__ = ["SegmentForces", "StanceInternalForces", "internal_forces", "segment_forces"]

#: stations per segment (both ends included), at equal spacing
STATIONS = 5


@dataclass(frozen=True)
class SegmentForces:
    """Internal forces (and stresses) of one segment at its stations.

    Attributes
    ----------
    foot, segment
        The leg (foot name) and the segment's name.
    s_m
        (k,) distance of each station from the segment's proximal end [m].
    resultants
        (k, 6) ``N, V_y, V_z [N], T, M_y, M_z [N m]`` in the segment's local axes.
    sigma_vm_Pa
        (k,) von Mises stress at the critical fibre [Pa] (``None`` without a section).
    allowable_Pa
        The material's allowable stress [Pa] (``None`` without one).
    """

    foot: str
    segment: str
    s_m: np.ndarray
    resultants: np.ndarray
    sigma_vm_Pa: np.ndarray | None
    allowable_Pa: float | None

    @property
    def safety(self) -> np.ndarray | None:
        """(k,) allowable over von Mises (``inf`` where unstressed)."""
        if self.sigma_vm_Pa is None or self.allowable_Pa is None:
            return None
        with np.errstate(divide="ignore"):
            return np.where(self.sigma_vm_Pa > 0, self.allowable_Pa / self.sigma_vm_Pa, np.inf)

    def to_dict(self) -> dict[str, object]:
        safety = self.safety
        stations = []
        for k, s in enumerate(self.s_m):
            N, Vy, Vz, T, My, Mz = (float(v) for v in self.resultants[k])
            row: dict[str, object] = {
                "s": float(s),
                "N": N,
                "Vy": Vy,
                "Vz": Vz,
                "T": T,
                "My": My,
                "Mz": Mz,
            }
            if self.sigma_vm_Pa is not None:
                row["sigma_vm"] = float(self.sigma_vm_Pa[k])
                row["safety"] = finite_or_none(safety[k])
            stations.append(row)
        return {"segment": self.segment, "stations": stations}


@dataclass(frozen=True)
class StanceInternalForces:
    """Every support leg's segment forces, and the stance's critical segment and station."""

    segments: tuple[SegmentForces, ...]

    def critical(self) -> tuple[SegmentForces, int] | None:
        """The segment and station with the smallest safety factor (``None``: no stresses)."""
        best = None
        for seg in self.segments:
            safety = seg.safety
            if safety is None:
                continue
            k = int(np.argmin(safety))
            if best is None or safety[k] < best[0]:
                best = (float(safety[k]), seg, k)
        return None if best is None else (best[1], best[2])

    def to_dict(self) -> dict[str, object]:
        legs: dict[str, list] = {}
        for seg in self.segments:
            legs.setdefault(seg.foot, []).append(seg.to_dict())
        doc: dict[str, object] = {
            "units": {
                "s": "m",
                "N": "N",
                "Vy": "N",
                "Vz": "N",
                "T": "N m",
                "My": "N m",
                "Mz": "N m",
                "sigma_vm": "Pa",
                "safety": "-",
            },
            "axes": "segment local: x hip to foot, y the proximal joint axis, z = x cross y",
            "legs": legs,
        }
        critical = self.critical()
        if critical is not None:
            seg, k = critical
            safety = seg.safety[k]
            doc["critical"] = {
                "foot": seg.foot,
                "segment": seg.segment,
                "s": float(seg.s_m[k]),
                "sigma_vm": float(seg.sigma_vm_Pa[k]),
                "safety": finite_or_none(safety),
            }
        return doc


def segment_forces(
    foot: str,
    segment: Segment,
    foot_point: np.ndarray,
    force_world: np.ndarray,
    stations: int = STATIONS,
) -> SegmentForces:
    """:class:`SegmentForces` of ``segment`` under the foot force ``force_world`` [N] at
    ``foot_point`` [m] (module notes)."""
    weights = np.linspace(0.0, 1.0, stations)
    points = segment.start + np.outer(weights, segment.end - segment.start)  # (k, 3)
    moments = np.cross(foot_point - points, force_world)  # (k, 3) world
    axes = segment.axes
    resultants = np.empty((stations, 6))
    resultants[:, :3] = axes @ force_world  # N, Vy, Vz (the same at every station)
    resultants[:, 3:] = moments @ axes.T  # T, My, Mz
    sigma = None
    section, material = segment.section, segment.material
    if section is not None:
        sigma = von_mises(section, resultants)
    return SegmentForces(
        foot,
        segment.name,
        weights * segment.length,
        resultants,
        sigma,
        None if material is None else material.allowable_Pa,
    )


def von_mises(section: Section, resultants: np.ndarray) -> np.ndarray:
    """(k,) von Mises stress [Pa] at the critical fibre of ``section`` (module notes)."""
    N, T, My, Mz = resultants[:, 0], resultants[:, 3], resultants[:, 4], resultants[:, 5]
    if section.round:
        bending = np.hypot(My, Mz) * section.c_y_m / section.I_y_m4
    else:
        bending = np.abs(My) * section.c_z_m / section.I_y_m4
        bending = bending + np.abs(Mz) * section.c_y_m / section.I_z_m4
    sigma = np.abs(N) / section.A_m2 + bending
    tau = np.abs(T) / section.W_t_m3
    return np.sqrt(sigma**2 + 3 * tau**2)


def internal_forces(
    structure: StanceStructure, forces_world: dict[str, np.ndarray], stations: int = STATIONS
) -> StanceInternalForces:
    """Internal forces of every support leg of ``structure`` under the foot forces
    ``forces_world`` (foot name -> (3,) terrain force on the foot, world [N])."""
    out = []
    for leg in structure.legs:
        force = np.asarray(forces_world[leg.foot], dtype=float)
        out.extend(_leg(leg, force, stations))
    return StanceInternalForces(tuple(out))


def _leg(leg: LegStructure, force: np.ndarray, stations: int) -> list[SegmentForces]:
    return [segment_forces(leg.foot, s, leg.foot_point, force, stations) for s in leg.segments]
