"""The legs' inverse kinematics of a placement: on the terrain or on given footholds, the
staged base-and-legs solve, joint limits, wheel axles, redundant legs' posture, soles on the
terrain (:mod:`legforce.stance.placement`'s module notes give the rules).
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import numpy as np
import pinocchio as pin

from legforce.core.constants import (
    JOINT_LIMIT_TOL_RAD,
    MAX_NEWTON_ITER,
    PLACEMENT_TOL_M,
)
from legforce.core.errors import PlacementError, ReachError
from legforce.core.threads import single_blas_thread
from legforce.core.vec import cross3
from legforce.robot.joints import joint_motion
from legforce.robot.model import Foot, RobotModel
from legforce.stance.placement_types import (
    FootPlacement,
    JointLimitError,
    Placement,
    feet_in_base,
    support_feet,
)
from legforce.terrain.surface import Surface

log = logging.getLogger(__name__)


def _so3_exp(omega: np.ndarray) -> np.ndarray:
    return pin.exp3(omega)


#: weight of base motion against joint motion in the footholds problem (larger: base moves less)
_BASE_WEIGHT = 10.0

#: convergence of the placement iterations [m]
_SOLVE_TOL_M = 1e-13


# -- joint angles given: base pose only -----------------------------------------------------------
@single_blas_thread()
def place_on_terrain(
    robot: RobotModel,
    surface: Surface,
    q_guess: np.ndarray,
    support: Sequence[str] | None = None,
    warn_swing: bool = True,
) -> Placement:
    """Solve the base pose that puts every support foot on the surface, joint angles fixed.

    Gauss-Newton with the minimum-norm step: residuals ``sd_i = sd(p + R b_i)``, Jacobian rows
    ``[n_i^T, ((R b_i) x n_i)^T]`` for a world-frame twist ``(dp, dtheta)``. With 3 to 5 feet the
    solution nearest the guess is taken; with 6 or more the feet must be able to touch at once.
    Swing feet keep their angles (``warn_swing``: log those inside the terrain; :func:`place`
    lifts them instead).

    Raises
    ------
    ReachError
        Some support foot cannot touch the surface with these joint angles (names the foot with
        the largest gap).
    """
    names = support_feet(robot, support)
    index = [robot.foot_names.index(n) for n in names]
    feet_base = feet_in_base(robot, q_guess)[index]
    sole = robot.sole_offsets[index]  # the soles touch: sd(frame origin) = sole
    p, R = RobotModel.base_pose(q_guess)
    residual = np.full(len(names), np.inf)
    iterations = 0
    for iterations in range(1, MAX_NEWTON_ITER + 1):  # noqa: B007 - count kept after the loop
        rows, residual = [], np.empty(len(names))
        for k, b in enumerate(feet_base):
            arm = R @ b
            query = surface.query(p + arm)
            residual[k] = query.signed_distance - sole[k]
            rows.append(np.concatenate([query.normal, cross3(arm, query.normal)]))
        if np.max(np.abs(residual)) < _SOLVE_TOL_M:
            break
        step = -np.linalg.lstsq(np.array(rows), residual, rcond=None)[0]
        p = p + step[:3]
        R = _so3_exp(step[3:]) @ R
        if np.linalg.norm(step) < 1e-15:
            break
    q = robot.configuration(p, R, None)
    q[7:] = q_guess[7:]
    worst = int(np.argmax(np.abs(residual)))
    if abs(residual[worst]) > PLACEMENT_TOL_M:
        raise ReachError(
            names[worst],
            abs(residual[worst]),
            f"with the given joint angles the support feet cannot all touch terrain {surface.name}",
        )
    return _warned(_finish(robot, surface, q, names, "joints", iterations), warn_swing)


# -- footholds given: leg IK and base pose together ---------------------------------------------
@single_blas_thread()
def place_on_footholds(
    robot: RobotModel,
    surface: Surface,
    footholds: dict[str, np.ndarray],
    q_guess: np.ndarray,
    move_base: bool = True,
    warn_swing: bool = True,
    adjust_height: bool = True,
) -> Placement:
    """Solve leg inverse kinematics and the base pose so each support foot is on its foothold.

    Levenberg-Marquardt on ``foot_i(q) - target_i = 0`` with Pinocchio's foot Jacobians, bounded
    by the joints' position limits (projected: a joint at a limit whose step points outward is
    frozen for that step, every step is clipped to the limits; where no limit is reached this is
    the unbounded iteration, step for step). Only the support legs' own joints move
    (inter-module and swing-leg joints keep their angles). The legs try alone first; if a foot
    cannot reach and ``move_base`` is set, the base joins in with its columns scaled by
    ``1 / _BASE_WEIGHT``. Without ``move_base`` (a base height asked for) but with
    ``adjust_height``, where the limits are what leaves a foot short (the unbounded legs reach
    every foothold), the base's height, roll and pitch join in (the tilt within
    :data:`_MAX_TILT_RAD`; x, y and heading stay) and the change is logged as a warning. The
    support set is the keys of ``footholds``. A wheel foot's axle is also kept perpendicular to
    the terrain normal (:func:`_solve_ik`); a redundant leg's spare motion is resolved towards the
    stance (:func:`_toward_stance`).
    ``warn_swing``: log swing feet inside the terrain (:func:`place` lifts them instead).

    Raises
    ------
    JointLimitError
        A foot reaches its foothold only with a joint beyond its limit (names the foot, the
        joint, the limit, the angle needed and the gap left within the limits).
    ReachError
        A foot cannot reach its foothold even without limits (names the foot and the gap [m]).
    """
    names = support_feet(robot, list(footholds))
    soles = np.array([np.asarray(footholds[n], dtype=float) for n in names])
    targets = _origin_targets(robot, surface, names, soles)
    axles = _axle_normals(robot, surface, names, soles)
    # Legs alone first (base as guessed); the base joins in only where a leg cannot reach.
    stage = _IkStage(base_scale=0.0)
    q, gaps, iterations = _solve_ik(
        robot, names, targets, q_guess, 0.0, clamp_limits=True, axle_normals=axles
    )
    start = q_guess
    if np.max(gaps) > PLACEMENT_TOL_M:
        if move_base:
            stage = _IkStage(base_scale=1.0 / _BASE_WEIGHT)
        elif adjust_height and _limits_are_the_cause(robot, names, targets, q_guess, axles):
            stage = _IkStage(base_scale=1.0 / _BASE_WEIGHT, base_columns=_HEIGHT_TILT)
        if stage.base_scale > 0.0:
            start = q
            q, gaps, more = _solve_ik(
                robot, names, targets, q, **stage.kwargs(), axle_normals=axles
            )
            iterations += more
    if np.max(gaps) > PLACEMENT_TOL_M:
        _raise_cause(robot, names, gaps, soles, targets, start, stage, "foothold", axles)
    _log_base_change(robot, q_guess, q, stage)
    _check_limits(robot, q)
    placement = _finish(robot, surface, q, names, "footholds", iterations)
    return _warned(_soles_on_terrain(placement), warn_swing)


#: free-flyer velocity columns (local frame) of the base's height, roll and pitch: with the base
#: level (its z axis against gravity) these are the vertical and the two tilts
_HEIGHT_TILT = (2, 3, 4)

#: the base's height alone (a gait instant's plan keeps its base's x, y and orientation)
_HEIGHT = (2,)

#: largest tilt of the base from its guessed orientation when a requested base height gives way
#: to the joint limits [rad]: 5 deg, legforce's choice (a small correction, not a new stance)
_MAX_TILT_RAD = np.radians(5.0)

#: two joints' excursions beyond their limits closer than this count as equal [rad]
_TIE_RAD = 1e-9


@dataclass(frozen=True)
class _IkStage:
    """How the base takes part in a bounded IK solve."""

    base_scale: float
    base_columns: tuple[int, ...] = (0, 1, 2, 3, 4, 5)

    @property
    def tilt_max_rad(self) -> float | None:
        return _MAX_TILT_RAD if self.base_columns == _HEIGHT_TILT else None

    def kwargs(self, clamp_limits: bool = True) -> dict[str, object]:
        return {
            "base_scale": self.base_scale,
            "clamp_limits": clamp_limits,
            "base_columns": self.base_columns,
            "tilt_max_rad": self.tilt_max_rad,
        }


def _limits_are_the_cause(
    robot: RobotModel,
    names: tuple[str, ...],
    targets: np.ndarray,
    q_guess: np.ndarray,
    axle_normals: np.ndarray | None = None,
) -> bool:
    """Whether the legs alone reach every target from ``q_guess`` once unbounded (so that the
    joint limits, not the legs' reach, left a foot short)."""
    _, gaps, _ = _solve_ik(
        robot, names, targets, q_guess, base_scale=0.0, axle_normals=axle_normals
    )
    return bool(np.max(gaps) <= PLACEMENT_TOL_M)


def _raise_cause(
    robot: RobotModel,
    names: tuple[str, ...],
    gaps: np.ndarray,
    soles: np.ndarray,
    targets: np.ndarray,
    start: np.ndarray,
    stage: _IkStage,
    what: str,
    axle_normals: np.ndarray | None = None,
) -> None:
    """Raise the real cause of a foot left short by the bounded IK of ``stage`` from ``start``.

    The same solve without limits tells: if it reaches every target, the joint that passes its
    limit by most is the cause (:class:`JointLimitError`, its foot the one of that joint's leg);
    if it does not, the foot cannot reach even unbounded (:class:`ReachError` with the unbounded
    gap, as before the IK was bounded).
    """
    q_free, gaps_free, _ = _solve_ik(
        robot, names, targets, start, **stage.kwargs(False), axle_normals=axle_normals
    )
    if np.max(gaps_free) <= PLACEMENT_TOL_M:
        model = robot.model
        worst = None  # (excess, joint, foot, limit, requested)
        for k, foot in enumerate(names):
            for joint in robot.foot(foot).leg_joints:
                jm = model.joints[model.getJointId(joint)]
                if jm.nq != 1:
                    continue
                i = jm.idx_q
                lo, hi = model.lowerPositionLimit[i], model.upperPositionLimit[i]
                excess = max(lo - q_free[i], q_free[i] - hi)
                # ties (symmetric legs, to rounding) go to the first foot, joint in order
                if excess > 0.0 and (worst is None or excess > worst[0] + _TIE_RAD):
                    limit = lo if q_free[i] < lo else hi
                    worst = (excess, joint, k, limit, q_free[i])
        if worst is not None:
            _, joint, k, limit, requested = worst
            raise JointLimitError(
                names[k], joint, limit, requested, float(gaps[k]), _joint_unit(robot, joint)
            )
    # unreachable even unbounded: the reach is the cause, and the gap that of the unbounded legs
    _raise_unreached(names, np.maximum(gaps_free, 0.0), soles, what)


def _joint_unit(robot: RobotModel, joint: str) -> str:
    """``m`` for a prismatic joint, else the description's angle unit (``deg`` or ``rad``)."""
    model = robot.model
    if model.joints[model.getJointId(joint)].shortname().startswith("JointModelP"):
        return "m"
    return "deg" if getattr(robot.spec, "angle_unit", "rad") == "deg" else "rad"


def _log_base_change(
    robot: RobotModel, q_guess: np.ndarray, q: np.ndarray, stage: _IkStage
) -> None:
    """Warn where a requested base height gave way to the joint limits."""
    if stage.base_columns not in (_HEIGHT_TILT, _HEIGHT):
        return
    p0, R0 = RobotModel.base_pose(q_guess)
    p, R = RobotModel.base_pose(q)
    dz = float((p - p0) @ R0[:, 2])
    tilt = float(np.linalg.norm(pin.log3(R0.T @ R)))
    log.warning(
        "base moved %.4g m along its vertical and tilted %.3g deg from the requested pose so "
        "that every support foot reaches its foothold within the joint limits",
        dz,
        np.degrees(tilt),
    )


def _origin_targets(
    robot: RobotModel, surface: Surface, names: Sequence[str], soles_m: np.ndarray
) -> np.ndarray:
    """(n, 3) targets of the foot frame origins [m] that put each foot's sole on ``soles_m``
    (n, 3): ``sole + sole_m n``, ``n`` the outward normal of the surface point nearest the sole
    (on the surface, its own normal); the points themselves where a foot has no sole offset."""
    out = np.array(soles_m, dtype=float, copy=True)
    for k, name in enumerate(names):
        offset = robot.foot(name).sole_m
        if offset > 0.0:
            out[k] = out[k] + offset * surface.query(out[k]).normal
    return out


def _axle_normals(
    robot: RobotModel, surface: Surface, names: Sequence[str], soles_m: np.ndarray
) -> np.ndarray | None:
    """(n, 3) the terrain normal at each wheel foot's sole target (zeros for the other feet),
    which that wheel's axle is kept perpendicular to; ``None`` where no foot is a wheel."""
    if not any(robot.foot(name).wheel for name in names):
        return None
    out = np.zeros((len(names), 3))
    for k, name in enumerate(names):
        if robot.foot(name).wheel:
            out[k] = surface.query(np.asarray(soles_m[k], dtype=float)).normal
    return out


def _wheel_rows(
    robot: RobotModel,
    data: pin.Data,
    names: Sequence[str],
    normals: np.ndarray,
    jacobians: bool,
) -> tuple[np.ndarray, np.ndarray | None]:
    """Residuals ``r a.n`` [m] (n,) of the wheel feet's axles against their terrain normals
    (0 for the other feet; ``r`` the wheel's radius, ``a`` its world axle) and, with
    ``jacobians``, their (n, nv) rows ``r (a x n)^T J_w`` (``da = w x a``) from the kinematics
    in ``data`` (frame placements, and joint Jacobians when asked)."""
    model = robot.model
    residual = np.zeros(len(names))
    rows = np.zeros((len(names), model.nv)) if jacobians else None
    for k, name in enumerate(names):
        foot = robot.foot(name)
        if not foot.wheel:
            continue
        joint = model.frames[foot.frame_id].parentJoint
        axle = data.oMi[joint].rotation @ joint_motion(model, joint)[1]
        residual[k] = foot.sole_m * float(axle @ normals[k])
        if rows is not None:
            frame = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
            omega = pin.getFrameJacobian(model, data, foot.frame_id, frame)[3:]
            rows[k] = foot.sole_m * (np.cross(axle, normals[k]) @ omega)
    return residual, rows


def _raise_unreached(
    names: Sequence[str], gaps: np.ndarray, targets: np.ndarray, what: str
) -> None:
    """ReachError for the foot farthest from its target when any gap exceeds the tolerance."""
    worst = int(np.argmax(gaps))
    if gaps[worst] > PLACEMENT_TOL_M:
        raise ReachError(names[worst], gaps[worst], f"{what} {targets[worst].round(4).tolist()} m")


def _solve_ik(
    robot: RobotModel,
    names: tuple[str, ...],
    targets: np.ndarray,
    q_guess: np.ndarray,
    base_scale: float,
    clamp_limits: bool = False,
    base_columns: Sequence[int] = (0, 1, 2, 3, 4, 5),
    tilt_max_rad: float | None = None,
    axle_normals: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, int]:
    """Levenberg-Marquardt on foot positions; the free-flyer velocity columns ``base_columns``
    scaled by ``base_scale`` (0: base fixed), the others fixed.

    ``axle_normals`` (n, 3) (:func:`_axle_normals`): each wheel foot's axle is also driven
    perpendicular to its normal, one more residual ``r a.n`` [m] per wheel (:func:`_wheel_rows`),
    so that the rim point below the centre, ``centre - r n``, is the wheel's contact point.

    With ``clamp_limits`` the moving joints stay within their position limits: a joint at a limit
    whose step points outward is frozen for that step, and every step is clipped to the limits
    (the result is then the nearest the legs come to the targets within their limits).
    ``tilt_max_rad``: the base's rotation from its guess is kept within that angle (a step that
    passes it is scaled back onto the bound).

    Returns the configuration, the per-foot gaps [m] and the iteration count.
    """
    model, data = robot.model, robot.model.createData()
    frame_ids = [robot.foot(n).frame_id for n in names]
    scale = _leg_columns(robot, names)
    scale[:6] = 0.0
    scale[list(base_columns)] = base_scale
    q, damping = q_guess.copy(), 1e-6
    limits = _Limits.of(robot, scale) if clamp_limits else None
    R_guess = RobotModel.base_pose(q_guess)[1]
    if limits is not None:
        q = limits.clip(q)  # a start beyond a limit (a stance outside it) starts at the limit

    def residuals(q: np.ndarray) -> np.ndarray:
        """(n, 3) foot position residuals, or (n, 4) with the wheel axles' last."""
        pin.framesForwardKinematics(model, data, q)
        r = np.array([data.oMf[f].translation for f in frame_ids]) - targets
        if axle_normals is None:
            return r
        return np.column_stack([r, _wheel_rows(robot, data, names, axle_normals, False)[0]])

    def stacked(r: np.ndarray) -> np.ndarray:
        """The residual vector: the positions, then the wheel axles (if any)."""
        return r.ravel() if axle_normals is None else np.concatenate([r[:, :3].ravel(), r[:, 3]])

    r = residuals(q)
    iterations = 0
    for iterations in range(1, 4 * MAX_NEWTON_ITER + 1):  # noqa: B007 - count kept
        if np.max(np.linalg.norm(r, axis=1)) < _SOLVE_TOL_M:
            break
        pin.computeJointJacobians(model, data, q)
        frame = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        jac = np.vstack([pin.getFrameJacobian(model, data, f, frame)[:3] for f in frame_ids])
        if axle_normals is not None:
            jac = np.vstack([jac, _wheel_rows(robot, data, names, axle_normals, True)[1]])
        dq = _lm_step(jac, scale, stacked(r), damping)
        if limits is not None:
            frozen = limits.blocked(q, dq)
            if frozen.any():
                dq = _lm_step(jac, np.where(frozen, 0.0, scale), stacked(r), damping)
        q_new = pin.integrate(model, q, dq)
        if limits is not None:
            q_new = limits.clip(q_new)
        if tilt_max_rad is not None:
            q_new = _bound_tilt(q_new, R_guess, tilt_max_rad)
        r_new = residuals(q_new)
        if np.sum(r_new**2) < np.sum(r**2):
            q, r, damping = q_new, r_new, max(damping / 10.0, 1e-14)
        else:
            damping *= 10.0
            if damping > 1e6:
                break
    posture = _redundant_columns(robot, names, axle_normals) if base_scale == 0.0 else None
    if posture is not None and np.max(np.linalg.norm(r, axis=1)) < _SOLVE_TOL_M:

        def task(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            r = residuals(q)  # also the kinematics the Jacobians read
            pin.computeJointJacobians(model, data, q)
            frame = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
            jac = np.vstack([pin.getFrameJacobian(model, data, f, frame)[:3] for f in frame_ids])
            if axle_normals is not None:
                jac = np.vstack([jac, _wheel_rows(robot, data, names, axle_normals, True)[1]])
            return stacked(r), jac * scale

        refined, more = _toward_stance(robot, q, task, posture, limits)
        r_refined = residuals(refined)
        if np.max(np.linalg.norm(r_refined, axis=1)) < _SOLVE_TOL_M:
            q, r, iterations = refined, r_refined, iterations + more
    return q, np.linalg.norm(r, axis=1), iterations


#: null-space posture iterations of a redundant leg: at most, and the gain of each step [-]
_POSTURE_ITER, _POSTURE_GAIN = 100, 1.0

#: the posture is settled when its null-space error is below this [rad]
_POSTURE_TOL_RAD = 1e-9


def _redundant_columns(
    robot: RobotModel, names: Sequence[str], axle_normals: np.ndarray | None
) -> np.ndarray | None:
    """(nv,) 1 on the joints of the legs of ``names`` that have more joints than their foot has
    conditions (3, and 1 more for a wheel's axle), 0 elsewhere; ``None`` if there is none."""
    model = robot.model
    out = np.zeros(model.nv)
    for name in names:
        foot = robot.foot(name)
        rows = 3 + int(foot.wheel and axle_normals is not None)
        if len(foot.leg_joints) > rows:
            for joint in foot.leg_joints:
                out[model.joints[model.getJointId(joint)].idx_v] = 1.0
    return out if out.any() else None


def _toward_stance(
    robot: RobotModel,
    q: np.ndarray,
    task: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]],
    columns: np.ndarray,
    limits: _Limits | None,
) -> tuple[np.ndarray, int]:
    """The redundancy of the legs ``columns`` resolved towards the stance: from the solution
    ``q``, steps ``-J^+ r - k (I - J^+ J) e`` (``J``, ``r`` the IK's Jacobian and residual from
    ``task(q)``, ``e`` the tangent from the stance's joint angles to ``q`` on ``columns``, ``k``
    :data:`_POSTURE_GAIN`) until the null-space error ``(I - J^+ J) e`` is below
    :data:`_POSTURE_TOL_RAD`: the feet stay on their targets and the joints come as near the
    stance as the targets allow (minimum joint-space distance), whatever the start, so that a
    gait's instants do not drift along the legs' self-motion. Steps are clipped to the limits.

    Returns the configuration and the iteration count (the caller keeps it only if the feet are
    still on their targets).
    """
    model = robot.model
    reference = q.copy()
    reference[7:] = robot.q_stance[7:]
    moving = np.flatnonzero(columns)  # the redundant legs' velocity columns

    def step(jac: np.ndarray, r: np.ndarray, error: np.ndarray) -> tuple[np.ndarray, float]:
        """The step (nv,) and the null-space error's norm [rad]."""
        sub = jac[:, moving]
        pseudo = np.linalg.pinv(sub, rcond=1e-10)
        null = error - pseudo @ (sub @ error)
        out = np.zeros(model.nv)
        out[moving] = -pseudo @ r - _POSTURE_GAIN * null
        return out, float(np.linalg.norm(null))

    iterations = 0
    for iterations in range(1, _POSTURE_ITER + 1):  # noqa: B007 - count kept
        r, jac = task(q)
        dq, null = step(jac, r, pin.difference(model, reference, q)[moving])
        if null < _POSTURE_TOL_RAD:
            break
        q = pin.integrate(model, q, dq)
        if limits is not None:
            q = limits.clip(q)
    for _ in range(MAX_NEWTON_ITER):  # the last posture step's second-order error off the feet
        r, jac = task(q)
        if np.max(np.abs(r)) < 0.1 * _SOLVE_TOL_M:
            break
        q = pin.integrate(model, q, step(jac, r, np.zeros(len(moving)))[0])
        if limits is not None:
            q = limits.clip(q)
    return q, iterations


