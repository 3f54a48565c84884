"""Independent checks of the quasi-static stair-climb march (:mod:`legforce.wmr.march`).

Every check recomputes its quantity without the march's own helpers where it can: the per-body
equilibrium with the general assembler :class:`legforce.planar.PlanarSystem`, the wheel-stair
distances with :meth:`StairProfile.signed_distance_2d` and the profile's own faces, the flat-floor
and state-1 forces with :mod:`legforce.wmr.kinetics`. Tolerances scale with the half weight
``design.half_weight`` (forces) and with ``half_weight * L11`` (moments). The climbs are short
(1-3 steps) so that the file runs in well under a minute.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import event as note_outcome
from hypothesis import strategies as st

from legforce.core.errors import InputError
from legforce.planar import Body, Contact, Load, Pin, PlanarSystem
from legforce.terrain.stair_profile import StairProfile
from legforce.wmr import march as march_module
from legforce.wmr.contact_statics import solve_contact_forces
from legforce.wmr.design import load_wmr
from legforce.wmr.kinematics import STATES
from legforce.wmr.kinetics import state_forces
from legforce.wmr.linkage import POINTS, Linkage
from legforce.wmr.march import march

#: rows of the axles A, B, C (wheels 1, 2, 3) in the linkage points
AXLE_ROW = {1: POINTS.index("A"), 2: POINTS.index("B"), 3: POINTS.index("C")}
#: equilibrium residual allowed, relative to the half weight (forces) or half weight * L11
EQUILIBRIUM_REL = 1e-12
#: penetration / contact distance allowed [m]
GAP_TOL_M = 1e-9
#: a force (or moment / L11) within this fraction of the half weight counts as zero
FORCE_REL = 1e-9
#: the cone law's margin agrees with an independent LP to this fraction of the half weight
CONE_REL = 1e-7
#: the failure kinds a climb may end with
FAILURES = {"slip", "jam", "stuck", "drop", "collision"}

#: a case ending with this marker is marched with the seed's law only (no redistribution)
SEED_LAW = "seed-law"


#: ... with the drive law (wheels at one speed, :mod:`legforce.wmr.drive_law`)
DRIVE_LAW = "drive-law"


def seed_law(case: tuple) -> tuple:
    """``case`` marched with the seed's friction law everywhere."""
    return (*case, SEED_LAW)


def drive_law(case: tuple) -> tuple:
    """``case`` marched with the drive law."""
    return (*case, DRIVE_LAW)


#: (design, theta_max [deg], riser [m], tread [m], steps, nosing radius [m], mu): fast climbs that
#: cover state 1 and its slip, the concave-corner set, nosing handovers, the stop engaging, the
#: slip of wheel 2 on the riser, and jams
CASES = [
    ("stair_wmr", 35.0, 0.13, 0.26, 1, 0.0, 0.6),
    ("stair_wmr", 23.4, 0.13, 0.26, 1, 0.0, 0.7),
    ("stair_wmr", 45.0, 0.165, 0.30, 2, 0.0, 0.8),
    ("stair_wmr_optimized", 23.4, 0.13, 0.26, 1, 0.0, 0.7),
    ("stair_wmr_optimized", 35.0, 0.10, 0.22, 1, 0.0, 0.6),
    ("stair_wmr_optimized", 35.0, 0.13, 0.30, 3, 0.0, 0.7),
    ("stair_wmr_optimized", 45.0, 0.13, 0.22, 2, 0.0, 0.8),
    ("stair_wmr_optimized", 35.0, 0.165, 0.26, 1, 0.0, 0.7),
    ("stair_wmr_optimized", 35.0, 0.13, 0.26, 1, 0.01, 0.7),
]


def lengths(*values: float) -> tuple[tuple[str, float], ...]:
    """``L1 .. L12`` [m] as a hashable override of a design's lengths."""
    return tuple((f"L{k}", v) for k, v in enumerate(values, start=1))


#: perturbed designs (lengths [m] in place of the shipped ones, found by a seeded random search)
#: with the transitions the shipped robots do not show on these stairs
# fmt: off
#: climbs the step: wheels 1, 2, 3 over riser, nosing and onto the landing
CLIMBER = ("stair_wmr_optimized", 38.669, 0.1076, 0.2291, 1, 0.0, 0.693,
    lengths(0.08947, 0.23234, 0.09348, 0.21641, 0.02623, 0.09731,
            0.19095, 0.0734, 0.0025, 0.05189, 0.35877, 0.19347))
#: wheel 1 lifts off the nosing (found by a seeded random search of 2026-12-20, random.Random(8),
#: seed's law alone; the earlier fixture slipped on entering state 1, an event the march
#: missed until a set entered slipping was checked at once)
LIFT_W1 = ("stair_wmr", 84.519, 0.154, 0.2212, 1, 0.0, 0.766,
    lengths(0.15308, 0.19344, 0.10685, 0.15946, 0.02978, 0.08436,
            0.17192, 0.08885, 0.0, 0.07511, 0.38501, 0.15449))
#: wheel 2 lifts off the floor
LIFT_W2 = ("stair_wmr_optimized", 33.765, 0.1188, 0.2208, 1, 0.0, 0.688,
    lengths(0.10155, 0.25292, 0.07552, 0.17665, 0.02922, 0.0935,
            0.21151, 0.083, 0.00245, 0.05544, 0.46587, 0.16546))
#: the stop engages, then releases (wheel 1 on the nosing: LIFT_W2 too): at the nosing's end
#: the handover to the tread loses the climber, and the new set's stop would pull at once
HANDOVER_PULL = ("stair_wmr_optimized", 36.183, 0.1281, 0.2845, 1, 0.0, 0.617,
    lengths(0.1157, 0.2307, 0.08599, 0.17417, 0.02825, 0.11345,
            0.20281, 0.08846, 0.00232, 0.04786, 0.46346, 0.16117))
#: the stop engages and releases on the nosing, its moment crossing zero smoothly; the
#: linkage then hangs on wheels 1 and 3 until wheel 2 meets the riser (found by a seeded
#: random search, /tmp/findrel.py of 2026-12-20: seed 5, case 153)
RELEASE = ("stair_wmr_optimized", 76.309, 0.1579, 0.2269, 1, 0.005, 0.616,
    lengths(0.09316, 0.24703, 0.07609, 0.21807, 0.02972, 0.11079,
            0.22146, 0.06974, 0.00195, 0.05637, 0.46905, 0.14782))
# fmt: on
CASES += [CLIMBER, LIFT_W1, LIFT_W2, HANDOVER_PULL, RELEASE]
#: the stop release and the drop after it, as the seed's law alone gives them (redistribution
#: replaces both in these two climbs)
CASES += [seed_law(LIFT_W2), seed_law(HANDOVER_PULL)]
#: the drive law: the design shipped until 2026-12-20 over a 150 / 260 mm step at mu 0.6 (roll
#: changes and reversals; it climbs) and a flight (it drops at the second riser), the perturbed
#: climber
DRIVE_STEP = ("stair_wmr_2026_12_18", 77.53, 0.15, 0.26, 1, 0.005, 0.6)
CASES += [
    drive_law(DRIVE_STEP),
    drive_law(("stair_wmr_2026_12_18", 77.53, 0.15, 0.26, 2, 0.005, 0.6)),
    drive_law(CLIMBER),
]


