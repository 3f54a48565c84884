"""Utilisation of the leg segments: the summary per segment of :mod:`legforce.beams.internal`.

A segment's utilisation is ``sigma_vm / allowable`` at its most stressed station (the inverse
of its smallest safety factor; 1 is the allowable stress reached); it needs the segment's section
by shape and its material (without them: ``None``, "no section"). The stance's (or a gait
instant's) worst utilisation is the largest over its support legs' segments.

:func:`segment_utilisation_many` gives the same numbers for many stances at once from the
segments as arrays (the batched gait analysis, :mod:`legforce.gait.batch`), with the
resultants and stresses of :mod:`legforce.beams.internal` at the same stations.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from legforce.beams.internal import STATIONS, SegmentForces, StanceInternalForces, von_mises
from legforce.beams.structure import StanceStructure
from legforce.sections.shapes import Section

__all__ = [
    "SegmentUtilisation",
    "segment_utilisation",
    "segment_utilisation_many",
    "utilisation_table",
    "worst_segment",
    "worst_utilisation",
]


@dataclass(frozen=True)
class SegmentUtilisation:
    """The largest internal forces and stress of one segment over its stations.

    Attributes
    ----------
    foot, segment
        The leg (foot name) and the segment's name.
    max_N_N, max_T_Nm, max_M_Nm
        Largest ``|N|`` [N], ``|T|`` [N m] and bending resultant ``|M| = sqrt(M_y^2 + M_z^2)``
        [N m] over the stations.
    max_sigma_vm_Pa
        Largest von Mises stress [Pa] (``None``: no section).
    safety
        Smallest safety factor, allowable / von Mises (``inf``: unstressed; ``None``: no
        section or material).
    utilisation
        Largest ``sigma_vm / allowable`` (``None``: no section or material).
    critical_s_m
        Distance of the most stressed station from the proximal end [m] (``None``: no section).
    """

    foot: str
    segment: str
    max_N_N: float
    max_T_Nm: float
    max_M_Nm: float
    max_sigma_vm_Pa: float | None
    safety: float | None
    utilisation: float | None
    critical_s_m: float | None

    @property
    def label(self) -> str:
        """``"<foot>.<segment>"``, e.g. ``"LF.middle"``."""
        return f"{self.foot}.{self.segment}"

    def to_dict(self) -> dict[str, object]:
        """JSON fields (finite numbers only: an unstressed segment's infinite safety is
        ``None``)."""
        safety = self.safety
        return {
            "foot": self.foot,
            "segment": self.segment,
            "max_N": self.max_N_N,
            "max_T": self.max_T_Nm,
            "max_M": self.max_M_Nm,
            "max_sigma_vm": self.max_sigma_vm_Pa,
            "safety": safety if safety is not None and np.isfinite(safety) else None,
            "utilisation": self.utilisation,
            "critical_s": self.critical_s_m,
        }


def segment_utilisation(forces: SegmentForces) -> SegmentUtilisation:
    """The :class:`SegmentUtilisation` of one segment's internal forces."""
    N, T, My, Mz = (forces.resultants[:, j] for j in (0, 3, 4, 5))
    sigma, allowable = forces.sigma_vm_Pa, forces.allowable_Pa
    peak = None if sigma is None else int(np.argmax(sigma))
    stressed = sigma is not None and allowable is not None
    return SegmentUtilisation(
        foot=forces.foot,
        segment=forces.segment,
        max_N_N=float(np.abs(N).max()),
        max_T_Nm=float(np.abs(T).max()),
        max_M_Nm=float(np.hypot(My, Mz).max()),
        max_sigma_vm_Pa=None if sigma is None else float(sigma[peak]),
        safety=float(forces.safety.min()) if stressed else None,  # type: ignore[union-attr]
        utilisation=float(sigma[peak] / allowable) if stressed else None,  # type: ignore[index,operator]
        critical_s_m=None if peak is None else float(forces.s_m[peak]),
    )


def utilisation_table(internal: StanceInternalForces) -> list[SegmentUtilisation]:
    """Every segment's :class:`SegmentUtilisation`, legs and segments in the structure's order."""
    return [segment_utilisation(s) for s in internal.segments]


