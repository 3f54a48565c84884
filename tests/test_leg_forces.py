"""Leg mechanism kinetostatics with inertia (seed 001 eqs. (28)-(30)): the power balance, every
body's equilibrium, the batched systems equal to the planar assembler's, a leg at rest equals
pure statics, slip flags."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from legforce.leg.kinematics import solve_kinematics
from legforce.leg.kinetostatics import batched_system, instant_system, solve_forces
from legforce.leg.model import leg_from_dict
from legforce.leg.step import analyse_step
from tests.leg_fixtures import DRIVES, TERRAINS, drive_leg, ground, leg_data, make_leg


def _kin(leg, terrain, n=41):
    return solve_kinematics(leg, ground(terrain), np.linspace(0.0, leg.duration, n))


@pytest.mark.parametrize("terrain", TERRAINS)
@pytest.mark.parametrize("joints", DRIVES)
def test_power_balance(terrain, joints):
    """Drive power (one or two drives) + the hip's power = d/dt (kinetic + potential energy);
    P does no work. With a hip load the hip's power is R01 . v_A with R01_y the known one."""
    leg = drive_leg(joints)
    f = solve_forces(leg, _kin(leg, terrain))
    scale = np.max(np.abs(f.drive_power) + np.abs(f.hip_power) + np.abs(f.energy_rate))
    assert np.max(np.abs(f.power_residual)) <= 1e-8 * scale


def test_energy_rate_matches_finite_differences_of_the_energy():
    """The energy rate of the balance, against a central difference of KE + PE (independent of
    the accelerations)."""
    leg = make_leg()
    g = ground("flat")
    t = np.linspace(0.05, 0.45, 9)
    h = 1e-5
    f = solve_forces(leg, solve_kinematics(leg, g, t))
    lo = solve_forces(leg, solve_kinematics(leg, g, t - h))
    hi = solve_forces(leg, solve_kinematics(leg, g, t + h))
    energy = lambda r: r.kinetic_energy + r.potential_energy  # noqa: E731
    fd = (energy(hi) - energy(lo)) / (2 * h)
    assert np.max(np.abs(fd - f.energy_rate)) <= 1e-7 * np.max(np.abs(f.energy_rate))


@pytest.mark.parametrize("terrain", TERRAINS)
@pytest.mark.parametrize("joints", DRIVES)
def test_every_body_in_equilibrium(terrain, joints):
    leg = drive_leg(joints)
    for method in ("batched", "planar"):
        f = solve_forces(leg, _kin(leg, terrain), method=method)
        assert np.max(np.abs(f.body_residual) / f.residual_scale[:, None, :]) <= 1e-12


@pytest.mark.parametrize("joints", DRIVES)
def test_batched_systems_equal_the_planar_assembler(joints):
    leg = drive_leg(joints)
    kin = _kin(leg, "stairs", 13)
    A, b, unknowns = batched_system(leg, kin)
    for i in range(kin.t.size):
        system = instant_system(leg, kin, i)
        Ai, bi, names, equations = system.assemble()
        assert names == unknowns
        assert equations == [f"{n}.{e}" for n in ("AB", "BC", "foot") for e in ("Fx", "Fy", "M")]
        assert np.allclose(A[i], Ai, rtol=0, atol=1e-13 * np.max(np.abs(Ai)))
        assert np.allclose(b[i], bi, rtol=0, atol=1e-13 * np.max(np.abs(bi)))
    batched = solve_forces(leg, kin)
    planar = solve_forces(leg, kin, method="planar")
    for name in ("N", "T", "drives", "R01", "R12", "R32"):
        x, y = getattr(batched, name), getattr(planar, name)
        assert np.allclose(x, y, rtol=0, atol=1e-11 * np.max(np.abs(y))), name


