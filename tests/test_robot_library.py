"""The robot library (``robots/library/``, ``pip install legforce[robots]``): every library robot,
as shipped, placed on flat and slope-10deg ground, solved by every force method, checked
against independent identities (equilibrium of the Pinocchio weight, Pinocchio's RNEA torques,
the soles on the terrain), its stability margins computed, and a short wave gait on flat ground.

Skipped, with the reason, when the example-robot-data package is not installed (it is ~130 MB,
so it is in the ``robots`` extra, not in the ``test`` extra). The not-installed path (one line,
exit 2, naming the extra) is tested always, with the package hidden.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from helpers import run_cli, run_installed

from legforce import load_robot, load_terrain
from legforce.core.library import data_package_available, list_library
from legforce.forces import solve
from legforce.gait import analyse_gait
from legforce.gait.plan import GaitParameters
from legforce.stability.margins import stance_stability
from legforce.stance.placement import place

LIBRARY = list_library()
METHODS = ("flexibility", "stiffness", "qp")
INSTALLED = data_package_available("example-robot-data")
needs_package = pytest.mark.skipif(
    not INSTALLED,
    reason="example-robot-data is not installed (pip install legforce[robots]): the library "
    "robots' URDFs are in it",
)


def test_the_library_holds_the_ten_robots():
    assert set(LIBRARY) >= {"solo12", "solo8", "anymal_b", "anymal_c", "go1", "go2", "a1", "b1"}
    assert set(LIBRARY) >= {"hyq", "laikago"}


def rnea_at_soles(robot, solution, placement) -> np.ndarray:
    """Generalised forces by Pinocchio's RNEA (zero velocity and acceleration) with each foot
    force, world axes, applied at its sole (the contact point) as an external force expressed
    in the foot's parent joint frame: independent of legforce's ``g(q) - sum J^T f``."""
    model, data = robot.model, robot.model.createData()
    pin.framesForwardKinematics(model, data, placement.q)
    soles = {f.name: f.position for f in placement.feet}
    fext = [pin.Force.Zero() for _ in range(model.njoints)]
    for foot, force in zip(solution.feet, solution.forces_world, strict=True):
        joint = model.frames[robot.foot(foot.name).frame_id].parentJoint
        point = soles[foot.name]
        fext[joint] += data.oMi[joint].actInv(pin.Force(force, np.cross(point, force)))
    zero = np.zeros(model.nv)
    return pin.rnea(model, data, placement.q, zero, zero, fext)


@pytest.fixture(scope="module", params=LIBRARY)
def library_robot(request):
    if not INSTALLED:
        pytest.skip(
            "example-robot-data is not installed (pip install legforce[robots]): the library "
            "robots' URDFs are in it"
        )
    with pytest.warns(UserWarning, match="estimate"):  # the sections are estimates: said once
        return load_robot(request.param)


@needs_package
@pytest.mark.parametrize("terrain", ["flat", "slope-10deg"])
def test_place_solve_every_method_equals_rnea(library_robot, terrain):
    robot = library_robot
    surface = load_terrain(terrain)
    placement = place(robot, surface)
    for foot in placement.feet:  # the soles (not the frame origins) on the terrain
        assert abs(surface.signed_distance(foot.position)) < 1e-9, (robot.name, foot.name)
    weight = robot.mass * float(np.linalg.norm(surface.gravity))
    for method in METHODS:
        solution = solve(placement, method)
        assert solution.residual.force_N <= 1e-9 * weight, (robot.name, method)
        # equilibrium checked independently: the forces sum to minus the Pinocchio weight
        total = np.sum(solution.forces_world, axis=0)
        np.testing.assert_allclose(total, -robot.mass * surface.gravity, rtol=0, atol=1e-9 * weight)
        rnea = rnea_at_soles(robot, solution, placement)
        tau = np.array([solution.joint_torques[n] for n in robot.joint_names])
        np.testing.assert_allclose(rnea[6:], tau, rtol=0, atol=1e-8)  # N m
        assert np.abs(rnea[:6]).max() <= 1e-9 * weight  # the base balances (RNEA's own)


@needs_package
def test_stability_and_a_short_wave_gait(library_robot):
    robot = library_robot
    flat = load_terrain("flat")
    report = stance_stability(place(robot, flat))
    assert report.stable and len(report.polygon_feet) == 4
    assert all(np.isfinite(m.value) for m in report.margins.values())
    # a short wave gait: steps scaled to the robot (a tenth of the fore-aft foot spread)
    feet = np.array([f.position for f in place(robot, flat).feet])
    spread = float(np.ptp(feet[:, 0]))
    params = GaitParameters(
        step_length=0.1 * spread, step_height=0.05 * spread, instants=4, cycles=1
    )
    instants = analyse_gait(robot, flat, "wave", params, method="qp")
    assert len(instants) == 4
    failed = [(i.time, i.flags) for i in instants if i.placement is None or i.flags]
    assert failed == [], (robot.name, failed)
    weight = robot.mass * 9.81
    assert all(i.residual <= 1e-9 * weight for i in instants)
    for instant in instants:
        for foot in instant.placement.support_contacts:
            assert abs(flat.signed_distance(foot.position)) < 1e-9


@needs_package
def test_cli_solve_go1_on_wavy_and_robots_lists_the_library(capsys):
    done = run_installed("solve", "go1", "--terrain", "wavy")  # a fresh interpreter, as a user
    code, out, err = done.returncode, done.stdout, done.stderr
    assert code == 0, err
    assert "sections estimated" in err  # the CLI shows the estimate warning
    assert all(leg in out for leg in ("LF", "RF", "LH", "RH"))
    code, out, _ = run_cli(capsys, "robots")
    assert code == 0
    assert f"robot library ({len(LIBRARY)} robots, all installed)" in out


def test_library_robot_without_the_package_one_line_exit_2(capsys, monkeypatch):
    """The data package hidden (as when the extra is not installed): one line naming the
    extra, exit 2; ``legforce robots`` says which are not installed."""
    from importlib import metadata

    real = metadata.distribution

    def hidden(name):
        if name == "example-robot-data":
            raise metadata.PackageNotFoundError(name)
        return real(name)

    monkeypatch.setattr(metadata, "distribution", hidden)
    code, out, err = run_cli(capsys, "solve", "go1", "--terrain", "wavy")
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and "pip install legforce[robots]" in err
    code, out, _ = run_cli(capsys, "robots")
    assert code == 0 and f"not installed: {LIBRARY[0]}, {LIBRARY[1]}" in out
    main_list = out.split("\nrobot library")[0].splitlines()
    go1 = next(line for line in main_list if line.startswith("go1 "))
    assert go1.split(None, 2)[2].startswith("[not installed] ")  # marked in the main list, first
    assert all(len(line) <= 100 for line in main_list)
    hexapod = next(line for line in main_list if line.startswith("hexapod "))
    assert "not installed" not in hexapod


def test_fixed_joint_with_a_zero_axis_is_accepted_a_moving_one_refused(tmp_path, capsys):
    """Go2's URDF gives its fixed foot joints ``<axis xyz="0 0 0"/>`` (unused by a fixed
    joint): accepted, the same forces as without it; a revolute joint's zero axis is refused."""
    from pathlib import Path

    from helpers import shipped, write_yaml

    urdf = (Path(__file__).resolve().parent.parent / "robots" / "minipod.urdf").read_text()
    fixed = '<joint name="FL_foot_fixed" type="fixed">'
    assert fixed in urdf
    data = dict(shipped("robots", "minipod"), urdf="robot.urdf")
    (tmp_path / "robot.urdf").write_text(urdf.replace(fixed, fixed + '<axis xyz="0 0 0"/>'))
    zero_axis = load_robot(write_yaml(tmp_path / "robot.yaml", data))
    reference = load_robot("minipod")
    flat = load_terrain("flat")
    a, b = solve(place(zero_axis, flat), "qp"), solve(place(reference, flat), "qp")
    np.testing.assert_allclose(a.forces_world, b.forces_world, rtol=0, atol=1e-9)
    knee = '<axis xyz="0 1 0"/>'
    start = urdf.index('<joint name="FL_knee"')
    moving = urdf[:start] + urdf[start:].replace(knee, '<axis xyz="0 0 0"/>', 1)
    (tmp_path / "robot.urdf").write_text(moving)
    code, _, err = run_cli(capsys, "place", str(tmp_path / "robot.yaml"), "--terrain", "flat")
    assert code == 2 and err.count("\n") == 1 and "expected a non-zero axis" in err
