"""The independent frame solver (tests/fe_frame.py) against closed forms of structural mechanics.

legforce's foot forces are cross-checked against ``fe_frame``; these tests are why that check can
be trusted: single elements against the cantilever formulas, a propped cantilever and an L-frame
(transformation, pinned support), rigid plates on three and four legs against their statics,
equilibrium and invariance on random frames, and enforced support displacements (a settled prop,
directly and through a spring; an axially rigid member on a moving support; a square platform
with one foot low).
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from fe_frame import Beam, beam_axes, local_stiffness, solve_frame, solve_stance

W = 240.0  # weight-like load [N]


def unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def perpendicular(x, hint) -> np.ndarray:
    """Unit vector perpendicular to ``x``, in the plane of ``x`` and ``hint``."""
    x = unit(x)
    h = np.asarray(hint, dtype=float)
    return unit(h - (h @ x) * x)


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    if np.linalg.det(q) < 0:
        q[:, 0] = -q[:, 0]
    return q


def segment(start, end, EI_y=40.0, EI_z=60.0, GI_x=30.0, EA=2.0e6, y_axis=None) -> dict:
    start, end = np.asarray(start, float), np.asarray(end, float)
    if y_axis is None:
        y_axis = perpendicular(
            end - start, [0.3, 0.7, 0.1] if abs(end[2] - start[2]) else [0, 0, 1]
        )
    return {
        "start": start.tolist(),
        "end": end.tolist(),
        "EI_y": EI_y,
        "EI_z": EI_z,
        "GI_x": GI_x,
        "EA": EA,
        "y_axis": np.asarray(y_axis, float).tolist(),
    }


def vertical_legs(hips, ea=2.0e6, **section) -> dict:
    """Straight vertical one-segment legs from each hip down to z = 0."""
    legs = []
    for k, hip in enumerate(hips):
        hip = np.asarray(hip, float)
        e = ea[k] if isinstance(ea, (list, tuple)) else ea
        foot = [hip[0], hip[1], 0.0]
        legs.append({"foot": f"F{k}", "segments": [segment(hip, foot, EA=e, **section)]})
    return {"legs": legs}


def vertical_load(x0, y0, z0=0.4, w=W) -> dict:
    return {"point": [x0, y0, z0], "force": [0.0, 0.0, -w], "moment": [0.0, 0.0, 0.0]}


def tripod_hips(radius=0.25, height=0.3) -> list[list[float]]:
    angles = np.deg2rad([90.0, 210.0, 330.0])
    return [[radius * np.cos(a), radius * np.sin(a), height] for a in angles]


def wrench_imbalance(structure: dict, load: dict, reactions: dict) -> np.ndarray:
    """Global equilibrium computed here, independently of the solver's own residual."""
    p = np.asarray(load["point"], float)
    f = np.asarray(load["force"], float).copy()
    m = np.asarray(load["moment"], float).copy()
    for leg in structure["legs"]:
        r = np.asarray(reactions[leg["foot"]], float)
        foot = np.asarray(leg["segments"][-1]["end"], float)
        f += r
        m += np.cross(foot - p, r)
    return np.r_[f, m]


# ---------------------------------------------------------------- single elements


OBLIQUE_START = np.array([0.1, -0.2, 0.3])
OBLIQUE_END = np.array([0.9, 0.4, -0.5])
OBLIQUE_Y = perpendicular(OBLIQUE_END - OBLIQUE_START, [0.2, -0.5, 0.8])


def oblique_cantilever(tip_local: np.ndarray, EA: float | None = 7.0e5):
    """One element, clamped at the start, a tip wrench given in local axes; local tip motion."""
    R, L = beam_axes(OBLIQUE_START, OBLIQUE_END, OBLIQUE_Y)
    beam = Beam(0, 1, EI_y=30.0, EI_z=80.0, GI_x=25.0, EA=EA, y_axis=tuple(OBLIQUE_Y))
    tip_world = np.r_[R.T @ tip_local[:3], R.T @ tip_local[3:]]
    sol = solve_frame([OBLIQUE_START, OBLIQUE_END], [beam], {0: range(6)}, {1: tip_world})
    u = sol.displacements[1]
    return np.r_[R @ u[:3], R @ u[3:]], sol, beam, L


def test_local_axes_are_orthonormal_right_handed():
    R, L = beam_axes(OBLIQUE_START, OBLIQUE_END, OBLIQUE_Y)
    np.testing.assert_allclose(L, np.linalg.norm(OBLIQUE_END - OBLIQUE_START), rtol=1e-15)
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-15)
    assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-15)
    np.testing.assert_allclose(R[0], unit(OBLIQUE_END - OBLIQUE_START), atol=1e-15)
    np.testing.assert_allclose(R[1], OBLIQUE_Y, atol=1e-15)
    # A y_axis off by round-off-sized amounts (within the 1e-9 tolerance) is re-orthonormalised.
    nearly = OBLIQUE_Y + 5e-10 * R[0]
    R2, _ = beam_axes(OBLIQUE_START, OBLIQUE_END, nearly)
    np.testing.assert_allclose(R2 @ R2.T, np.eye(3), atol=1e-15)
    np.testing.assert_allclose(R2[0], R[0], atol=1e-15)