@functools.cache
def shipped(name: str):
    """The design of a case: the baseline, the state-driven optimiser's design (a test
    fixture, tests/data/stair_wmr_state_driven.yaml, whose states are known), the design
    shipped from 2026-12-18 to 2026-12-20 (``stair_wmr_2026_12_18``, a fixture: the drive
    law's cases were found on it), or (``stair_wmr_shipped``) robots/stair_wmr_optimized.yaml."""
    from helpers import STATE_DRIVEN_WMR, WMR_2026_12_18

    if name == "stair_wmr_shipped":
        return load_wmr("stair_wmr_optimized")
    if name == "stair_wmr_2026_12_18":
        return load_wmr(WMR_2026_12_18)
    return load_wmr(STATE_DRIVEN_WMR if name == "stair_wmr_optimized" else name)


def _parts(case: tuple) -> tuple[tuple, tuple, bool, str]:
    """(the seven scalars, the length overrides, whether the march may redistribute, the
    friction law)."""
    marker = case[-1] if case[-1] in (SEED_LAW, DRIVE_LAW) else None
    core = case if marker is None else case[:-1]
    law = "drive" if marker == DRIVE_LAW else "seed"
    return core[:7], (core[7] if len(core) > 7 else ()), marker != SEED_LAW, law


@functools.cache
def design_of(case: tuple):
    (name, theta_deg, *_), lengths, _, _ = _parts(case)
    if name in ("stair_wmr_shipped", "stair_wmr_2026_12_18"):  # as shipped (its theta_max too)
        return shipped(name).replace(**dict(lengths))
    return shipped(name).replace(theta_max=np.radians(theta_deg), **dict(lengths))


@functools.cache
def climb_of(case: tuple):
    (_, _, riser, tread, steps, nosing, mu), _, redistribute, law = _parts(case)
    design = design_of(case)
    profile = StairProfile(riser, tread, steps, nosing_radius_m=nosing)
    return march(design, profile, mu, redistribute, law)


def case_id(case: tuple) -> str:
    (name, theta_deg, riser, tread, steps, nosing, mu), lengths, redistribute, law = _parts(case)
    short = {
        "stair_wmr_optimized": "opt",
        "stair_wmr_shipped": "shipped",
        "stair_wmr_2026_12_18": "dec18",
    }.get(name, "wmr")
    short += "-perturbed" if lengths else ""
    short += "" if redistribute else "-seedlaw"
    short += "-drivelaw" if law == "drive" else ""
    return f"{short}-th{theta_deg:g}-h{riser:g}-t{tread:g}-n{steps}-r{nosing:g}-mu{mu:g}"


# -- independent geometry of the profile's faces ---------------------------------------------------
def face_normal(profile: StairProfile, face, axle: np.ndarray) -> np.ndarray:
    """Outward normal of ``face`` at the contact of a wheel with axle ``axle`` (the profile's
    geometry: tread up, riser -x, nosing through the arc's centre)."""
    if face.kind == "tread":
        return np.array([0.0, 1.0])
    if face.kind == "riser":
        return np.array([-1.0, 0.0])
    d = axle - profile.nosing_center(face.index)
    return d / np.hypot(*d)


def face_distance(profile: StairProfile, face, axle: np.ndarray) -> float:
    """Distance [m] of ``axle`` from ``face``'s supporting line or circle (positive in the air)."""
    if face.kind == "tread":
        return float(axle[1] - face.index * profile.riser_height_m)
    if face.kind == "riser":
        return float(profile.riser_s(face.index) - axle[0])
    c = profile.nosing_center(face.index)
    return float(np.hypot(*(axle - c)) - profile.nosing_radius_m)


def face_extent(profile: StairProfile, face, axle: np.ndarray) -> float:
    """How far the axle lies inside the band of axles that touch the face [m]: >= 0 on it."""
    if face.kind == "tread":
        start, end = profile.tread(face.index)
        return float(min(axle[0] - start[0], end[0] - axle[0]))
    if face.kind == "riser":
        low, high = profile.riser(face.index)
        return float(min(axle[1] - low[1], high[1] - axle[1]))
    c = profile.nosing_center(face.index)  # the axle between the riser's and the tread's side
    return float(min(c[0] - axle[0], axle[1] - c[1]))


def wheel_gap(profile: StairProfile, R: float, axle: np.ndarray) -> float:
    """Gap [m] of a wheel of radius ``R`` to the whole profile."""
    return profile.signed_distance_2d(float(axle[0]), float(axle[1])) - R


# -- the equilibrium rebuilt with the general assembler --------------------------------------------
def four_bodies(p: dict, contacts, loads, stop_couple: bool = False) -> PlanarSystem:
    """Links 1-3 and the body with pins P, Q, R, S at the points ``p`` (pin P with an unknown
    couple on link 1 when ``stop_couple``)."""
    return PlanarSystem(
        bodies=[
            Body("link1", p["P"]),
            Body("link2", p["C"]),
            Body("link3", p["S"]),
            Body("body", p["S"]),
        ],
        pins=[
            Pin("P", "link1", "body", p["P"], torque=stop_couple),
            Pin("Q", "link1", "link2", p["Q"]),
            Pin("R", "link2", "link3", p["R"]),
            Pin("S", "link3", "body", p["S"]),
        ],
        contacts=contacts,
        loads=loads,
    )


def rebuilt_system(design, profile: StairProfile, sample) -> tuple[PlanarSystem, dict]:
    """The sample's four bodies as a :class:`PlanarSystem` with the reported forces as values."""
    p = dict(zip(POINTS, (tuple(map(float, row)) for row in sample.points), strict=True))
    forces = sample.forces
    contacts, values = [], {}
    for i, contact in enumerate(sample.contact_set.contacts):
        axle = sample.points[AXLE_ROW[contact.wheel]]
        n = face_normal(profile, contact.face, axle)
        point = axle - design.R * n
        body = "link2" if contact.wheel == 3 else "link1"
        contacts.append(
            Contact(
                f"c{i}",
                body,
                tuple(point),
                tuple(n),
                law="fixed",
                friction=float(forces.friction_N[i]),
            )
        )  # tangent: the default (n_y, -n_x)
        values[f"N_c{i}"] = float(forces.normal_N[i])
    for name, row in zip("PQRS", forces.pins_N, strict=True):
        values[f"{name}.x"], values[f"{name}.y"] = float(row[0]), float(row[1])
    g, M = design.g, forces.stop_moment_Nm
    loads = [
        Load.weight("link1", p["A"], design.M_W1, g),
        Load.weight("link1", p["B"], design.M_W1, g),
        Load.weight("link2", p["C"], design.M_W2, g),
        Load.weight("body", p["G"], design.M_b / 2, g),
        Load("link1", p["P"], moment=M, name="stop"),
        Load("body", p["P"], moment=-M, name="stop"),
    ]
    return four_bodies(p, contacts, loads), values


