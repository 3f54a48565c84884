"""Every library robot (parametrised over ``list_library()``: robots added later are covered) on
flat, slope-10deg, wavy and stairs: placed, solved by every force method, reported through the
CLI, and walking a short wave gait, each figure checked by an independent computation:

* the soles: from Pinocchio's foot frame, the sidecar's sole offset (read from the YAML, not
  from legforce's model) and the terrain's normal at the point nearest the frame origin; a
  support foot's sole on the terrain and its ball tangent to it (the frame origin ``r`` from the
  terrain) to 1e-9 m, a swing foot's ball clear of the terrain;
* equilibrium: the foot forces sum to minus Pinocchio's weight, to 1e-9 of the weight;
* the joint torques: Pinocchio's RNEA with each foot force applied at the independent sole, to
  1e-8 N m, and RNEA's base wrench balanced to 1e-9 of the weight.

On the stairs each robot stands where a climb starts: the front feet mid-way along the first
tread (the nominal stance's front-foot offset from the feet's centroid gives ``--at``), the hind
feet on the floor or a lower tread. Skipped, with the reason, without example-robot-data.
"""

from __future__ import annotations

import json
import math
import warnings

import numpy as np
import pinocchio as pin
import pytest
import yaml
from helpers import run_cli, shipped

from legforce import load_robot, load_terrain
from legforce.core.library import data_dir, data_package_available, list_library
from legforce.forces import solve
from legforce.gait import analyse_gait
from legforce.gait.plan import GaitParameters, plan_gait
from legforce.stance.footholds import planar_feet
from legforce.stance.placement import feet_in_base, place

LIBRARY = list_library()
TERRAINS = ("flat", "slope-10deg", "wavy", "stairs")
METHODS = ("flexibility", "stiffness", "qp", "elastic-friction")
INSTALLED = data_package_available("example-robot-data")
REASON = (
    "example-robot-data is not installed (pip install legforce[robots]): the library robots' "
    "URDFs are in it"
)
pytestmark = pytest.mark.skipif(not INSTALLED, reason=REASON)
SOLE_TOL_M = 1e-9
TORQUE_TOL_NM = 1e-8
EQUILIBRIUM_REL = 1e-9


@pytest.fixture(scope="module", params=LIBRARY)
def robot(request):
    with pytest.warns(UserWarning, match="estimate"):  # the sections are estimates: said once
        return load_robot(request.param)


def sidecar_feet(name: str) -> dict[str, tuple[str, float]]:
    """Foot name -> (URDF frame, sole offset [m]) as the sidecar writes them (``radius`` or
    ``offset``; 0 for neither)."""
    text = (data_dir("robots") / "library" / f"{name}.yaml").read_text(encoding="utf-8")
    feet = yaml.safe_load(text)["feet"]
    return {f["name"]: (f["frame"], float(f.get("radius") or f.get("offset") or 0.0)) for f in feet}


def stance_xy(robot, terrain: str) -> tuple[float, float]:
    """Where the feet's centroid stands: the origin, or on the stairs the front feet mid-way
    along the first tread (terrain/stairs.yaml's start and tread)."""
    if terrain != "stairs":
        return (0.0, 0.0)
    stairs = shipped("terrain", "stairs")
    feet_x = feet_in_base(robot, robot.q_stance)[:, 0]
    front = float(feet_x.max() - feet_x.mean())  # front feet ahead of the centroid [m]
    return (stairs["start"] + 0.5 * stairs["tread_length"] - front, 0.0)


def independent_soles(robot, surface, q: np.ndarray) -> dict[str, tuple[np.ndarray, float]]:
    """Foot name -> (sole [m], signed distance of the frame origin [m]): Pinocchio's frame
    origin ``p``, the sidecar's offset ``r``, ``sole = p - r n`` with ``n`` the terrain normal
    at the point nearest ``p``."""
    model, data = robot.model, robot.model.createData()
    pin.framesForwardKinematics(model, data, q)
    out = {}
    for name, (frame_name, radius) in sidecar_feet(robot.name).items():
        frame = model.getFrameId(frame_name)
        assert frame < len(model.frames), frame_name
        origin = data.oMf[frame].translation.copy()
        query = surface.query(origin)
        out[name] = (origin - radius * query.normal, float(query.signed_distance))
    return out