@pytest.mark.parametrize("EA", [5.0e4, None])
def test_element_stiffness_rigid_body_modes(EA):
    """The world stiffness of an oblique element annihilates the six rigid-body motions."""
    R, L = beam_axes(OBLIQUE_START, OBLIQUE_END, OBLIQUE_Y)
    Te = np.kron(np.eye(4), R)
    k = Te.T @ local_stiffness(L, 30.0, 80.0, 25.0, EA) @ Te
    np.testing.assert_allclose(k, k.T, atol=1e-9)
    for mode in np.eye(6):
        t, th = mode[:3], mode[3:]
        u = np.r_[t + np.cross(th, OBLIQUE_START), th, t + np.cross(th, OBLIQUE_END), th]
        assert np.abs(k @ u).max() < 1e-10 * np.abs(k).max()
    eig = np.linalg.eigvalsh(k)
    assert np.sum(eig > 1e-9 * eig.max()) == (6 if EA is not None else 5)


def test_cantilever_tip_force_both_bending_planes():
    _, _, beam, L = oblique_cantilever(np.zeros(6))
    P = 3.5
    # Force along local z bends about local y: w = P L^3 / (3 EI_y), theta_y = -P L^2 / (2 EI_y).
    u, sol, _, _ = oblique_cantilever(np.array([0, 0, P, 0, 0, 0]))
    np.testing.assert_allclose(u[2], P * L**3 / (3 * beam.EI_y), rtol=1e-12)
    np.testing.assert_allclose(u[4], -P * L**2 / (2 * beam.EI_y), rtol=1e-12)
    np.testing.assert_allclose(u[[0, 1, 3, 5]], 0.0, atol=1e-14)
    assert sol.residual < 1e-10 * P
    # Force along local y bends about local z: v = P L^3 / (3 EI_z), theta_z = +P L^2 / (2 EI_z).
    u, _, _, _ = oblique_cantilever(np.array([0, P, 0, 0, 0, 0]))
    np.testing.assert_allclose(u[1], P * L**3 / (3 * beam.EI_z), rtol=1e-12)
    np.testing.assert_allclose(u[5], P * L**2 / (2 * beam.EI_z), rtol=1e-12)
    np.testing.assert_allclose(u[[0, 2, 3, 4]], 0.0, atol=1e-14)


def test_cantilever_tip_moments_torsion_and_axial():
    _, _, beam, L = oblique_cantilever(np.zeros(6))
    T, M, P = 1.7, 2.3, 900.0
    # Torsion: phi = T L / (G J).
    u, _, _, _ = oblique_cantilever(np.array([0, 0, 0, T, 0, 0]))
    np.testing.assert_allclose(u[3], T * L / beam.GI_x, rtol=1e-12)
    np.testing.assert_allclose(u[[0, 1, 2, 4, 5]], 0.0, atol=1e-14)
    # A moment along local y is resisted by EI_y: theta_y = M L / EI_y, w = -M L^2 / (2 EI_y).
    u, _, _, _ = oblique_cantilever(np.array([0, 0, 0, 0, M, 0]))
    np.testing.assert_allclose(u[4], M * L / beam.EI_y, rtol=1e-12)
    np.testing.assert_allclose(u[2], -M * L**2 / (2 * beam.EI_y), rtol=1e-12)
    # Axial: P L / EA, tension positive.
    u, sol, _, _ = oblique_cantilever(np.array([P, 0, 0, 0, 0, 0]))
    np.testing.assert_allclose(u[0], P * L / beam.EA, rtol=1e-12)
    np.testing.assert_allclose(sol.axial_forces, [P], rtol=1e-12)


def test_cantilever_axially_rigid_is_exact():
    P, V = 900.0, 2.0
    u, sol, beam, L = oblique_cantilever(np.array([P, 0, V, 0, 0, 0]), EA=None)
    assert abs(u[0]) < 1e-15  # no axial motion at all: exact, not a penalty
    np.testing.assert_allclose(u[2], V * L**3 / (3 * beam.EI_y), rtol=1e-12)
    np.testing.assert_allclose(sol.axial_forces, [P], rtol=1e-12)
    R, _ = beam_axes(OBLIQUE_START, OBLIQUE_END, OBLIQUE_Y)
    np.testing.assert_allclose(R @ sol.reactions[0, :3], [-P, 0, -V], rtol=1e-12, atol=1e-12)
    assert sol.residual < 1e-9


