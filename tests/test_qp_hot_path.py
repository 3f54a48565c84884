"""The QP hot path (preallocated buffers, native daqp / quadprog) against a plain construction.

The reference below assembles the same QP foot by foot and facet by facet into fresh arrays,
calls the backends directly and repeats the friction bisection and the infeasibility report on
the backends' answers. The optimised path must give the same forces to 1e-12 of the weight; its
least friction scale (proved by :mod:`legforce.forces.certificate`, not by the backends) must
lie within the reference bisection's tolerance of the reference's, and its report must name the
same feet.
"""

from __future__ import annotations

import numpy as np
import pytest

from legforce import InfeasibleError, load_terrain, place
from legforce.beams.structure import skew
from legforce.forces import QpOptions, contact_set, installed_solvers, stance_load
from legforce.forces.distribute import torque_limits
from legforce.forces.qp import TorqueLimits, solve_qp
from legforce.terrain.plane import Plane, normal_from_slope
from legforce.terrain.surface import FrictionMap

NATIVE = [s for s in ("daqp", "quadprog") if s in installed_solvers()]
pytestmark = pytest.mark.skipif(not NATIVE, reason="neither daqp nor quadprog installed")


#: the reference bisection's relative tolerance, and its floor (no friction needed)
BISECTION_TOL = 1e-9
BISECTION_FLOOR = 1e-9


def plane(slope_deg: float, azimuth_deg: float, mu: float) -> Plane:
    return Plane(
        name="plane",
        friction=FrictionMap(mu),
        point=np.zeros(3),
        unit_normal=normal_from_slope(slope_deg, azimuth_deg),
    )


# -- the reference: fresh arrays, loops over feet and facets --------------------------------------
def reference_problem(contacts, load, options: QpOptions, scale: float):
    """(M, rhs, q): rows 0-5 ``M x = rhs``, the others ``M x >= rhs``; cost ``x^T x / 2 + q x``."""
    n, k, weight = len(contacts), options.facets, load.weight_N
    R = contacts.rotations
    equilibrium = np.zeros((6, 3 * n))
    for i in range(n):
        lever = contacts.points[i] - load.reference
        equilibrium[:3, 3 * i : 3 * i + 3] = R[i]
        equilibrium[3:, 3 * i : 3 * i + 3] = skew(lever) @ R[i]
    rows, rhs = [equilibrium], [np.concatenate([load.force, load.moment]) / -weight]
    cos, sin = np.cos(2 * np.pi * np.arange(k) / k), np.sin(2 * np.pi * np.arange(k) / k)
    shrink = np.cos(np.pi / k) if options.cone == "inner" else 1.0
    friction = np.zeros((n * k, 3 * n))
    for i in range(n):
        for j in range(k):
            friction[i * k + j, 3 * i : 3 * i + 3] = (
                -cos[j],
                -sin[j],
                shrink * scale * contacts.mu[i],
            )
    rows.append(friction)
    rhs.append(np.zeros(n * k))
    normal = np.zeros((n, 3 * n))
    normal[np.arange(n), 3 * np.arange(n) + 2] = 1.0
    rows.append(normal)
    rhs.append(np.full(n, options.normal_min_N / weight))
    if options.normal_max_N is not None:
        rows.append(-normal)
        rhs.append(np.full(n, -options.normal_max_N / weight))
    limits = options.torque_limits
    if limits is not None:
        local = np.hstack(
            [limits.jacobian_T[:, 3 * i : 3 * i + 3] @ R[i] for i in range(n)]
        )  # torques of the contact-frame components
        rows += [local, -local]
        rhs += [(limits.tau_0 - limits.limit) / weight, (-limits.tau_0 - limits.limit) / weight]
    q = np.zeros(3 * n)
    if options.objective == "closest":
        reference = np.einsum("nji,nj->ni", R, options.reference_forces)
        q = -reference.ravel() / weight
    return np.vstack(rows), np.concatenate(rhs), q


def reference_solve(contacts, load, options: QpOptions, scale: float):
    """World forces (n, 3) or ``None`` (infeasible), the backend called directly."""
    M, rhs, q = reference_problem(contacts, load, options, scale)
    P = np.eye(M.shape[1])
    if options.solver == "daqp":
        import daqp

        upper = np.full(len(rhs), 1e30)
        upper[:6] = rhs[:6]
        sense = np.zeros(len(rhs), dtype=np.intc)
        sense[:6] = 5
        x, _, exitflag, _ = daqp.solve(P, q, M, upper, rhs, sense, primal_tol=1e-12)
        if exitflag <= 0:
            return None
    else:
        import quadprog

        try:
            x = quadprog.solve_qp(P, -q, M.T, rhs, 6)[0]
        except ValueError:
            return None
    return np.einsum("nij,nj->ni", contacts.rotations, x.reshape(-1, 3) * load.weight_N)