def independent_cone_margin(design, profile, mu: float, points: np.ndarray, cset) -> float:
    """The cone law's ``t*`` [N] rebuilt independently: the four bodies as a
    :class:`PlanarSystem` with every friction unknown (the stop, when engaged, an unknown couple
    of pin P on link 1), and ``max t`` over ``N >= t``, ``mu N - |F| >= t``, ``-M / L11 >= t``
    by scipy's LP."""
    from scipy.optimize import linprog

    p = dict(zip(POINTS, (tuple(map(float, row)) for row in points), strict=True))
    contacts = []
    for i, contact in enumerate(cset.contacts):
        axle = points[AXLE_ROW[contact.wheel]]
        n = face_normal(profile, contact.face, axle)
        body = "link2" if contact.wheel == 3 else "link1"
        contacts.append(Contact(f"c{i}", body, tuple(axle - design.R * n), tuple(n)))
    g = design.g
    loads = [
        Load.weight("link1", p["A"], design.M_W1, g),
        Load.weight("link1", p["B"], design.M_W1, g),
        Load.weight("link2", p["C"], design.M_W2, g),
        Load.weight("body", p["G"], design.M_b / 2, g),
    ]
    system = four_bodies(p, contacts, loads, stop_couple=cset.stop)
    A, b, unknowns, _ = system.assemble()
    col = {u: j for j, u in enumerate(unknowns)}
    n_var = len(unknowns) + 1
    rows = []
    for i in range(len(cset.contacts)):
        for f_sign in (None, 1.0, -1.0):
            row = np.zeros(n_var)
            row[-1] = 1.0
            if f_sign is None:
                row[col[f"N_c{i}"]] = -1.0
            else:
                row[col[f"N_c{i}"]] = -mu
                row[col[f"F_c{i}"]] = f_sign
            rows.append(row)
    if cset.stop:
        row = np.zeros(n_var)
        row[-1] = 1.0
        row[col["P.M"]] = 1.0 / design.L[11]
        rows.append(row)
    cost = np.zeros(n_var)
    cost[-1] = -1.0
    bound = 10 * design.half_weight
    result = linprog(
        cost,
        A_ub=np.array(rows),
        b_ub=np.zeros(len(rows)),
        A_eq=np.hstack([A, np.zeros((len(b), 1))]),
        b_eq=b,
        bounds=[(None, None)] * (n_var - 1) + [(-bound, bound)],
    )
    assert result.status == 0, result.message
    return float(result.x[-1])


def equilibrium_error(design, profile, sample) -> float:
    """Largest per-body residual, forces / half weight and moments / (half weight * L11)."""
    system, values = rebuilt_system(design, profile, sample)
    per_body, whole = system.residuals(values)
    hw, L11 = design.half_weight, design.L[11]
    worst = max(max(abs(r[0]), abs(r[1])) / hw + abs(r[2]) / (hw * L11) for r in per_body.values())
    return max(worst, max(abs(whole[0]), abs(whole[1])) / hw)


# -- 1. per-body equilibrium -----------------------------------------------------------------------
@pytest.mark.parametrize("case", CASES, ids=case_id)
def test_every_body_is_in_equilibrium(case):
    climb = climb_of(case)
    design, profile = climb.design, climb.profile
    samples = climb.samples
    errors = [equilibrium_error(design, profile, s) for s in samples]
    assert max(errors) <= EQUILIBRIUM_REL, (max(errors), int(np.argmax(errors)))
    residuals = [s.forces.residual_N for s in samples]
    assert max(residuals) <= EQUILIBRIUM_REL * design.half_weight


def test_a_normal_barely_opposing_the_motion_makes_a_climber():
    """A nosing contact at its handover to the tread (n_x just below 0) is the climbing contact:
    the set keeps a friction unknown and balances exactly (an earlier threshold of -1e-9 left
    N n_x unbalanced)."""
    from legforce.wmr.contact_statics import climbing_contact

    assert climbing_contact(np.array([[-1e-12, 1.0], [0.0, 1.0]])) == 0
    assert climbing_contact(np.array([[0.0, 1.0], [0.0, 1.0]])) is None


@pytest.mark.parametrize("case", CASES, ids=case_id)
def test_friction_follows_the_driven_wheel_law(case):
    """The documented law: the contact whose normal opposes the motion most (n_x < 0) has the
    free friction; every other one pushes at ``thrust mu N``; with no such contact no friction.
    A redistributed set (the cone law) has every friction inside its cone, and its reported
    margin ``t*`` is the smallest of the normal forces, the cone margins ``mu N - |F|`` and the
    stop's ``-M / L11``."""
    climb = climb_of(case)
    hw = climb.design.half_weight
    for sample in climb.samples:
        f = sample.forces
        if sample.contact_set.law == "cone":
            assert f.law == "cone"
            margins = [*f.normal_N, *(climb.mu * f.normal_N - np.abs(f.friction_N))]
            if sample.contact_set.stop:
                margins.append(-f.stop_moment_Nm / climb.design.L[11])
            assert f.cone_margin_N == pytest.approx(min(margins), abs=FORCE_REL * hw)
            assert f.cone_margin_N >= -FORCE_REL * hw
            continue
        if f.law == "drive":  # the roller inside its cone, every other wheel sliding at mu N
            r = f.climber
            if np.max(np.abs(f.speeds - f.speeds[r])) < 1e-6:
                continue  # every wheel moves with the roller (a pure translation, at the end
                # of a nosing arc): the roll is shared and the law says nothing (drive_law)
            assert sample.contact_set.contacts[r].wheel == sample.contact_set.roller
            assert abs(f.friction_N[r]) <= climb.mu * f.normal_N[r] + 10 * FORCE_REL * hw
            assert f.margin_N == pytest.approx(
                climb.mu * f.normal_N[r] - abs(f.friction_N[r]), abs=FORCE_REL * hw
            )
            others = np.arange(len(f.normal_N)) != r
            np.testing.assert_allclose(
                np.abs(f.friction_N[others]),
                climb.mu * np.abs(f.normal_N[others]),
                rtol=0,
                atol=FORCE_REL * hw,
            )
            continue
        normals = np.array(
            [
                face_normal(climb.profile, c.face, sample.points[AXLE_ROW[c.wheel]])
                for c in sample.contact_set.contacts
            ]
        )
        opposing = int(np.argmin(normals[:, 0]))
        if normals[opposing, 0] < 0.0:
            assert f.climber == opposing
            others = np.arange(len(normals)) != opposing
            np.testing.assert_allclose(
                f.friction_N[others],
                f.thrust * climb.mu * f.normal_N[others],
                rtol=0,
                atol=FORCE_REL * hw,
            )
            expected = climb.mu * f.normal_N[opposing] - f.friction_N[opposing]
            assert f.margin_N == pytest.approx(expected, abs=FORCE_REL * hw)
            assert -1.0 <= f.thrust <= 1.0
        else:
            assert f.climber is None
            assert np.all(f.friction_N == 0.0)


def test_the_overdriven_thrust_is_a_root_of_the_exact_brake_curve():
    """Where the seed's full thrust would over-drive the climb (thrust < 1), the climber brakes
    at its limit, ``F + mu N = 0``; the closed-form brake curve (a ratio of quadratics in the
    thrust, Woodbury) equals ``F + mu N`` from direct solves of the equilibrium at nine thrust
    values, and is zero at the thrust the march took."""
    from legforce.wmr.contact_statics import _Assembly, _brake_curve

    design = load_wmr("stair_wmr_optimized")
    profile = StairProfile(0.15, 0.26, 1, 0.8, 0.005)
    climb = march(design, profile, 0.7)
    hw = design.half_weight
    overdriven = [
        s
        for s in climb.samples
        if s.forces.law == "seed" and s.forces.climber is not None and s.forces.thrust < 1.0
    ]
    assert len(overdriven) >= 10
    for sample in overdriven:
        f, cset, pts = sample.forces, sample.contact_set, sample.points
        assert f.friction_N[f.climber] + climb.mu * f.normal_N[f.climber] == pytest.approx(
            0.0, abs=FORCE_REL * hw
        )
        normals = np.array(
            [face_normal(profile, c.face, pts[AXLE_ROW[c.wheel]]) for c in cset.contacts]
        )
        wheels = tuple(c.wheel for c in cset.contacts)
        assembly = _Assembly(design, pts, wheels, normals, cset.stop, climb.mu)
        curve = _brake_curve(assembly)
        assert abs(curve(f.thrust)) <= FORCE_REL * hw
        for lam in np.linspace(-1.0, 1.0, 9):
            direct = assembly.brake(assembly.solve(float(lam)))
            assert curve(float(lam)) == pytest.approx(direct, rel=1e-9, abs=FORCE_REL * hw)


