"""The tyre friction law (``legforce.wmr.tyre_law``, ``march(..., law="tyre")``): its
invariants at every pose, its limit (a stiff tyre with one wheel fastest is the drive law), the
stall, and the CLI. MuJoCo's comparison: ``tools/compare_wmr_tyre_mujoco.py`` (docs/wmr.md)."""

from __future__ import annotations

import functools

import numpy as np
import pytest
from helpers import state1_contacts

from legforce.cli.app import main as cli_main
from legforce.terrain.stair_profile import StairProfile
from legforce.wmr.design import load_wmr
from legforce.wmr.march import march
from legforce.wmr.tyre_law import TYRE_STIFFNESS_N_PER_M, solve_tyre_forces

STATE_DRIVEN = "tests/data/stair_wmr_state_driven.yaml"
#: the stair of tests/test_wmr_simulate.py: one 150 / 260 mm step
ONE_STEP = StairProfile(0.15, 0.26, 1, 0.8, 0.005)


@functools.cache
def _design():
    return load_wmr("stair_wmr_optimized")


@functools.cache
def _climb(law: str, steps: int = 1, stiffness: float = TYRE_STIFFNESS_N_PER_M):
    profile = StairProfile(0.15, 0.26, steps, 0.8, 0.005)
    options = {"stiffness_N_per_m": stiffness} if law == "tyre" else {}
    return march(_design(), profile, 0.6, law=law, **options)


def test_the_tyre_law_climbs_the_step_where_the_drive_law_drops():
    tyre, drive = _climb("tyre"), _climb("drive")
    assert tyre.climbs, tyre.failure
    assert not drive.climbs and drive.failure.kind == "drop"
    # several wheels roll at once somewhere (the drive law allows one)
    rolling = [len(s.forces.tyre.rolling) for s in tyre.samples if s.forces.tyre is not None]
    assert max(rolling) >= 2 and min(rolling) >= 1


@pytest.mark.parametrize("steps", [1, 3])
@pytest.mark.parametrize("stiffness", [3e3, 3e4, 3e5])
def test_every_tyre_pose_is_consistent_with_its_law(steps, stiffness):
    """Each pose: inside every cone, rolling tyres within mu N, sliding ones at +-mu N on the
    side of their status, deflection F / k_t, the equilibrium's residual at rounding level."""
    climb = _climb("tyre", steps, stiffness)
    assert climb.cone_violations() == []
    design, mu = climb.design, climb.mu
    tol = 1e-8 * design.half_weight
    tyre_poses = 0
    for sample in climb.samples:
        f, tyre = sample.forces, sample.forces.tyre
        if tyre is None:  # a linkage hanging on two supports keeps the seed's forces
            assert sample.contact_set.size == 2
            continue
        tyre_poses += 1
        assert f.residual_N < tol
        assert tyre.margin_N >= -tol
        for j, status in enumerate(tyre.status):
            n, t = f.normal_N[j], f.friction_N[j]
            if status == "roll":
                assert abs(t) <= mu * n + tol
            else:
                assert t == pytest.approx((1 if status == "push" else -1) * mu * n, abs=tol)
        np.testing.assert_allclose(tyre.deflection_m * stiffness, f.friction_N, atol=tol)
    assert tyre_poses > 20


@pytest.mark.parametrize("stiffness", [1e6, 1e9])
def test_a_stiff_tyre_is_the_drive_law_in_state_1(stiffness):
    """State 1 (wheel 1 climbing the riser, the fastest rim): once the springs have wound up,
    wheel 1 rolls and the others slide pushing at +mu N, the drive law's forces to 1e-9 of the
    weight at every state-1 pose of the drive-law march but the contact's own (where the tyres
    start undeflected)."""
    tyre, drive = _climb("tyre", 1, stiffness), _climb("drive")
    tol = 1e-9 * 2 * _design().half_weight
    state1 = [s for s in drive.samples if s.label == "1"]
    assert len(state1) >= 5
    at = {round(s.progress_m, 9): s for s in tyre.samples if s.label == "1"}
    for s in state1[1:]:
        t = at[round(s.progress_m, 9)]
        assert t.forces.tyre.status == ("roll", "push", "push")
        np.testing.assert_allclose(t.forces.normal_N, s.forces.normal_N, atol=tol)
        np.testing.assert_allclose(t.forces.friction_N, s.forces.friction_N, atol=tol)


