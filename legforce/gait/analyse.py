"""Gait-cycle analysis (seed 001, section 5; seed-math 2.5).

A gait plan (:mod:`legforce.gait.plan`: the tripod, wave and swinging gaits, the waved gait's
body shift) says what each foot and the body do at every instant. The analysis runs
:func:`~legforce.gait.instant.analyse_instant` at every instant (or the batched path of
:mod:`legforce.gait.batch`), and summarises: the worst instant, the counts, the joint-load
envelope. The gait's files (gait.json, gait.csv, plots) are written by :mod:`legforce.report.gait`.
"""

from __future__ import annotations

from legforce.core.progress import Progress, no_progress
from legforce.gait.instant import GaitInstant, analyse_instant
from legforce.gait.plan import GaitParameters, GaitPlan, plan_gait
from legforce.robot.joint_loads import JointLoadEnvelope, joint_load_envelope
from legforce.robot.model import RobotModel
from legforce.terrain.surface import Surface


def analyse_gait(
    robot: RobotModel,
    surface: Surface,
    gait: str,
    parameters: GaitParameters | None = None,
    method: str = "flexibility",
    strict_reach: bool = True,
    progress: Progress | None = None,
    batched: bool = True,
) -> list[GaitInstant]:
    """Plan ``cycles`` gait cycles (:func:`plan_gait`) and analyse every instant
    (:func:`analyse_plan`)."""
    plan = plan_gait(robot, surface, gait, parameters)
    return analyse_plan(robot, surface, plan, method, strict_reach, progress, batched)


def analyse_plan(
    robot: RobotModel,
    surface: Surface,
    plan: GaitPlan,
    method: str = "flexibility",
    strict_reach: bool = True,
    progress: Progress | None = None,
    batched: bool = True,
) -> list[GaitInstant]:
    """Placement, forces, margins and torques at every instant of ``plan``.

    Parameters
    ----------
    method
        Force method (:data:`legforce.forces.METHODS`).
    strict_reach
        Raise when a foot cannot reach (else flag the instant).
    progress
        ``progress(done, total)`` as instants are analysed (e.g.
        :func:`legforce.core.progress.terminal_progress`).
    batched
        Analyse the instants together (:mod:`legforce.gait.batch`) where the method and the
        robot allow it (the flexibility method, legs of revolute joints with beam sections, the
        plan's feet in the robot's order); the results equal those of the one-instant-at-a-time
        path (``batched=False``) to rounding.

    Raises
    ------
    ReachError
        With ``strict_reach``, a foot cannot reach its target at some instant: the step is too
        long (or the body too high) for the legs; names the leg, the gap and the time. Without
        it, such instants are flagged.
    """
    report = progress or no_progress
    if batched and method == "flexibility":
        from legforce.gait.batch import analyse_batched, batch_model

        model = batch_model(robot)
        if model is not None and plan.foot_names == robot.foot_names:
            return analyse_batched(model, surface, plan, strict_reach, report)
    instants: list[GaitInstant] = []
    angles = None
    for k in range(len(plan.times_s)):
        instant, q = analyse_instant(robot, surface, plan, k, angles, method, strict_reach)
        instants.append(instant)
        if q is not None:
            angles = robot.joint_angles(q)
        report(k + 1, len(plan.times_s))
    return instants


def worst_instant(instants: list[GaitInstant]) -> GaitInstant | None:
    """The instant of the largest utilisation (the first of equals; ``None``: no instant has
    one, e.g. no leg section given by shape)."""
    rated = [i for i in instants if i.utilisation is not None]
    return max(rated, key=lambda i: i.utilisation) if rated else None  # type: ignore[arg-type,return-value]


#: Units of gait.json (its "units" entry).
GAIT_UNITS = {
    "time": "s",
    "length": "m (positions world frame, z up against gravity)",
    "angle": "rad",
    "force": "N (forces_world_N: world frame, on the foot from the terrain)",
    "torque": "N m",
    "energy": "J",
    "base_quaternion_xyzw": "x, y, z, w (Pinocchio's order), world from base",
    "q": "Pinocchio configuration: base position [m], quaternion, joint angles [rad]",
}


def gait_summary(instants: list[GaitInstant]) -> dict[str, object]:
    """Counts of the instants: all, analysed, failed (with the first failure's time and reason)
    and flagged (a failed instant counts as flagged)."""
    failed = [i for i in instants if i.failure]
    first = failed[0] if failed else None
    return {
        "instants": len(instants),
        "analysed": len(instants) - len(failed),
        "failed": len(failed),
        "flagged": sum(bool(i.flags) for i in instants),
        "first_failure": None if first is None else {"time": first.time, "reason": first.failure},
    }


def gait_joint_load_envelope(instants: list[GaitInstant]) -> list[JointLoadEnvelope]:
    """Per joint, its largest axial, radial, tilting and torque load over the analysed instants
    and where each occurs (:func:`legforce.robot.joint_loads.joint_load_envelope`)."""
    return joint_load_envelope([i.time for i in instants], [i.joint_loads for i in instants])
