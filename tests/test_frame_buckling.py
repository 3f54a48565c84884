"""The leg frame's buckling load factor (issue 22, part 1): closed forms, an independent
eigenvalue analysis with PyNite's matrices, and properties.

Closed forms: Euler's pinned-pinned column ``pi^2 EI / L^2`` and cantilever
``pi^2 EI / (4 L^2)`` from the element matrices; a platform on vertical legs, feet pinned and
hips clamped, sways over its feet as cantilevers do (effective length 2 L).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from legforce import MechanismError, load_robot, load_terrain, place, solve
from legforce.beams.frame_buckling import (
    _lower_inverse,
    element_stiffness,
    frame_buckling,
    geometric_stiffness,
    load_point,
)
from legforce.beams.structure import LegStructure, Segment, StanceStructure, build_structure

#: four cubic elements per segment put a column's Euler load this much above the exact one
DISCRETISATION_RTOL = 1e-3


def _column_factor(parts: int, support: str, EI: float = 2.0, L: float = 0.5) -> float:
    """The Euler load of a column along x from the element matrices, one plane of bending
    (DOFs v, theta_z), for a unit compression."""
    Le = np.full(parts, L / parts)
    one = np.ones(parts)
    k_e = element_stiffness(Le, one, one * EI, one * EI, one)
    k_g = geometric_stiffness(Le, -one, 0 * one)
    size = 2 * (parts + 1)
    K, G = np.zeros((size, size)), np.zeros((size, size))
    plane = [1, 5, 7, 11]
    for e in range(parts):
        index = np.arange(2 * e, 2 * e + 4)
        K[np.ix_(index, index)] += k_e[e][np.ix_(plane, plane)]
        G[np.ix_(index, index)] += k_g[e][np.ix_(plane, plane)]
    held = {"pinned-pinned": [0, size - 2], "cantilever": [0, 1]}[support]
    free = [i for i in range(size) if i not in held]
    mu = np.linalg.eigvals(np.linalg.solve(K[np.ix_(free, free)], -G[np.ix_(free, free)]))
    return 1.0 / float(np.max(mu.real))


@pytest.mark.parametrize(("support", "length_factor"), [("pinned-pinned", 1), ("cantilever", 2)])
def test_a_column_buckles_at_eulers_load(support, length_factor):
    EI, L = 2.0, 0.5
    exact = math.pi**2 * EI / (length_factor * L) ** 2
    found = _column_factor(4, support, EI, L)
    assert exact <= found <= exact * (1 + DISCRETISATION_RTOL)
    assert abs(_column_factor(16, support, EI, L) / exact - 1) < 1e-5  # converges as 1/n^4


def _vertical_legs(EI_y=3.0, EI_z=3.0, L=0.3, count=4, EA=None) -> StanceStructure:
    legs = []
    for k in range(count):
        angle = 2 * math.pi * k / count
        hip = np.array([0.4 * math.cos(angle), 0.4 * math.sin(angle), L])
        foot = hip - np.array([0.0, 0.0, L])
        y = np.array([-math.sin(angle), math.cos(angle), 0.0])
        segment = Segment("lower", hip, foot, y, EI_y, EI_z, 5.0, EA)
        legs.append(LegStructure(f"F{k}", (segment,), foot, np.eye(3)))
    return StanceStructure(tuple(legs))


@pytest.mark.parametrize(("EI_y", "EI_z"), [(3.0, 3.0), (3.0, 7.0), (9.0, 2.0)])
def test_a_platform_on_vertical_legs_sways_as_cantilevers(EI_y, EI_z):
    """Each leg a column clamped to a platform that may sway, pinned at its foot: the sway
    mode's load is the cantilever's, ``pi^2 EI / (4 L^2)``, in the legs' weaker plane (the
    platform cannot turn in the symmetric sway: every leg bends alike)."""
    L, W = 0.3, 40.0
    structure = _vertical_legs(EI_y, EI_z, L)
    forces = np.tile([0.0, 0.0, W / 4], (4, 1))
    found = frame_buckling(structure, forces, np.array([0.0, 0.0, L]))  # load at the hips
    # the legs' weak planes turn with them: a sway along any direction bends some legs about
    # their stiff axis; the least mode bends every leg about a combination
    exact_weak = math.pi**2 * min(EI_y, EI_z) / (4 * L**2) / (W / 4)
    exact_mean = math.pi**2 * 0.5 * (EI_y + EI_z) / (4 * L**2) / (W / 4)
    assert exact_weak <= found.factor * (1 + 1e-12)
    assert found.factor <= exact_mean * (1 + DISCRETISATION_RTOL)
    if EI_y == EI_z:
        assert found.factor == pytest.approx(exact_weak, rel=DISCRETISATION_RTOL)
        for segment in found.segments:
            assert segment.share == pytest.approx(0.25, rel=1e-4)  # two equal sway modes mix
            assert segment.effective_length_m == pytest.approx(2 * L, rel=DISCRETISATION_RTOL)
    assert all(s.axial_N == pytest.approx(-W / 4) for s in found.segments)


def test_tension_everywhere_cannot_buckle():
    structure = _vertical_legs()
    found = frame_buckling(structure, np.tile([0.0, 0.0, -10.0], (4, 1)))
    assert found.factor == math.inf
    assert found.to_dict()["factor"] is None and found.location() == "-"


def test_two_feet_are_a_mechanism():
    structure = _vertical_legs(count=2)
    with pytest.raises(MechanismError, match="mechanism"):
        frame_buckling(structure, np.tile([0.0, 0.0, 10.0], (2, 1)))


@settings(max_examples=25, deadline=None)
@given(
    load=st.floats(0.1, 1e4),
    stiffness=st.floats(1e-2, 1e3),
    lean=st.floats(-0.3, 0.3),
)
def test_the_factor_scales_with_stiffness_over_load(load, stiffness, lean):
    """Linear buckling: ``lambda`` is inversely proportional to the loads and proportional to
    every stiffness scaled alike (axially rigid legs)."""
    base = _vertical_legs(EI_y=1.0, EI_z=1.5)
    forces = np.tile([lean, 0.5 * lean, 1.0], (4, 1))
    reference = frame_buckling(base, forces).factor
    stiffer = StanceStructure(
        tuple(
            dataclasses.replace(
                leg,
                segments=tuple(
                    dataclasses.replace(
                        s, EI_y=s.EI_y * stiffness, EI_z=s.EI_z * stiffness, GI_x=s.GI_x * stiffness
                    )
                    for s in leg.segments
                ),
            )
            for leg in base.legs
        )
    )
    scaled = frame_buckling(stiffer, load * forces).factor
    assert scaled == pytest.approx(reference * stiffness / load, rel=1e-6)


# -- against PyNite ------------------------------------------------------------------------------
STANCES = [("hexapod", "slope-10deg", {}), ("quadruped", "flat", {}),
           ("hexapod", "stairs", {"at_xy": (0.7, 0.0)})]  # fmt: skip
#: legforce against PyNite: the star of stiff members that is PyNite's platform adds the rigid
#: platform's second-order terms legforce leaves out (tests/pynite_frame.py), at most 0.2 % here
PYNITE_RTOL = 3e-3


@pytest.mark.parametrize(("robot", "terrain", "where"), STANCES)
def test_the_factor_matches_an_eigenvalue_analysis_with_pynites_matrices(robot, terrain, where):
    pytest.importorskip("Pynite", reason="PyNiteFEA (a test extra) is not installed")
    from pynite_frame import pynite_buckling

    placement = place(load_robot(robot), load_terrain(terrain), **where)
    solution = solve(placement, "flexibility")
    structure = build_structure(placement)
    forces = np.array([solution.forces_world_by_foot[leg.foot] for leg in structure.legs])
    found = frame_buckling(structure, forces, load_point(solution.load))
    reference = pynite_buckling(structure.to_dict(), solution.load.reference, solution.load.wrench)
    np.testing.assert_allclose(
        reference["reactions"], forces, atol=1e-3 * solution.load.weight_N
    )  # PyNite's own forces: the same stance
    assert found.factor == pytest.approx(reference["factor"], rel=PYNITE_RTOL)
    assert found.in_mode(), "the mode bends somewhere"


def test_compliant_module_joints_lower_the_factor_towards_the_rigid_platform():
    """Springs between the modules let the platform bend: a lower factor than the rigid
    platform's, and the rigid one's as the springs stiffen."""
    placement = place(load_robot("hexapod_compliant"), load_terrain("flat"))
    structure = build_structure(placement)
    solution = solve(placement, "flexibility", structure=structure)
    forces = np.array([solution.forces_world_by_foot[leg.foot] for leg in structure.legs])
    compliant = frame_buckling(structure, forces).factor
    rigid = frame_buckling(dataclasses.replace(structure, joints=()), forces).factor
    stiff = dataclasses.replace(
        structure,
        joints=tuple(
            dataclasses.replace(j, stiffness_Nm_per_rad=j.stiffness_Nm_per_rad * 1e8)
            for j in structure.joints
        ),
    )
    assert compliant < rigid
    assert frame_buckling(stiff, forces).factor == pytest.approx(rigid, rel=1e-5)


def test_a_load_high_above_the_hips_lowers_the_factor():
    """The rigid platform's own second-order term: nothing with the load in the hips' plane
    (the closed forms above), less stability the higher the load acts. On axially soft legs
    the platform rocks as an inverted pendulum: at height ``h`` the factor approaches
    ``k_rock / (W h)`` from below (``k_rock = sum EA / L r^2`` about a horizontal axis; the
    legs' bending softens it further)."""
    L, EA = 0.3, 100.0
    structure = _vertical_legs(L=L, EA=EA)
    forces = np.tile([0.0, 0.0, 10.0], (4, 1))
    without = frame_buckling(structure, forces).factor
    level = frame_buckling(structure, forces, np.array([0.0, 0.0, L])).factor
    assert level == pytest.approx(without, rel=1e-12)
    heights = [0.5, 2.0, 5.0]
    factors = [frame_buckling(structure, forces, np.array([0.0, 0.0, L + h])).factor
               for h in heights]  # fmt: skip
    assert without > factors[0] > factors[1] > factors[2]
    rocking = 2 * EA / L * 0.4**2 / (40.0 * heights[-1])  # two legs off each horizontal axis
    assert 0.8 * rocking <= factors[-1] <= rocking


@pytest.mark.parametrize("factor", [1.5, 3.0, 10.0])
def test_amplified_hip_moments_bound_pynites_p_delta_analysis(factor):
    """A platform on four vertical legs pushed sideways: the hip moments amplified by
    ``1 / (1 - 1 / lambda)`` (legforce.beams.modes, AISC's B2) lie above PyNite's P-Delta
    analysis of the same frame, and close to it (the exact beam-column factor of a sway
    cantilever, ``tan(kL) / kL``, is 1.41 at lambda 3 against B2's 1.5: B2 errs high, the more
    so the nearer lambda is to 1)."""
    pytest.importorskip("Pynite", reason="PyNiteFEA (a test extra) is not installed")
    from pynite_frame import pynite_buckling, pynite_hip_moments

    EI, L = 3.0, 0.3
    structure = _vertical_legs(EI, EI, L, EA=1e7)
    critical = math.pi**2 * EI / (4 * L**2)  # per leg
    V = 4 * critical / factor
    wrench = np.array([0.05 * V, 0.0, -V, 0.0, 0.0, 0.0])
    point = np.array([0.0, 0.0, L])  # the hips' plane: no platform term
    first = pynite_buckling(structure.to_dict(), point, wrench)
    forces = first["reactions"]  # PyNite's first-order foot forces
    found = frame_buckling(structure, forces, point)
    assert found.factor == pytest.approx(first["factor"], rel=PYNITE_RTOL)
    moments = pynite_hip_moments(structure.to_dict(), point, wrench)
    for leg, force, M1, M2 in zip(structure.legs, forces, moments["first"], moments["second"],
                                  strict=True):  # fmt: skip
        hip = leg.segments[0].start
        ours = float(np.linalg.norm(np.cross(leg.foot_point - hip, force)))
        assert ours == pytest.approx(M1, rel=1e-6)  # the same first-order moment
        amplified = ours / (1 - 1 / found.factor)
        assert M2 > M1  # P-Delta amplifies
        assert M2 * (1 - 1e-3) <= amplified <= (1 + 0.5 / factor) * M2  # B2 errs high


def _arrowhead_pencil(rng, shared: int, sizes) -> tuple[np.ndarray, np.ndarray]:
    """Random (K, M): legs of ``sizes`` DOFs coupled only through ``shared`` DOFs, K SPD."""
    n = shared + int(np.sum(sizes))
    K, M = np.zeros((n, n)), np.zeros((n, n))
    start = shared
    for m in sizes:
        block = np.r_[np.arange(shared), np.arange(start, start + m)]
        X = rng.normal(size=(len(block), len(block)))
        K[np.ix_(block, block)] += X @ X.T + len(block) * np.eye(len(block))
        Y = rng.normal(size=(len(block), len(block)))
        M[np.ix_(block, block)] += Y + Y.T
        start += m
    return K, M


@pytest.mark.parametrize("seed", range(5))
def test_arrowhead_reduction_matches_lapack_generalized_solver(seed):
    """The numpy Cholesky reduction of ``_largest_mu`` against scipy's ``sygvx`` on random
    arrowhead pencils (legs of random sizes coupled only through a shared block)."""
    import scipy.linalg

    from legforce.beams.frame_buckling import _largest_mu

    rng = np.random.default_rng(seed)
    shared = 6 + seed
    K, M = _arrowhead_pencil(rng, shared, rng.integers(3, 12, size=4))
    mu, phi = _largest_mu(np.linalg.cholesky(K), -M)
    reference = scipy.linalg.eigh(M, K, eigvals_only=True)[-1]
    assert mu == pytest.approx(reference, rel=1e-10)
    assert phi.shape[1] == 1  # random pencils: no tie
    residual = M @ phi[:, 0] - mu * (K @ phi[:, 0])
    assert np.linalg.norm(residual) <= 1e-9 * np.linalg.norm(K) * np.linalg.norm(phi)
    assert float(phi[:, 0] @ K @ phi[:, 0]) == pytest.approx(1.0, rel=1e-9)


@pytest.mark.parametrize("seed", range(3))
def test_tied_modes_give_the_clusters_projector(seed):
    """Two identical legs that do not couple through the shared DOFs tie the largest
    eigenvalue exactly (any mix of the two legs' modes is a mode): ``_largest_mu`` returns a
    K-orthonormal basis of the whole tied pair, whose projector ``phi phi^T K`` is scipy's
    (every basis of the pair gives the same one), so the shares summed over it do not depend on
    the rounding that picks a basis."""
    import scipy.linalg

    from legforce.beams.frame_buckling import _largest_mu

    rng = np.random.default_rng(100 + seed)
    shared, m = 4, 5
    K_leg, M_leg = _arrowhead_pencil(rng, 0, [m])
    K_shared, M_shared = _arrowhead_pencil(rng, 0, [shared])
    M_leg += 20.0 * np.eye(m)  # the legs' own modes above the shared block's
    K = scipy.linalg.block_diag(K_shared, K_leg, K_leg)
    M = scipy.linalg.block_diag(M_shared, M_leg, M_leg)
    values, vectors = scipy.linalg.eigh(M, K)
    top = values >= values[-1] * (1 - 1e-7)
    assert top.sum() == 2
    mu, phi = _largest_mu(np.linalg.cholesky(K), -M)
    assert mu == pytest.approx(values[-1], rel=1e-10)
    assert phi.shape[1] == 2
    reference = vectors[:, top] @ vectors[:, top].T @ K
    assert np.allclose(phi @ phi.T @ K, reference, atol=1e-8 * np.abs(reference).max())
    assert np.allclose(phi.T @ K @ phi, np.eye(2), atol=1e-9)


@settings(max_examples=25, deadline=None)
@given(order=st.integers(1, 420), seed=st.integers(0, 2**32 - 1))
def test_the_triangular_inverse_is_the_general_inverse(order, seed):
    """_lower_inverse (by halves) against LAPACK's general inverse, and L L^-1 = I, on
    well-conditioned random lower-triangular matrices of every order up to the hexapod's 420."""
    rng = np.random.default_rng(seed)
    L = np.tril(rng.normal(size=(order, order))) / np.sqrt(order)
    L[np.diag_indices(order)] = rng.uniform(1.0, 2.0, order)
    inverse = _lower_inverse(L)
    reference = np.linalg.inv(L)
    scale = np.abs(reference).max()
    assert np.abs(np.triu(inverse, 1)).max(initial=0.0) == 0.0
    assert np.abs(inverse - reference).max() <= 1e-10 * scale
    assert np.abs(L @ inverse - np.eye(order)).max() <= 1e-10 * scale * np.abs(L).max() * order