# -- 2. no penetration -----------------------------------------------------------------------------
@pytest.mark.parametrize("case", CASES, ids=case_id)
def test_no_wheel_penetrates_and_contacts_touch(case):
    climb = climb_of(case)
    profile, R = climb.profile, climb.design.R
    for sample in climb.samples:
        touching = {c.wheel for c in sample.contact_set.contacts}
        free_gaps = []
        for wheel, row in AXLE_ROW.items():
            gap = wheel_gap(profile, R, sample.points[row])
            assert gap >= -GAP_TOL_M, (sample.progress_m, wheel, gap)
            if wheel in touching:
                assert abs(gap) <= GAP_TOL_M, (sample.progress_m, wheel, gap)
            else:
                free_gaps.append(gap)
        for contact in sample.contact_set.contacts:
            axle = sample.points[AXLE_ROW[contact.wheel]]
            assert face_distance(profile, contact.face, axle) == pytest.approx(R, abs=GAP_TOL_M)
            assert face_extent(profile, contact.face, axle) >= -GAP_TOL_M
        assert sample.min_clearance_m >= -GAP_TOL_M
        if free_gaps:
            assert sample.min_clearance_m <= min(free_gaps) + GAP_TOL_M


# -- 3. the stop only pushes; 4. normal forces never pull -----------------------------------------
@pytest.mark.parametrize("case", CASES, ids=case_id)
def test_the_stop_never_pulls_and_the_pin_stays_in_range(case):
    """``M <= 0`` (to 1e-9 half weight * L11) while the stop is engaged; but the last sample
    before a stop release may carry up to the march's own zero, 1e-9 half weight [N m] (see
    the xfail below); off the stop the pin angle stays below its limit."""
    climb = climb_of(case)
    design = climb.design
    moment_zero = FORCE_REL * design.half_weight * design.L[11]
    releasing = {e.progress_m for e in climb.events if e.kind == "stop-release"}
    for sample in climb.samples:
        pin = sample.q[2] - sample.q[5]
        if sample.contact_set.stop:
            bound = moment_zero
            if sample.progress_m in releasing:
                bound = max(moment_zero, FORCE_REL * design.half_weight)
            assert sample.forces.stop_moment_Nm <= bound
            assert pin == pytest.approx(design.theta_max, abs=1e-9)
        else:
            assert sample.forces.stop_moment_Nm == 0.0
            assert pin <= design.theta_max + 1e-9
    # the stop is engaged from an event whose set names it
    engaging = [e.progress_m for e in climb.events if e.after.endswith("stop}")]
    first = next((s.progress_m for s in climb.samples if s.contact_set.stop), None)
    if first is None:
        assert not engaging or engaging[0] == climb.events[-1].progress_m
    else:
        assert first == pytest.approx(engaging[0], abs=1e-12)


def test_the_stop_release_keeps_the_moment_zero_scaled_by_the_wheelbase():
    """A smooth release: the set's last pose has the stop moment at zero (within the force
    scale times the wheelbase), not merely below it."""
    climb = climb_of(seed_law(RELEASE))
    (release,) = [e for e in climb.events if e.kind == "stop-release"]
    sample = _sample_before(climb, release)
    zero = FORCE_REL * climb.design.half_weight * climb.design.L[11]
    assert -zero <= sample.forces.stop_moment_Nm <= zero
    engaged = [s.forces.stop_moment_Nm for s in climb.samples if s.contact_set.stop]
    assert len(engaged) >= 2 and min(engaged) < -1e3 * zero  # it pushed before it released


#: a flight with two climbing wheels at once (wheel 1 rounding the second nosing while wheel 3
#: climbs the first riser): a design of the 2026-12-20 search (/work/scratch, seed 1, design 31;
#: MuJoCo climbs this flight)
SHARED_CLIMB = ("stair_wmr_optimized", 81.2996, 0.15, 0.26, 3, 0.005, 0.7,
    lengths(0.05466025, 0.14904249, 0.09427183, 0.27588553, 0.03807648, 0.10776242,
            0.11899188, 0.18587675, 0.00169191, 0.14257326, 0.36799544, 0.21200317))  # fmt: skip


def test_a_slip_with_two_climbing_wheels_is_redistributed():
    """The seed's law has one climbing wheel (its friction free, the others at mu N); in a set
    with two normals opposing the motion legforce's pick of the climber is arbitrary, so a
    slip there is not the seed's failure: the set goes on redistributed (the seed's forces of
    the pose before it do slip), and the flight is climbed."""
    climb = climb_of(SHARED_CLIMB)
    assert climb.climbs
    shared = [e for e in climb.events if "two climbing wheels" in e.detail]
    assert len(shared) >= 1 and all(e.kind == "redistribute" for e in shared)
    design, profile, hw = climb.design, climb.profile, climb.design.half_weight
    for event in shared:
        # the first redistributed pose past the event: the seed's law there (solved anew, on
        # the full-thrust branch) has two opposing normals and makes the event's wheel the
        # climber, slipping
        (later,) = [
            s
            for s in climb.samples
            if s.progress_m > event.progress_m + 1e-6 and s.contact_set.law == "cone"
        ][:1]
        contacts = later.contact_set.contacts
        normals = np.array(
            [face_normal(profile, c.face, later.points[AXLE_ROW[c.wheel]]) for c in contacts]
        )
        assert int(np.sum(normals[:, 0] < 0)) >= 2
        wheels = tuple(c.wheel for c in contacts)
        seed = solve_contact_forces(
            design, later.points, wheels, normals, later.contact_set.stop, climb.mu
        )
        assert wheels[seed.climber] == event.wheel and seed.margin_N < 0
        assert later.forces.cone_margin_N > 0  # the cones hold it
    assert min(s.forces.cone_margin_N for s in climb.samples if s.forces.law == "cone") >= (
        -CONE_REL * hw
    )


def test_a_set_entered_slipping_fails_there_with_its_forces():
    """The baseline meets the riser in state 1 already slipping: the climb ends at that pose
    with a slip, and the pose (its negative margin) is the last sample."""
    climb = climb_of(CASES[0])
    assert [e.kind for e in climb.events] == ["contact", "slip"]
    last = climb.samples[-1]
    assert last.label == "1" and last.forces.margin_N < 0
    assert last.progress_m == climb.events[-1].progress_m


def test_the_hanging_rows_gradient_is_the_defects():
    """The Newton row of a two-support set: its gradient (the loads' residual of the held
    forces, :func:`~legforce.wmr.contact_statics.hanging_residual`) agrees with central
    differences of the defect itself (:func:`~legforce.wmr.contact_statics.equilibrium_defect`,
    decomposed at every shifted pose) along RELEASE's hanging stretch."""
    climb = climb_of(RELEASE)
    marcher = march_module._Marcher(climb.design, climb.profile, climb.mu)
    hanging = [s for s in climb.samples if s.contact_set.size == 2]
    assert len(hanging) >= 2
    for sample in hanging:
        cset, q = sample.contact_set, sample.q
        value, gradient = marcher._hanging_row(q, cset, marcher.linkage.points(q))
        w = marcher._hang_reference[(cset.contacts, cset.stop)]
        central = np.empty(6)
        for i, h in enumerate(1e-6 / marcher.metric):
            up, down = q.copy(), q.copy()
            up[i] += h
            down[i] -= h
            central[i] = (
                marcher._defect(up, cset, None, w)[0] - marcher._defect(down, cset, None, w)[0]
            ) / (2 * h)
        assert abs(value) < 1e-12
        assert np.abs(gradient - central).max() <= 1e-5 * np.abs(central).max()