def test_propped_cantilever_pinned_end():
    """Clamped at 0, pinned at L (rotation free), P at midspan: pin reaction 5P/16."""
    L, P, EI = 1.2, 10.0, 50.0
    nodes = [[0, 0, 0], [L / 2, 0, 0], [L, 0, 0]]
    beams = [Beam(k, k + 1, EI, EI, 20.0, 1.0e6, (0.0, 1.0, 0.0)) for k in range(2)]
    sol = solve_frame(nodes, beams, {0: range(6), 2: [0, 1, 2]}, {1: [0, 0, -P, 0, 0, 0]})
    np.testing.assert_allclose(sol.reactions[2, :3], [0, 0, 5 * P / 16], atol=1e-12)
    np.testing.assert_allclose(sol.reactions[0, :3], [0, 0, 11 * P / 16], atol=1e-12)
    np.testing.assert_allclose(sol.reactions[0, 4], -3 * P * L / 16, rtol=1e-12)  # clamp moment
    np.testing.assert_allclose(sol.reactions[2, 3:], 0.0)  # a pin carries no moment
    np.testing.assert_allclose(sol.end_forces[1][9:], 0.0, atol=1e-12)
    # Midspan deflection 7 P L^3 / (768 EI).
    np.testing.assert_allclose(sol.displacements[1, 2], -7 * P * L**3 / (768 * EI), rtol=1e-12)


def test_l_frame_out_of_plane_load():
    """Clamped L-frame (a along x, then b along y), tip load P along z:
    delta = P a^3 / (3 EI_1) + P b^3 / (3 EI_2) + P a b^2 / (G J_1)."""
    a, b, P = 0.6, 0.4, 5.0
    EI1, GJ1, EI2 = 70.0, 45.0, 35.0
    nodes = [[0, 0, 0], [a, 0, 0], [a, b, 0]]
    beams = [
        Beam(0, 1, EI_y=EI1, EI_z=3 * EI1, GI_x=GJ1, EA=1e6, y_axis=(0.0, 1.0, 0.0)),
        Beam(1, 2, EI_y=5 * EI2, EI_z=EI2, GI_x=2 * GJ1, EA=1e6, y_axis=(0.0, 0.0, 1.0)),
    ]
    sol = solve_frame(nodes, beams, {0: range(6)}, {2: [0, 0, P, 0, 0, 0]})
    delta = P * a**3 / (3 * EI1) + P * b**3 / (3 * EI2) + P * a * b**2 / GJ1
    np.testing.assert_allclose(sol.displacements[2, 2], delta, rtol=1e-12)
    np.testing.assert_allclose(sol.reactions[0], [0, 0, -P, -P * b, P * a, 0], atol=1e-12)


# ---------------------------------------------------------------- rigid plates on legs


@pytest.mark.parametrize("EA", [2.0e6, None])
def test_tripod_central_load_each_leg_carries_a_third(EA):
    hips = tripod_hips()
    structure = vertical_legs(hips, ea=EA)
    out = solve_stance(structure, vertical_load(0.0, 0.0, z0=0.3))
    for r in out["reactions"].values():
        np.testing.assert_allclose(r, [0, 0, W / 3], atol=1e-9 * W)
    L = hips[0][2]
    sink = 0.0 if EA is None else -W / 3 * L / EA
    np.testing.assert_allclose(out["platform_displacement"], [0, 0, sink, 0, 0, 0], atol=1e-15)
    assert out["residual"] < 1e-10 * W


def splayed_legs(hips, ea, rng: np.random.Generator) -> dict:
    """Two-segment legs from each hip out to a foot on z = 0, bent at a knee."""
    legs = []
    for k, hip in enumerate(np.asarray(hips, float)):
        out = unit([hip[0], hip[1], 0.0])
        foot = hip + 0.15 * out + rng.uniform(-0.03, 0.03, 3)
        foot[2] = 0.0
        knee = hip + 0.2 * out + [0.0, 0.0, -0.1] + rng.uniform(-0.02, 0.02, 3)
        segs = [
            segment(p, q, EA=ea, y_axis=perpendicular(q - p, rng.normal(size=3)))
            for p, q in ((hip, knee), (knee, foot))
        ]
        legs.append({"foot": f"F{k}", "segments": segs})
    return {"legs": legs}