def reference_scale(contacts, load, options: QpOptions, upper: float):
    """Smallest common friction factor with a feasible QP, by bisection, and the forces of the
    last feasible solve (``None``: none); stops at the floor where no friction is needed."""
    forces = reference_solve(contacts, load, options, upper)
    if forces is None:
        return None
    low, high = 0.0, upper
    while high - low > BISECTION_TOL * high and high > BISECTION_FLOOR:
        mid = 0.5 * (low + high)
        trial = reference_solve(contacts, load, options, mid)
        if trial is None:
            low = mid
        else:
            high, forces = mid, trial
    return high, forces


def reference_infeasible(contacts, load, options: QpOptions):
    """(feet at their cone limit, least friction scale) by the reference bisection (on the
    backend's answers), or ``None`` where even 1e3 times the friction is infeasible."""
    relaxed = QpOptions(**{**options.__dict__, "objective": "min-force"})
    found = reference_scale(contacts, load, relaxed, upper=1e3)
    if found is None:
        return None
    scale, forces = found
    local = np.einsum("nji,nj->ni", contacts.rotations, forces)
    k = options.facets
    angles = 2 * np.pi * np.arange(k) / k
    along = local[:, :1] * np.cos(angles) + local[:, 1:2] * np.sin(angles)
    shrink = np.cos(np.pi / k) if options.cone == "inner" else 1.0
    use = along.max(axis=1) / (shrink * contacts.mu * local[:, 2])
    tied = np.flatnonzero(use >= use.max() * (1 - 1e-5))
    return [contacts.names[i] for i in tied], scale


def reference_qp(contacts, load, options: QpOptions):
    """(forces, friction scale) of the reference, or ("infeasible", report)."""
    if options.objective == "min-friction":
        found = reference_scale(contacts, load, options, upper=1.0)
        if found is None:
            return "infeasible", reference_infeasible(contacts, load, options)
        scale, forces = found
        return forces, scale
    forces = reference_solve(contacts, load, options, 1.0)
    if forces is None:
        return "infeasible", reference_infeasible(contacts, load, options)
    return forces, None


#: the proved least friction scale against the reference bisection's (relative): both brackets
SCALE_RTOL = 1e-6


def assert_same_as_reference(contacts, load, options: QpOptions) -> None:
    expected = reference_qp(contacts, load, options)
    if isinstance(expected[0], str):
        with pytest.raises(InfeasibleError) as info:
            solve_qp(contacts, load, options)
        report = expected[1]
        if report is None:
            assert "even with unlimited friction" in str(info.value)
            return
        feet, scale = report
        low, high = info.value.friction_scale
        assert low < high and high == pytest.approx(scale, rel=SCALE_RTOL)
        message = str(info.value)
        assert message.startswith(
            f"the stance is infeasible with the given friction ({options.cone}"
        )
        named = message.split(": ", 1)[1].split(";")[0]
        assert all(foot in named for foot in feet), (named, feet)
        return
    forces, diagnostics = solve_qp(contacts, load, options)
    if expected[1] is None:
        np.testing.assert_allclose(forces, expected[0], rtol=0, atol=1e-12 * load.weight_N)
        return
    scale = diagnostics["friction_scale"]
    assert scale == pytest.approx(expected[1], rel=SCALE_RTOL, abs=2 * BISECTION_FLOOR)
    assert diagnostics["friction_scale_proved_infeasible"] < scale
    # the forces at the proved scale are the backend's there (where it answers), to the bit
    at_scale = reference_solve(contacts, load, options, scale)
    if at_scale is not None and "fallback" not in diagnostics:
        np.testing.assert_allclose(forces, at_scale, rtol=0, atol=1e-12 * load.weight_N)


# -- the tests ------------------------------------------------------------------------------------
STANCES = [
    (0.0, 0.0, 0.6, 0.0),
    (8.0, 30.0, 0.7, 1.0),
    (17.0, -120.0, 0.5, -2.0),
    (20.0, 75.0, 0.9, 2.5),
    (14.0, 75.0, 0.3, 2.5),
]


@pytest.fixture(scope="module")
def plane_stances(hexapod):
    out = []
    for slope, azimuth, mu, yaw in STANCES:
        placement = place(hexapod, plane(slope, azimuth, mu), yaw_rad=yaw)
        out.append((contact_set(placement), stance_load(placement)))
    return out