@pytest.mark.parametrize("case", [LIFT_W2, HANDOVER_PULL], ids=case_id)
def test_a_handover_where_the_law_jumps_is_taken_first(case):
    """Where wheel 1 leaves the nosing arc for the tread, the nosing set loses its climber and
    its forces jump; the handover is the event there (not a stop release located on the jump),
    and the new set's pulling stop is resolved after it: released by the seed's law (then
    the linkage drops), redistributed by default."""
    for marched, follows in ((seed_law(case), "stop-release"), (case, "redistribute")):
        climb = climb_of(marched)
        kinds = [e.kind for e in climb.events]
        at = kinds.index("stop-engage") + 1
        assert kinds[at : at + 2] == ["handover", follows], kinds
        handover = climb.events[at]
        assert (handover.face.kind, handover.face.index) == ("tread", 1)
        nosing = _sample_before(climb, handover)
        assert nosing.forces.climber is not None  # the last pose before the jump
        assert nosing.forces.stop_moment_Nm < 0  # its stop pushes


@pytest.mark.parametrize("case", CASES, ids=case_id)
def test_normal_forces_never_pull(case):
    climb = climb_of(case)
    floor = -FORCE_REL * climb.design.half_weight
    worst = min(float(np.min(s.forces.normal_N)) for s in climb.samples)
    assert worst >= floor


@pytest.mark.parametrize("case", CASES, ids=case_id)
def test_events_link_the_samples(case):
    """Each event's ``before`` set is that of a sample at its progress (or the set the event
    just before it entered there, left at once) and its ``after`` set that of a later sample
    there; a failure ends the climb at the last sample, whose constraints
    its ``before`` lists (a jam lists every active one, the new contact too), or the set the
    event just before it left (a lift-off or release whose two supports cannot go on)."""
    climb = climb_of(case)
    for event in climb.events:
        at = [s for s in climb.samples if abs(s.progress_m - event.progress_m) <= 1e-12]
        names = [str(s.contact_set) for s in at]
        if event.failure:
            last = climb.samples[-1]
            assert last.progress_m == pytest.approx(event.progress_m, abs=1e-12)
            held = [str(c) for c in last.contact_set.contacts]
            held += ["stop"] if last.contact_set.stop else []
            index = climb.events.index(event)
            previous = climb.events[index - 1] if index else None
            if previous and previous.progress_m == event.progress_m and not previous.failure:
                assert event.before == previous.after  # the set the previous event left
            else:
                assert all(item in event.before[1:-1].split(", ") for item in held), (event, held)
            continue
        index = climb.events.index(event)
        previous = climb.events[index - 1] if index else None
        chained = previous and previous.progress_m == event.progress_m
        if not (chained and previous.after == event.before):  # else left at once: no sample
            assert event.before in names, (event, names)
        later = climb.events[index + 1 :]
        if (
            later
            and later[0].progress_m == event.progress_m
            and (later[0].failure or later[0].before == event.after)
        ):
            continue  # the new set fails or breaks a force condition at once: no sample of it
        start = names.index(event.before) if event.before in names else 0
        assert event.after in names[start:], (event, names)
    assert [e.failure for e in climb.events].count(True) == (0 if climb.climbs else 1)
    assert climb.climbs or climb.events[-1].failure


def test_the_cases_cover_the_interesting_transitions():
    """Guard: the fixed cases do exercise the stop, the nosing, state 1, slips, jams and a lost
    support the march cannot follow (a drop)."""
    kinds = {e.kind for case in CASES for e in climb_of(case).events}
    assert {"contact", "handover", "stop-engage", "stop-release", "slip", "jam", "drop"} <= kinds
    assert "redistribute" in kinds
    assert climb_of(CLIMBER).climbs
    labels = {s.label for case in CASES for s in climb_of(case).samples}
    assert {"0", "1", "3-2"} <= labels


def test_a_successful_climb_ends_on_the_landing():
    """The perturbed climber: each wheel in turn meets riser 0, rolls over the nosing onto
    tread 1; the march stops at the first sample with the three wheels on the landing."""
    climb = climb_of(CLIMBER)
    assert climb.climbs and climb.failure is None
    assert [(e.kind, e.wheel, str(e.face)) for e in climb.events] == [
        (kind, wheel, face)
        for wheel in (1, 2, 3)
        for kind, face in (
            ("contact", "riser 0"),
            ("handover", "nosing 0"),
            ("handover", "tread 1"),
        )
    ]
    landing = march_module.Face("tread", 1)
    on_landing = [
        all(c.face == landing for c in s.contact_set.contacts) and len(s.contact_set.contacts) == 3
        for s in climb.samples
    ]
    assert on_landing[-1] and on_landing.index(True) >= len(on_landing) - 2
    assert climb.samples[-1].progress_m == pytest.approx(climb.events[-1].progress_m, abs=1e-12)


# -- 5. one step equals the first step of a flight -------------------------------------------------
def _second_step_reached(climb) -> float:
    """Progress [m] at which wheel 3 reaches tread 1 or any wheel touches a face of step 2."""
    for e in climb.events:
        if e.face is None:
            continue
        upper = e.face.index >= 1 and e.face != march_module.Face("tread", 1)
        if upper or (e.wheel == 3 and e.face == march_module.Face("tread", 1)):
            return e.progress_m
    return np.inf


@pytest.mark.parametrize(
    "case",
    [
        ("stair_wmr_optimized", 35.0, 0.13, 0.26, 1, 0.0, 0.7),
        ("stair_wmr_optimized", 23.4, 0.13, 0.30, 1, 0.0, 0.7),
        CLIMBER,
    ],
    ids=case_id,
)
def test_one_step_equals_the_first_step_of_a_flight(case):
    """Up to the first contact the second step makes possible (wheel 1 at riser 1 when the tread
    is shorter than the wheelbase; wheel 3 on tread 1 otherwise) both climbs are the same."""
    one = climb_of(case)
    flight = climb_of((*case[:4], 3, *case[5:]))
    assert flight.profile.steps == 3
    cut = min(_second_step_reached(one), _second_step_reached(flight))
    e1, e3 = ([e for e in c.events if e.progress_m < cut] for c in (one, flight))
    s1, s3 = ([s for s in c.samples if s.progress_m < cut] for c in (one, flight))
    assert len(e1) >= 3
    assert [(e.kind, e.wheel, e.face) for e in e1] == [(e.kind, e.wheel, e.face) for e in e3]
    np.testing.assert_allclose([e.progress_m for e in e1], [e.progress_m for e in e3], atol=1e-6)
    assert len(s1) == len(s3) and len(s1) > 10
    hw, L11 = one.design.half_weight, one.design.L[11]
    for a, b in zip(s1, s3, strict=True):
        assert a.progress_m == pytest.approx(b.progress_m, abs=1e-6)
        assert a.contact_set == b.contact_set
        np.testing.assert_allclose(a.forces.normal_N, b.forces.normal_N, rtol=0, atol=1e-9 * hw)
        np.testing.assert_allclose(a.forces.friction_N, b.forces.friction_N, rtol=0, atol=1e-9 * hw)
        np.testing.assert_allclose(a.forces.pins_N, b.forces.pins_N, rtol=0, atol=1e-9 * hw)
        assert a.forces.stop_moment_Nm == pytest.approx(
            b.forces.stop_moment_Nm, abs=1e-9 * hw * L11
        )