@pytest.mark.parametrize("legs", ["vertical", "splayed"])
@pytest.mark.parametrize("EA", [2.0e6, None])
@pytest.mark.parametrize("z0", [0.3, 0.55])
def test_tripod_off_centre_vertical_load_statics(legs, EA, z0):
    """Rigid plate on three supports: the vertical reactions are statically determinate.

    Horizontal reactions at feet in the plane z = 0 do not enter the moments about horizontal
    axes in that plane, and pinned feet carry no moment, so sum R_z = W, sum R_z x = W x0,
    sum R_z y = W y0 fix the vertical components whatever the legs' shape and stiffness, and
    whatever the load height. (Straight vertical legs carry no horizontal force at all: a tilt of
    the plate about a point of the feet's plane turns each leg rigidly about its foot pin.)
    """
    rng = np.random.default_rng(5)
    offsets = np.array([[0.05, 0, 0], [0, -0.04, 0.02], [0.01, 0.03, -0.03]])
    hips = np.array(tripod_hips(radius=0.3)) + offsets
    x0, y0 = 0.06, -0.045
    if legs == "vertical":
        structure = vertical_legs(hips.tolist(), ea=EA)
    else:
        structure = splayed_legs(hips, EA, rng)
    load = vertical_load(x0, y0, z0)
    out = solve_stance(structure, load)
    feet = np.array([leg["segments"][-1]["end"] for leg in structure["legs"]])
    A = np.vstack([np.ones(3), feet[:, 0], feet[:, 1]])
    expected = np.linalg.solve(A, [W, W * x0, W * y0])
    Rs = np.array([out["reactions"][f"F{k}"] for k in range(3)])
    np.testing.assert_allclose(Rs[:, 2], expected, atol=1e-9 * W)
    np.testing.assert_allclose(Rs[:, :2].sum(axis=0), 0.0, atol=1e-9 * W)
    if legs == "vertical":
        np.testing.assert_allclose(Rs[:, :2], 0.0, atol=1e-9 * W)
    else:
        assert np.abs(Rs[:, :2]).max() > 1e-3 * W  # a hyperstatic frame, not a bare statics case
    tilt = np.linalg.norm(out["platform_displacement"][3:5])
    assert (tilt < 1e-15) if (EA is None and legs == "vertical") else (tilt > 1e-9)
    assert np.linalg.norm(wrench_imbalance(structure, load, out["reactions"])) < 1e-9 * W
    assert out["residual"] < 1e-10 * W


def test_rigid_plate_on_four_springs():
    """Rigid plate on four vertical springs k_i = EA_i / L_i: R_i = k_i (w0 + a x_i + b y_i).

    The legs are straight, vertical beams clamped into the plate (bending present, hips at
    different heights) and pinned on the plane z = 0; axial and bending decouple in a straight
    member, so each vertical reaction is k_i times its hip's sinking, and the three equilibrium
    equations (vertical force, moments about horizontal axes in the feet's plane) give w0, a, b.
    """
    hips = np.array(
        [[0.3, 0.2, 0.35], [-0.25, 0.22, 0.30], [-0.28, -0.18, 0.40], [0.27, -0.2, 0.33]]
    )
    ea = [1.5e6, 2.5e6, 0.8e6, 1.9e6]
    k = np.array(ea) / hips[:, 2]
    x0, y0 = 0.07, 0.05
    load = vertical_load(x0, y0, z0=0.5)
    structure = vertical_legs(hips.tolist(), ea=ea, EI_y=120.0, EI_z=90.0)
    out = solve_stance(structure, load)
    x, y = hips[:, 0], hips[:, 1]
    M = np.array(
        [[k.sum(), k @ x, k @ y], [k @ x, k @ x**2, k @ (x * y)], [k @ y, k @ (x * y), k @ y**2]]
    )
    w0, a, b = np.linalg.solve(M, [W, W * x0, W * y0])
    expected = k * (w0 + a * x + b * y)
    Rs = np.array([out["reactions"][f"F{i}"] for i in range(4)])
    np.testing.assert_allclose(Rs[:, 2], expected, atol=1e-9 * W)
    # The hips sink by exactly R_i / k_i under the plate's rigid motion.
    d = np.asarray(out["platform_displacement"])
    sink = -(d[2] + np.cross(d[3:], hips - load["point"])[:, 2])
    np.testing.assert_allclose(sink, Rs[:, 2] / k, rtol=1e-9)
    assert out["residual"] < 1e-10 * W


def test_subdivided_segments_give_the_same_forces():
    """Euler-Bernoulli elements are exact under end loads: splitting every segment in two
    collinear halves must not change anything."""
    rng = np.random.default_rng(7)
    structure, load = random_stance(rng, n_legs=4)
    split = {"legs": []}
    for leg in structure["legs"]:
        segs = []
        for s in leg["segments"]:
            mid = ((np.asarray(s["start"]) + np.asarray(s["end"])) / 2).tolist()
            segs += [dict(s, end=mid), dict(s, start=mid)]
        split["legs"].append({"foot": leg["foot"], "segments": segs})
    a, b = solve_stance(structure, load), solve_stance(split, load)
    for foot, r in a["reactions"].items():
        np.testing.assert_allclose(b["reactions"][foot], r, atol=1e-10 * W)
    np.testing.assert_allclose(b["platform_displacement"], a["platform_displacement"], atol=1e-14)


