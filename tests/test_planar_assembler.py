"""Planar equilibrium assembler: closed forms, the 12 x 12 system (15) of seed 000, bad input.

The design numbers of the wheeled robot (lengths, masses, mu) are plausible values chosen for the
tests (the seed gives none; R = 50 mm follows from "height about three times the wheel radius"
and a 150 mm step). They are not the paper's.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from wmr_reference import closed_form, coefficients, link3_length

from legforce.core.errors import AnalysisError, InputError, MechanismError, PlanarMechanismError
from legforce.planar import Body, Contact, Load, Pin, PlanarSystem

G = 9.81


# --------------------------------------------------------------------------- closed forms


def ladder(angle: float, length: float = 3.0, mass: float = 20.0):
    """A ladder on a rough floor at (0, 0) leaning on a frictionless wall at its top."""
    top = (length * math.cos(angle), length * math.sin(angle))
    return PlanarSystem(
        bodies=[Body("ladder", moment_point=(0.3, -0.2))],  # any point: the solution is the same
        contacts=[
            Contact("floor", "ladder", (0.0, 0.0), normal=(0.0, 1.0), tangent=(1.0, 0.0), mu=0.5),
            Contact("wall", "ladder", top, normal=(-1.0, 0.0), law="frictionless"),
        ],
        loads=[Load.weight("ladder", (top[0] / 2, top[1] / 2), mass)],
    )


@pytest.mark.parametrize("angle_deg", [35.0, 60.0, 75.0])
def test_ladder_closed_form(angle_deg):
    angle = math.radians(angle_deg)
    W = 20.0 * G
    sol = ladder(angle).solve()
    assert sol.unknowns == ("F_floor", "N_floor", "N_wall")
    assert sol["F_floor"] == pytest.approx(W / 2 / math.tan(angle), rel=1e-12)
    assert sol["N_floor"] == pytest.approx(W, rel=1e-12)
    assert sol["N_wall"] == pytest.approx(W / 2 / math.tan(angle), rel=1e-12)
    np.testing.assert_allclose(sol.contact_force_world("wall"), [-W / 2 / math.tan(angle), 0.0])
    margin = sol.friction_margins()["floor"]
    assert margin == pytest.approx(0.5 * W - W / 2 / math.tan(angle), rel=1e-12)
    assert sol.friction_margins(mu=0.25)["floor"] == pytest.approx(0.25 * W - sol["F_floor"])
    assert np.abs(sol.system_residual).max() < 1e-12
    assert np.abs(sol.body_residuals["ladder"]).max() < 1e-12


@pytest.mark.parametrize(("slope_deg", "mu"), [(30.0, 0.3), (20.0, 0.1)])
def test_block_on_incline_coulomb_limit(slope_deg, mu):
    """A block (2a long, CG at height h) about to slide down, held by a rope along the slope.

    Both corners at the Coulomb limit (friction mu N up the slope); the rope is a frictionless
    "contact" whose normal is the pull direction. Closed form: T = m g (sin b - mu cos b),
    N_rear, N_front = (m g cos b / 2)(1 +- mu h / a).
    """
    beta, a, h, m = math.radians(slope_deg), 0.2, 0.15, 8.0
    s = np.array([math.cos(beta), math.sin(beta)])  # up the slope
    n = np.array([-math.sin(beta), math.cos(beta)])  # out of the slope
    origin = np.array([1.0, 0.5])

    def at(u, v):
        return tuple(origin + u * s + v * n)

    sys = PlanarSystem(
        bodies=[Body("block", moment_point=at(0.0, h))],
        contacts=[
            Contact("front", "block", at(a, 0.0), tuple(n), tuple(s), law="coulomb", mu=mu),
            Contact("rear", "block", at(-a, 0.0), tuple(n), tuple(s), law="coulomb", mu=mu),
            Contact("rope", "block", at(a, h), tuple(s), tuple(-n), law="frictionless"),
        ],
        loads=[Load.weight("block", at(0.0, h), m)],
    )
    sol = sys.solve()
    W = m * G
    assert sol["N_rope"] == pytest.approx(W * (math.sin(beta) - mu * math.cos(beta)), rel=1e-12)
    assert sol["N_front"] == pytest.approx(W * math.cos(beta) / 2 * (1 - mu * h / a), rel=1e-12)
    assert sol["N_rear"] == pytest.approx(W * math.cos(beta) / 2 * (1 + mu * h / a), rel=1e-12)
    normal, friction = sol.contact_force("front")
    assert friction == pytest.approx(mu * normal, rel=1e-15)
    assert sol.friction_margins() == {}  # no contact of law "unknown"


def test_two_bar_truss_pin_forces():
    """Two bars from ground pins A (0, 0) and C (2a, 0) meeting at pin B (a, h), load (H, -V) at B.

    Bars are two-force members: compressions c1 = l/2 (V/h - H/a), c2 = l/2 (V/h + H/a); the
    ground pushes bar 1 with c1 u1 at A and bar 2 with c2 u2 at C, and bar 2 pushes bar 1 at B
    with c2 u2 (u1 = (a, h)/l, u2 = (-a, h)/l).
    """
    a, h, H, V = 1.5, 2.0, 300.0, 1000.0
    ell = math.hypot(a, h)
    sys = PlanarSystem(
        bodies=[Body("bar1", (0.0, 0.0)), Body("bar2", (2 * a, 0.0))],
        pins=[
            Pin("A", "bar1", None, (0.0, 0.0)),
            Pin("B", "bar1", "bar2", (a, h)),
            Pin("C", "bar2", None, (2 * a, 0.0)),
        ],
        loads=[Load("bar1", (a, h), force=(H, -V))],
    )
    sol = sys.solve()
    c1, c2 = ell / 2 * (V / h - H / a), ell / 2 * (V / h + H / a)
    u1, u2 = np.array([a, h]) / ell, np.array([-a, h]) / ell
    np.testing.assert_allclose(sol.pin_force("A"), c1 * u1, rtol=1e-12)
    np.testing.assert_allclose(sol.pin_force("B"), c2 * u2, rtol=1e-12)
    np.testing.assert_allclose(sol.pin_force("C"), c2 * u2, rtol=1e-12)
    for r in sol.body_residuals.values():
        assert np.abs(r).max() < 1e-10


def test_driven_crank_with_dalembert_load():
    """A bar pinned to the ground at O and driven there, at rest (omega = 0), angular
    acceleration alpha: torque = (I_G + m d^2) alpha + m g d cos(phi), d = OG."""
    m, ell, phi, alpha = 2.0, 0.6, math.radians(40.0), 3.0
    d, I_G = ell / 2, m * ell**2 / 12
    g_pt = (d * math.cos(phi), d * math.sin(phi))
    a_G = (-alpha * g_pt[1], alpha * g_pt[0])  # alpha x r, omega = 0
    sys = PlanarSystem(
        bodies=[Body("crank", g_pt)],
        pins=[Pin("O", "crank", None, (0.0, 0.0), torque=True)],
        loads=[
            Load.weight("crank", g_pt, m),
            Load.inertia("crank", g_pt, m, a_G, inertia=I_G, angular_acceleration=alpha),
        ],
    )
    sol = sys.solve()
    assert sol["O.M"] == pytest.approx((I_G + m * d**2) * alpha + m * G * d * math.cos(phi))
    np.testing.assert_allclose(sol.pin_force("O"), [m * a_G[0], m * a_G[1] + m * G], rtol=1e-12)


# --------------------------------------------------------------------------- seed 000, state 1

#: Plausible test design (chosen here, not the paper's): lengths [m], masses [kg], mu [-].
DESIGN = dict(
    R=0.05, L1=0.20, L2=0.20, L3=0.12, L4=0.15, L5=0.04, L6=0.10,
    L7=0.20, L8=0.08, L9=0.02, L10=0.12, L11=0.40, L12=0.18,
    M_W1=1.0, M_W2=1.0, M_b=10.0, mu=0.7,
)  # fmt: skip
UNKNOWNS_15 = [
    "F_W1",
    "N_W1",
    "N_W2",
    "N_W3",
    "P.x",
    "P.y",
    "Q.x",
    "Q.y",
    "R.x",
    "R.y",
    "S.x",
    "S.y",
]
EQUATIONS_15 = [f"{b}.{k}" for b in ("link1", "link2", "link3", "body") for k in ("Fx", "Fy", "M")]


def rot(t):
    return np.array([[math.cos(t), -math.sin(t)], [math.sin(t), math.cos(t)]])


def state1_angles(d, th1):
    """theta2, theta3, theta_b of state 1 from eqs. (20) and (21) (seed-math 1.7)."""
    R, L3, L4 = d["R"], d["L3"], d["L4"]
    K1 = (L3 - R) * math.cos(th1) + (L4 - d["L11"] + d["L12"]) * math.sin(th1)
    root = math.sqrt(L4**2 + (L3 - R) ** 2 - K1**2)
    th2 = math.atan2(L4 * K1 - (L3 - R) * root, (L3 - R) * K1 + L4 * root)
    a1, b1 = d["L4"] + d["L6"] - d["L11"], d["L3"] + d["L5"] - R
    Mx = b1 * math.sin(th1) - a1 * math.cos(th1) + (L4 - d["L8"]) * math.cos(th2)
    Mx += (d["L7"] - L3) * math.sin(th2)
    My = -b1 * math.cos(th1) - a1 * math.sin(th1) + (L4 - d["L8"]) * math.sin(th2)
    My -= (d["L7"] - L3) * math.cos(th2)
    Dx, Dy = d["L11"] - d["L6"] - d["L10"], d["L9"] - d["L5"]
    L = link3_length(d)
    B1sq, B2sq = Dx**2 + Dy**2, Mx**2 + My**2
    a, b, c = Mx * Dx + My * Dy, My * Dx - Mx * Dy, (B1sq + B2sq - L**2) / 2
    thb = 2 * math.atan((b + math.sqrt(a**2 + b**2 - c**2)) / (a + c))
    k = (B2sq + L**2 - B1sq) / (2 * L)
    th3 = 2 * math.atan((-Mx + math.sqrt(B2sq - k**2)) / (My - k))
    return th2, th3, thb


def wmr_points(d, th1, th2, th3, thb):
    """Points of seed-math 1.2 with the wheel-3 axle C at (0, R); returns the points and the
    loop-closure gap (P - S) - Rot(thb) (L11 - L6 - L10, L9 - L5)."""
    R = d["R"]
    p = {"C": np.array([0.0, R])}
    p["Q"] = p["C"] + rot(th2) @ [d["L4"], d["L3"] - R]
    p["P"] = p["Q"] - rot(th1) @ [d["L4"] + d["L6"] - d["L11"], d["L3"] + d["L5"] - R]
    p["A"] = p["P"] + rot(th1) @ [d["L6"], d["L5"]]
    p["B"] = p["P"] + rot(th1) @ [d["L6"] - d["L12"], d["L5"]]
    p["R"] = p["C"] + rot(th2) @ [d["L8"], d["L7"] - R]
    p["S"] = p["R"] - link3_length(d) * np.array([-math.sin(th3), math.cos(th3)])
    p["G"] = p["S"] + rot(thb) @ [d["L2"] - d["L10"], d["L1"] + d["L9"] - R]
    p["C1"], p["C2"], p["C3"] = p["A"] + [R, 0.0], p["B"] - [0.0, R], p["C"] - [0.0, R]
    gap = p["P"] - p["S"] - rot(thb) @ [d["L11"] - d["L6"] - d["L10"], d["L9"] - d["L5"]]
    return p, gap


def wmr_system(d, p, turn=0.0, **order):
    """State 1 of seed 000 on the assembler; ``turn`` rotates the whole scene (and gravity)."""
    Q = rot(turn)

    def pt(name):
        return tuple(Q @ p[name])

    def vec(v):
        return tuple(Q @ np.asarray(v, dtype=float))

    def weight(body, name, m):
        return Load(body, pt(name), force=vec((0.0, -m * G)), name=f"weight at {name}")

    mu = d["mu"]
    return PlanarSystem(
        bodies=[Body("link1", pt("P")), Body("link2", pt("C")), Body("link3", pt("S")),
                Body("body", pt("S"))],
        pins=[Pin("P", "link1", "body", pt("P")), Pin("Q", "link1", "link2", pt("Q")),
              Pin("R", "link2", "link3", pt("R")), Pin("S", "link3", "body", pt("S"))],
        contacts=[
            Contact("W1", "link1", pt("C1"), vec((-1, 0)), vec((0, 1)), "unknown", mu=mu),
            Contact("W2", "link1", pt("C2"), vec((0, 1)), vec((1, 0)), "coulomb", mu=mu),
            Contact("W3", "link2", pt("C3"), vec((0, 1)), vec((1, 0)), "coulomb", mu=mu),
        ],
        loads=[weight("link1", "A", d["M_W1"]), weight("link1", "B", d["M_W1"]),
               weight("link2", "C", d["M_W2"]), weight("body", "G", d["M_b"] / 2)],
        **order,
    )  # fmt: skip


def system_15(d, C):
    """The 12 x 12 matrix and right-hand side of eq. (15), row by row from seed-math 1.5."""
    mu, g = d["mu"], G
    col = {u: j for j, u in enumerate(UNKNOWNS_15)}
    rows = [
        ({"N_W1": -1, "N_W2": mu, "P.x": 1, "Q.x": 1}, 0.0),
        ({"F_W1": 1, "N_W2": 1, "P.y": 1, "Q.y": 1}, 2 * d["M_W1"] * g),
        ({"F_W1": C["C31"], "N_W1": C["C32"], "N_W2": C["C33"], "Q.x": C["C37"],
          "Q.y": C["C38"]}, d["M_W1"] * g * C["C313"]),
        ({"N_W3": mu, "Q.x": -1, "R.x": 1}, 0.0),
        ({"N_W3": 1, "Q.y": -1, "R.y": 1}, d["M_W2"] * g),
        ({"N_W3": C["C64"], "Q.x": C["C67"], "Q.y": C["C68"], "R.x": C["C69"],
          "R.y": C["C610"]}, 0.0),
        ({"R.x": -1, "S.x": 1}, 0.0),
        ({"R.y": -1, "S.y": 1}, 0.0),
        ({"R.x": C["C99"], "R.y": C["C910"]}, 0.0),
        ({"P.x": -1, "S.x": -1}, 0.0),
        ({"P.y": -1, "S.y": -1}, d["M_b"] * g / 2),
        ({"P.x": C["C125"], "P.y": C["C126"]}, d["M_b"] * g / 2 * C["C1213"]),
    ]  # fmt: skip
    A, b = np.zeros((12, 12)), np.zeros(12)
    for i, (entries, rhs) in enumerate(rows):
        for name, value in entries.items():
            A[i, col[name]] = value
        b[i] = rhs
    return A, b


THETA1_DEG = [0.0, 5.0, 12.0, 20.0, 30.0]


@pytest.mark.parametrize("th1_deg", THETA1_DEG)
def test_wmr_state1_geometry_closes(th1_deg):
    th1 = math.radians(th1_deg)
    th2, th3, thb = state1_angles(DESIGN, th1)
    p, gap = wmr_points(DESIGN, th1, th2, th3, thb)
    assert np.abs(gap).max() < 1e-14
    assert p["B"][1] == pytest.approx(DESIGN["R"], abs=1e-15)  # wheel 2 on the floor, eq. (20)
    if th1_deg == 0.0:  # the rest pose of seed-math 1.2: link angles 0, points from the table
        assert abs(th2) < 1e-15 and abs(thb) < 1e-15
        d = DESIGN
        np.testing.assert_allclose(p["P"], [d["L11"] - d["L6"], d["R"] - d["L5"]], atol=1e-15)
        np.testing.assert_allclose(p["S"], [d["L10"], d["R"] - d["L9"]], atol=1e-15)
        np.testing.assert_allclose(p["G"], [d["L2"], d["L1"]], atol=1e-15)
        np.testing.assert_allclose(p["A"], [d["L11"], d["R"]], atol=1e-15)


@pytest.mark.parametrize("th1_deg", THETA1_DEG)
def test_wmr_state1_is_system_15(th1_deg):
    d, th1 = DESIGN, math.radians(th1_deg)
    angles = state1_angles(d, th1)
    p, _ = wmr_points(d, th1, *angles)
    sys = wmr_system(d, p)
    A, b, unknowns, equations = sys.assemble()
    assert unknowns == UNKNOWNS_15  # the default order is the order of (15)
    assert equations == EQUATIONS_15
    C = coefficients(d, th1, *angles)
    A15, b15 = system_15(d, C)
    np.testing.assert_allclose(A, A15, rtol=0, atol=1e-12)
    np.testing.assert_allclose(b, b15, rtol=0, atol=1e-12)
    assert np.array_equal(A != 0, A15 != 0)  # same sparsity pattern

    sol = sys.solve()
    expected = closed_form(d, C)
    for name in UNKNOWNS_15:
        assert sol[name] == pytest.approx(expected[name], rel=1e-9, abs=1e-9), name

    # whole-robot balance, summed here from the contact forces and the weights
    fw = {c: sol.contact_force_world(c) for c in ("W1", "W2", "W3")}
    at = {"W1": p["C1"], "W2": p["C2"], "W3": p["C3"]}
    weights = [
        (p["A"], d["M_W1"]),
        (p["B"], d["M_W1"]),
        (p["C"], d["M_W2"]),
        (p["G"], d["M_b"] / 2),
    ]
    force = sum(fw.values()) + sum(np.array([0.0, -m * G]) for _, m in weights)
    moment = sum(at[c][0] * fw[c][1] - at[c][1] * fw[c][0] for c in fw)
    moment += sum(-m * G * pt[0] for pt, m in weights)
    assert np.abs(force).max() < 1e-12 and abs(moment) < 1e-12
    assert np.abs(sol.system_residual).max() < 1e-12
    for r in sol.body_residuals.values():
        assert np.abs(r).max() < 1e-12
    # horizontal balance: wall normal = floor frictions (seed-math 1.6)
    assert sol["N_W1"] == pytest.approx(d["mu"] * (sol["N_W2"] + sol["N_W3"]), rel=1e-12)
    margin = sol.friction_margins()["W1"]
    assert margin == pytest.approx(d["mu"] * sol["N_W1"] - abs(sol["F_W1"]), rel=1e-12)


def whole_robot_moment(d, p, x):
    """Moment about the origin [N m] of the contact forces and weights for the solution x of
    (15), summed directly (wall force (-N_W1, F_W1), floor forces (mu N, N))."""
    v = dict(zip(UNKNOWNS_15, x, strict=True))
    mu = d["mu"]
    forces = [
        (p["C1"], (-v["N_W1"], v["F_W1"])),
        (p["C2"], (mu * v["N_W2"], v["N_W2"])),
        (p["C3"], (mu * v["N_W3"], v["N_W3"])),
    ]
    forces += [
        (p[k], (0.0, -m * G))
        for k, m in (("A", d["M_W1"]), ("B", d["M_W1"]), ("C", d["M_W2"]), ("G", d["M_b"] / 2))
    ]
    return sum(r[0] * f[1] - r[1] * f[0] for r, f in forces)  # fmt: skip


@pytest.mark.parametrize("coef", ["C37", "C126"])
def test_wmr_garbled_signs_break_whole_robot_balance(coef):
    """The garbled coefficient list of the seed prints C37 without its leading minus and C12,6
    with inconsistent signs; flipping either one (the rest as in (3) and (13)) leaves the robot
    with a net moment, so the signs of (3) and (13), which the assembler reproduces, are forced."""
    d, th1 = DESIGN, math.radians(12.0)
    angles = state1_angles(d, th1)
    p, _ = wmr_points(d, th1, *angles)
    C = coefficients(d, th1, *angles)
    A15, b15 = system_15(d, C)
    assert abs(whole_robot_moment(d, p, np.linalg.solve(A15, b15))) < 1e-12
    C[coef] = -C[coef]
    A_bad, b_bad = system_15(d, C)
    assert abs(whole_robot_moment(d, p, np.linalg.solve(A_bad, b_bad))) > 1.0


def test_wmr_state1_trends_of_fig7():
    """Seed-math 1.9 / Figs. 7-8: as theta1 goes 0 -> 30 deg, F_W1 falls and turns negative,
    N_W1 and N_W2 rise, N_W3 falls, mu N_W1 - F_W1 rises from about zero (for this design)."""
    d = DESIGN
    rows = []
    for deg in THETA1_DEG:
        th1 = math.radians(deg)
        p, _ = wmr_points(d, th1, *state1_angles(d, th1))
        sol = wmr_system(d, p).solve()
        rows.append([sol[k] for k in ("F_W1", "N_W1", "N_W2", "N_W3")])
    F1, N1, N2, N3 = np.array(rows).T
    assert np.all(np.diff(F1) < 0) and F1[-1] < 0 < F1[0]
    assert np.all(np.diff(N1) > 0) and np.all(np.diff(N2) > 0) and np.all(np.diff(N3) < 0)
    of1 = d["mu"] * N1 - F1
    assert np.all(np.diff(of1) > 0) and abs(of1[0]) < 0.2 * of1[-1]


def test_wmr_state1_orders_and_invariance():
    """Permuted rows and columns permute A; turning the whole scene leaves N, F unchanged and
    turns the pin forces."""
    d, th1 = DESIGN, math.radians(12.0)
    angles = state1_angles(d, th1)
    p, _ = wmr_points(d, th1, *angles)
    base = wmr_system(d, p).solve()
    rng = np.random.default_rng(15)
    cols, rows = rng.permutation(12), rng.permutation(12)
    shuffled = wmr_system(
        d,
        p,
        unknown_order=[UNKNOWNS_15[j] for j in cols],
        equation_order=[EQUATIONS_15[i] for i in rows],
    )
    A, b, _, _ = shuffled.assemble()
    np.testing.assert_array_equal(A, base.A[np.ix_(rows, cols)])
    np.testing.assert_array_equal(b, base.b[rows])
    turn = 0.7
    turned = wmr_system(d, p, turn=turn).solve()
    for name in ("F_W1", "N_W1", "N_W2", "N_W3"):
        assert turned[name] == pytest.approx(base[name], rel=1e-10)
    for pin in "PQRS":
        np.testing.assert_allclose(
            turned.pin_force(pin), rot(turn) @ base.pin_force(pin), rtol=1e-10, atol=1e-10
        )


def test_wmr_without_link3_is_a_count_mismatch():
    d = DESIGN
    p, _ = wmr_points(d, 0.0, *state1_angles(d, 0.0))
    full = wmr_system(d, p)
    cut = PlanarSystem(
        bodies=[b for b in full.bodies if b.name != "link3"],
        pins=[pin for pin in full.pins if pin.name not in ("R", "S")],
        contacts=full.contacts,
        loads=full.loads,
    )
    with pytest.raises(InputError, match=r"8 unknowns .* but 9 equations"):
        cut.solve()


# --------------------------------------------------------------------------- bad input


def test_count_mismatch_names_both():
    sys = PlanarSystem(
        bodies=[Body("ladder")],
        contacts=[
            Contact("floor", "ladder", (0, 0), (0, 1)),
            Contact("wall", "ladder", (1, 2), (-1, 0)),  # rough wall too: 4 unknowns
        ],
        loads=[Load.weight("ladder", (0.5, 1.0), 10.0)],
    )
    with pytest.raises(InputError, match=r"4 unknowns \(F_floor, N_floor, F_wall, N_wall\) but 3"):
        sys.solve()


def test_mechanism_names_the_free_motion_and_the_self_stress():
    """A bar on three frictionless supports at x = 0, 1, 3: it slides along x (motion bar.Fx)
    and N = (2, -3, 1) k is a self-stress."""
    sys = PlanarSystem(
        bodies=[Body("bar")],
        contacts=[Contact(f"c{i}", "bar", (x, 0.0), (0, 1), law="frictionless")
                  for i, x in enumerate((0.0, 1.0, 3.0))],
        loads=[Load.weight("bar", (1.2, 0.1), 5.0)],
    )  # fmt: skip
    with pytest.raises(MechanismError, match=r"rank 2 of 3.*bar\.Fx") as info:
        sys.solve()
    err = info.value
    assert isinstance(err, PlanarMechanismError) and isinstance(err, AnalysisError)
    assert err.motion[0] == pytest.approx({"bar.Fx": 1.0})
    self_stress = err.undetermined[0]
    assert self_stress == pytest.approx({"N_c0": -2 / 3, "N_c1": 1.0, "N_c2": -1 / 3})


def test_unknown_body_names():
    with pytest.raises(InputError, match="pin Q refers to unknown body 'link9'"):
        PlanarSystem(bodies=[Body("link1")], pins=[Pin("Q", "link1", "link9", (0, 0))])
    with pytest.raises(InputError, match="contact W1 refers to unknown body 'wheel'"):
        PlanarSystem(bodies=[Body("link1")], contacts=[Contact("W1", "wheel", (0, 0), (0, 1))])
    with pytest.raises(InputError, match="load g refers to unknown body 'base'"):
        PlanarSystem(bodies=[Body("link1")], loads=[Load("base", (0, 0), (0, -1), name="g")])
    with pytest.raises(InputError, match="unique"):
        PlanarSystem(bodies=[Body("a"), Body("a")])


def test_bad_contacts():
    with pytest.raises(InputError, match=r"normal must be a unit vector.*length 1\.4142"):
        Contact("c", "b", (0, 0), (1, 1))
    with pytest.raises(InputError, match="not perpendicular"):
        Contact("c", "b", (0, 0), (0, 1), tangent=(0.6, 0.8))
    with pytest.raises(InputError, match="needs mu"):
        Contact("c", "b", (0, 0), (0, 1), law="coulomb")
    with pytest.raises(InputError, match="law 'sticky' is not one of"):
        Contact("c", "b", (0, 0), (0, 1), law="sticky")
    with pytest.raises(InputError, match="needs the known friction"):
        Contact("c", "b", (0, 0), (0, 1), law="fixed")
    with pytest.raises(InputError, match="must be finite"):
        Contact("c", "b", (0, float("nan")), (0, 1))
    with pytest.raises(InputError, match="joins body 'b' to itself"):
        Pin("p", "b", "b", (0, 0))


def test_bad_orders_and_names():
    bodies = [Body("ladder")]
    contacts = [
        Contact("floor", "ladder", (0, 0), (0, 1)),
        Contact("wall", "ladder", (1, 2), (-1, 0), law="frictionless"),
    ]
    with pytest.raises(InputError, match=r"missing \['N_wall'\].*unknown \['N_w'\]"):
        PlanarSystem(bodies, contacts=contacts, unknown_order=["F_floor", "N_floor", "N_w"])
    with pytest.raises(InputError, match=r"repeated \['ladder.Fx'\]"):
        PlanarSystem(bodies, contacts=contacts, equation_order=["ladder.Fx"] * 2 + ["ladder.M"])
    with pytest.raises(InputError, match="must be unique"):
        PlanarSystem(bodies, contacts=[contacts[0], contacts[0]])
    sol = ladder(1.0).solve()
    with pytest.raises(InputError, match="no unknown 'N_roof'"):
        sol["N_roof"]
    no_mu = PlanarSystem(bodies, contacts=contacts, loads=[Load.weight("ladder", (0.5, 1), 1.0)])
    with pytest.raises(InputError, match="no mu for its Coulomb margin"):
        no_mu.solve().friction_margins()


def test_fixed_friction_goes_to_the_right_hand_side():
    """Ladder with a known floor friction of 50 N (law "fixed") and a rough wall (N, F unknown):
    N_wall = 50, F_wall from the moments about the foot, N_floor = W - F_wall."""
    W, top = 100.0, (1.0, 2.0)
    sys = PlanarSystem(
        bodies=[Body("ladder")],
        contacts=[
            Contact("floor", "ladder", (0, 0), (0, 1), law="fixed", friction=50.0),
            Contact("wall", "ladder", top, (-1, 0), tangent=(0, 1)),
        ],
        loads=[Load("ladder", (0.5, 1.0), (0.0, -W))],
    )
    sol = sys.solve()
    assert sol["N_wall"] == pytest.approx(50.0, rel=1e-12)
    # moments about the foot: N_wall * 2 + F_wall * 1 = W * 0.5 -> F_wall = 50 - 100 = -50
    assert sol["F_wall"] == pytest.approx(W * 0.5 - 2 * 50.0, rel=1e-12)
    assert sol["N_floor"] == pytest.approx(W - sol["F_wall"], rel=1e-12)
    assert sol.contact_force("floor") == pytest.approx((sol["N_floor"], 50.0))


# --------------------------------------------------------------------------- known pin components


def _pressed_bar(V: float, H: float, known: bool):
    """A bar from the ground pin A (0, L) to the floor contact P (d, 0), weight W at its middle,
    a horizontal load H there; A's vertical force on the bar is the known -V (pressed down)."""
    L, d, W = 0.8, 0.3, 40.0
    A = (0.0, L)
    if known:
        hip = {"pins": [Pin("A", "bar", None, A, known_y=-V)], "contacts": []}
    else:  # the same force by other elements: a wall-like contact at A, friction fixed at V
        hip = {
            "pins": [],
            "contacts": [Contact("A", "bar", A, normal=(1.0, 0.0), law="fixed", friction=V)],
        }
    return PlanarSystem(
        bodies=[Body("bar", A)],
        pins=hip["pins"],
        contacts=[Contact("P", "bar", (d, 0.0), normal=(0.0, 1.0), tangent=(1.0, 0.0))]
        + hip["contacts"],
        loads=[Load("bar", (d / 2, L / 2), force=(H, -W))],
    ), (L, d, W)


