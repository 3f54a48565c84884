"""One instant of a gait cycle (seed 001, section 5; seed-math 2.5): its support set, placement
(the legs reach the plan's targets by inverse kinematics, the base where the plan puts it),
force distribution (any method), stability margins, joint torques and joint loads, and the legs'
worst utilisation (:mod:`legforce.beams.utilisation`), with the flags of :func:`instant_flags`.
:mod:`legforce.gait.analyse` runs it over a plan; :mod:`legforce.gait.batch` is the batched
path of the same analysis.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field

import numpy as np

from legforce.beams.structure import StanceStructure, build_structure
from legforce.beams.utilisation import worst_segment
from legforce.core.errors import LegforceError, PlacementError, ReachError
from legforce.core.io import finite_or_none
from legforce.forces.distribute import solve
from legforce.gait.plan import GaitPlan
from legforce.robot.joint_loads import JointLoads
from legforce.robot.model import RobotModel
from legforce.stability.margins import stance_stability
from legforce.stance.placement import Placement, place_feet
from legforce.terrain.surface import Surface

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class GaitInstant:
    """One instant of the cycle."""

    time: float
    support: tuple[str, ...]
    placement: Placement | None
    ssm: float
    energy: float
    normal: dict[str, float]
    slip: dict[str, bool]
    max_torque_ratio: float
    residual: float
    flags: tuple[str, ...] = field(default=())
    joint_torques: dict[str, float] = field(default_factory=dict)  # [N m], by joint name
    com_world_m: tuple[float, float, float] | None = None  # centre of mass, when known
    #: largest sigma_vm / allowable over the support legs' segments (None: no section, or the
    #: instant failed) and that segment, "<foot>.<segment>"
    utilisation: float | None = None
    critical_segment: str | None = None
    #: why the instant could not be analysed (``None``: it was); its numbers are then NaN here,
    #: ``null`` in gait.json and empty cells in gait.csv
    failure: str | None = None
    #: contact force of every support foot, world [N]
    forces_world_N: dict[str, tuple[float, float, float]] = field(default_factory=dict)
    #: what every joint transmits (:mod:`legforce.robot.joint_loads`; empty for a failed instant);
    #: gait.json carries their envelope, not each instant's
    joint_loads: JointLoads = field(default_factory=JointLoads)

    def center_of_mass(self) -> np.ndarray | None:
        """(3,) centre of mass, world [m]: the one carried, else Pinocchio's at the placement
        (``None`` for an instant that was not placed)."""
        if self.com_world_m is not None:
            return np.array(self.com_world_m, dtype=float)
        if self.placement is not None:
            return self.placement.robot.center_of_mass(self.placement.q)
        return None

    def to_row(self) -> dict[str, object]:
        """The instant as gait.json writes it: SI units, ``null`` for every number it lacks
        (a failed instant, no section), the base pose and configuration where it was placed."""
        com = self.center_of_mass()
        return {
            "time": self.time,
            "status": "failed" if self.failure else "ok",
            "failure": self.failure,
            "support": list(self.support),
            "com": None if com is None else com.tolist(),
            "ssm": finite_or_none(self.ssm),
            "energy": finite_or_none(self.energy),
            "normal": {k: finite_or_none(v) for k, v in self.normal.items()},
            "slip": self.slip,
            "max_torque_ratio": finite_or_none(self.max_torque_ratio),
            "joint_torques": {k: finite_or_none(v) for k, v in self.joint_torques.items()},
            "equilibrium_residual": finite_or_none(self.residual),
            "utilisation": self.utilisation,
            "critical_segment": self.critical_segment,
            "flags": list(self.flags),
            "pose": None if self.placement is None else pose_of(self.placement),
            "forces_world_N": {k: list(v) for k, v in self.forces_world_N.items()},
        }


def pose_of(placement: Placement) -> dict[str, object]:
    """The placement's pose, enough to re-place it (world frame, SI units): the base position
    [m], its orientation (quaternion ``x, y, z, w``, Pinocchio's order, and the rotation matrix,
    world from base), the joint angles by name [rad], Pinocchio's whole configuration ``q``
    (its ``nq`` entries: base position, quaternion, then the joints in ``joint_names`` order)
    and every foot point [m] and whether it supports."""
    robot, q = placement.robot, np.asarray(placement.q, dtype=float)
    position, rotation = robot.base_pose(q)
    return {
        "base_position_m": position.tolist(),
        "base_quaternion_xyzw": q[3:7].tolist(),
        "base_rotation": rotation.tolist(),
        "joint_angles_rad": robot.joint_angles(q),
        "q": q.tolist(),
        "feet_world_m": {f.name: np.asarray(f.position).tolist() for f in placement.feet},
    }


def _failed(t: float, support: list[str], placement: Placement | None, reason: str) -> GaitInstant:
    """An instant that could not be placed or solved: no numbers, the reason as its flag."""
    log.info("gait instant at t = %.4g s failed: %s", t, reason)
    return GaitInstant(
        t, tuple(support), placement, np.nan, np.nan, {}, {}, np.nan, np.nan,
        (f"failed: {reason}",), failure=reason,
    )  # fmt: skip


def analyse_instant(
    robot: RobotModel,
    surface: Surface,
    plan: GaitPlan,
    k: int,
    joint_angles: dict[str, float] | None,
    method: str = "flexibility",
    strict_reach: bool = True,
) -> tuple[GaitInstant, np.ndarray | None]:
    """Instant ``k`` of ``plan`` on its own: the legs start from ``joint_angles`` (those of the
    last placed instant; ``None``: the stance). Returns the instant and its configuration
    (``None`` when the feet could not be placed)."""
    t = float(plan.times_s[k])
    support = plan.support_names(k)
    targets = dict(zip(plan.foot_names, plan.targets_world_m[k], strict=True))
    q = robot.configuration(plan.base_world_m[k], plan.base_rotation[k], joint_angles)
    causes = (
        "step too long, body too high or tilt too large"
        if plan.gait == "swinging"
        else ("step too long or body too high")
    )
    when = f"at t = {t:.4g} s of the {plan.gait} gait"
    try:
        placement = place_feet(robot, surface, targets, support, q, not plan.height_given)
    except ReachError as exc:  # the legs are too short for the step: its usual causes
        if strict_reach:
            raise ReachError(exc.foot, exc.gap_m, f"{when} ({causes})") from None
        return _failed(t, support, None, str(exc)), None
    except PlacementError as exc:  # a joint limit: the error names the joint, not a cause
        if strict_reach:
            raise PlacementError(f"{when}: {exc}") from None
        return _failed(t, support, None, str(exc)), None
    try:
        structure = _structure(placement, method)
        solution = solve(placement, method, structure=structure)
        report = stance_stability(placement)
    except (LegforceError, np.linalg.LinAlgError) as exc:  # the method cannot answer here
        return _failed(t, support, placement, f"{method} method: {exc}"), placement.q
    worst = None if structure is None else worst_segment(structure, solution.forces_world_by_foot)
    ssm = report.margins["ssm"].value
    slips = {f.name: f.slip for f in solution.feet}
    lifts = {f.name: f.lift_off for f in solution.feet}
    ratio = torque_ratio(robot, solution.joint_torques)
    utilisation, critical = (None, None) if worst is None else worst
    instant = GaitInstant(
        t, tuple(support), placement, ssm, report.margins["energy"].value,
        {f.name: f.N for f in solution.feet}, slips, ratio, solution.residual.relative,
        tuple(instant_flags(ssm, slips, ratio, lifts, (utilisation, critical))),
        dict(solution.joint_torques), utilisation=utilisation, critical_segment=critical,
        forces_world_N={n: tuple(map(float, f)) for n, f in solution.forces_world_by_foot.items()},
        joint_loads=solution.joint_loads,
    )  # fmt: skip
    return instant, placement.q


def _structure(placement: Placement, method: str) -> StanceStructure | None:
    """The stance's structure, built once for the force method and the utilisation: for the
    elastic methods (their errors are theirs), else where a support leg has a stressed section
    (``None`` when it cannot be built: no utilisation)."""
    if method in ("flexibility", "stiffness"):
        return build_structure(placement)
    robot = placement.robot
    stressed = any(
        s.beam_section() is not None
        for c in placement.support_contacts
        for s in robot.foot(c.name).sections
    )
    if not stressed:
        return None
    try:
        return build_structure(placement)
    except LegforceError as exc:
        log.debug("no structure for the utilisation: %s", exc)
        return None


def torque_ratio(robot: RobotModel, joint_torques: dict[str, float]) -> float:
    """Largest ``|tau| / limit`` over the joints with a torque limit (0 without any)."""
    ratios = [abs(joint_torques[n]) / lim for n, lim in robot.effort_limits.items()]
    return max(ratios) if ratios else 0.0


def instant_flags(
    ssm: float,
    slips: dict[str, bool],
    ratio: float,
    lift_offs: dict[str, bool] | None = None,
    utilisation: tuple[float | None, str | None] = (None, None),
) -> list[str]:
    """Flags of an analysed instant: margin below zero, feet in tension ("foot X lifts off",
    :attr:`legforce.forces.FootForce.lift_off`), slipping feet ("foot X slips"), a torque over
    its limit, a segment over its allowable stress (``utilisation``: the worst utilisation and
    its segment)."""
    flags = []
    if ssm < 0:
        flags.append(f"centre of mass outside the support polygon (margin {ssm:.4g} m)")
    flags += [f"foot {n} lifts off" for n, lifts in (lift_offs or {}).items() if lifts]
    flags += [f"foot {n} slips" for n, s_ in slips.items() if s_]
    if ratio > 1.0:
        flags.append(f"joint torque {ratio:.3g} x its limit")
    worst, segment = utilisation
    if worst is not None and worst > 1.0:
        flags.append(f"segment {segment} at {worst:.3g} x its allowable stress")
    return flags