def _bound_tilt(q: np.ndarray, R_guess: np.ndarray, tilt_max_rad: float) -> np.ndarray:
    """``q`` with its base rotation scaled back to ``tilt_max_rad`` from ``R_guess`` if beyond."""
    R = RobotModel.base_pose(q)[1]
    omega = pin.log3(R_guess.T @ R)
    angle = float(np.linalg.norm(omega))
    if angle <= tilt_max_rad:
        return q
    q = q.copy()
    R_new = R_guess @ pin.exp3(omega * (tilt_max_rad / angle))
    q[3:7] = pin.Quaternion(R_new).normalized().coeffs()
    return q


def _leg_columns(robot: RobotModel, feet: Sequence[str]) -> np.ndarray:
    """(nv,) 1 on the velocity columns of the joints of the legs of ``feet``, 0 elsewhere."""
    model = robot.model
    columns = np.zeros(model.nv)
    for name in feet:
        for joint in robot.foot(name).leg_joints:
            columns[model.joints[model.getJointId(joint)].idx_v] = 1.0
    return columns


def _lm_step(jac: np.ndarray, scale: np.ndarray, r: np.ndarray, damping: float) -> np.ndarray:
    """(nv,) damped least-squares step of the columns ``scale`` lets move."""
    jac = jac * scale
    lhs = jac @ jac.T + damping * np.eye(jac.shape[0])
    return -scale * (jac.T @ np.linalg.solve(lhs, r))