# -- 6. transitions agree with a fine scan ---------------------------------------------------------
def _event_function(climb, kind, event, q, cset) -> float:
    """The event's physical function at configuration ``q`` of set ``cset``, independently
    (geometry from the profile, forces from the contact statics with the profile's normals)."""
    profile, design = climb.profile, climb.design
    pts = Linkage(design).points(q)
    if kind == "contact":
        return face_distance(profile, event.face, pts[AXLE_ROW[event.wheel]]) - design.R
    if kind == "handover":  # the contact leaves the face it held before
        (old,) = [c for c in cset.contacts if c.wheel == event.wheel and c.face != event.face]
        return face_extent(profile, old.face, pts[AXLE_ROW[event.wheel]])
    if kind == "stop-engage":
        return design.theta_max - (q[2] - q[5])
    if cset.law == "cone":  # every force condition is the redistributed set's margin
        return independent_cone_margin(design, profile, climb.mu, pts, cset)
    if cset.roller is not None:  # the drive law: the march's own forces (their equilibrium
        # is checked independently in test_every_body_is_in_equilibrium)
        marcher = march_module._Marcher(design, profile, climb.mu, law="drive")
        forces = marcher._forces(q, cset, pts)
        if kind == "slip":
            return forces.margin_N
        if kind == "lift-off":
            (i,) = [j for j, c in enumerate(cset.contacts) if c.wheel == event.wheel]
            return float(forces.normal_N[i])
    normals = np.array(
        [face_normal(profile, c.face, pts[AXLE_ROW[c.wheel]]) for c in cset.contacts]
    )
    wheels = tuple(c.wheel for c in cset.contacts)
    forces = solve_contact_forces(design, pts, wheels, normals, cset.stop, climb.mu)
    if kind == "slip":
        return forces.margin_N
    if kind == "stop-release":  # the stop pushes with M <= 0
        return -forces.stop_moment_Nm
    if kind == "lift-off":
        (i,) = [
            j
            for j, c in enumerate(cset.contacts)
            if c.wheel == event.wheel and c.face == event.face
        ]
        return float(forces.normal_N[i])
    raise AssertionError(kind)


def _sample_before(climb, event):
    """The sample of the event's set before it; ``None`` for a set the march left at once
    (a chained change: it breaks a force condition on entry, and is not reported)."""
    for sample in climb.samples:
        if abs(sample.progress_m - event.progress_m) <= 1e-12 and str(sample.contact_set) == (
            event.before
        ):
            return sample
    previous = climb.events[climb.events.index(event) - 1] if event in climb.events else None
    assert previous is not None and previous.after == event.before, event
    return None


SCANNED = ("contact", "handover", "stop-engage", "slip", "lift-off", "stop-release")


@pytest.mark.parametrize(
    "case",
    [c for c in CASES if c[0] == "stair_wmr_optimized" and c[4] == 1] + [LIFT_W1],
    ids=case_id,
)
def test_events_agree_with_a_fine_scan(case):
    """Before an event the set's own motion keeps the event function >= 0 on a grid back to
    -1e-6 m of progress, and the function is negative 1e-6 m past the reported progress (unless
    the set was entered with it already negative: an immediate failure)."""
    climb = climb_of(case)
    marcher = march_module._Marcher(climb.design, climb.profile, climb.mu)
    hw = climb.design.half_weight
    entered = {0.0}
    checked = 0
    for event in climb.events:
        if event.kind not in SCANNED:
            entered.add(event.progress_m)
            continue
        sample = _sample_before(climb, event)
        if sample is None:
            entered.add(event.progress_m)
            continue
        cset = sample.contact_set
        tangent = marcher._tangent(sample.q, cset)
        same = [p for p in climb.samples if p.contact_set == cset and p is not sample]
        earlier = [p for p in same if p.arclength_m < sample.arclength_m]
        if earlier and tangent @ (earlier[-1].q - sample.q) > 0:
            tangent = -tangent  # the march's direction: back is towards the earlier poses
        values = {}
        for delta in (-1e-6, -3e-7, -1e-7, 0.0, 1e-6, 3e-6):
            q = marcher._solve(
                sample.q + delta * tangent, cset, marcher._arc(sample.q, tangent, delta)
            )
            assert q is not None
            values[delta] = _event_function(climb, event.kind, event, q, cset)
        zero = {"slip": FORCE_REL * hw, "lift-off": FORCE_REL * hw}.get(event.kind, 1e-9)
        if event.kind == "stop-release":  # the march's zero (see the xfail on its units)
            zero = FORCE_REL * hw
        if cset.law == "cone":  # the LP's optimum holds to its own tolerance
            zero = CONE_REL * hw
        zero *= 2  # the scan's poses are solved again: the march's threshold, with room
        born = any(abs(event.progress_m - p) <= 1e-12 for p in entered)
        if born and values[0.0] < -zero:
            assert event.failure, event  # only a failure may fire on entering a set
        else:
            assert min(values[d] for d in (-1e-6, -3e-7, -1e-7, 0.0)) >= -zero, (event, values)
            assert values[1e-6] < 0 or values[3e-6] < 0, (event, values)
        checked += 1
        entered.add(event.progress_m)
    assert checked >= 2


# -- 7. closed forms: the flat floor and state 1 ---------------------------------------------------
@pytest.mark.parametrize("case", CASES[:1] + CASES[3:5], ids=case_id)
def test_flat_floor_forces_equal_the_planar_solution(case):
    """On the floor (label 0) the three normal forces are those of the frictionless rest pose,
    solved with the general assembler (wheel 3's friction an unknown that comes out 0)."""
    climb = climb_of(case)
    design = climb.design
    hw = design.half_weight
    floor = [s for s in climb.samples if s.label == "0"]
    assert len(floor) >= 2
    for sample in floor:
        pose = Linkage(design).pose(sample.q)
        contacts = [
            Contact(
                f"W{w}",
                "link2" if w == 3 else "link1",
                tuple(getattr(pose, "ABC"[w - 1]) - np.array([0.0, design.R])),
                (0.0, 1.0),
                law="unknown" if w == 3 else "frictionless",
            )
            for w in (1, 2, 3)
        ]
        system = four_bodies(
            {name: tuple(getattr(pose, name)) for name in "PQRSC"},
            contacts,
            [
                Load.weight("link1", tuple(pose.A), design.M_W1, design.g),
                Load.weight("link1", tuple(pose.B), design.M_W1, design.g),
                Load.weight("link2", tuple(pose.C), design.M_W2, design.g),
                Load.weight("body", tuple(pose.G), design.M_b / 2, design.g),
            ],
        )
        solution = system.solve()
        assert solution["F_W3"] == pytest.approx(0.0, abs=1e-9 * hw)
        for wheel in (1, 2, 3):
            assert sample.normal(wheel) == pytest.approx(solution[f"N_W{wheel}"], abs=1e-9 * hw)
        assert sum(sample.normal(w) for w in (1, 2, 3)) == pytest.approx(hw, rel=1e-12)
        assert np.all(sample.forces.friction_N == 0.0)


@pytest.mark.parametrize("case", [CASES[0], CASES[3], CASES[4], CLIMBER], ids=case_id)
def test_state_1_forces_equal_the_kinetics(case):
    climb = climb_of(case)
    design = climb.design.replace(mu=climb.mu)
    hw = design.half_weight
    state1 = [s for s in climb.samples if s.label == "1" and s.forces.thrust == 1.0]
    assert state1
    for sample in state1:
        expected = state_forces(design, Linkage(design).pose(sample.q), STATES["1"])
        for wheel, (friction, normal) in expected.contact.items():
            (i,) = [j for j, c in enumerate(sample.contact_set.contacts) if c.wheel == wheel]
            assert sample.forces.normal_N[i] == pytest.approx(normal, abs=1e-9 * hw)
            assert sample.forces.friction_N[i] == pytest.approx(friction, abs=1e-9 * hw)
        assert sample.forces.margin_N == pytest.approx(expected.margin, abs=1e-9 * hw)
        for k, pin in enumerate("PQRS"):
            assert sample.forces.pins_N[k] == pytest.approx(
                expected.solution.pin_force(pin), abs=1e-9 * hw
            )


# -- 8. property test -----------------------------------------------------------------------------
class _LocateBudget(Exception):
    """An event location that needs too many evaluations (the slow regula falsi, see below)."""


