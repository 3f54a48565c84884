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

One kernel serves one segment and a batch (:func:`segment_resultants`, :class:`FibreStress`).
With ``r = p - start`` the foot point relative to the segment's proximal end, the resultants at
the distance ``s`` from the proximal end are ``N = x . f``, ``V_y = y . f``, ``V_z = z . f``,
``T = x . (r x f)`` (constant along the segment) and the bending moments
``M_y(s) = y . (r x f) + s V_z``, ``M_z(s) = z . (r x f) - s V_y`` (``dM/ds = V``, the same
moments as ``(p - point(s)) x f``). The kernel works on component-major arrays (3, ...), so that
over a batch of stances of one robot (:func:`~legforce.beams.stacked.stack_stances`:
:func:`internal_batch`, :func:`internal_stations`) every operation is one long elementwise
loop, with no Python loop over stances, legs or segments (only over the stations).

"No section" is explicit in a batch, never NaN: :attr:`SectionArrays.stressed` says which
segments have a section (von Mises 0 elsewhere) and :attr:`SectionArrays.rated` which also have
a material's allowable stress (a safety factor; ``inf`` elsewhere, as where the segment is
unstressed); a stance with no rated segment has its critical indices ``-1`` and its smallest
safety ``inf``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from legforce.beams.stacked import StanceArrays
from legforce.beams.structure import LegStructure, Segment, StanceStructure
from legforce.core.io import finite_or_none
from legforce.core.vec import cross3
from legforce.sections.shapes import Section

__all__ = [
    "CHUNK",
    "FibreCoefficients",
    "FibreStress",
    "InternalBatch",
    "InternalStations",
    "SectionArrays",
    "SegmentForces",
    "SegmentResultants",
    "StanceInternalForces",
    "internal_batch",
    "internal_forces",
    "internal_stations",
    "segment_forces",
    "segment_resultants",
    "stack_sections",
    "von_mises",
]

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


def segment_resultants(
    start: np.ndarray,
    end: np.ndarray,
    y_axis: np.ndarray,
    foot_point: np.ndarray,
    force: np.ndarray,
) -> SegmentResultants:
    """The station-independent resultants of segments (module notes): every argument
    component-major, ``(3, ...)`` (one segment: ``(3,)``; a batch: ``(3, B, n, s)``, the force
    and foot point ``(3, B, n, 1)``), broadcast together."""
    axis = end - start
    length = np.sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2])
    x = axis / length
    z = cross3(x, y_axis)
    moment = cross3(foot_point - start, force)

    def dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]

    return SegmentResultants(
        length_m=length, N=dot(x, force), Vy=dot(y_axis, force), Vz=dot(z, force),
        T=dot(x, moment), My0=dot(y_axis, moment), Mz0=dot(z, moment),
    )  # fmt: skip