def check_soles(robot, surface, q: np.ndarray, support: set[str], where: str) -> dict:
    """Assert the support soles on the terrain (ball tangent), the swing balls clear; returns
    the soles."""
    radii = {n: r for n, (_, r) in sidecar_feet(robot.name).items()}
    soles = independent_soles(robot, surface, q)
    for name, (sole, origin_sd) in soles.items():
        if name in support:
            assert abs(surface.signed_distance(sole)) <= SOLE_TOL_M, (where, name)
            assert abs(origin_sd - radii[name]) <= SOLE_TOL_M, (where, name, origin_sd)
        else:  # the swing ball (its centre at least r from the terrain) is clear of it
            assert origin_sd - radii[name] >= -SOLE_TOL_M, (where, name, origin_sd)
    return {n: s for n, (s, _) in soles.items()}


def rnea(robot, q: np.ndarray, forces_world: dict[str, np.ndarray], soles: dict) -> np.ndarray:
    """Generalised forces by Pinocchio's RNEA (zero velocity and acceleration) with each foot
    force (world axes) applied at its independent sole, in its parent joint's frame."""
    model, data = robot.model, robot.model.createData()
    pin.framesForwardKinematics(model, data, q)
    frames = {n: frame for n, (frame, _) in sidecar_feet(robot.name).items()}
    fext = [pin.Force.Zero() for _ in range(model.njoints)]
    for name, force in forces_world.items():
        joint = model.frames[model.getFrameId(frames[name])].parentJoint
        force = np.asarray(force, dtype=float)
        fext[joint] += data.oMi[joint].actInv(pin.Force(force, np.cross(soles[name], force)))
    zero = np.zeros(model.nv)
    return pin.rnea(model, data, q, zero, zero, fext)


def check_statics(robot, surface, q, forces_world, torques, soles, where: str) -> None:
    weight = robot.mass * float(np.linalg.norm(surface.gravity))
    total = np.sum([np.asarray(f, dtype=float) for f in forces_world.values()], axis=0)
    np.testing.assert_allclose(
        total, -robot.mass * surface.gravity, rtol=0, atol=EQUILIBRIUM_REL * weight, err_msg=where
    )
    generalised = rnea(robot, q, forces_world, soles)
    tau = np.array([torques[n] for n in robot.joint_names])
    np.testing.assert_allclose(generalised[6:], tau, rtol=0, atol=TORQUE_TOL_NM, err_msg=where)
    assert np.abs(generalised[:6]).max() <= EQUILIBRIUM_REL * weight, where  # the base balances


@pytest.mark.parametrize("terrain", TERRAINS)
def test_place_and_every_method_against_pinocchio(robot, terrain):
    surface = load_terrain(terrain)
    placement = place(robot, surface, at_xy=stance_xy(robot, terrain))
    soles = check_soles(robot, surface, placement.q, set(robot.foot_names), terrain)
    weight = robot.mass * float(np.linalg.norm(surface.gravity))
    for method in METHODS:
        where = f"{robot.name} on {terrain}, {method}"
        solution = solve(placement, method)
        assert solution.residual.force_N <= EQUILIBRIUM_REL * weight, where
        forces = dict(zip([f.name for f in solution.feet], solution.forces_world, strict=True))
        check_statics(robot, surface, placement.q, forces, solution.joint_torques, soles, where)


@pytest.mark.parametrize("terrain", TERRAINS)
def test_wave_gait_against_pinocchio(robot, terrain):
    """A short wave gait (one cycle of 8 instants; stride a tenth of the fore-aft foot spread,
    swing height a twentieth): every instant analysed, in equilibrium, its torques RNEA's, its
    support soles on the terrain and its swing feet clear of it."""
    surface = load_terrain(terrain)
    spread = float(np.ptp(feet_in_base(robot, robot.q_stance)[:, 0]))
    params = GaitParameters(
        step_length=0.1 * spread,
        step_height=0.05 * spread,
        instants=8,
        cycles=1,
        start_xy_m=stance_xy(robot, terrain),
    )
    instants = analyse_gait(robot, surface, "wave", params, method="flexibility")
    assert len(instants) == 8
    failed = [(i.time, i.failure) for i in instants if i.placement is None or i.failure]
    assert failed == [], (robot.name, terrain, failed)
    swings = 0
    for instant in instants:
        where = f"{robot.name} on {terrain} at t = {instant.time:.4g} s"
        assert instant.residual <= EQUILIBRIUM_REL, where  # relative to the weight
        q = instant.placement.q
        soles = check_soles(robot, surface, q, set(instant.support), where)
        check_statics(
            robot, surface, q, instant.forces_world_N, instant.joint_torques, soles, where
        )
        swings += len(robot.foot_names) - len(instant.support)
    assert swings > 0  # the gait lifted feet, whose clearance was checked