# ---------------------------------------------------------------- random frames


def random_stance(rng: np.random.Generator, n_legs: int, rigid_fraction: float = 0.3):
    """Legs of 2-3 segments from hips around the platform to feet on uneven ground."""
    legs = []
    for k in range(n_legs):
        ang = 2 * np.pi * k / n_legs + rng.uniform(-0.3, 0.3)
        hip = np.array([0.25 * np.cos(ang), 0.18 * np.sin(ang), 0.3]) + rng.uniform(-0.03, 0.03, 3)
        foot = np.array([0.45 * np.cos(ang), 0.35 * np.sin(ang), 0.0]) + rng.uniform(-0.05, 0.05, 3)
        n_seg = rng.integers(2, 4)
        pts = [hip]
        for t in np.linspace(0, 1, n_seg + 1)[1:-1]:
            pts.append(hip + t * (foot - hip) + rng.uniform(-0.08, 0.08, 3) + [0, 0, 0.1])
        pts.append(foot)
        segs = []
        for p, q in itertools.pairwise(pts):
            segs.append(
                segment(
                    p,
                    q,
                    EI_y=10 ** rng.uniform(1, 3),
                    EI_z=10 ** rng.uniform(1, 3),
                    GI_x=10 ** rng.uniform(1, 3),
                    EA=None if rng.random() < rigid_fraction else 10 ** rng.uniform(5, 7),
                    y_axis=perpendicular(q - p, rng.normal(size=3)),
                )
            )
        legs.append({"foot": f"L{k}", "segments": segs})
    load = {
        "point": (rng.uniform(-0.05, 0.05, 3) + np.array([0, 0, 0.35])).tolist(),
        "force": (rng.normal(size=3) * [30, 30, 20] + [0, 0, -W]).tolist(),
        "moment": rng.normal(size=3).tolist(),
    }
    return {"legs": legs}, load


@pytest.mark.parametrize("seed", range(8))
def test_random_frames_are_in_equilibrium(seed):
    rng = np.random.default_rng(seed)
    structure, load = random_stance(rng, n_legs=3 + seed % 4)
    out = solve_stance(structure, load)
    assert out["residual"] < 1e-9 * W
    assert np.linalg.norm(wrench_imbalance(structure, load, out["reactions"])) < 1e-9 * W
    assert set(out["reactions"]) == {leg["foot"] for leg in structure["legs"]}


def transform_stance(structure: dict, load: dict, Q: np.ndarray, shift: np.ndarray):
    def pt(v):
        return (Q @ np.asarray(v) + shift).tolist()

    def vec(v):
        return (Q @ np.asarray(v)).tolist()

    legs = [
        {
            "foot": leg["foot"],
            "segments": [
                dict(s, start=pt(s["start"]), end=pt(s["end"]), y_axis=vec(s["y_axis"]))
                for s in leg["segments"]
            ],
        }
        for leg in structure["legs"]
    ]
    moved = {"point": pt(load["point"]), "force": vec(load["force"]), "moment": vec(load["moment"])}
    return {"legs": legs}, moved


@pytest.mark.parametrize("seed", range(5))
def test_rotating_frame_and_load_rotates_reactions(seed):
    rng = np.random.default_rng(100 + seed)
    structure, load = random_stance(rng, n_legs=3 + seed % 4)
    Q, shift = random_rotation(rng), rng.normal(size=3)
    base = solve_stance(structure, load)
    moved = solve_stance(*transform_stance(structure, load, Q, shift))
    for foot, r in base["reactions"].items():
        np.testing.assert_allclose(moved["reactions"][foot], Q @ r, atol=1e-9 * W)
    d0, d1 = np.asarray(base["platform_displacement"]), np.asarray(moved["platform_displacement"])
    np.testing.assert_allclose(d1[:3], Q @ d0[:3], atol=1e-12)
    np.testing.assert_allclose(d1[3:], Q @ d0[3:], atol=1e-12)


def test_reactions_do_not_depend_on_the_load_reference_point():
    rng = np.random.default_rng(11)
    structure, load = random_stance(rng, n_legs=5)
    p, f, m = (np.asarray(load[k]) for k in ("point", "force", "moment"))
    q = p + np.array([0.2, -0.1, 0.3])
    other = {"point": q.tolist(), "force": f.tolist(), "moment": (m + np.cross(p - q, f)).tolist()}
    a, b = solve_stance(structure, load), solve_stance(structure, other)
    for foot, r in a["reactions"].items():
        np.testing.assert_allclose(b["reactions"][foot], r, atol=1e-10 * W)
    da, db = np.asarray(a["platform_displacement"]), np.asarray(b["platform_displacement"])
    np.testing.assert_allclose(db[3:], da[3:], atol=1e-14)  # same rotation
    np.testing.assert_allclose(db[:3], da[:3] + np.cross(da[3:], q - p), atol=1e-14)