@dataclass(frozen=True)
class SegmentResultants:
    """``N, V_y, V_z`` [N] and ``T`` [N m] (the same at every station), the bending moments
    ``M_y, M_z`` [N m] at the proximal end, and the length [m], each of the segments' shape."""

    length_m: np.ndarray
    N: np.ndarray
    Vy: np.ndarray
    Vz: np.ndarray
    T: np.ndarray
    My0: np.ndarray
    Mz0: np.ndarray

    def bending_at(self, s_m: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
        """``M_y, M_z`` [N m] at the distance ``s_m`` from the proximal end (``dM/ds = V``)."""
        return self.My0 + s_m * self.Vz, self.Mz0 - s_m * self.Vy


@dataclass(frozen=True)
class FibreCoefficients:
    """A section's stress per unit resultant (any shape: one section, or (n, s)): ``1 / A``,
    ``1 / W_t``, ``c / I`` of a circular section (per ``sqrt(M_y^2 + M_z^2)``), ``c_z / I_y``
    and ``c_y / I_z`` of another (its corner, per ``|M_y|`` and ``|M_z|``); 0 where they do
    not apply."""

    inv_A: np.ndarray | float
    inv_W_t: np.ndarray | float
    bending_round: np.ndarray | float
    bending_y: np.ndarray | float
    bending_z: np.ndarray | float

    @classmethod
    def of(cls, section: Section) -> FibreCoefficients:
        if section.round:
            return cls(1.0 / section.A_m2, 1.0 / section.W_t_m3,
                       section.c_y_m / section.I_y_m4, 0.0, 0.0)  # fmt: skip
        return cls(1.0 / section.A_m2, 1.0 / section.W_t_m3, 0.0,
                   section.c_z_m / section.I_y_m4, section.c_y_m / section.I_z_m4)  # fmt: skip


class FibreStress:
    """Von Mises at the critical fibre (module notes) of sections of :class:`FibreCoefficients`
    ``c``, in two steps so that a batch computes the station-independent part once."""

    def __init__(self, c: FibreCoefficients | SectionArrays) -> None:
        self.c = c
        self.any_round = bool(np.any(c.bending_round))
        self.any_corner = bool(np.any(c.bending_y) or np.any(c.bending_z))

    def axial(self, N: np.ndarray, T: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The station-independent parts: ``|N| / A`` and ``3 tau^2`` (``tau = |T| / W_t``)."""
        tau = np.abs(T) * self.c.inv_W_t
        return np.abs(N) * self.c.inv_A, 3.0 * tau * tau

    def von_mises(
        self, normal: np.ndarray, shear: np.ndarray, My: np.ndarray, Mz: np.ndarray
    ) -> np.ndarray:
        sigma = np.zeros(np.broadcast_shapes(np.shape(normal), np.shape(My)))
        sigma += normal
        self._add_bending(sigma, My, Mz)
        sigma *= sigma
        sigma += shear
        return np.sqrt(sigma, out=sigma)

    def bending(self, My: np.ndarray, Mz: np.ndarray) -> np.ndarray:
        """The bending stress at the critical fibre [Pa] of moments ``M_y, M_z`` [N m]."""
        shape = np.broadcast_shapes(np.shape(My), np.shape(self.c.bending_round))
        return self._add_bending(np.zeros(shape), My, Mz)

    def _add_bending(self, sigma: np.ndarray, My: np.ndarray, Mz: np.ndarray) -> np.ndarray:
        if self.any_round:
            sigma += np.hypot(My, Mz) * self.c.bending_round
        if self.any_corner:
            sigma += np.abs(My) * self.c.bending_y
            sigma += np.abs(Mz) * self.c.bending_z
        return sigma


def von_mises(section: Section, resultants: np.ndarray) -> np.ndarray:
    """(k,) von Mises stress [Pa] at the critical fibre of ``section`` (module notes) from
    (k, 6) resultants ``N, V_y, V_z, T, M_y, M_z``."""
    stress = FibreStress(FibreCoefficients.of(section))
    normal, shear = stress.axial(resultants[:, 0], resultants[:, 3])
    return stress.von_mises(normal, shear, resultants[:, 4], resultants[:, 5])


def segment_forces(
    foot: str,
    segment: Segment,
    foot_point: np.ndarray,
    force_world: np.ndarray,
    stations: int = STATIONS,
) -> SegmentForces:
    """:class:`SegmentForces` of ``segment`` under the foot force ``force_world`` [N] at
    ``foot_point`` [m] (module notes): the batch kernel (:func:`segment_resultants`) on one
    segment."""
    seg = segment_resultants(segment.start, segment.end, segment.axes[1],
                             np.asarray(foot_point, dtype=float),
                             np.asarray(force_world, dtype=float))  # fmt: skip
    s_m = np.linspace(0.0, 1.0, stations) * segment.length
    My, Mz = seg.bending_at(s_m)
    resultants = np.empty((stations, 6))
    resultants[:, 0], resultants[:, 1], resultants[:, 2] = seg.N, seg.Vy, seg.Vz
    resultants[:, 3], resultants[:, 4], resultants[:, 5] = seg.T, My, Mz
    sigma = None
    section, material = segment.section, segment.material
    if section is not None:
        stress = FibreStress(FibreCoefficients.of(section))
        sigma = stress.von_mises(*stress.axial(seg.N, seg.T), My, Mz)
    return SegmentForces(
        foot, segment.name, s_m, resultants, sigma,
        None if material is None else material.allowable_Pa,
    )  # fmt: skip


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


# ------------------------------------------------ many stances at once (the batched path)

#: stances per chunk: the temporaries (a few dozen arrays of chunk x legs x segments doubles)
#: stay in the cache; the best of 512 to 20,000 in bench/bench_internal.py
CHUNK = 2048


@dataclass(frozen=True)
class SectionArrays:
    """Section properties of a robot's support legs, (n, s) for n legs of s segments.

    The batch's segments are those of :func:`~legforce.forces.batch.stack_stances`, in the
    same order (legs as the stance's support feet, segments hip to foot).

    Attributes
    ----------
    feet
        The support feet (legs), in order.
    segments
        The segment names of each leg.
    stressed
        (n, s) bool: the segment has a section (stresses follow).
    rated
        (n, s) bool: it has a section and a material's allowable stress (a safety factor).
    inv_A
        (n, s) ``1 / A`` [1/m^2] (0 without a section).
    bending_y, bending_z
        (n, s) ``c_z / I_y`` and ``c_y / I_z`` [1/m^3]: the corner stress of a non-circular
        section per unit ``|M_y|`` and ``|M_z|`` (0 for a circular section or none).
    bending_round
        (n, s) ``c / I`` [1/m^3]: a circular section's fibre stress per unit
        ``sqrt(M_y^2 + M_z^2)`` (0 for a non-circular section or none).
    inv_W_t
        (n, s) ``1 / W_t`` [1/m^3] (0 without a section).
    allowable_Pa
        (n, s) the material's allowable stress [Pa] (0 where not rated).
    """

    feet: tuple[str, ...]
    segments: tuple[tuple[str, ...], ...]
    stressed: np.ndarray
    rated: np.ndarray
    inv_A: np.ndarray
    bending_y: np.ndarray
    bending_z: np.ndarray
    bending_round: np.ndarray
    inv_W_t: np.ndarray
    allowable_Pa: np.ndarray


def stack_sections(structure: StanceStructure) -> SectionArrays:
    """The :class:`SectionArrays` of ``structure``'s support legs (any stance of the batch:
    the sections are the robot's, the same in every stance)."""
    legs = structure.legs
    shape = (len(legs), max(len(leg.segments) for leg in legs))
    if any(len(leg.segments) != shape[1] for leg in legs):
        raise ValueError("stack_sections: every leg needs the same number of segments")
    out = {
        name: np.zeros(shape)
        for name in ("inv_A", "bending_y", "bending_z", "bending_round", "inv_W_t", "allowable_Pa")
    }
    stressed, rated = np.zeros(shape, dtype=bool), np.zeros(shape, dtype=bool)
    for i, leg in enumerate(legs):
        for j, segment in enumerate(leg.segments):
            if segment.section is None:
                continue
            stressed[i, j] = True
            coefficients = FibreCoefficients.of(segment.section)  # one segment's, the same formulas
            for name in ("inv_A", "inv_W_t", "bending_round", "bending_y", "bending_z"):
                out[name][i, j] = getattr(coefficients, name)
            if segment.material is not None:
                rated[i, j] = True
                out["allowable_Pa"][i, j] = segment.material.allowable_Pa
    return SectionArrays(
        feet=tuple(leg.foot for leg in legs),
        segments=tuple(tuple(s.name for s in leg.segments) for leg in legs),
        stressed=stressed,
        rated=rated,
        **out,
    )


@dataclass(frozen=True)
class InternalBatch:
    """Per-segment extremes and per-stance critical points of a batch of B stances.

    Attributes
    ----------
    sections
        The batch's sections (which segments are stressed and rated).
    max_abs
        (B, n, s, 6) largest ``|N|, |V_y|, |V_z|`` [N], ``|T|, |M_y|, |M_z|`` [N m] over the
        segment's stations.
    sigma_vm_max_Pa
        (B, n, s) largest von Mises stress over the stations [Pa] (0 without a section).
    segment_station
        (B, n, s) int: the station of that largest stress (the first of equal ones; 0 without
        a section).
    safety_min
        (B, n, s) smallest safety factor over the stations (``inf`` where not rated or
        unstressed).
    min_safety
        (B,) the stance's smallest safety factor (``inf`` without a rated segment).
    critical_leg, critical_segment, critical_station
        (B,) int: where it is (the first of equal ones, legs then segments then stations, as
        :meth:`~legforce.beams.internal.StanceInternalForces.critical`; ``-1`` without a rated
        segment).
    """

    sections: SectionArrays
    max_abs: np.ndarray
    sigma_vm_max_Pa: np.ndarray
    segment_station: np.ndarray
    safety_min: np.ndarray
    min_safety: np.ndarray
    critical_leg: np.ndarray
    critical_segment: np.ndarray
    critical_station: np.ndarray

    def __len__(self) -> int:
        return self.max_abs.shape[0]


@dataclass(frozen=True)
class InternalStations:
    """Every station of every segment of a batch of B stances (one chunk's worth).

    Attributes
    ----------
    sections
        The batch's sections.
    s_m
        (B, n, s, k) distance of each station from the segment's proximal end [m].
    resultants
        (B, n, s, k, 6) ``N, V_y, V_z [N], T, M_y, M_z [N m]`` in the segment's local axes.
    sigma_vm_Pa
        (B, n, s, k) von Mises stress at the critical fibre [Pa] (0 without a section).
    safety
        (B, n, s, k) allowable over von Mises (``inf`` where not rated or unstressed).
    """

    sections: SectionArrays
    s_m: np.ndarray
    resultants: np.ndarray
    sigma_vm_Pa: np.ndarray
    safety: np.ndarray


def _component_major(vectors: np.ndarray) -> np.ndarray:
    """(..., 3) -> (3, ...) contiguous."""
    return np.ascontiguousarray(np.moveaxis(vectors, -1, 0))


def _chunk_resultants(
    arrays: StanceArrays, forces: np.ndarray, start: int, stop: int
) -> SegmentResultants:
    """:func:`segment_resultants` of every segment of stances ``start:stop``, (b, n, s)."""
    rows = slice(start, stop)
    return segment_resultants(
        _component_major(arrays.starts[rows]),
        _component_major(arrays.ends[rows]),
        _component_major(arrays.y_axes[rows]),
        _component_major(arrays.foot_points[rows])[..., None],
        _component_major(forces[rows])[..., None],
    )


def _station_offsets(stations: int) -> np.ndarray:
    return np.linspace(0.0, 1.0, stations)


def _safety(allowable_Pa: np.ndarray, rated: np.ndarray, sigma: np.ndarray) -> np.ndarray:
    """Allowable over ``sigma`` (``inf`` where not rated or unstressed), broadcast."""
    safety = np.full(sigma.shape, np.inf)
    np.divide(allowable_Pa, sigma, out=safety, where=(sigma > 0) & rated)
    return safety


def _maxima_chunk(
    stress: FibreStress,
    arrays: StanceArrays,
    forces: np.ndarray,
    rows: slice,
    stations: int,
    out: tuple[np.ndarray, np.ndarray, np.ndarray],
) -> None:
    """Each segment's extremes over its stations for the stances ``rows``, written into the
    ``rows`` of ``out`` (``max_abs, sigma_vm_max_Pa, segment_station``)."""
    max_abs, best, where = (a[rows] for a in out)
    seg = _chunk_resultants(arrays, forces, rows.start, rows.stop)
    normal, shear = stress.axial(seg.N, seg.T)
    for k, value in enumerate((seg.N, seg.Vy, seg.Vz, seg.T)):
        np.abs(value, out=max_abs[..., k])
    My_max, Mz_max = np.abs(seg.My0), np.abs(seg.Mz0)
    best[...] = stress.von_mises(normal, shear, seg.My0, seg.Mz0)
    where[...] = 0
    for k, w in enumerate(_station_offsets(stations)[1:], start=1):
        s_m = w * seg.length_m
        My = seg.My0 + s_m * seg.Vz
        Mz = seg.Mz0 - s_m * seg.Vy
        np.maximum(My_max, np.abs(My), out=My_max)
        np.maximum(Mz_max, np.abs(Mz), out=Mz_max)
        sigma = stress.von_mises(normal, shear, My, Mz)
        where[sigma > best] = k  # the first of equal ones
        np.maximum(best, sigma, out=best)
    max_abs[..., 4], max_abs[..., 5] = My_max, Mz_max


def internal_batch(
    arrays: StanceArrays,
    sections: SectionArrays,
    forces: np.ndarray,
    chunk: int = CHUNK,
    stations: int = STATIONS,
) -> InternalBatch:
    """Per-segment extremes of the internal forces and stresses of every stance of a batch.

    Parameters
    ----------
    arrays
        The stances (:func:`~legforce.forces.batch.stack_stances`).
    sections
        Their sections (:func:`stack_sections`).
    forces
        (B, n, 3) terrain forces on the feet, world [N] (e.g.
        :func:`~legforce.forces.batch.flexibility_batch`'s).
    chunk
        Stances per chunk of the computation (memory: a few dozen arrays of ``chunk x n x s``
        doubles).
    stations
        Stations per segment, both ends included.

    Returns
    -------
    InternalBatch
        Equal, stance by stance, to :func:`~legforce.beams.internal.internal_forces` (its
        largest values per segment and its critical point) to round-off.
    """
    forces = _checked_forces(arrays, sections, forces)
    stress = FibreStress(sections)
    shape = (len(arrays), *sections.stressed.shape)
    out = (np.empty((*shape, 6)), np.empty(shape), np.empty(shape, dtype=np.intp))
    for k in range(0, len(arrays), chunk):
        _maxima_chunk(stress, arrays, forces, slice(k, min(k + chunk, len(arrays))), stations, out)
    max_abs, sigma, where = out
    safety = _safety(sections.allowable_Pa, sections.rated, sigma)
    critical = _critical(sections, safety, where)
    return InternalBatch(sections, max_abs, sigma, where, safety, *critical)


def _critical(
    sections: SectionArrays, safety: np.ndarray, where: np.ndarray
) -> tuple[np.ndarray, ...]:
    """Smallest safety factor of each stance and its leg, segment and station."""
    count = len(safety)
    rated = np.flatnonzero(sections.rated.ravel())
    if rated.size == 0:
        none = np.full(count, -1, dtype=np.intp)
        return np.full(count, np.inf), none, none.copy(), none.copy()
    flat = safety.reshape(count, -1)[:, rated]
    pick = np.argmin(flat, axis=1)  # the first of equal ones, as internal.py's critical()
    cell = rated[pick]
    leg, segment = np.unravel_index(cell, sections.rated.shape)
    station = where.reshape(count, -1)[np.arange(count), cell]
    return flat[np.arange(count), pick], leg, segment, station


def internal_stations(
    arrays: StanceArrays,
    sections: SectionArrays,
    forces: np.ndarray,
    start: int = 0,
    stop: int | None = None,
    stations: int = STATIONS,
) -> InternalStations:
    """Every station's resultants, von Mises stress and safety factor of stances
    ``start:stop`` (one chunk: ``B n s k`` x 9 doubles), in the arrays of
    :func:`~legforce.beams.internal.internal_forces` stacked."""
    forces = _checked_forces(arrays, sections, forces)
    stop = len(arrays) if stop is None else min(stop, len(arrays))
    seg = _chunk_resultants(arrays, forces, start, stop)
    stress = FibreStress(sections)
    normal, shear = stress.axial(seg.N, seg.T)
    s_m = _station_offsets(stations)[:, None, None, None] * seg.length_m  # (k, b, n, s)
    My = seg.My0 + s_m * seg.Vz
    Mz = seg.Mz0 - s_m * seg.Vy
    sigma = stress.von_mises(normal, shear, My, Mz)
    shape = My.shape
    resultants = np.stack(
        [np.broadcast_to(v, shape) for v in (seg.N, seg.Vy, seg.Vz, seg.T)] + [My, Mz], axis=-1
    )
    to_last = (1, 2, 3, 0)
    sigma = np.transpose(sigma, to_last)
    return InternalStations(
        sections,
        np.ascontiguousarray(np.transpose(s_m, to_last)),
        np.ascontiguousarray(np.transpose(resultants, (1, 2, 3, 0, 4))),
        np.ascontiguousarray(sigma),
        _safety(sections.allowable_Pa[..., None], sections.rated[..., None], sigma),
    )


def _checked_forces(
    arrays: StanceArrays, sections: SectionArrays, forces: np.ndarray
) -> np.ndarray:
    forces = np.asarray(forces, dtype=float)
    expected = (len(arrays), *sections.stressed.shape)
    if forces.shape != (*expected[:2], 3) or arrays.starts.shape[:3] != expected:
        raise ValueError(
            f"internal_batch: forces {forces.shape} and segments {arrays.starts.shape[:3]} do "
            f"not match {len(arrays)} stances of {expected[1]} legs of {expected[2]} segments"
        )
    return forces
