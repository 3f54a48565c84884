"""The batched internal forces and stresses (legforce/beams/internal.py) against the
per-stance ones (legforce.beams.internal.internal_forces, themselves checked against the FE
frame in tests/test_beams.py), stance by stance, on random stances and forces: a robot with
round and rectangular sections of three materials, the shipped hexapod (its coxa without a
section) and the minipod (no sections at all); and two closed forms (the foot transmits no
moment; the shear and axial forces are the foot force's components)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from helpers import plane_stances, sectioned_hexapod_file

from legforce import load_robot
from legforce.beams.internal import (
    STATIONS,
    internal_batch,
    internal_forces,
    internal_stations,
    stack_sections,
)
from legforce.beams.stacked import stack_stances
from legforce.forces.batch import flexibility_batch

RTOL = 1e-12

#: a circular tube, a rectangular tube and a solid rectangle (both fibre formulas of
#: internal.py in one robot), of three shipped materials; legforce's choice for this test
MIXED = {
    "upper": {
        "section": {"shape": "rect_tube", "b": 0.03, "h": 0.02, "wall": 0.002},
        "material": "aluminium-7075-t6",
    },
    "middle": {
        "section": {"shape": "tube", "outer_diameter": 0.020, "wall": 0.002},
        "material": "aluminium-6061-t6",
    },
    "lower": {"section": {"shape": "rect", "b": 0.012, "h": 0.008}, "material": "steel-s355"},
}


@pytest.fixture(scope="module")
def mixed_hexapod(tmp_path_factory):
    return load_robot(sectioned_hexapod_file(tmp_path_factory.mktemp("robots"), MIXED))


def assert_matches_per_stance(items, forces):
    """Every station's resultants, stresses and safety factors, every segment's extremes and
    every stance's critical point equal internal_forces', to RTOL of the stance's scale."""
    arrays = stack_stances(items)
    sections = stack_sections(items[0][2])
    full = internal_stations(arrays, sections, forces)
    extremes = internal_batch(arrays, sections, forces, chunk=3)  # several chunks, one partial
    for out in (full.resultants, full.sigma_vm_Pa, extremes.max_abs, extremes.sigma_vm_max_Pa):
        assert np.all(np.isfinite(out))  # no NaN, no inf where a value is expected
    compared = 0
    for b, (_, _, structure) in enumerate(items):
        ref = internal_forces(
            structure, {leg.foot: forces[b, i] for i, leg in enumerate(structure.legs)}
        )
        segments = iter(ref.segments)
        force_scale = np.abs(forces[b]).max()
        moment_scale = max(np.abs(s.resultants[:, 3:]).max() for s in ref.segments)
        scale = np.r_[np.full(3, force_scale), np.full(3, moment_scale)]
        sigma_scale = max(
            [s.sigma_vm_Pa.max() for s in ref.segments if s.sigma_vm_Pa is not None], default=1.0
        )
        for i, leg in enumerate(structure.legs):
            for j, _segment in enumerate(leg.segments):
                seg = next(segments)
                assert np.all(np.abs(full.resultants[b, i, j] - seg.resultants) <= RTOL * scale)
                np.testing.assert_allclose(full.s_m[b, i, j], seg.s_m, rtol=RTOL, atol=0)
                assert np.all(
                    np.abs(extremes.max_abs[b, i, j] - np.abs(seg.resultants).max(axis=0))
                    <= RTOL * scale
                )
                if seg.sigma_vm_Pa is None:
                    assert not sections.stressed[i, j]
                    assert np.all(full.sigma_vm_Pa[b, i, j] == 0.0)
                    assert extremes.sigma_vm_max_Pa[b, i, j] == 0.0
                else:
                    assert sections.stressed[i, j]
                    err = np.abs(full.sigma_vm_Pa[b, i, j] - seg.sigma_vm_Pa)
                    assert np.all(err <= RTOL * sigma_scale)
                    assert abs(extremes.sigma_vm_max_Pa[b, i, j] - seg.sigma_vm_Pa.max()) <= (
                        RTOL * sigma_scale
                    )
                    assert extremes.segment_station[b, i, j] == np.argmax(seg.sigma_vm_Pa)
                safety = seg.safety
                if safety is None:
                    assert not sections.rated[i, j]
                    assert np.all(full.safety[b, i, j] == np.inf)
                    assert extremes.safety_min[b, i, j] == np.inf
                else:  # as stresses (a near-zero stress has a huge, ill-conditioned safety)
                    allowable = seg.allowable_Pa
                    err = np.abs(allowable / full.safety[b, i, j] - allowable / safety)
                    assert np.all(err <= RTOL * sigma_scale)
                    err = allowable / extremes.safety_min[b, i, j] - allowable / safety.min()
                    assert abs(err) <= RTOL * sigma_scale
                compared += 1
        critical = ref.critical()
        if critical is None:
            assert extremes.min_safety[b] == np.inf
            assert extremes.critical_leg[b] == extremes.critical_segment[b] == -1
            assert extremes.critical_station[b] == -1
        else:
            seg, k = critical
            i = structure.feet.index(seg.foot)
            j = [s.name for s in structure.legs[i].segments].index(seg.segment)
            assert (extremes.critical_leg[b], extremes.critical_segment[b]) == (i, j)
            assert extremes.critical_station[b] == k
            assert extremes.min_safety[b] == pytest.approx(seg.safety[k], rel=RTOL)
    assert compared == arrays.starts.shape[0] * arrays.starts.shape[1] * arrays.starts.shape[2]
    return extremes