@dataclass(frozen=True)
class _Limits:
    """Position limits of the one-coordinate joints that move in an IK solve."""

    idx_q: np.ndarray  # configuration indices
    idx_v: np.ndarray  # matching velocity indices
    lower: np.ndarray  # [rad]
    upper: np.ndarray  # [rad]
    nv: int

    @classmethod
    def of(cls, robot: RobotModel, scale: np.ndarray) -> _Limits:
        model = robot.model
        iq, iv = [], []
        for j in range(2, model.njoints):
            joint = model.joints[j]
            if joint.nq == 1 and joint.nv == 1 and scale[joint.idx_v] != 0.0:
                iq.append(joint.idx_q)
                iv.append(joint.idx_v)
        iq_a = np.array(iq, dtype=int)
        return cls(iq_a, np.array(iv, dtype=int), model.lowerPositionLimit[iq_a],
                   model.upperPositionLimit[iq_a], model.nv)  # fmt: skip

    def blocked(self, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """(nv,) joints at a limit that ``dq`` pushes further out."""
        at_low = (q[self.idx_q] <= self.lower) & (dq[self.idx_v] < 0.0)
        at_high = (q[self.idx_q] >= self.upper) & (dq[self.idx_v] > 0.0)
        out = np.zeros(self.nv, dtype=bool)
        out[self.idx_v] = at_low | at_high
        return out

    def clip(self, q: np.ndarray) -> np.ndarray:
        q = q.copy()
        q[self.idx_q] = np.clip(q[self.idx_q], self.lower, self.upper)
        return q


def place_feet(
    robot: RobotModel,
    surface: Surface,
    targets: dict[str, np.ndarray],
    support: Sequence[str],
    q_guess: np.ndarray,
    height_free: bool = False,
) -> Placement:
    """Every foot of ``targets`` to its target by leg inverse kinematics, the base kept where
    ``q_guess`` puts it (a gait instant: support feet on footholds, swing feet in the air).

    The inverse kinematics is bounded by the joint limits (as in :func:`place_on_footholds`).
    Where a foot is left short, the base's height alone gives way (x, y and orientation stay;
    logged as a warning), kept where every foot then reaches: with ``height_free`` whatever
    the cause (a gait whose body height was not asked for), else only where the joint limits,
    not the legs' reach, are the cause.

    Raises
    ------
    JointLimitError
        A foot reaches its target only with a joint beyond its limit (names the joint).
    ReachError
        A foot cannot reach its target (names the foot and the gap in metres).
    """
    names = tuple(targets)
    soles = np.array([np.asarray(targets[n], dtype=float) for n in names])
    goal = _origin_targets(robot, surface, names, soles)
    axles = _axle_normals(robot, surface, names, soles)
    stage = _IkStage(base_scale=0.0)
    q, gaps, iterations = _solve_ik(
        robot, names, goal, q_guess, **stage.kwargs(), axle_normals=axles
    )
    short = np.max(gaps) > PLACEMENT_TOL_M
    if short and (height_free or _limits_are_the_cause(robot, names, goal, q_guess, axles)):
        # the base's height gives way (logged; the plan's x, y and orientation stay), kept only
        # where it reaches every target (else the cause is told from the plan's base)
        given_way = _IkStage(base_scale=1.0 / _BASE_WEIGHT, base_columns=_HEIGHT)
        q_moved, gaps_moved, more = _solve_ik(
            robot, names, goal, q, **given_way.kwargs(), axle_normals=axles
        )
        if np.max(gaps_moved) <= PLACEMENT_TOL_M:
            q, gaps, stage, iterations = q_moved, gaps_moved, given_way, iterations + more
    if np.max(gaps) > PLACEMENT_TOL_M:
        _raise_cause(robot, names, gaps, soles, goal, q_guess, stage, "target", axles)
    _log_base_change(robot, q_guess, q, stage)
    _check_limits(robot, q)
    placement = _finish(robot, surface, q, support_feet(robot, support), "targets", iterations)
    return _warned(_soles_on_terrain(placement))


def _check_limits(robot: RobotModel, q: np.ndarray) -> None:
    model = robot.model
    deg = getattr(robot.spec, "angle_unit", "rad") == "deg"
    for name in robot.joint_names:
        if model.joints[model.getJointId(name)].nq != 1:
            continue  # a continuous joint (cos, sin): no limits
        idx = robot.joint_q_index(name)
        lo, hi = model.lowerPositionLimit[idx], model.upperPositionLimit[idx]
        if not (lo - JOINT_LIMIT_TOL_RAD <= q[idx] <= hi + JOINT_LIMIT_TOL_RAD):
            conv = np.degrees if deg else (lambda v: v)
            unit = "deg" if deg else "rad"
            raise PlacementError(
                f"joint {name} would be at {conv(q[idx]):.4g} {unit}, outside its limits "
                f"[{conv(lo):.4g}, {conv(hi):.4g}] {unit}"
            )


def _finish(
    robot: RobotModel,
    surface: Surface,
    q: np.ndarray,
    support: tuple[str, ...],
    mode: str,
    iterations: int,
) -> Placement:
    positions = robot.foot_positions(q)
    feet = []
    for foot, position in zip(robot.feet, positions, strict=True):
        contact = surface.contact(position)
        if foot.sole_m > 0.0:  # the sole: the frame origin moved by sole_m against the normal
            nearest = position - contact.signed_distance * contact.normal  # to the origin
            position = position - foot.sole_m * contact.normal
            contact = replace(contact, signed_distance=contact.signed_distance - foot.sole_m)
            if foot.name in support and contact.signed_distance < -PLACEMENT_TOL_M:
                _raise_ball_inside(foot, nearest, -contact.signed_distance, surface)
        feet.append(
            FootPlacement(
                foot.name, foot.name in support, position, contact, min(foot.mu, contact.mu)
            )
        )
    residual = max(abs(f.contact.signed_distance) for f in feet if f.support)
    return Placement(robot, surface, q, tuple(feet), float(residual), mode, iterations)


def _raise_ball_inside(foot: Foot, nearest_m: np.ndarray, depth_m: float, surface: Surface) -> None:
    """Refuse a support foot whose ball (or wheel) of radius ``sole_m`` enters the terrain:
    its centre is nearer than ``sole_m`` to the terrain point ``nearest_m`` (another face than
    the sole's, a riser beside a tread), so that point, not the sole, would be the contact.

    Raises
    ------
    PlacementError
        Always (one line: the foot, the depth, the point, what to do).
    """
    what = "wheel" if foot.wheel else "ball foot"
    raise PlacementError(
        f"foot {foot.name}: its {what} of radius {foot.sole_m:.4g} m enters terrain "
        f"{surface.name} by {depth_m:.4g} m at {np.round(nearest_m, 4).tolist()} m (another "
        "face within its radius of the centre, e.g. a riser); place the robot elsewhere (--at)"
    )


def _soles_on_terrain(placement: Placement) -> Placement:
    """``placement`` once every support foot's sole is on the terrain (the frame origins on
    their targets do not guarantee it: a ball foot whose target lies beside a riser cuts into
    it); else :class:`PlacementError` naming the foot, never a stance with a foot in the ground."""
    for f in placement.feet:
        gap = f.contact.signed_distance
        if f.support and abs(gap) > PLACEMENT_TOL_M:
            where = "inside" if gap < 0 else "above"
            raise PlacementError(
                f"foot {f.name}: its sole is {abs(gap):.4g} m {where} the terrain at "
                f"{np.round(f.position, 4).tolist()} m (the foot's contact geometry does not "
                "fit the foothold)"
            )
    return placement


def _warned(placement: Placement, warn: bool = True) -> Placement:
    """``placement``, after logging a warning for each swing foot inside the terrain."""
    for f in placement.feet:
        if warn and not f.support and f.contact.signed_distance < -PLACEMENT_TOL_M:
            log.warning(
                "swing foot %s is %.3g m inside the terrain", f.name, -f.contact.signed_distance
            )
    return placement