@pytest.mark.parametrize(("V", "H"), [(50.0, 0.0), (49.05, -7.5), (0.0, 12.0)])
def test_pin_with_a_known_vertical_component_closed_form(V, H):
    """Fy: N = V + W; moments about A: d N + L F - d W / 2 + L H / 2 = 0; Fx: A.x = -F - H."""
    system, (L, d, W) = _pressed_bar(V, H, known=True)
    assert system.unknowns == ("F_P", "N_P", "A.x")
    sol = system.solve()
    N = V + W
    F = (d * W / 2 - d * N - L * H / 2) / L
    scale = V + W + abs(H)
    assert sol["N_P"] == pytest.approx(N, rel=1e-13)
    assert sol["F_P"] == pytest.approx(F, abs=1e-13 * scale)
    assert sol["A.x"] == pytest.approx(-F - H, abs=1e-13 * scale)
    np.testing.assert_allclose(sol.pin_force("A"), [-F - H, -V], rtol=1e-13, atol=1e-13 * scale)
    # the same force modelled by a fixed-friction contact: the same solution
    other = _pressed_bar(V, H, known=False)[0].solve()
    assert other["N_P"] == pytest.approx(sol["N_P"], rel=1e-13)
    assert other["F_P"] == pytest.approx(sol["F_P"], abs=1e-13 * scale)
    assert other["N_A"] == pytest.approx(sol["A.x"], abs=1e-13 * scale)