@pytest.mark.parametrize("solver", NATIVE)
@pytest.mark.parametrize("cone", ["inner", "outer"])
@pytest.mark.parametrize("objective", ["min-force", "min-friction", "closest"])
def test_hot_path_matches_the_plain_construction_on_planes(plane_stances, solver, cone, objective):
    rng = np.random.default_rng(7)
    for contacts, load in plane_stances:
        extra = {}
        if objective == "closest":
            share = np.array([0.0, 0.0, load.weight_N / len(contacts)])
            extra["reference_forces"] = share + rng.normal(
                scale=0.1 * share[2], size=(len(contacts), 3)
            )
        options = QpOptions(solver=solver, cone=cone, objective=objective, **extra)
        assert_same_as_reference(contacts, load, options)


@pytest.mark.parametrize("solver", NATIVE)
@pytest.mark.parametrize("terrain", ["wavy", "stairs", "rubble", "saddle"])
def test_hot_path_matches_the_plain_construction_on_terrains(hexapod, solver, terrain):
    """Uneven ground: a different frame, friction and lever arm at every foot."""
    placement = place(hexapod, load_terrain(terrain))
    contacts, load = contact_set(placement), stance_load(placement)
    for cone, facets, bounds in (
        ("inner", 8, {}),
        ("outer", 4, {"normal_min_N": 0.14 * load.weight_N}),
        ("inner", 16, {"normal_max_N": 0.2 * load.weight_N}),
    ):
        for objective in ("min-force", "min-friction"):
            options = QpOptions(
                solver=solver, cone=cone, facets=facets, objective=objective, **bounds
            )
            assert_same_as_reference(contacts, load, options)


@pytest.mark.parametrize("solver", NATIVE)
@pytest.mark.parametrize("cone", ["inner", "outer"])
def test_infeasible_message_matches_the_plain_construction(hexapod, solver, cone):
    """35 deg plane, mu 0.4: the message names the friction needed, as the reference does."""
    placement = place(hexapod, plane(35.0, 20.0, 0.4), keep_joints=True)
    contacts, load = contact_set(placement), stance_load(placement)
    for objective in ("min-force", "min-friction"):
        options = QpOptions(solver=solver, cone=cone, objective=objective)
        expected = reference_qp(contacts, load, options)
        assert expected[0] == "infeasible" and expected[1] is not None
        assert_same_as_reference(contacts, load, options)


@pytest.mark.parametrize("solver", NATIVE)
def test_torque_rows_match_the_plain_construction(hexapod, solver):
    placement = place(hexapod, plane(10.0, 40.0, 0.7))
    contacts, load = contact_set(placement), stance_load(placement)
    limits = torque_limits(placement, contacts)
    free, _ = solve_qp(contacts, load, QpOptions(solver=solver))
    tau = limits.tau_0 - limits.jacobian_T @ free.ravel()
    tight = TorqueLimits(
        limits.names, limits.jacobian_T, limits.tau_0, np.full(len(tau), 0.9 * np.abs(tau).max())
    )
    options = QpOptions(solver=solver, torque_limits=tight)
    assert_same_as_reference(contacts, load, options)
    forces, _ = solve_qp(contacts, load, options)
    assert np.abs(tight.tau_0 - tight.jacobian_T @ forces.ravel()).max() <= tight.limit[0] * (
        1 + 1e-9
    )


def test_reused_buffers_leave_nothing_behind(plane_stances):
    """Alternating stances, objectives, bounds and backends on the same buffers: every answer
    equals the reference, so no entry of an earlier call survives into a later one."""
    first, second = plane_stances[1], plane_stances[3]
    # an uneven reference (foot 0 unloaded) and a lower normal bound that binds on its answer
    uneven = np.tile([0.0, 0.0, second[1].weight_N / 5], (6, 1))
    uneven[0, 2] = 0.0
    closest = QpOptions(solver=NATIVE[-1], objective="closest", reference_forces=uneven)
    free, _ = solve_qp(*second, closest)
    normal = second[0].to_contact(free)[:, 2]
    bounded = QpOptions(
        **{**closest.__dict__, "normal_min_N": 0.5 * (normal.min() + normal.mean())}
    )
    sequence = [
        (first, QpOptions(solver=NATIVE[0], objective="closest", reference_forces=uneven)),
        (second, bounded),
        (first, QpOptions(solver=NATIVE[-1])),
        (second, closest),
        (second, QpOptions(solver=NATIVE[0], cone="outer")),
        (first, QpOptions(solver=NATIVE[0], objective="min-friction")),
        (first, QpOptions(solver=NATIVE[0])),
    ]
    for (contacts, load), options in sequence * 2:
        assert_same_as_reference(contacts, load, options)
    forces, _ = solve_qp(*second, bounded)
    assert np.abs(forces - free).max() > 1e-3 * second[1].weight_N  # the bound binds