def test_one_increment_tends_to_the_drive_law_as_the_tyre_stiffens():
    """The solver alone at a drive-law pose: undeflected tyres moved by the rim travel each
    needs over 1 mm of the path (``b_j`` times 1 mm); as ``k_t`` grows the wheel with the
    largest ``b`` rolls, the others push, and the forces converge to the drive law's (whose
    roller is the fastest there)."""
    sample, wheels, normals = state1_contacts(_climb("drive"), ONE_STEP, _design().R)
    f = sample.forces
    assert f.climber == int(np.argmax(f.speeds))
    errors = []
    for k in (1e5, 1e7, 1e9):
        got = solve_tyre_forces(
            _design(), sample.points, wheels, normals, False, 0.6, k, np.zeros(3), 1e-3 * f.speeds
        )
        assert got.tyre.status == ("roll", "push", "push")
        errors.append(
            np.max(np.abs(np.r_[got.normal_N - f.normal_N, got.friction_N - f.friction_N]))
        )
    assert errors[-1] < 1e-9 * 2 * _design().half_weight


def test_the_state_driven_design_stalls_over_the_nosing():
    """The design that MuJoCo stalls over the first nosing (docs/wmr.md): as the pin reaches
    its stop there every tyre would slide, a ``slip`` failure (the stall) on nosing 0."""
    climb = march(load_wmr(STATE_DRIVEN), ONE_STEP, 0.6, law="tyre")
    assert not climb.climbs
    failure = climb.failure
    assert failure.kind == "slip" and "stalls" in failure.detail
    assert str(failure.face) == "nosing 0"
    # the set the pin's stop makes is entered stalled: its pose, the last, is reported
    assert {i for i, *_ in climb.cone_violations()} <= {len(climb.samples) - 1}


def test_cli_reports_the_tyres(capsys):
    args = ["wmr", "climb", "stair_wmr_optimized", "--stair", "stairs", "--steps", "1"]
    code = cli_main([*args, "--friction-law", "tyre", "--tyre-stiffness", "1e4"])
    out = capsys.readouterr().out
    assert code == 0
    assert "tyres (roll | push | brake)" in out and "W1 roll, W2 push, W3 push" in out
    code = cli_main([*args, "--tyre-stiffness", "1e4"])
    assert code == 2


def test_march_rejects_a_bad_stiffness():
    with pytest.raises(ValueError):
        march(_design(), ONE_STEP, 0.6, law="tyre", stiffness_N_per_m=0.0)


def test_the_regularity_screen_judges_as_the_singular_values_do():
    """``_regular`` takes a matrix without its SVD only where ``|M|_F |M^-1|_F`` bounds its
    condition number below 1e12; it must pick exactly the matrices whose singular values pass
    ``sigma_min > 1e-12 sigma_max``, in a stack with well and badly conditioned and exactly
    singular members (which make LU fail for the whole stack)."""
    from legforce.wmr.tyre_law import _regular

    rng = np.random.default_rng(7)
    U, _ = np.linalg.qr(rng.standard_normal((12, 12)))
    V, _ = np.linalg.qr(rng.standard_normal((12, 12)))

    def with_condition(cond: float) -> np.ndarray:
        return U @ np.diag(np.geomspace(1.0, 1.0 / cond, 12)) @ V.T

    conditions = [1.0, 1e3, 1e11, 5e11, 2e12, 1e14, 1e17]
    stack = np.array([with_condition(c) for c in conditions])

    def by_svd(matrices):
        sigma = np.linalg.svd(matrices, compute_uv=False)
        return np.flatnonzero(sigma[:, -1] > 1e-12 * sigma[:, 0])

    assert _regular(stack).tolist() == by_svd(stack).tolist() == [0, 1, 2, 3]
    singular = stack.copy()
    singular[5] = 0.0  # LU fails on the stack: every member judged by its singular values
    singular[5, 0, 0] = 1.0
    assert _regular(singular).tolist() == by_svd(singular).tolist() == [0, 1, 2, 3]
