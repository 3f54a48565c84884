"""Every QP verdict is the same whatever the backend and the facet count, and it is right.

Issue 21: osqp on finely faceted pyramids called feasible stances infeasible, and its "needs mu
>= X" figures were not the minimum (up to 27 times too high, sometimes below the friction
available). The checks here are independent of the library's problem assembly and of its conic
solver: the foot forces are the world-axis variables of a linear program built below from the
contact points and frames, solved by HiGHS (scipy's ``linprog``, a simplex method), and the
least friction scale is found by bisection on its feasibility. The exact cone is checked by the
same LP with 1024-facet pyramids on both sides of it (they differ by ``1/cos(pi/1024) - 1 =
4.7e-6``).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog

from legforce import ExternalLoad, InfeasibleError, LegforceError, load_robot, load_terrain, place
from legforce.forces import QpOptions, certificate, contact_set, installed_solvers, stance_load
from legforce.forces.certificate import farkas_bound, verdict
from legforce.forces.qp import _problem, solve_qp

#: an exhaustive sweep: left out of the default run, run by .ci/run (pyproject.toml)
pytestmark = pytest.mark.slow

SOLVERS = installed_solvers()
FACETS = (4, 8, 16, 32, 64, 128)
#: the independent bisection's relative width; the library's bracket is 1e-7 wide
LP_RTOL = 1e-8
#: the library's proved least scale against the independent one (relative)
SCALE_RTOL = 2e-6
#: stances whose least scale lies this close to 1 are on the boundary: no verdict is compared
BOUNDARY_RTOL = 1e-5


# -- the independent reference: a linear program in world axes, by HiGHS -------------------------
def _lp_rows(contacts, load, cone: str, facets: int, scale: float, normal_min_N: float):
    """Equalities ``A v = b`` (equilibrium about the load's reference) and ``G v <= h``
    (pyramid facets, normal-force bounds) on ``v = (tau1, tau2, N)`` per foot, the foot force
    being ``f = scale (tau1 t1 + tau2 t2) + N n`` [N] (world axes): the tangential part scaled
    by the friction scale, so that the facets read ``c tau1 + s tau2 <= mu' N`` whatever the
    scale (well conditioned where the scale is small)."""
    n = len(contacts)
    world = np.zeros((3, 3 * n))  # f = world @ v
    for i in range(n):
        t1, t2, normal = contacts.rotations[i].T
        world[:, 3 * i : 3 * i + 3] = np.column_stack([scale * t1, scale * t2, normal])
    A = np.zeros((6, 3 * n))
    for i, point in enumerate(contacts.points):
        r = point - load.reference
        cross = np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])
        A[:3, 3 * i : 3 * i + 3] = world[:, 3 * i : 3 * i + 3]
        A[3:, 3 * i : 3 * i + 3] = cross @ world[:, 3 * i : 3 * i + 3]
    b = -np.concatenate([load.force, load.moment])
    shrink = math.cos(math.pi / facets) if cone == "inner" else 1.0
    G, h = [], []
    for i in range(n):
        for j in range(facets):
            angle = 2 * math.pi * j / facets
            row = np.zeros(3 * n)
            row[3 * i : 3 * i + 3] = [math.cos(angle), math.sin(angle), -shrink * contacts.mu[i]]
            G.append(row)
            h.append(0.0)
        row = np.zeros(3 * n)
        row[3 * i + 2] = -1.0
        G.append(row)
        h.append(-normal_min_N)
    return A, b, np.array(G), np.array(h), world


def lp_feasible(contacts, load, cone, facets, scale, normal_min_N=0.0) -> bool | None:
    """Feasibility by HiGHS (dual simplex without presolve at tight tolerances, then its interior
    point method, then both at HiGHS' defaults, until one decides), on the forces in units of
    the weight; None where none decides. HiGHS' defaults (presolve, 1e-7 tolerances)
    contradict themselves within 1e-8 of the least scale."""
    A, b, G, h, _ = _lp_rows(contacts, load, cone, facets, scale, normal_min_N)
    weight = load.weight_N
    tight = {
        "presolve": False,
        "primal_feasibility_tolerance": 1e-10,
        "dual_feasibility_tolerance": 1e-10,
    }
    attempts = [("highs-ds", tight), ("highs-ipm", tight), ("highs-ds", {}), ("highs-ipm", {})]
    for method, options in attempts:
        result = linprog(
            np.zeros(A.shape[1]),
            A_ub=G,
            b_ub=h / weight,
            A_eq=A,
            b_eq=b / weight,
            bounds=(None, None),
            method=method,
            options=options,
        )
        if result.status in (0, 2):  # solved, or proved infeasible
            return result.status == 0
    return None  # undecided: HiGHS reports a numerical difficulty


#: below this scale a stance needs no friction (the library's floor too)
LP_FLOOR = 1e-9


#: HiGHS may be undecided this close (relative) to the least scale, never farther
LP_UNDECIDED_RTOL = 1e-4


@dataclasses.dataclass(frozen=True)
class Bracket:
    """The least scale by the LP: infeasible at ``low``, feasible at ``high``."""

    low: float
    high: float

    def holds(self, scale: float, rtol: float = SCALE_RTOL) -> bool:
        return self.low * (1 - rtol) <= scale <= self.high * (1 + rtol)


def lp_least_scale(contacts, load, cone, facets, normal_min_N=0.0, upper=1e4) -> Bracket:
    """The least common friction scale by bisection on the LP (``high`` inf above ``upper``;
    ``high`` the floor where none is needed). Where HiGHS is undecided the bisection stops; that
    may happen only within :data:`LP_UNDECIDED_RTOL` of the answer."""
    if not lp_feasible(contacts, load, cone, facets, upper, normal_min_N):
        return Bracket(upper, math.inf)
    if lp_feasible(contacts, load, cone, facets, LP_FLOOR, normal_min_N):
        return Bracket(0.0, LP_FLOOR)
    low, high = LP_FLOOR, upper
    while high - low > LP_RTOL * high:
        mid = math.sqrt(low * high) if high > 8 * low else 0.5 * (low + high)
        feasible = lp_feasible(contacts, load, cone, facets, mid, normal_min_N)
        if feasible is None:
            assert high - low <= LP_UNDECIDED_RTOL * high, (low, high)
            break
        if feasible:
            high = mid
        else:
            low = mid
    return Bracket(low, high)


def assert_forces_admissible(contacts, load, forces, cone, facets, scale=1.0):
    """Equilibrium and every facet, checked on the world forces [N] by the LP's own rows."""
    A, b, G, h, world = _lp_rows(contacts, load, cone, facets, scale, 0.0)
    blocks = world.reshape(3, -1, 3).transpose(1, 0, 2)  # (n, 3, 3): f_i = blocks_i v_i
    v = np.linalg.solve(blocks, forces[:, :, None])[:, :, 0].ravel()
    weight = load.weight_N
    assert np.abs(A @ v - b).max() <= 1e-8 * weight
    assert (G @ v - h).max() <= 1e-8 * weight


# -- stances -------------------------------------------------------------------------------------
ROBOTS = {name: load_robot(name) for name in ("hexapod", "quadruped")}
TERRAINS = {name: load_terrain(name) for name in ("rubble", "wavy", "flat")}


def stance(robot: str, terrain: str, support_seed: int, x: float, y: float, mu: float):
    """(contacts with every mu replaced, load) of a placed stance, or None (unplaceable)."""
    model = ROBOTS[robot]
    feet = [f.name for f in model.feet]
    rng = np.random.default_rng(support_seed)
    size = int(rng.integers(3, len(feet) + 1))
    support = sorted(rng.choice(feet, size=size, replace=False).tolist())
    try:
        placement = place(model, TERRAINS[terrain], support=support, at_xy=(x, y))
    except LegforceError:
        return None
    contacts = contact_set(placement)
    contacts = dataclasses.replace(contacts, mu=np.full(len(contacts), mu))
    return contacts, stance_load(placement)


def verdict_of(contacts, load, options: QpOptions):
    """("feasible", forces) or ("infeasible", (low, high))."""
    try:
        forces, _ = solve_qp(contacts, load, options)
    except InfeasibleError as error:
        return "infeasible", error.friction_scale
    return "feasible", forces


def check_against_lp(contacts, load, cone: str, facets: int) -> None:
    """Every installed backend's verdict and figure against the independent LP."""
    least = lp_least_scale(contacts, load, cone, facets)
    if least.low * (1 - BOUNDARY_RTOL) <= 1.0 <= least.high * (1 + BOUNDARY_RTOL):
        return
    for solver in SOLVERS:
        kind, value = verdict_of(contacts, load, QpOptions(solver=solver, cone=cone, facets=facets))
        if least.high < 1.0:
            assert kind == "feasible", (solver, least, value)
            assert_forces_admissible(contacts, load, value, cone, facets)
        else:
            assert kind == "infeasible", (solver, least)
            low, high = value
            assert low < high
            assert least.holds(high), (solver, value, least)
            # the bracket's ends, independently (to HiGHS' tolerance, which leaves violations of
            # 1e-9 W: 1e-6 of the scale beyond them): feasible above high, infeasible below low
            assert lp_feasible(contacts, load, cone, facets, high * (1 + 1e-6)) is True
            assert lp_feasible(contacts, load, cone, facets, low * (1 - 1e-6)) is False


@settings(
    max_examples=60,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)
@given(
    robot=st.sampled_from(sorted(ROBOTS)),
    terrain=st.sampled_from(["rubble", "wavy"]),
    support_seed=st.integers(0, 10_000),
    x=st.floats(-1.2, 1.2),
    y=st.floats(-1.2, 1.2),
    mu=st.sampled_from([0.2, 0.3, 0.45, 0.66, 0.9, 1.5]),
    facets=st.sampled_from(FACETS),
    cone=st.sampled_from(["inner", "outer"]),
)
def test_property_every_backend_gives_the_lps_verdict_and_figure(
    robot, terrain, support_seed, x, y, mu, facets, cone
):
    found = stance(robot, terrain, support_seed, x, y, mu)
    assume(found is not None)  # a stance the legs can take
    check_against_lp(*found, cone, facets)


def test_the_osqp_cases_of_issue_21_are_right(capsys):
    """Stances osqp and proxqp got wrong before (three feet on the rubble): a feasible stance
    called infeasible at 128 facets, and figures 1-8 % too high, on every backend now."""
    cases = [  # robot, support, at, mu, facets, cone
        ("quadruped", ["LH", "RF", "RH"], (-0.7, 0.64), 1.5, 128, "inner"),
        ("quadruped", ["LF", "LH", "RF"], (-0.62, 0.6), 0.66, 32, "inner"),
        ("quadruped", ["LF", "LH", "RF"], (0.03, -0.77), 0.66, 128, "inner"),
        ("hexapod", ["RF", "RH", "RM"], (-0.44, -0.03), 1.5, 128, "inner"),
        ("quadruped", ["LF", "LH", "RF"], (-1.5, -1.5), 0.66, 8, "inner"),
    ]
    for robot, support, at, mu, facets, cone in cases:  # the stances of issue 21, as placed then
        placement = place(
            ROBOTS[robot], TERRAINS["rubble"], support=support, at_xy=at, footholds="nominal"
        )
        contacts = dataclasses.replace(contact_set(placement), mu=np.full(3, mu))
        check_against_lp(contacts, stance_load(placement), cone, facets)


def test_the_hexapod_case_of_issue_21_on_its_chosen_footholds():
    """The same hexapod stance placed with the footholds chosen today (RH moved 1 cm off an
    edge): its exact cone's bisection met a midpoint it could prove neither way and stopped
    with a bracket 1.3e-4 wide; it now steps around it and the bracket is narrow."""
    placement = place(
        ROBOTS["hexapod"], TERRAINS["rubble"], support=["RF", "RH", "RM"], at_xy=(-0.44, -0.03)
    )
    contacts = dataclasses.replace(contact_set(placement), mu=np.full(3, 1.5))
    check_against_lp(contacts, stance_load(placement), "inner", 128)


@pytest.mark.parametrize("robot", sorted(ROBOTS))
def test_one_verdict_over_facet_counts_cones_and_backends(robot):
    """Away from the boundary by more than the pyramids' spread (1/cos(pi/4)), the stance has
    one verdict over every facet count 4..128, both pyramids, the exact cone and every backend;
    and the least scales nest as the cones do: outer(k) <= exact <= inner(k), each within
    cos(pi/k) of the exact one."""
    rng = np.random.default_rng(21)
    compared = 0
    for _ in range(40):
        found = stance(robot, "rubble", int(rng.integers(1 << 30)), *rng.uniform(-1, 1, 2), 0.6)
        if found is None:
            continue
        contacts, load = found
        exact = exact_least_scale(contacts, load)
        if math.cos(math.pi / 4) < exact < 1 / math.cos(math.pi / 4):
            continue
        expected = "feasible" if exact < 1 else "infeasible"
        for facets in FACETS:
            shrink = math.cos(math.pi / facets)
            for cone in ("inner", "outer"):
                least = lp_least_scale(contacts, load, cone, facets)
                if cone == "inner":
                    assert exact * (1 - 1e-6) <= least.high
                    assert least.low <= exact / shrink * (1 + 1e-6)
                else:
                    assert exact * shrink * (1 - 1e-6) <= least.high
                    assert least.low <= exact * (1 + 1e-6)
                for solver in SOLVERS:
                    options = QpOptions(solver=solver, cone=cone, facets=facets)
                    assert verdict_of(contacts, load, options)[0] == expected, (solver, facets)
        assert verdict_of(contacts, load, QpOptions(cone="exact"))[0] == expected
        compared += 1
        if compared == 4:
            break
    assert compared == 4


#: the exact cone's proved bracket may stop this wide (relative) where an interior-point answer
#: cannot be proved on the cone of a foot with almost no normal force
EXACT_BRACKET_RTOL = 1e-4


def exact_least_scale(contacts, load) -> float:
    """The exact cone's least scale by the library (the top of its proved bracket), checked
    against the LP's 1024-facet pyramids: the bracket ``(low, high]`` meets
    ``[outer(1024), inner(1024)]`` (the exact cone lies between them), and is narrow."""
    options = QpOptions(cone="exact", objective="min-friction")
    kind, value = verdict_of(contacts, load, options)
    if kind == "feasible":
        _, diagnostics = solve_qp(contacts, load, options)
        low, high = diagnostics["friction_scale_proved_infeasible"], diagnostics["friction_scale"]
    else:
        low, high = value
    outer = lp_least_scale(contacts, load, "outer", 1024)
    inner = lp_least_scale(contacts, load, "inner", 1024)
    assert outer.low * (1 - 1e-6) <= high and low <= inner.high * (1 + 1e-6), (
        outer,
        (low, high),
        inner,
    )
    assert high - low <= EXACT_BRACKET_RTOL * high
    return high


@pytest.mark.parametrize("x", [-0.4, 0.0, 0.5])
def test_exact_cone_figure_lies_between_the_1024_facet_pyramids(x):
    found = stance("quadruped", "rubble", 5, x, 0.3, 0.3)
    assert found is not None
    exact_least_scale(*found)


# -- closed forms --------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def flat_stance():
    placement = place(ROBOTS["hexapod"], TERRAINS["flat"])
    return placement, contact_set(placement)


@pytest.mark.parametrize("cone, facets", [("exact", 8), ("outer", 8), ("inner", 8), ("inner", 5)])
@pytest.mark.parametrize("push", [0.3, 0.9, 2.5])
def test_horizontal_push_on_flat_ground_needs_its_closed_form_friction(
    flat_stance, cone, facets, push
):
    """A push P = push mu W along x at the centre of mass of a robot on flat ground (contact
    frames t1 = x, t2 = y): the feet's friction must add up to -P along x, and the most it can is
    sum_i N_i h(-x) = W h(-x), h the support function of the cone's section at N = 1. For the
    exact cone h = mu; for a pyramid whose facet normals lie at 2 pi j / k, with delta the angle
    from -x to the nearest facet normal, h = mu / cos(delta) (outer: facets at distance mu) or
    mu cos(pi / k) / cos(delta) (inner: vertices at radius mu). The least scale is push / (h/mu):
    push itself for the exact cone and for an odd k's inner pyramid (-x is a vertex direction),
    push / cos(pi / k) for an even k's inner pyramid (-x is a facet normal)."""
    placement, contacts = flat_stance
    np.testing.assert_allclose(contacts.rotations, np.broadcast_to(np.eye(3), (6, 3, 3)))
    weight = stance_load(placement).weight_N
    mu = float(contacts.mu[0])
    force = np.array([push * mu * weight, 0.0, 0.0])
    com = placement.robot.center_of_mass(placement.q)
    load = stance_load(placement, ExternalLoad(force=force, point=com))
    normals = 2 * np.pi * np.arange(facets) / facets
    delta = np.abs(np.angle(np.exp(1j * (np.pi - normals)))).min()
    extent = {
        "exact": 1.0,
        "outer": 1.0 / math.cos(delta),
        "inner": math.cos(math.pi / facets) / math.cos(delta),
    }[cone]
    expected = push / extent
    options = QpOptions(cone=cone, facets=facets)
    if expected < 1:
        forces, _ = solve_qp(contacts, load, options)
        assert np.abs(forces.sum(axis=0) + load.force).max() <= 1e-9 * weight
        friction = QpOptions(cone=cone, facets=facets, objective="min-friction")
        _, diagnostics = solve_qp(contacts, load, friction)
        assert diagnostics["friction_scale"] == pytest.approx(expected, rel=1e-6)
    else:
        with pytest.raises(InfeasibleError) as info:
            solve_qp(contacts, load, options)
        low, high = info.value.friction_scale
        assert low < expected <= high * (1 + 1e-9)
        assert high == pytest.approx(expected, rel=1e-6)
        # every foot at its limit, the friction named rounded up (4 digits): it suffices
        needed = expected * mu
        digits = 10.0 ** (math.floor(math.log10(needed)) - 3)
        named = math.ceil(needed / digits * (1 - 1e-9)) * digits
        assert f"need mu >= {named:.4g} (have {mu:.4g})" in str(info.value)
        assert named >= needed


def test_a_friction_beyond_the_search_is_reported_as_such(flat_stance):
    """A push of 10 W in the plane of the soles (no tipping moment) on soles of mu 1e-6 needs
    the friction 1e7 times larger (the load itself stays within the command line's bound)."""
    placement, contacts = flat_stance
    contacts = dataclasses.replace(contacts, mu=np.full(len(contacts), 1e-6))
    weight = stance_load(placement).weight_N
    push = np.array([10.0 * weight, 0.0, 0.0])
    load = stance_load(placement, ExternalLoad(force=push, point=contacts.points.mean(axis=0)))
    with pytest.raises(InfeasibleError, match="more than 1e\\+06 times"):
        solve_qp(contacts, load, QpOptions())


@pytest.mark.parametrize("cone", ["inner", "exact"])
def test_normal_bounds_no_friction_can_meet_are_proved_so(flat_stance, cone):
    """Six feet each pushing at least W/3: 2 W in all against a weight W."""
    placement, contacts = flat_stance
    load = stance_load(placement)
    options = QpOptions(cone=cone, normal_min_N=load.weight_N / 3)
    with pytest.raises(InfeasibleError, match="even with unlimited friction") as info:
        solve_qp(contacts, load, options)
    assert "proved" in str(info.value)
    assert not lp_feasible(contacts, load, "outer", 8, 1e6, load.weight_N / 3)


# -- the checks can fail -------------------------------------------------------------------------
def test_a_backend_answer_off_the_constraints_is_not_taken(flat_stance, monkeypatch, caplog):
    """A backend whose answer breaks a facet by 1e-6 of the weight: the check refuses it and
    clarabel's checked answer stands in (and says so)."""
    from legforce.forces import qp

    placement, contacts = flat_stance
    load = stance_load(placement)
    honest, _ = solve_qp(contacts, load, QpOptions(solver="daqp"))
    real = qp._NATIVE["daqp"]

    def sloppy(ws, q):
        x = real(ws, q)
        x[0] += 1e-6 + 0.6 * x[2]  # T1 of the first foot beyond its cone
        return x

    monkeypatch.setitem(qp._NATIVE, "daqp", sloppy)
    forces, diagnostics = solve_qp(contacts, load, QpOptions(solver="daqp"))
    assert "clarabel" in diagnostics["fallback"]
    assert "daqp gave an answer off by" in caplog.text
    np.testing.assert_allclose(forces, honest, atol=1e-7 * load.weight_N)
    assert_forces_admissible(contacts, load, forces, "inner", 8)


def test_a_backend_that_fails_a_feasible_problem_is_replaced(flat_stance, monkeypatch):
    from legforce.forces import qp

    placement, contacts = flat_stance
    load = stance_load(placement)
    monkeypatch.setitem(qp._NATIVE, "daqp", lambda ws, q: None)
    forces, diagnostics = solve_qp(contacts, load, QpOptions(solver="daqp"))
    assert diagnostics["fallback"] == "clarabel (daqp: no answer)"
    assert_forces_admissible(contacts, load, forces, "inner", 8)


def test_a_certificate_that_proves_nothing_is_refused(flat_stance):
    """Random multipliers prove nothing; a true certificate of a pushed stance proves its
    infeasibility, and the same multipliers prove nothing of the unpushed (feasible) stance:
    no bound can exceed the largest force component of a feasible distribution."""
    from legforce.forces.certificate import _phase_one

    placement, contacts = flat_stance
    load = stance_load(placement)
    options = QpOptions()
    problem = _problem(contacts, load, options, 1.0)
    feasible = verdict(problem)
    assert feasible.feasible is True
    largest = float(np.abs(feasible.x).max())
    rng = np.random.default_rng(3)
    for _ in range(20):
        assert farkas_bound(problem, rng.normal(size=len(problem.b))) <= largest
    com = placement.robot.center_of_mass(placement.q)
    push = ExternalLoad(force=np.array([2.0 * load.weight_N, 0, 0]), point=com)
    pushed = _problem(contacts, stance_load(placement, push), options, 1.0)
    _, z = _phase_one(pushed)
    assert farkas_bound(pushed, z) >= 1e6
    assert verdict(pushed).feasible is False
    assert farkas_bound(problem, z) <= largest


def _least_friction_case():
    """Three feet on the rubble, a friction coefficient of 3 (about 0.6 of it is needed)."""
    placement = place(ROBOTS["quadruped"], TERRAINS["rubble"], support=["LF", "LH", "RF"])
    return dataclasses.replace(contact_set(placement), mu=np.full(3, 3.0)), stance_load(placement)


def test_the_quick_bracket_is_proved_at_both_ends(monkeypatch):
    """The least friction starts from a bisection on the backend's answers; two proofs then
    close it (a checked distribution above, a certificate just below), and the figure is the
    one the bisection on proofs alone finds."""
    contacts, load = _least_friction_case()
    options = QpOptions(objective="min-friction")
    slow = certificate.least_friction_scale(lambda s: _problem(contacts, load, options, s), 1.0)
    calls = []
    real = certificate.verdict
    monkeypatch.setattr(certificate, "verdict", lambda p: calls.append(p) or real(p))
    _, diagnostics = solve_qp(contacts, load, options)
    assert len(calls) == 1  # the certificate below; the point above is the backend's own
    assert 0.0 < slow.low < slow.high < 1.0
    assert diagnostics["friction_scale_proved_infeasible"] < diagnostics["friction_scale"]
    assert math.isclose(diagnostics["friction_scale"], slow.high, rel_tol=2e-7)  # twice SCALE_RTOL


def test_a_backend_wrong_about_the_least_friction_does_not_move_it(monkeypatch):
    """A backend that says "infeasible" below twice the least friction: its bracket's lower end
    is not proved, and the proofs alone find the figure."""
    from legforce.forces import qp

    contacts, load = _least_friction_case()
    options = QpOptions(objective="min-friction")
    _, honest = solve_qp(contacts, load, options)
    real = qp._backend_x
    limit = 2.0 * honest["friction_scale"]
    monkeypatch.setattr(
        qp, "_backend_x", lambda c, ld, o, s: real(c, ld, o, s) if s >= limit else None
    )
    forces, diagnostics = solve_qp(contacts, load, options)
    assert math.isclose(diagnostics["friction_scale"], honest["friction_scale"], rel_tol=2e-7)
    assert_forces_admissible(contacts, load, forces, "inner", 8)