def test_round_and_rectangular_sections_match_internal_forces(mixed_hexapod):
    items = plane_stances(mixed_hexapod, 10, seed=1)
    rng = np.random.default_rng(2)
    forces = rng.normal(scale=60.0, size=(len(items), 6, 3))  # any forces: every sign
    forces[0, 2] = 0.0  # an unloaded leg: zero stress, infinite safety, no NaN
    sections = stack_sections(items[0][2])
    assert sections.stressed.all() and sections.rated.all()
    assert np.any(sections.bending_round) and np.any(sections.bending_y)
    extremes = assert_matches_per_stance(items, forces)
    assert np.all(extremes.safety_min[0, 2] == np.inf)
    assert np.all(np.isfinite(extremes.min_safety))


def _plain_segment(segment, foot_point, force, stations=STATIONS):
    """The plainly written model, independent of the library's kernel: the moment at each
    station ``(p - point) x f`` in world axes, projected on the segment's axes; von Mises from
    the section's constants, by its shape's formula (legforce/beams/internal.py notes)."""
    weights = np.linspace(0.0, 1.0, stations)
    points = segment.start + np.outer(weights, segment.end - segment.start)
    moments = np.cross(foot_point - points, force)
    rows = np.empty((stations, 6))
    rows[:, :3] = segment.axes @ force
    rows[:, 3:] = moments @ segment.axes.T
    section = segment.section
    if section is None:
        return rows, None
    N, T, My, Mz = rows[:, 0], rows[:, 3], rows[:, 4], rows[:, 5]
    if section.round:
        bending = np.hypot(My, Mz) * section.c_y_m / section.I_y_m4
    else:
        bending = (
            np.abs(My) * section.c_z_m / section.I_y_m4
            + np.abs(Mz) * section.c_y_m / section.I_z_m4
        )
    sigma = np.abs(N) / section.A_m2 + bending
    return rows, np.sqrt(sigma**2 + 3 * (np.abs(T) / section.W_t_m3) ** 2)


def test_the_kernel_against_the_plain_model(mixed_hexapod):
    """internal_forces (the batch kernel on one stance) against :func:`_plain_segment`, on
    random stances and forces of every sign, round and rectangular sections."""
    items = plane_stances(mixed_hexapod, 6, seed=7)
    rng = np.random.default_rng(8)
    for _, _, structure in items:
        forces = {leg.foot: rng.normal(scale=60.0, size=3) for leg in structure.legs}
        found = {(s.foot, s.segment): s for s in internal_forces(structure, forces).segments}
        for leg in structure.legs:
            for segment in leg.segments:
                rows, sigma = _plain_segment(segment, leg.foot_point, forces[leg.foot])
                got = found[(leg.foot, segment.name)]
                scale = np.abs(rows).max()
                np.testing.assert_allclose(got.resultants, rows, rtol=0, atol=1e-12 * scale)
                np.testing.assert_allclose(got.sigma_vm_Pa, sigma, rtol=0, atol=1e-12 * sigma.max())