def test_cli_report_writes_its_files(robot, tmp_path, capsys):
    """``legforce report ROBOT --terrain T --at X,Y -o dir``: exit 0, the report's files, its
    JSON finite and naming this robot and terrain. One terrain per robot, in turn along the
    library's order (a report, with its plots, takes ~3 s: all four terrains for every robot
    would double the module's time); every terrain is reported by some robot."""
    terrain = TERRAINS[LIBRARY.index(robot.name) % len(TERRAINS)]
    x, y = stance_xy(robot, terrain)
    folder = tmp_path / "report"
    with warnings.catch_warnings():  # the estimate warning, once per process, is not the point
        warnings.filterwarnings("ignore", message=".*sections estimated")
        code, _, err = run_cli(
            capsys, "report", robot.name, "--terrain", terrain, "--at", f"{x!r},{y!r}", "-o",
            str(folder),
        )  # fmt: skip
    assert code == 0, err
    for name in ("report.md", "report.json", "forces.csv"):
        assert (folder / name).is_file() and (folder / name).stat().st_size > 0, name
    report = json.loads((folder / "report.json").read_text(encoding="utf-8"), parse_constant=float)

    def numbers(value):
        if isinstance(value, dict):
            for v in value.values():
                yield from numbers(v)
        elif isinstance(value, list):
            for v in value:
                yield from numbers(v)
        elif isinstance(value, float):
            yield value

    assert all(math.isfinite(v) for v in numbers(report))
    text = json.dumps(report)
    assert robot.name in text and terrain in text
    assert robot.name in (folder / "report.md").read_text(encoding="utf-8")


def test_planar_legs_shift_along_the_heading_and_refuse_the_tilt(robot, capsys):
    """A robot whose legs move their feet only in their planes (Solo-8): the waved gait's body
    shift stays along the heading (the base never moves sideways; where no such shift reaches
    the margin, that is the error), and the swinging gait, whose tilt the legs cannot follow,
    is refused in one line, exit 2."""
    planar = planar_feet(robot)
    if not planar:
        pytest.skip(f"{robot.name}: no planar leg")
    flat = load_terrain("flat")
    plan = plan_gait(robot, flat, "wave", GaitParameters(instants=16, cycles=1))
    np.testing.assert_allclose(plan.base_world_m[:, 1], plan.base_world_m[0, 1], rtol=0, atol=0)
    moves = np.diff(plan.base_world_m[:, 0])
    assert np.ptp(moves) > 1e-3  # the shift is there: the base does not advance uniformly
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*sections estimated")
        code, out, err = run_cli(
            capsys, "gait", robot.name, "--gait", "swinging", "--terrain", "flat", "-o", "unused"
        )
    assert code == 2 and out == "" and err.count("\n") == 1 and "planar" in err
    assert len(err) < 300
    # a margin no shift along the heading reaches: said, not replaced by a sideways shift
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*sections estimated")
        code, out, err = run_cli(
            capsys, "gait", robot.name, "--gait", "wave", "--terrain", "flat",
            "--shift-margin", "0.2", "-o", "unused",
        )  # fmt: skip
    assert code == 2 and out == "" and err.count("\n") == 1 and len(err) < 300
    assert "along [1.0, 0.0]" in err and "planar legs cannot follow a sideways shift" in err


def test_default_stride_on_the_stairs_gives_way_by_height_only(robot):
    """The wave gait at legforce's default stride (0.10 m, 48 instants) on the stairs: an
    instant either passes the independent checks or fails with its one-line reason (a leg's
    reach or a joint limit, never a crash or a foot in the ground); where the base's height gave
    way to the legs, its x, y and orientation are exactly the plan's."""
    stairs = load_terrain("stairs")
    params = GaitParameters(start_xy_m=stance_xy(robot, "stairs"))
    plan = plan_gait(robot, stairs, "wave", params)
    instants = analyse_gait(robot, stairs, "wave", params, strict_reach=False)
    assert len(instants) == len(plan.times_s)
    for k, instant in enumerate(instants):
        where = f"{robot.name} at t = {instant.time:.4g} s"
        if instant.failure is not None:
            assert "\n" not in instant.failure and "cannot reach" in instant.failure, where
            continue
        q = instant.placement.q
        np.testing.assert_array_equal(q[:2], plan.base_world_m[k, :2], err_msg=where)
        rotation = pin.Quaternion(q[3:7]).toRotationMatrix()
        np.testing.assert_allclose(rotation, plan.base_rotation[k], rtol=0, atol=1e-12)
        soles = check_soles(robot, stairs, q, set(instant.support), where)
        check_statics(robot, stairs, q, instant.forces_world_N, instant.joint_torques, soles, where)