@pytest.mark.parametrize("joints", DRIVES)
def test_leg_at_rest_equals_pure_statics(joints):
    leg = drive_leg(joints, hip={"x": "0", "y": 0.40}, drive__phi1=-1.3)
    kin = _kin(leg, "slope-10deg", 5)
    assert np.max(np.abs(kin.dphi)) == 0.0 and np.max(np.abs(kin.ddphi)) == 0.0
    dynamic = solve_forces(leg, kin)
    static = solve_forces(leg, kin, inertia=False)
    for name in ("N", "T", "drives", "R01", "R12", "R32"):
        assert np.array_equal(getattr(dynamic, name), getattr(static, name)), name
    # the whole leg: hip force + ground force balance the weights
    weight = leg.gravity * sum(b.mass for b in leg.links)
    ground_force = static.N * kin.normal + static.T * kin.tangent
    total = static.R01 + ground_force
    assert np.allclose(total[0], 0.0, atol=1e-12 * weight)
    assert np.allclose(total[1], weight, rtol=1e-13)


@pytest.mark.parametrize("joints", [("A", "B"), ("A", "C"), ("B", "C")])
@pytest.mark.parametrize("load_n", [0.0, 49.05, 400.0])
def test_leg_at_rest_on_flat_ground_carries_the_hip_load(joints, load_n):
    """Closed form of the whole leg's balance on flat ground (normal +y, tangent +x), at rest:
    vertical, N = hip load + the leg's weight; horizontal, T = -R01_x; both methods."""
    leg = drive_leg(joints, load_n, hip={"x": "0", "y": 0.40}, drive__phi1=-1.3)
    kin = _kin(leg, "flat", 5)
    assert np.array_equal(kin.normal, np.tile([[0.0], [1.0]], (1, 5)))
    weight = leg.gravity * sum(b.mass for b in leg.links)
    for method in ("batched", "planar"):
        f = solve_forces(leg, kin, method=method)
        assert np.all(f.R01[1] == -load_n)
        assert np.allclose(f.N, load_n + weight, rtol=1e-12, atol=0.0)
        assert np.allclose(f.T, -f.R01[0], rtol=0.0, atol=1e-12 * (load_n + weight))
        assert np.max(np.abs(f.body_residual) / f.residual_scale[:, None, :]) <= 1e-12
        assert f.drives.shape == (2, 5) and f.drive_joints == joints


def test_hip_load_reaches_the_ground_along_the_step():
    """Moving, on flat ground: the ground carries the hip load plus the leg's weight and
    inertia, N = hip load + sum m_j (g + a_Gj,y), exactly (the whole leg's vertical balance)."""
    leg = make_leg()
    assert leg.hip_load_N == pytest.approx(49.05) and leg.drive_joints == ("A", "B")
    kin = _kin(leg, "flat")
    f = solve_forces(leg, kin)
    _, _, acc = kin.com(leg)
    expected = leg.hip_load_N + sum(
        b.mass * (leg.gravity + acc[j][1]) for j, b in enumerate(leg.links)
    )
    assert np.allclose(f.N, expected, rtol=1e-12, atol=0.0)
    one = solve_forces(drive_leg(("A",)), kin)
    assert np.min(f.N - one.N) > 40.0  # without the hip load the hip carries it, not the foot


def test_moving_leg_differs_from_statics():
    """The inertia loads matter at the shipped speed (the test above is not vacuous)."""
    leg = make_leg()
    kin = _kin(leg, "flat")
    d = solve_forces(leg, kin).N - solve_forces(leg, kin, inertia=False).N
    assert np.max(np.abs(d)) > 0.1


@pytest.mark.parametrize("terrain", TERRAINS)
def test_slip_flags_follow_the_margin(terrain):
    leg = make_leg()
    r = analyse_step(leg, ground(terrain), instants=61)
    margin = leg.mu * r.forces.N - np.abs(r.forces.T)
    assert np.array_equal(r.slips, margin < 0)
    assert np.array_equal(r.lifts_off, r.forces.N <= 0)
    s = r.summary()
    assert s["slips"] == bool(np.any(margin < 0))
    assert s["min_slip_margin_N"] == pytest.approx(np.min(margin), rel=1e-15)