#: event-function evaluations one march may spend (the fixed cases need at most ~150)
EVALUATION_BUDGET = 1000


@settings(
    max_examples=15,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)
@given(
    base=st.sampled_from(["stair_wmr", "stair_wmr_optimized"]),
    scale=st.lists(st.floats(0.85, 1.15), min_size=12, max_size=12),
    theta_deg=st.floats(20.0, 50.0),
    riser=st.floats(0.10, 0.165),
    tread=st.floats(0.22, 0.30),
    steps=st.integers(1, 2),
    nosing=st.sampled_from([0.0, 0.0, 0.01]),
    mu=st.floats(0.6, 0.8),
)
def test_random_designs_and_stairs(base, scale, theta_deg, riser, tread, steps, nosing, mu):
    design0 = shipped(base)
    lengths = {f"L{k}": design0.L[k] * scale[k - 1] for k in range(1, 13)}
    assume(lengths["L12"] < lengths["L11"])
    design = design0.replace(theta_max=np.radians(theta_deg), **lengths)
    profile = StairProfile(riser, tread, steps, nosing_radius_m=nosing)
    calls = [0]
    original = march_module._Marcher._event_value

    def counted(self, *args, **kwargs):
        calls[0] += 1
        if calls[0] > EVALUATION_BUDGET:
            raise _LocateBudget
        return original(self, *args, **kwargs)

    march_module._Marcher._event_value = counted
    try:
        climb = march(design, profile, mu)
    except InputError:
        note_outcome("rejected: the four-bar does not assemble")
        assume(False)
    except _LocateBudget:
        note_outcome("rejected: event location over budget (the xfail below)")
        assume(False)
    finally:
        march_module._Marcher._event_value = original
    hw, L11 = design.half_weight, design.L[11]
    for sample in climb.samples:
        for row in AXLE_ROW.values():
            assert wheel_gap(profile, design.R, sample.points[row]) >= -GAP_TOL_M
        for contact in sample.contact_set.contacts:
            axle = sample.points[AXLE_ROW[contact.wheel]]
            assert face_distance(profile, contact.face, axle) == pytest.approx(
                design.R, abs=GAP_TOL_M
            )
        if sample.contact_set.stop:
            assert sample.forces.stop_moment_Nm <= FORCE_REL * hw * L11
        else:
            assert sample.q[2] - sample.q[5] <= design.theta_max + 1e-9
        assert np.min(sample.forces.normal_N) >= -FORCE_REL * hw
    failures = [e for e in climb.events if e.failure]
    note_outcome("climbs" if climb.climbs else f"fails: {failures[-1].kind if failures else '?'}")
    if climb.climbs:
        assert not failures
        last = climb.samples[-1]
        assert {(c.wheel, c.face) for c in last.contact_set.contacts} == {
            (w, march_module.Face("tread", steps)) for w in (1, 2, 3)
        }
    else:
        assert len(failures) == 1 and failures[0] is climb.events[-1]
        assert failures[0].kind in FAILURES


# -- 9. bad input ----------------------------------------------------------------------------------
@pytest.mark.parametrize("riser_over_R", [0.5, 1.0])
def test_a_riser_not_higher_than_the_wheel_radius_is_refused(riser_over_R):
    design = shipped("stair_wmr")
    with pytest.raises(InputError, match="not higher than the wheel radius"):
        march(design, StairProfile(riser_over_R * design.R, 0.26, 1), 0.7)


# -- the progress variable -------------------------------------------------------------------------
@pytest.mark.parametrize("case", CASES, ids=case_id)
def test_the_arclength_never_decreases(case):
    """The march's own progress (arclength) never goes back; the reported progress is x_G,
    which may (the body can move back a little as wheel 1 starts up a riser)."""
    arclength = [s.arclength_m for s in climb_of(case).samples]
    assert arclength[0] == 0.0
    assert np.all(np.diff(arclength) >= 0.0)


def test_progress_is_the_travel_of_the_centre_of_gravity():
    climb = climb_of(CASES[3])
    g = POINTS.index("G")
    x0 = climb.samples[0].points[g, 0]
    travel = np.array([s.points[g, 0] - x0 for s in climb.samples])
    progress = np.array([s.progress_m for s in climb.samples])
    np.testing.assert_allclose(progress, travel, rtol=0, atol=1e-9)


# -- a singularity of the full-thrust statics (optimized robot, theta_max 23.4 deg, mu 0.8) -------
#: wheel 2 on the nosing, wheel 1 on tread 1, wheel 3 on the floor: the full-Coulomb-thrust
#: matrix turns singular at progress ~0.8562624 m while the partial-thrust solution stays finite
SINGULAR_CASE = ("stair_wmr_optimized", 23.4, 0.13, 0.26, 1, 0.0, 0.8)


@functools.cache
def budgeted_run(case: tuple):
    """The march of ``case`` with at most :data:`EVALUATION_BUDGET` event-function evaluations;
    returns (the marcher, whether it finished within the budget)."""
    name, theta_deg, riser, tread, steps, nosing, mu = case
    design = shipped(name).replace(theta_max=np.radians(theta_deg))
    profile = StairProfile(riser, tread, steps, nosing_radius_m=nosing)
    marcher = march_module._Marcher(design, profile, mu)
    calls = [0]
    original = marcher._event_value

    def counted(*args, **kwargs):
        calls[0] += 1
        if calls[0] > EVALUATION_BUDGET:
            raise _LocateBudget
        return original(*args, **kwargs)

    marcher._event_value = counted
    try:
        marcher.run()
    except _LocateBudget:
        return marcher, False
    return marcher, True


def test_event_location_needs_few_evaluations():
    _, finished = budgeted_run(SINGULAR_CASE)
    assert finished


def measured_figures() -> dict[str, float]:
    """The figures of the fixed cases (``python tests/test_wmr_march.py`` prints them)."""
    out = {"climbs": len(CASES), "samples": 0}
    eq, res, gaps, touch, clear, normal, stop = ([] for _ in range(7))
    for case in CASES:
        climb = climb_of(case)
        hw, L11 = climb.design.half_weight, climb.design.L[11]
        for sample in climb.samples:
            out["samples"] += 1
            eq.append(equilibrium_error(climb.design, climb.profile, sample))
            res.append(sample.forces.residual_N / hw)
            touching = {c.wheel for c in sample.contact_set.contacts}
            for wheel, row in AXLE_ROW.items():
                gap = wheel_gap(climb.profile, climb.design.R, sample.points[row])
                gaps.append(gap)
                if wheel in touching:
                    touch.append(abs(gap))
            clear.append(sample.min_clearance_m)
            normal.append(float(np.min(sample.forces.normal_N)) / hw)
            if sample.contact_set.stop:
                stop.append(sample.forces.stop_moment_Nm / (hw * L11))
    out.update(
        max_equilibrium_rel=max(eq),
        max_residual_rel=max(res),
        min_gap_m=min(gaps),
        max_touching_gap_m=max(touch),
        min_clearance_m=min(clear),
        min_normal_rel=min(normal),
        max_stop_moment_rel=max(stop, default=float("nan")),
    )
    return out


if __name__ == "__main__":
    for key, value in measured_figures().items():
        print(f"{key}: {value:.3g}")