def worst_utilisation(rows: list[SegmentUtilisation]) -> SegmentUtilisation | None:
    """The row of the largest utilisation (the first of equals; ``None``: no segment has a
    section and material)."""
    stressed = [r for r in rows if r.utilisation is not None]
    return max(stressed, key=lambda r: r.utilisation) if stressed else None  # type: ignore[arg-type,return-value]


def segment_utilisation_many(
    section: Section,
    allowable_Pa: float,
    starts_m: np.ndarray,
    ends_m: np.ndarray,
    y_axes: np.ndarray,
    foot_points_m: np.ndarray,
    forces_N: np.ndarray,
    stations: int = STATIONS,
) -> np.ndarray:
    """(...,) utilisation of many segments of one section, as :func:`segment_utilisation`.

    Parameters
    ----------
    section, allowable_Pa
        The segments' section and allowable stress [Pa].
    starts_m, ends_m, y_axes
        (..., 3) proximal and distal ends [m] and unit local y axes (world).
    foot_points_m, forces_N
        (..., 3) the foot point of each segment's leg [m] and its foot force [N] (world).
    stations
        Stations per segment (those of :func:`legforce.beams.internal.segment_forces`).
    """
    weights = np.linspace(0.0, 1.0, stations)
    span = ends_m - starts_m
    x = span / np.linalg.norm(span, axis=-1, keepdims=True)
    z = np.cross(x, y_axes)
    points = starts_m[..., None, :] + weights[:, None] * span[..., None, :]  # (..., k, 3)
    moments = np.cross(foot_points_m[..., None, :] - points, forces_N[..., None, :])
    resultants = np.zeros((*points.shape[:-1], 6))
    resultants[..., 0] = np.einsum("...i,...i->...", x, forces_N)[..., None]
    for j, axis in ((3, x), (4, y_axes), (5, z)):
        resultants[..., j] = np.einsum("...ki,...i->...k", moments, axis)
    sigma = von_mises(section, resultants.reshape(-1, 6)).reshape(points.shape[:-1])
    return sigma.max(axis=-1) / allowable_Pa


def worst_segment(
    structure: StanceStructure, forces_world: dict[str, np.ndarray]
) -> tuple[float, str] | None:
    """The largest utilisation over ``structure``'s segments under ``forces_world`` (foot name
    -> (3,) world force [N]) and its segment, ``"<foot>.<segment>"`` (the first of equals in
    the structure's order); ``None`` when no segment has a section and material.

    The value of :func:`worst_utilisation` of :func:`utilisation_table`, without the table: the
    segments of one section are evaluated together (:func:`segment_utilisation_many`), which
    makes it cheap enough for every instant of a gait.
    """
    groups: list[_Group] = []
    labels = []
    for leg in structure.legs:
        force = np.asarray(forces_world[leg.foot], dtype=float)
        for seg in leg.segments:
            if seg.section is None or seg.material is None:
                continue
            group = _group(groups, seg.section, seg.material.allowable_Pa)
            group.index.append(len(labels))
            group.rows.append((seg.start, seg.end, seg.y_axis, leg.foot_point, force))
            labels.append(f"{leg.foot}.{seg.name}")
    if not labels:
        return None
    use = np.empty(len(labels))
    for group in groups:
        columns = (np.array(c) for c in zip(*group.rows, strict=True))
        use[group.index] = segment_utilisation_many(group.section, group.allowable_Pa, *columns)
    k = int(np.argmax(use))
    return float(use[k]), labels[k]


@dataclass
class _Group:
    """Segments of one section and allowable stress: their places and their arrays."""

    section: Section
    allowable_Pa: float
    index: list[int] = field(default_factory=list)
    rows: list[tuple[np.ndarray, ...]] = field(default_factory=list)


def _group(groups: list[_Group], section: Section, allowable_Pa: float) -> _Group:
    """The group of ``section`` and ``allowable_Pa`` in ``groups`` (added when new)."""
    for group in groups:
        if group.section == section and group.allowable_Pa == allowable_Pa:
            return group
    groups.append(_Group(section, allowable_Pa))
    return groups[-1]