def test_json_lets_an_independent_check_rebuild_every_body_balance():
    """From the JSON only (points, angles and rates, masses, forces): Newton-Euler for each body,
    accelerations rebuilt from the hip's and the angles' derivatives (eqs. (28)-(30))."""
    leg = make_leg()
    data = analyse_step(leg, ground("slope-10deg"), instants=11).to_json()
    g = data["gravity"]
    bodies = data["bodies"]

    def perp(v):
        return np.array([-v[1], v[0]])

    for row in data["instants"]:
        phi, dphi, ddphi = (np.array(row[k]) for k in ("phi", "dphi", "ddphi"))
        e = [np.array([np.cos(p), np.sin(p)]) for p in phi]
        a_A = np.array(row["ddA"])
        a_B = a_A + bodies[0]["length_m"] * (ddphi[0] * perp(e[0]) - dphi[0] ** 2 * e[0])
        a_C = a_B + bodies[1]["length_m"] * (ddphi[1] * perp(e[1]) - dphi[1] ** 2 * e[1])
        normal = np.array(row["normal"])
        ground_force = row["N"] * normal + row["T"] * np.array([normal[1], -normal[0]])
        R01, R12, R32 = (np.array(row[k]) for k in ("R01", "R12", "R32"))
        origins = {
            "AB": (np.array(row["A"]), a_A),
            "BC": (np.array(row["B"]), a_B),
            "foot": (np.array(row["C"]), a_C),
        }
        # forces on each body: (force, point)
        pins = {
            "AB": [(R01, row["A"]), (-R12, row["B"])],
            "BC": [(R12, row["B"]), (R32, row["C"])],
            "foot": [(-R32, row["C"]), (ground_force, row["P"])],
        }
        couples = {"AB": 0.0, "BC": 0.0, "foot": 0.0}
        drives = row["drives"]
        assert set(drives) == {"M01", "M12"}  # the shipped leg: hip and knee driven
        couples["AB"] += drives.get("M01", 0.0) - drives.get("M12", 0.0)  # M01 from the hip
        couples["BC"] += drives.get("M12", 0.0) - drives.get("M23", 0.0)  # M12 on BC from AB
        couples["foot"] += drives.get("M23", 0.0)  # M23 on the foot from BC
        assert R01[1] == -data["hip_load"]["vertical_N"]
        for j, body in enumerate(bodies):
            name = body["name"]
            origin, a_origin = origins[name]
            G = np.array(row["G"][name])
            r = G - origin
            assert np.allclose(np.hypot(*r), np.hypot(*body["com_local_m"]), atol=1e-14)
            a_G = a_origin + ddphi[j] * perp(r) - dphi[j] ** 2 * r
            m = body["mass_kg"]
            total = sum(f for f, _ in pins[name]) + np.array([0.0, -m * g])
            scale = sum(np.abs(f).sum() for f, _ in pins[name]) + m * g
            assert np.allclose(total, m * a_G, rtol=0, atol=1e-12 * scale), name
            moment = (
                sum(
                    (np.asarray(p) - G)[0] * f[1] - (np.asarray(p) - G)[1] * f[0]
                    for f, p in pins[name]
                )
                + couples[name]
            )
            assert moment == pytest.approx(body["inertia_kg_m2"] * ddphi[j], abs=1e-12 * scale)


settings_ = settings(max_examples=15, deadline=None, derandomize=True)


@settings_
@given(
    masses=st.lists(st.floats(0.1, 3.0), min_size=3, max_size=3),
    coms=st.lists(st.floats(-0.05, 0.1), min_size=6, max_size=6),
    inertias=st.lists(st.floats(1e-4, 1e-2), min_size=3, max_size=3),
)
def test_power_balance_for_any_mass_distribution(masses, coms, inertias):
    data = leg_data()
    for j, key in enumerate(("AB", "BC", "foot")):
        data[key]["mass"] = masses[j]
        data[key]["com"] = coms[2 * j : 2 * j + 2]
        data[key]["inertia"] = inertias[j]
    leg = leg_from_dict(data)
    f = solve_forces(leg, _kin(leg, "slope-10deg", 17))
    scale = np.max(np.abs(f.drive_power) + np.abs(f.hip_power) + np.abs(f.energy_rate))
    assert np.max(np.abs(f.power_residual)) <= 1e-8 * scale
    assert np.max(np.abs(f.body_residual) / f.residual_scale[:, None, :]) <= 1e-12