def test_axially_rigid_is_the_limit_of_stiff():
    """|R(EA) - R(rigid)| ~ 1/EA: the exact constraint is the limit, not a penalty stand-in."""
    rng = np.random.default_rng(3)
    structure, load = random_stance(rng, n_legs=4, rigid_fraction=0.0)

    def with_ea(ea):
        legs = [
            {"foot": g["foot"], "segments": [dict(s, EA=ea) for s in g["segments"]]}
            for g in structure["legs"]
        ]
        r = solve_stance({"legs": legs}, load)["reactions"]
        return np.concatenate([r[g["foot"]] for g in structure["legs"]])

    rigid = with_ea(None)
    errs = [np.abs(with_ea(ea) - rigid).max() for ea in (1e7, 1e8, 1e9)]
    assert errs[0] > 1e-6 * W  # the axial flexibility matters at all
    np.testing.assert_allclose(errs[0] / errs[1], 10.0, rtol=0.05)
    np.testing.assert_allclose(errs[1] / errs[2], 10.0, rtol=0.05)


# ---------------------------------------------------------------- mechanisms and bad input


@pytest.mark.parametrize(
    "hips",
    [
        [[0.0, 0.0, 0.3]],  # one pinned foot: the plate turns about it
        [[0.2, 0.0, 0.3], [-0.2, 0.0, 0.3]],  # turns about the line through two feet
        [[0.2, 0.0, 0.3], [0.0, 0.0, 0.3], [-0.2, 0.0, 0.3]],  # three collinear feet
    ],
)
def test_mechanism_raises(hips):
    with pytest.raises(ValueError, match="mechanism"):
        solve_stance(vertical_legs(hips), vertical_load(0.0, 0.0))


def test_unsupported_node_is_a_mechanism():
    beam = Beam(0, 1, 1.0, 1.0, 1.0, 1.0, (0.0, 1.0, 0.0))
    with pytest.raises(ValueError, match="mechanism"):
        solve_frame([[0, 0, 0], [1, 0, 0], [2, 0, 0]], [beam], {0: range(6)}, {})


def test_redundant_rigid_legs_raise():
    """Four axially rigid vertical legs: their vertical forces are not unique."""
    hips = [[0.2, 0.2, 0.3], [-0.2, 0.2, 0.3], [-0.2, -0.2, 0.3], [0.2, -0.2, 0.3]]
    with pytest.raises(ValueError, match="redundant"):
        solve_stance(vertical_legs(hips, ea=None), vertical_load(0.01, 0.02))
    # three of them are fine (determinate), and a fourth elastic one is too
    solve_stance(vertical_legs(hips[:3], ea=None), vertical_load(0.01, 0.02))
    solve_stance(vertical_legs(hips, ea=[None, None, None, 1e6]), vertical_load(0.01, 0.02))


def test_bad_structures_raise():
    hips = tripod_hips()
    good = vertical_legs(hips)
    broken = vertical_legs(hips)
    broken["legs"][0]["segments"].append(segment([0.5, 0.5, 0.0], [0.5, 0.6, 0.0]))
    with pytest.raises(ValueError, match="not the previous end"):
        solve_stance(broken, vertical_load(0, 0))
    skew = vertical_legs(hips)
    skew["legs"][1]["segments"][0]["y_axis"] = unit([1.0, 0.0, 0.01]).tolist()
    with pytest.raises(ValueError, match="perpendicular"):
        solve_stance(skew, vertical_load(0, 0))
    twice = vertical_legs(hips)
    twice["legs"][2]["foot"] = twice["legs"][0]["foot"]
    with pytest.raises(ValueError, match="twice"):
        solve_stance(twice, vertical_load(0, 0))
    soft = vertical_legs(hips)
    soft["legs"][0]["segments"][0]["EI_z"] = 0.0
    with pytest.raises(ValueError, match="EI_z"):
        solve_stance(soft, vertical_load(0, 0))
    no_ea = vertical_legs(hips)
    del no_ea["legs"][0]["segments"][0]["EA"]
    with pytest.raises(ValueError, match="EA missing"):
        solve_stance(no_ea, vertical_load(0, 0))
    solve_stance(good, vertical_load(0, 0))


