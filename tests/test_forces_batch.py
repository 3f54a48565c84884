"""The vectorised flexibility method against the one-stance implementation."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import plane_stances

from legforce import load_terrain, place
from legforce.beams.stacked import stack_stances
from legforce.beams.structure import TerrainCompliance
from legforce.forces import solve, stance_load
from legforce.forces.batch import compliance_world, flexibility_batch, flexibility_many
from legforce.forces.flexibility import solve_flexibility


def _simpson_compliance(leg) -> np.ndarray:
    """The plainly written Mohr integrals of one leg, independent of the library's closed-form
    kernel: ``C = sum_k (1 / S_k) int S(s)^T e_k e_k^T S(s) ds`` by Simpson's rule at each
    segment's ends and middle (exact for the linear moment diagrams), ``S(s) = skew(p - s)``,
    plus ``L / EA x x^T`` and the terrain springs (seed-math 2.4)."""
    total = np.zeros((3, 3))
    for seg in leg.segments:
        stations = (seg.start, 0.5 * (seg.start + seg.end), seg.end)
        weights = np.array([1.0, 4.0, 1.0]) * seg.length / 6.0
        flexibility = np.array([1.0 / seg.GI_x, 1.0 / seg.EI_y, 1.0 / seg.EI_z])
        for station, weight in zip(stations, weights, strict=True):
            d = leg.foot_point - station
            arm = np.array([[0.0, -d[2], d[1]], [d[2], 0.0, -d[0]], [-d[1], d[0], 0.0]])
            local = seg.axes @ arm
            total += weight * local.T @ (flexibility[:, None] * local)
        if seg.EA is not None:
            total += (seg.length / seg.EA) * np.outer(seg.axes[0], seg.axes[0])
    if leg.terrain is not None:
        R, t = leg.contact_rotation, leg.terrain
        total += R @ np.diag([1 / t.k_t, 1 / t.k_t, 1 / t.k_n]) @ R.T
    return total


def test_closed_form_compliance_equals_simpson_per_segment(hexapod):
    """The one compliance kernel (batched, and per stance through the structure) against the
    plain Simpson sums, on random stances with and without terrain springs."""
    for terrain in (None, TerrainCompliance(k_n=2e4, k_t=1e4)):
        items = plane_stances(hexapod, 5, seed=1, mu=0.6, terrain=terrain)
        closed = compliance_world(stack_stances(items))
        for k, (_, _, structure) in enumerate(items):
            simpson = np.array([_simpson_compliance(leg) for leg in structure.legs])
            scale = np.abs(simpson).max()
            np.testing.assert_allclose(structure.compliance_blocks(), simpson, rtol=0,
                                       atol=1e-12 * scale)  # fmt: skip
            if terrain is None:  # compliance_world is the legs' alone (the batch adds springs)
                np.testing.assert_allclose(closed[k], simpson, rtol=0, atol=1e-12 * scale)


@pytest.mark.parametrize(
    ("support", "terrain", "payload"),
    [
        (None, None, False),
        (["LF", "RF", "LM", "RH"], None, True),
        (None, TerrainCompliance(k_n=2e4, k_t=1e4), True),
        (["LF", "RM", "LH"], None, False),
    ],
)
def test_batch_equals_one_at_a_time(hexapod, support, terrain, payload):
    items = plane_stances(
        hexapod, 12, seed=2, mu=0.6, support=support, terrain=terrain, payload=payload
    )
    forces, redundants, basic = flexibility_batch(stack_stances(items), chunk=5)
    assert redundants.shape == (12, 3 * len(items[0][0]) - 6) and basic.shape == (6,)
    for k, (contacts, load, structure) in enumerate(items):
        reference, _ = solve_flexibility(contacts, load, structure)
        np.testing.assert_allclose(forces[k], reference, rtol=0, atol=1e-9 * load.weight_N)


def test_flexibility_many_from_placements(quadruped):
    placements = [place(quadruped, load_terrain(t)) for t in ("flat", "slope-10deg", "wavy")]
    forces = flexibility_many(placements)
    for placement, f in zip(placements, forces, strict=True):
        load = stance_load(placement)
        np.testing.assert_allclose(f.sum(axis=0), -load.force, atol=1e-9 * load.weight_N)
        # not only admissible: the flexibility forces of each stance
        reference = solve(placement, "flexibility").forces_world
        np.testing.assert_allclose(f, reference, rtol=0, atol=1e-9 * load.weight_N)