def test_the_shipped_hexapod_with_its_flexibility_forces(hexapod):
    """The coxa has no section: no stress, no safety factor, never NaN; the forces are the
    batched flexibility method's."""
    items = plane_stances(hexapod, 8, seed=3)
    forces = flexibility_batch(stack_stances(items))[0]
    sections = stack_sections(items[0][2])
    assert not sections.stressed[:, 0].any() and sections.rated[:, 1:].all()
    extremes = assert_matches_per_stance(items, forces)
    assert np.all(extremes.critical_segment >= 1)


def test_a_robot_without_sections_has_no_stresses():
    """The minipod's legs give stiffnesses only: resultants, but no stress and no critical
    point (indices -1, safety inf), represented without NaN."""
    items = plane_stances(load_robot("minipod"), 5, seed=4)
    forces = flexibility_batch(stack_stances(items))[0]
    sections = stack_sections(items[0][2])
    assert not sections.stressed.any() and not sections.rated.any()
    extremes = assert_matches_per_stance(items, forces)
    assert np.all(extremes.critical_leg == -1) and np.all(extremes.min_safety == np.inf)
    assert not np.any(np.isnan(extremes.safety_min))


def test_a_section_without_a_material_has_stresses_but_no_safety(hexapod):
    """A hand-built segment may have a section and no material: von Mises, but no safety
    factor (inf, not rated) and never the critical segment."""

    def unrated(structure):
        leg = structure.legs[1]
        segments = (leg.segments[0], replace(leg.segments[1], material=None), leg.segments[2])
        legs = list(structure.legs)
        legs[1] = replace(leg, segments=segments)
        return replace(structure, legs=tuple(legs))

    items = [(c, ld, unrated(st)) for c, ld, st in plane_stances(hexapod, 4, seed=8)]
    sections = stack_sections(items[0][2])
    assert sections.stressed[1, 1] and not sections.rated[1, 1]
    forces = np.random.default_rng(9).normal(scale=60.0, size=(len(items), 6, 3))
    extremes = assert_matches_per_stance(items, forces)
    assert np.all(extremes.sigma_vm_max_Pa[:, 1, 1] > 0)
    assert np.all(extremes.safety_min[:, 1, 1] == np.inf)


def test_closed_forms_at_the_foot_and_chunking(mixed_hexapod):
    """At the last segment's distal end (the foot) the moments vanish; at every station
    ``N^2 + V_y^2 + V_z^2 = |f|^2`` (orthonormal local axes); the result does not depend on
    the chunk size."""
    items = plane_stances(mixed_hexapod, 6, seed=5)
    arrays = stack_stances(items * 3)
    sections = stack_sections(items[0][2])
    forces = np.random.default_rng(6).normal(scale=60.0, size=(len(arrays), 6, 3))
    full = internal_stations(arrays, sections, forces, start=2, stop=11)
    lever = np.abs(arrays.foot_points - arrays.starts[:, :, 0]).max()  # [m]
    tip = full.resultants[:, :, -1, -1, 3:]
    assert np.abs(tip).max() <= 1e-13 * lever * np.abs(forces).max()
    shear = np.sum(full.resultants[..., :3] ** 2, axis=-1)
    expected = np.sum(forces[2:11] ** 2, axis=-1)[:, :, None, None]
    np.testing.assert_allclose(shear, np.broadcast_to(expected, shear.shape), rtol=1e-13)
    assert full.resultants.shape == (9, 6, 3, STATIONS, 6)
    one, many = (internal_batch(arrays, sections, forces, chunk=c) for c in (len(arrays), 4))
    for name in ("max_abs", "sigma_vm_max_Pa", "safety_min", "min_safety", "critical_station"):
        np.testing.assert_array_equal(getattr(one, name), getattr(many, name))


def test_forces_of_the_wrong_shape_are_refused(hexapod):
    items = plane_stances(hexapod, 2, seed=7)
    arrays, sections = stack_stances(items), stack_sections(items[0][2])
    with pytest.raises(ValueError, match="do not match 2 stances of 6 legs"):
        internal_batch(arrays, sections, np.zeros((2, 5, 3)))