def test_hinge_spring_adds_its_rotation_to_a_cantilever():
    """A cantilever clamped at x = L, a rotational spring k about z at its free end x = 0 and a
    rigid arm to x = -a carrying a load P along y. Maxwell-Mohr with M(s) = P (a + s) along the
    beam and P a through the spring: the load point moves
    ``P ((a + L)^3 - a^3) / (3 EI_z) + P a^2 / k``; the spring turns ``P a / k``."""
    L, a, EI_z, k, P = 0.4, 0.15, 60.0, 25.0, 3.0
    nodes = [[-a, 0.0, 0.0], [0.0, 0.0, 0.0], [L, 0.0, 0.0]]
    beam = Beam(1, 2, EI_y=40.0, EI_z=EI_z, GI_x=30.0, EA=2.0e6, y_axis=(0.0, 1.0, 0.0))
    spring = (np.zeros(3), np.array([0.0, 0.0, 1.0]), k)
    sol = solve_frame(
        nodes,
        [beam],
        {2: range(6)},
        {0: [0.0, P, 0.0, 0.0, 0.0, 0.0]},
        hinges={1: (0, [spring])},
    )
    expected = P * ((a + L) ** 3 - a**3) / (3 * EI_z) + P * a**2 / k
    assert sol.displacements[0, 1] == pytest.approx(expected, rel=1e-12)
    assert abs(sol.spring_rotations[0]) == pytest.approx(P * a / k, rel=1e-12)
    # the clamp balances the load: force -P, moment -((-a - L) x P)_z = P (a + L)
    np.testing.assert_allclose(sol.reactions[2], [0, -P, 0, 0, 0, P * (a + L)], atol=1e-12)
    stiff = solve_frame(
        nodes, [beam], {2: range(6)}, {0: [0, P, 0, 0, 0, 0]}, hinges={1: (0, [])}
    )  # no spring: a rigid link
    assert stiff.displacements[0, 1] == pytest.approx(expected - P * a**2 / k, rel=1e-12)


def test_hinge_without_springs_is_rigid_and_stance_with_springs_balances():
    plate = vertical_legs([[0.3, 0.2, 0.5], [0.3, -0.2, 0.5], [-0.3, 0.2, 0.5], [-0.3, -0.2, 0.5]])
    load = {"point": [0.0, 0.0, 0.5], "force": [0.0, 0.0, -W], "moment": [0.0, 0.0, 0.0]}
    rigid = solve_stance(plate, load)
    modules = {**plate, "modules": [{"name": "A", "parent": None}, {"name": "B", "parent": "A"}]}
    for k, leg in enumerate(modules["legs"]):
        leg["module"] = "A" if k < 2 else "B"
    split = {**load, "parts": [{"module": "A", "point": [0.0, 0.0, 0.5], "force": [0, 0, -W]}]}
    linked = solve_stance(modules, split)  # modules but no spring: the same rigid plate
    for foot, force in rigid["reactions"].items():
        np.testing.assert_allclose(linked["reactions"][foot], force, rtol=0, atol=1e-9 * W)
    spring = {"name": "roll", "parent": "A", "child": "B", "origin": [0.0, 0.0, 0.5]}
    hinged = {
        **modules,
        "springs": [{**spring, "axis": [1.0, 0.0, 0.0], "stiffness_Nm_per_rad": 2.0}],
    }
    offset = {**split, "parts": [{"module": "B", "point": [0.0, 0.1, 0.5], "force": [0, 0, -W]}]}
    offset["moment"] = [-0.1 * W, 0.0, 0.0]
    result = solve_stance(hinged, offset)
    assert result["residual"] < 1e-9 * W
    # a soft roll spring: module A's feet carry (almost) none of B's roll moment
    roll_a = sum(
        np.cross(
            np.array(leg["segments"][-1]["end"]) - [0, 0, 0.5], result["reactions"][leg["foot"]]
        )[0]
        for leg in hinged["legs"][:2]
    )
    assert abs(roll_a) == pytest.approx(2.0 * abs(result["spring_rotations"]["roll"]), abs=1e-9)
    with pytest.raises(ValueError, match="load split by module"):
        solve_stance(hinged, load)


# ---------------------------------------------------------------- enforced displacements


