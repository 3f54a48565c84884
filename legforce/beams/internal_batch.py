"""Internal forces and stresses of many stances at once (issue 11, deliverable 8).

The same model as :mod:`legforce.beams.internal` (each support leg a cantilever from its hip
loaded by its foot force; resultants ``N, V_y, V_z, T, M_y, M_z`` in the segment's local axes
at :data:`~legforce.beams.internal.STATIONS` equally spaced stations; von Mises at the critical
fibre; safety factor = allowable / von Mises), vectorised over a batch of stances of one robot
(:func:`~legforce.forces.batch.stack_stances`) with no Python loop over stances, legs or
segments (only over the stations).

With ``r = p - start`` the foot point relative to the segment's proximal end and ``f`` the foot
force, the resultants at the distance ``s`` from the proximal end are ``N = x . f``,
``V_y = y . f``, ``V_z = z . f``, ``T = x . (r x f)`` (constant along the segment: ``x`` is the
segment's axis) and the bending moments ``M_y(s) = y . (r x f) + s V_z``,
``M_z(s) = z . (r x f) - s V_y`` (``dM/ds = V``, the same moments as ``(p - point(s)) x f``).
The kernel works on component-major arrays (3, stances, legs, segments) so that every
operation is one long elementwise loop.

"No section" is explicit, never NaN: :attr:`SectionArrays.stressed` says which segments have a
section (von Mises 0 elsewhere) and :attr:`SectionArrays.rated` which also have a material's
allowable stress (a safety factor; ``inf`` elsewhere, as where the segment is unstressed); a
stance with no rated segment has its critical indices ``-1`` and its smallest safety ``inf``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from legforce.beams.internal import STATIONS
from legforce.beams.stacked import StanceArrays
from legforce.beams.structure import StanceStructure
from legforce.core.vec import cross3

__all__ = [
    "CHUNK",
    "InternalBatch",
    "InternalStations",
    "SectionArrays",
    "internal_batch",
    "internal_stations",
    "stack_sections",
]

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
            section = segment.section
            if section is None:
                continue
            stressed[i, j] = True
            out["inv_A"][i, j] = 1.0 / section.A_m2
            out["inv_W_t"][i, j] = 1.0 / section.W_t_m3
            if section.round:
                out["bending_round"][i, j] = section.c_y_m / section.I_y_m4
            else:
                out["bending_y"][i, j] = section.c_z_m / section.I_y_m4
                out["bending_z"][i, j] = section.c_y_m / section.I_z_m4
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


@dataclass(frozen=True)
class _Segments:
    """Station-independent quantities of a chunk, (b, n, s) each (component-major inputs)."""

    length_m: np.ndarray
    N: np.ndarray
    Vy: np.ndarray
    Vz: np.ndarray
    T: np.ndarray
    My0: np.ndarray
    Mz0: np.ndarray


def _component_major(vectors: np.ndarray) -> np.ndarray:
    """(..., 3) -> (3, ...) contiguous."""
    return np.ascontiguousarray(np.moveaxis(vectors, -1, 0))


def _segments(arrays: StanceArrays, forces: np.ndarray, start: int, stop: int) -> _Segments:
    """Resultants at the proximal end of every segment of stances ``start:stop``."""
    begin = _component_major(arrays.starts[start:stop])  # (3, b, n, s)
    axis = _component_major(arrays.ends[start:stop]) - begin
    length = np.sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2])
    x = axis / length
    y = _component_major(arrays.y_axes[start:stop])
    z = cross3(x, y)
    f = _component_major(forces[start:stop])[..., None]  # (3, b, n, 1)
    arm = _component_major(arrays.foot_points[start:stop])[..., None] - begin
    moment = cross3(arm, f)

    def dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]

    return _Segments(
        length_m=length,
        N=dot(x, f),
        Vy=dot(y, f),
        Vz=dot(z, f),
        T=dot(x, moment),
        My0=dot(y, moment),
        Mz0=dot(z, moment),
    )


class _Stress:
    """Von Mises at the critical fibre from the resultants, with the sections broadcast."""

    def __init__(self, sections: SectionArrays) -> None:
        self.sections = sections
        self.any_round = bool(np.any(sections.bending_round))
        self.any_corner = bool(np.any(sections.bending_y) or np.any(sections.bending_z))

    def axial(self, seg: _Segments) -> tuple[np.ndarray, np.ndarray]:
        """The station-independent parts: ``|N| / A`` and ``3 tau^2`` (``tau = |T| / W_t``)."""
        tau = np.abs(seg.T) * self.sections.inv_W_t
        return np.abs(seg.N) * self.sections.inv_A, 3.0 * tau * tau

    def von_mises(
        self, normal: np.ndarray, shear: np.ndarray, My: np.ndarray, Mz: np.ndarray
    ) -> np.ndarray:
        s = self.sections
        sigma = np.zeros(np.broadcast_shapes(normal.shape, My.shape))
        sigma += normal
        if self.any_round:
            sigma += np.hypot(My, Mz) * s.bending_round
        if self.any_corner:
            sigma += np.abs(My) * s.bending_y
            sigma += np.abs(Mz) * s.bending_z
        sigma *= sigma
        sigma += shear
        return np.sqrt(sigma, out=sigma)


def _station_offsets(stations: int) -> np.ndarray:
    return np.linspace(0.0, 1.0, stations)


def _safety(allowable_Pa: np.ndarray, rated: np.ndarray, sigma: np.ndarray) -> np.ndarray:
    """Allowable over ``sigma`` (``inf`` where not rated or unstressed), broadcast."""
    safety = np.full(sigma.shape, np.inf)
    np.divide(allowable_Pa, sigma, out=safety, where=(sigma > 0) & rated)
    return safety


def _maxima_chunk(
    stress: _Stress,
    arrays: StanceArrays,
    forces: np.ndarray,
    rows: slice,
    stations: int,
    out: tuple[np.ndarray, np.ndarray, np.ndarray],
) -> None:
    """Each segment's extremes over its stations for the stances ``rows``, written into the
    ``rows`` of ``out`` (``max_abs, sigma_vm_max_Pa, segment_station``)."""
    max_abs, best, where = (a[rows] for a in out)
    seg = _segments(arrays, forces, rows.start, rows.stop)
    normal, shear = stress.axial(seg)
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
    stress = _Stress(sections)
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
    seg = _segments(arrays, forces, start, stop)
    stress = _Stress(sections)
    normal, shear = stress.axial(seg)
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
