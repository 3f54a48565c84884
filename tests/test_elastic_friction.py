"""The elastic structure on unilateral, frictional contacts (issue 11, deliverable 5):
``elastic-friction`` (minimum complementary energy under the friction cones: a convex program,
associated flow) against the flexibility method where every cone holds, a closed form of a
lifted foot, the incremental stick-slip computation with the same (associated) flow rule, the
displacement compatibility of the deflections module, and Coulomb's non-associated
``stick-slip`` beside it (their difference measured, as the issue asks)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from helpers import run_cli
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_foothold_errors import _vertical_legs

from legforce import load_robot, load_terrain, place, solve
from legforce.beams.deflections import deflections
from legforce.beams.structure import build_structure
from legforce.core.errors import AnalysisError, LegforceError
from legforce.forces.distribute import imposed_displacements
from legforce.forces.elastic_friction import elastic_problem, solve_elastic_friction
from legforce.forces.stick_slip import solve_stick_slip
from legforce.stance.contacts import contact_set
from legforce.stance.load import stance_load

#: the README's stairs stance: the pinned front feet need T / (mu N) = 1.299
STAIRS = ("stairs", (0.7, 0.0))


def _stance(robot, terrain, at, yaw=0.0):
    placement = place(robot, load_terrain(terrain), at_xy=at, yaw_rad=yaw)
    return placement, contact_set(placement), stance_load(placement, None)


def _inside_cones(solution, rtol=1e-9):
    weight = solution.load.weight_N
    for foot in solution.feet:
        assert -rtol * weight <= foot.N, foot
        assert foot.mu * foot.N + rtol * weight >= foot.T, foot


def _energy(problem, forces_contact):
    f = np.asarray(forces_contact).ravel()
    return 0.5 * f @ problem.P @ f + problem.q @ f


# -- where every cone holds, the pinned solution ------------------------------------------------
@pytest.mark.parametrize(
    ("terrain", "at", "errors"),
    [
        ("flat", (0.0, 0.0), None),
        ("slope-10deg", (0.0, 0.0), None),
        ("wavy", (0.3, -0.2), None),
        ("flat", (0.0, 0.0), {"RM": (0.0, 0.0, 0.00005)}),
    ],
)
def test_equals_the_flexibility_method_where_no_foot_is_at_its_cone(hexapod, terrain, at, errors):
    placement = place(hexapod, load_terrain(terrain), at_xy=at)
    pinned = solve(placement, "flexibility", foothold_errors=errors)
    assert pinned.max_friction_use < 1.0 and not pinned.any_lift_off
    elastic = solve(placement, "elastic-friction", foothold_errors=errors)
    weight = pinned.load.weight_N
    np.testing.assert_allclose(
        elastic.forces_world, pinned.forces_world, rtol=0, atol=1e-9 * weight
    )
    assert elastic.diagnostics["pinned_solution_holds"] is True
    assert set(elastic.diagnostics["contact_states"].values()) == {"stick"}
    assert np.abs(np.array(list(elastic.diagnostics["slip_m"].values()))).max() == 0.0


def test_compliant_inter_module_joints_enter_the_energy(request):
    """The compliant hexapod's springs are part of the structure: where every cone holds the
    result is the flexibility method's with its springs (not the rigid platform's)."""
    robot = load_robot("hexapod_compliant")
    placement = place(robot, load_terrain("slope-10deg"))
    pinned = solve(placement, "flexibility")
    elastic = solve(placement, "elastic-friction")
    weight = pinned.load.weight_N
    np.testing.assert_allclose(
        elastic.forces_world, pinned.forces_world, rtol=0, atol=1e-9 * weight
    )
    rigid = solve(place(load_robot("hexapod"), load_terrain("slope-10deg")), "flexibility")
    assert np.abs(rigid.forces_world - pinned.forces_world).max() > 1e-3 * weight


# -- a foot that would pull lifts off: a closed form ---------------------------------------------
def test_a_lifted_foot_leaves_a_determinate_triangle():
    """Four vertical legs (axial stiffness k = EA / L) at the corners of a square, the load
    off-centre towards RH, LF's foothold 1 mm low. Pinned, LF would pull (-200 N). Lifted, the
    other three feet form a determinate triangle: their normal forces follow from statics alone,
    there is no tangential force, and LF hangs above its foothold by delta minus the platform's
    drop there (a rigid platform: d_LF = d_RF + d_LH - d_RH, d_i = N_i / k)."""
    EA, L, delta, half = 2.0e5, 0.2, 1e-3, 0.15
    contacts, load, structure = _vertical_legs(EA, half, L)
    x0, y0 = -0.03, -0.02
    load = type(load)(
        **{**load.__dict__, "com": np.array([x0, y0, L]), "reference": np.array([x0, y0, L])}
    )
    imposed = np.zeros((4, 3))
    imposed[0, 2] = -delta
    forces, diagnostics = solve_elastic_friction(contacts, load, structure, imposed)
    assert diagnostics["contact_states"] == {
        "LF": "lift",
        "RF": "stick",
        "LH": "stick",
        "RH": "stick",
    }
    # statics of the triangle RF, LH, RH: sum N = 100, sum N x = 100 x0, sum N y = 100 y0
    corners = contacts.points[1:, :2]
    statics = np.vstack([np.ones(3), corners[:, 0], corners[:, 1]])
    expected = np.linalg.solve(statics, 100.0 * np.array([1.0, x0, y0]))
    np.testing.assert_allclose(forces[1:, 2], expected, rtol=1e-9)
    np.testing.assert_allclose(forces[0], 0.0, atol=1e-12)
    np.testing.assert_allclose(forces[:, :2], 0.0, atol=1e-9 * 100.0)
    drop = expected / (EA / L)
    gap = delta - (drop[0] + drop[1] - drop[2])
    assert gap > 0
    assert diagnostics["slip_m"]["LF"][2] == pytest.approx(gap, rel=1e-6)


def test_the_issues_lf_2_mm_low_lifts_off_instead_of_pulling(hexapod):
    """The issue's frame model gives LF -140 N pinned; on unilateral contacts LF lifts off and
    the others carry the robot inside their cones."""
    placement = place(hexapod, load_terrain("flat"))
    errors = {"LF": (0.0, 0.0, -0.002)}
    pinned = solve(placement, "flexibility", foothold_errors=errors)
    assert pinned.feet[0].N < -100
    elastic = solve(placement, "elastic-friction", foothold_errors=errors)
    assert elastic.diagnostics["contact_states"]["LF"] == "lift"
    assert elastic.feet[0].status == "lifted" and elastic.feet[0].N == 0.0
    assert elastic.diagnostics["slip_m"]["LF"][2] > 0  # above its (lowered) foothold
    _inside_cones(elastic)
    assert elastic.residual.relative < 1e-12


# -- sliding: the stairs example ------------------------------------------------------------------
def test_the_stairs_front_feet_slide_and_every_foot_stays_in_its_cone(hexapod):
    placement = place(hexapod, load_terrain(STAIRS[0]), at_xy=STAIRS[1])
    pinned = solve(placement, "flexibility")
    elastic = solve(placement, "elastic-friction")
    sliding = {f.name for f in pinned.feet if f.friction_use > 1.0}
    assert sliding == {"LF", "RF"}
    states = elastic.diagnostics["contact_states"]
    assert {n for n, s in states.items() if s == "slide"} == sliding
    _inside_cones(elastic)
    assert elastic.residual.relative < 1e-12
    for foot in elastic.feet:
        if states[foot.name] != "slide":
            continue
        assert foot.friction_use == pytest.approx(1.0, abs=1e-9) and foot.status == "slides"
        s = np.array(elastic.diagnostics["slip_m"][foot.name])
        t = np.array([foot.T1, foot.T2])
        # the slip opposes the friction force; associated flow: it separates mu times as much
        cross = s[0] * t[1] - s[1] * t[0]
        assert abs(cross) <= 1e-9 * np.linalg.norm(s) * foot.T
        assert s[:2] @ t < 0
        assert s[2] == pytest.approx(foot.mu * np.hypot(*s[:2]), rel=1e-9)


def test_deflections_confirm_the_feet_compatible_with_their_slips(capsys):
    """The deflections module (an independent least-squares compatibility of the legs' and
    platform's displacements, issue 11 deliverable 3) finds the elastic-friction forces
    compatible once each foot is where its slip puts it, and its platform displacement equals
    the multiplier of equilibrium."""
    for method in ("elastic-friction", "stick-slip"):
        code, out, err = run_cli(
            capsys, "solve", "hexapod", "--terrain", "stairs", "--at", "0.7,0", "--method",
            method, "--json",
        )  # fmt: skip
        assert code == 0, err
        doc = json.loads(out)
        assert doc["deflections"]["compatibility_residual_m"] < 1e-12
        states = {f["name"]: f.get("contact_state") for f in doc["feet"]}
        assert states["LF"] == states["RF"] == "slide"
        assert doc["diagnostics"]["flow_rule"].startswith(
            "associated" if method == "elastic-friction" else "non-associated"
        )


def test_platform_displacement_is_the_multiplier_of_equilibrium(hexapod):
    placement, contacts, load = _stance(hexapod, *STAIRS)
    structure = build_structure(placement)
    forces, diagnostics = solve_elastic_friction(contacts, load, structure)
    slips = np.array([diagnostics["slip_m"][n] for n in contacts.names])
    block = deflections(structure, contacts, forces, load.reference, slips)
    twist = np.concatenate([block["platform"]["translation_m"], block["platform"]["rotation_rad"]])
    np.testing.assert_allclose(twist, diagnostics["platform_displacement"], rtol=1e-9, atol=1e-15)


# -- the incremental stick-slip computation -------------------------------------------------------
def test_incremental_with_associated_flow_equals_the_convex_program(hexapod):
    """The same structure by load increments (feet sticking until |T| = mu N, then sliding
    along the cone's normal): the convex program's solution, whatever the step count."""
    placement, contacts, load = _stance(hexapod, *STAIRS)
    structure = build_structure(placement)
    convex, _ = solve_elastic_friction(contacts, load, structure)
    for increments in (1, 7, 40):
        stepped, d = solve_stick_slip(contacts, load, structure, increments=increments,
                                      associated=True)  # fmt: skip
        np.testing.assert_allclose(stepped, convex, rtol=0, atol=1e-9 * load.weight_N)
        assert d["contact_states"]["LF"] == "slide"


def test_coulomb_stick_slip_on_the_stairs_and_its_difference(hexapod):
    """Coulomb's law (a sliding foot keeps contact: non-associated) by increments. Its feet are
    in their cones and on the ground, its slips oppose friction; it is path independent under
    this proportional load (1 and 50 steps agree). Against the convex program, measured on the
    README's stairs stance: LF and RF carry 18.06 N instead of 19.76 N, the largest force
    difference is 2.6 % of the weight (the associated flow lifts a sliding foot by mu times its
    0.073 mm slip; the legs' axial stiffness makes that 0.044 mm matter)."""
    placement, contacts, load = _stance(hexapod, *STAIRS)
    coulomb = solve(placement, "stick-slip")
    _inside_cones(coulomb)
    assert coulomb.residual.relative < 1e-12
    states = coulomb.diagnostics["contact_states"]
    assert {n for n, s in states.items() if s == "slide"} == {"LF", "RF"}
    for foot in coulomb.feet:
        s = np.array(coulomb.diagnostics["slip_m"][foot.name])
        if states[foot.name] == "slide":
            assert s[2] == 0.0 and s[:2] @ np.array([foot.T1, foot.T2]) < 0
            assert foot.friction_use == pytest.approx(1.0, abs=1e-9)
    one_step, _ = solve_stick_slip(contacts, load, build_structure(placement), increments=1)
    np.testing.assert_allclose(one_step, coulomb.forces_world, rtol=0, atol=1e-9 * load.weight_N)
    convex = solve(placement, "elastic-friction")
    difference = np.abs(coulomb.forces_world - convex.forces_world).max() / load.weight_N
    assert 0.02 < difference < 0.03  # measured 0.0259 (see the docstring)
    assert pytest.approx(18.059, abs=1e-3) == coulomb.feet[0].N
    assert pytest.approx(19.757, abs=1e-3) == convex.feet[0].N


def test_a_robot_left_on_a_line_of_feet_is_flagged(quadruped):
    """The symmetric quadruped with LF's foothold 0.96 mm high rests on the diagonal LF-RH
    (its centre of mass is on it): the convex program's answer, flagged as a mechanism."""
    placement = place(quadruped, load_terrain("flat"))
    solution = solve(placement, "elastic-friction", foothold_errors={"LF": (0, 0, 0.00096)})
    states = solution.diagnostics["contact_states"]
    assert states == {"LF": "stick", "RF": "lift", "LH": "lift", "RH": "stick"}
    assert solution.diagnostics["mechanism"] is True
    assert solution.residual.relative < 1e-9


def test_coulomb_finds_no_stance_when_the_robot_is_left_on_a_diagonal(capsys):
    """The quadruped with a foothold 0.76 mm high rocks onto the diagonal LF-RH: under the
    convex program's associated flow RF and LH keep 5 N while sliding; with Coulomb's law
    (no dilatancy) they unload completely and the robot balances on two feet, a mechanism.
    stick-slip says so (exit 1, one line); elastic-friction answers."""
    argv = (
        "solve", "quadruped", "--terrain", "flat", "--at", "-0.00669,0.1906", "--yaw", "15.796",
        "--foothold-error", "RH=-0.00046,0.000726,0.000763",
    )  # fmt: skip
    code, out, err = run_cli(capsys, *argv, "--method", "stick-slip")
    assert code == 1 and "Traceback" not in err
    assert "no consistent contact states" in err and len(err.strip().splitlines()) == 1
    code, out, err = run_cli(capsys, *argv, "--method", "elastic-friction")
    assert code == 0, err
    assert out.count("slides") == 2


# -- seeded random stances -------------------------------------------------------------------------
@settings(
    max_examples=40,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.function_scoped_fixture],
)
@given(
    robot=st.sampled_from(["hexapod", "quadruped", "hexapod_compliant"]),
    terrain=st.sampled_from(["flat", "slope-10deg", "wavy", "stairs"]),
    x=st.floats(-0.25, 0.7),
    y=st.floats(-0.2, 0.2),
    yaw=st.floats(-0.5, 0.5),
    foot=st.integers(0, 5),
    error=st.tuples(*[st.floats(-1e-3, 1e-3)] * 3),
)
def test_random_stances(robot, terrain, x, y, yaw, foot, error):
    """On random stances (with a random foothold error): every foot in its cone, equilibrium,
    the associated incremental computation equal to the convex program (1e-9 W), and the
    convex program's complementary energy no larger than that of Coulomb's forces (which are
    admissible for it) when those exist."""
    model = load_robot(robot)
    try:
        placement, contacts, load = _stance(model, terrain, (x, y), yaw)
    except LegforceError:
        return  # unreachable stance
    errors = {contacts.names[foot % len(contacts)]: error}
    structure = build_structure(placement)
    imposed = imposed_displacements(contacts, errors)
    convex, diagnostics = solve_elastic_friction(contacts, load, structure, imposed)
    weight = load.weight_N
    local = contacts.to_contact(convex)
    assert np.all(local[:, 2] >= -1e-9 * weight)
    assert np.all(np.hypot(local[:, 0], local[:, 1]) <= contacts.mu * local[:, 2] + 1e-9 * weight)
    try:
        stepped, _ = solve_stick_slip(
            contacts, load, structure, imposed, increments=3, associated=True
        )
    except AnalysisError:
        # only where the convex program itself leaves the robot balancing on a line of feet
        assert diagnostics["mechanism"]
        return
    np.testing.assert_allclose(stepped, convex, rtol=0, atol=1e-9 * weight)
    problem = elastic_problem(contacts, load, structure, imposed)
    try:
        coulomb, _ = solve_stick_slip(contacts, load, structure, imposed, increments=3)
    except AnalysisError:
        return
    scale = abs(_energy(problem, local)) + 1e-12
    assert _energy(problem, local) <= _energy(problem, contacts.to_contact(coulomb)) + 1e-9 * scale