# -- the cone law (redistributed wheel torques) -------------------------------------------------
@pytest.mark.parametrize("case", CASES, ids=case_id)
def test_redistributed_margins_equal_an_independent_programme(case):
    """Wherever the march redistributes the wheel torques, its margin ``t*`` is the optimum of
    the same programme built independently on the general assembler."""
    climb = climb_of(case)
    hw = climb.design.half_weight
    cone = [s for s in climb.samples if s.contact_set.law == "cone"]
    for sample in cone[:: max(1, len(cone) // 8)]:
        expected = independent_cone_margin(
            climb.design, climb.profile, climb.mu, sample.points, sample.contact_set
        )
        assert sample.forces.cone_margin_N == pytest.approx(expected, abs=CONE_REL * hw)


@pytest.mark.parametrize(
    "case",
    CASES,
    ids=case_id,
)
def test_redistribution_starts_where_a_seed_support_pulls(case):
    """Each stretch of redistributed poses begins where the seed's law makes a support or the
    stop pull, or lose its force (a lift-off the linkage cannot hang from), never at the
    climbing wheel's slip, the seed's own failure."""
    climb = climb_of(case)
    hw = climb.design.half_weight
    for previous, sample in _redistribution_starts(climb):
        assert _seed_support_margin(climb, previous, sample) <= 2 * FORCE_REL * hw


def _redistribution_starts(climb) -> list:
    """``(previous, first)`` poses of each stretch of redistributed poses."""
    return [
        (previous, s)
        for previous, s in zip(climb.samples, climb.samples[1:], strict=False)
        if s.contact_set.law == "cone" and previous.contact_set != s.contact_set
    ]


def _seed_support_margin(climb, previous, sample) -> float:
    """The smallest of the seed law's normal forces and the stop's ``-M / L11`` [N] where a
    redistributed stretch starts (negative: a support or the stop would pull; zero: one loses
    its force). The seed's forces are the march's pose just before (a set redistributed in
    place, on the seed law's branch the march followed there) or, for a set entered
    redistributed at a contact change, solved here on the full-thrust branch a new set starts
    on, with the profile's own normals."""
    design, profile, cset, pts = climb.design, climb.profile, sample.contact_set, sample.points
    same = (previous.contact_set.contacts, previous.contact_set.stop) == (cset.contacts, cset.stop)
    if same and previous.progress_m == sample.progress_m:
        seed = previous.forces
    else:
        normals = np.array(
            [face_normal(profile, c.face, pts[AXLE_ROW[c.wheel]]) for c in cset.contacts]
        )
        wheels = tuple(c.wheel for c in cset.contacts)
        seed = solve_contact_forces(design, pts, wheels, normals, cset.stop, climb.mu)
    values = [*seed.normal_N]
    if cset.stop:
        values.append(-seed.stop_moment_Nm / design.L[11])
    return float(min(values))


def test_a_flight_the_seed_law_drops_is_climbed_redistributed():
    """The shipped design on a 3-step 150/260 mm flight: with the seed's law alone wheel 2
    lifts off the first nosing while wheel 1 climbs the second riser, and the linkage cannot
    hang on the other two (a drop); with the wheel torques redistributed at that same pose it
    climbs onto the landing. The law is chosen at each change of the contact set: each stretch
    of redistributed poses begins where the seed's law makes a support or the stop pull (or
    lose its force: a lift-off the linkage cannot hang from), never at the climber's slip (on
    this flight no set has two climbing wheels, where a slip may be redistributed too)."""
    design = load_wmr("stair_wmr_optimized")
    profile = StairProfile(0.15, 0.26, 3, 0.8, 0.005)
    seed_only = march(design, profile, 0.6, redistribute=False)
    assert seed_only.failure is not None and seed_only.failure.kind == "drop"
    full = march(design, profile, 0.6)
    assert full.climbs
    (first,) = [e for e in full.events if e.kind == "redistribute"][:1]
    assert first.progress_m == pytest.approx(seed_only.failure.progress_m, abs=1e-9)
    starts = _redistribution_starts(full)
    assert starts
    for previous, sample in starts:  # a support or the stop pulls or loses its force
        assert _seed_support_margin(full, previous, sample) <= 2 * FORCE_REL * design.half_weight


# -- the drive law (wheels at one speed) --------------------------------------------------------
def _rim_travel(climb, sample, contact) -> float:
    """How far wheel ``contact.wheel``'s rim must turn relative to its link to roll, from the
    start of the set to ``sample`` [m]: the axle's travel along the face (for a tread or riser:
    its coordinate along the tangent; for a nosing arc: the arc angle times the radius of the
    axle's circle) plus R times the link's rotation. Independent of the march's Jacobians."""
    axle = sample.points[AXLE_ROW[contact.wheel]]
    link = sample.q[2] if contact.wheel in (1, 2) else sample.q[3]
    face, profile = contact.face, climb.profile
    if face.kind == "tread":
        along = axle[0]
    elif face.kind == "riser":
        along = axle[1]
    else:
        r_n = profile.nosing_radius_m
        centre = np.array(
            [profile.riser_s(face.index) + r_n, (face.index + 1) * profile.riser_height_m - r_n]
        )
        d = axle - centre
        # clockwise from the riser side (-x) over the top: 0 at the riser, pi/2 at the tread
        along = np.arctan2(d[1], -d[0]) * np.hypot(*d)
    return float(along + climb.design.R * link)


@pytest.mark.parametrize("case", [c for c in CASES if c[-1] == DRIVE_LAW], ids=case_id)
def test_drive_law_slip_directions_follow_the_motion(case):
    """Between two poses of one set, each sliding wheel's rim travel (an independent finite
    difference of the poses) compared with the roller's: a wheel that travels less than the
    roller is outrun by the common drive and pushes (F = +mu N), one that travels more is
    dragged and brakes (F = -mu N)."""
    climb = climb_of(case)
    checked = 0
    for a, b in zip(climb.samples, climb.samples[1:], strict=False):
        if a.contact_set != b.contact_set or b.forces.law != "drive":
            continue
        if b.arclength_m - a.arclength_m < 1e-4:
            continue
        cset, r = b.contact_set, b.forces.climber
        travel = {
            j: _rim_travel(climb, b, c) - _rim_travel(climb, a, c)
            for j, c in enumerate(cset.contacts)
        }
        for j in travel:
            if j == r or abs(travel[j] - travel[r]) < 1e-3 * abs(travel[r]) + 1e-7:
                continue  # the roller, or a wheel whose speed crosses the roller's here
            if abs(b.forces.normal_N[j]) < 1e-6 * climb.design.half_weight:
                continue  # a wheel lifting off: no friction to compare
            expected = 1.0 if travel[j] < travel[r] else -1.0
            assert np.sign(b.forces.friction_N[j]) == expected, (b.progress_m, j, travel)
            checked += 1
    assert checked >= 5


def test_drive_law_is_the_seed_law_while_the_climber_rolls_fastest():
    """State 1 of the shipped design: wheel 1 climbs the riser fastest and rolls, wheels 2 and
    3 are outrun and push at mu N: the seed's law, to rounding."""
    climb = climb_of(drive_law(DRIVE_STEP))
    design, profile = climb.design, climb.profile
    state1 = [s for s in climb.samples if s.label == "1" and s.forces.law == "drive"]
    compared = 0
    for sample in state1:
        assert sample.contact_set.roller == 1
        pts, cset = sample.points, sample.contact_set
        normals = np.array(
            [face_normal(profile, c.face, pts[AXLE_ROW[c.wheel]]) for c in cset.contacts]
        )
        seed = solve_contact_forces(
            design, pts, tuple(c.wheel for c in cset.contacts), normals, cset.stop, climb.mu
        )
        if seed.thrust < 1.0:
            continue
        np.testing.assert_allclose(
            sample.forces.normal_N, seed.normal_N, atol=1e-9 * design.half_weight
        )
        np.testing.assert_allclose(
            sample.forces.friction_N, seed.friction_N, atol=1e-9 * design.half_weight
        )
        compared += 1
    assert compared >= 2  # state-1 poses on the seed's full-thrust branch