@pytest.mark.parametrize("spring", [None, 3.0e4])
def test_settled_prop_of_a_cantilever(spring):
    """Clamped at 0, propped at L by a pin that settles by delta (directly, or through a
    spring k): the prop's reaction is delta / (L^3 / (3 EI) + 1 / k), exact (no penalty)."""
    L, EI, delta = 0.8, 50.0, -2e-3
    nodes = [[0, 0, 0], [L / 2, 0, 0], [L, 0, 0]]
    beams = [Beam(k, k + 1, EI, EI, 20.0, 1.0e6, (0.0, 1.0, 0.0)) for k in range(2)]
    settle = [0.0, 0.0, delta, 0.0, 0.0, 0.0]
    if spring is None:
        sol = solve_frame(nodes, beams, {0: range(6), 2: [0, 1, 2]}, {}, prescribed={2: settle})
        prop, flexibility = 2, L**3 / (3 * EI)
    else:
        ground = np.diag([spring, spring, spring])
        sol = solve_frame(
            [*nodes, [L, 0, 0]], beams, {0: range(6), 3: range(6)}, {},
            prescribed={3: settle}, translational_springs=[(2, 3, ground)],
        )  # fmt: skip
        prop, flexibility = 3, L**3 / (3 * EI) + 1 / spring
    force = delta / flexibility
    np.testing.assert_allclose(sol.reactions[prop, :3], [0, 0, force], rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(sol.reactions[0, :3], [0, 0, -force], rtol=1e-12, atol=1e-15)
    tip = delta if spring is None else delta - force / spring
    np.testing.assert_allclose(sol.displacements[2, 2], tip, rtol=1e-12)
    assert sol.residual < 1e-12 * abs(force)


def test_settled_end_of_an_axially_rigid_member():
    """An axially rigid oblique member clamped at a support that moves by s, a lateral tip load
    P: the tip moves by s plus the cantilever's P L^3 / (3 EI), the member's length stays
    exact (the constraint's right-hand side carries the settlement)."""
    s = np.array([1e-3, -2e-3, 5e-4])
    R, L = beam_axes(OBLIQUE_START, OBLIQUE_END, OBLIQUE_Y)
    beam = Beam(0, 1, 40.0, 60.0, 30.0, None, tuple(OBLIQUE_Y))
    P = 3.0
    sol = solve_frame(
        [OBLIQUE_START, OBLIQUE_END], [beam], {0: range(6)}, {1: np.r_[P * R[2], 0, 0, 0]},
        prescribed={0: np.r_[s, 0, 0, 0]},
    )  # fmt: skip
    expected = s + R[2] * P * L**3 / (3 * beam.EI_y)
    np.testing.assert_allclose(sol.displacements[1, :3], expected, rtol=1e-12)
    np.testing.assert_allclose(sol.axial_forces, [0.0], atol=1e-12 * P)
    np.testing.assert_allclose(sol.reactions[0, :3], -P * R[2], rtol=1e-12, atol=1e-12 * P)


def test_one_foot_low_under_a_square_platform():
    """Four vertical legs (axial stiffness k = EA / L) at the corners of a square (F0 and F2
    diagonal): a foot settling by delta is resisted by the twist pattern (1, -1, 1, -1) only (a
    rigid platform takes up the rest), so the normal forces change by k delta / 4 times it (F0
    standing 1 mm low and its diagonal lose, the other two gain); the weight stays shared."""
    hips = [[0.2, 0.2, 0.3], [-0.2, 0.2, 0.3], [-0.2, -0.2, 0.3], [0.2, -0.2, 0.3]]
    structure = vertical_legs(hips)
    delta, k = -1e-3, 2.0e6 / 0.3
    frames = {f"F{i}": np.eye(3) for i in range(4)}
    out = solve_stance(structure, vertical_load(0.0, 0.0), frames, {"F0": [0.0, 0.0, delta]})
    normal = np.array([out["reactions"][f"F{i}"][2] for i in range(4)])
    expected = W / 4 + k * delta / 4 * np.array([1.0, -1.0, 1.0, -1.0])
    np.testing.assert_allclose(normal, expected, rtol=1e-9)
    np.testing.assert_allclose(out["foot_displacements"]["F0"], [0.0, 0.0, delta], atol=1e-15)
    assert out["residual"] < 1e-10 * W


def test_bad_settlements_raise():
    hips = tripod_hips()
    beam = Beam(0, 1, 1.0, 1.0, 1.0, 1.0, (0.0, 1.0, 0.0))
    with pytest.raises(ValueError, match="are not fixed"):
        solve_frame([[0, 0, 0], [1, 0, 0]], [beam], {0: [0, 1, 2]}, {}, prescribed={0: np.ones(6)})
    with pytest.raises(ValueError, match="need its contact frame"):
        solve_stance(vertical_legs(hips), vertical_load(0, 0), foothold_errors={"F0": [0, 0, 1e-3]})
    with pytest.raises(ValueError, match="not in the structure"):
        solve_stance(vertical_legs(hips), vertical_load(0, 0), {"X": np.eye(3)})
    with pytest.raises(ValueError, match="rotation"):
        solve_stance(vertical_legs(hips), vertical_load(0, 0), {"F0": 2 * np.eye(3)})
    springs = vertical_legs(hips)
    springs["legs"][0]["terrain"] = {"k_n": 1e5, "k_t": 1e5}
    with pytest.raises(ValueError, match="need its contact frame"):
        solve_stance(springs, vertical_load(0, 0))