def test_known_pin_component_acts_on_both_bodies():
    """Between two bodies a known component acts on ``body`` and, opposite, on ``other``: the
    same as two explicit loads; the whole system's balance holds."""
    common = {
        "bodies": [Body("a", (0.0, 0.0)), Body("b", (1.0, 0.0))],
        "contacts": [Contact("floor", "b", (1.5, 0.0), normal=(0.0, 1.0), tangent=(1.0, 0.0))],
    }
    weights = [Load.weight("a", (0.5, 0.2), 3.0), Load.weight("b", (1.2, 0.1), 2.0)]
    known = PlanarSystem(
        pins=[
            Pin("O", "a", None, (0.0, 0.0)),
            Pin("K", "b", "a", (1.0, 0.3), known_x=7.0, torque=True),
        ],
        loads=weights,
        **common,
    )
    explicit = PlanarSystem(
        pins=[
            Pin("O", "a", None, (0.0, 0.0)),
            Pin("Ky", "b", "a", (1.0, 0.3), known_x=0.0, torque=True),
        ],
        loads=[*weights, Load("b", (1.0, 0.3), (7.0, 0.0)), Load("a", (1.0, 0.3), (-7.0, 0.0))],
        **common,
    )
    assert known.unknowns == ("F_floor", "N_floor", "O.x", "O.y", "K.y", "K.M")
    s1, s2 = known.solve(), explicit.solve()
    for a, b in (("K.y", "Ky.y"), ("K.M", "Ky.M"), ("O.x", "O.x"), ("N_floor", "N_floor")):
        assert s1[a] == pytest.approx(s2[b], rel=1e-12, abs=1e-12)
    assert s1.pin_force("K")[0] == 7.0
    assert np.abs(s1.system_residual).max() < 1e-12 * 100


def test_bad_known_pin_component():
    with pytest.raises(InputError, match="pin A: known_y must be finite"):
        Pin("A", "bar", None, (0.0, 0.0), known_y=float("nan"))
    with pytest.raises(InputError, match="pin A: known_x must be a number"):
        Pin("A", "bar", None, (0.0, 0.0), known_x="heavy")  # type: ignore[arg-type]
