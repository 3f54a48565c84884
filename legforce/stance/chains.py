"""Batched leg chains: forward and inverse kinematics over many configurations of one robot, base
pose given.

Along a gait the base pose of every instant is known and only the legs move: in the base frame
every joint outside the legs (the inter-module joints keep their angles) stands still, and each
leg is a serial chain of revolute joints about +-x, y or z from a fixed mount to its foot.
:class:`LegChains` holds those chains as arrays, so that forward kinematics (Pinocchio's
``oMi = oMi_parent jointPlacement R_axis(q)``), leg inverse kinematics (Levenberg-Marquardt on
the foot positions, as :func:`legforce.stance.placement._solve_ik` with the base fixed), the centre
of mass and the quasi-static joint torques ``tau = g(q) - sum_i J_i^T f_i`` are a few numpy
operations over all configurations at once instead of Pinocchio calls one configuration at a
time.

Everything here works in the base frame; the caller moves results to the world with the base pose.
"""

from __future__ import annotations

import itertools
import logging
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from legforce.core.constants import MAX_NEWTON_ITER
from legforce.robot.joints import joint_motion
from legforce.robot.model import ZERO_SEGMENT_M, RobotModel
from legforce.stance.placement_ik import _SOLVE_TOL_M

__all__ = ["LegChains", "LegPoses", "leg_chains"]

log = logging.getLogger(__name__)


def _turn(R: np.ndarray, axis_index: np.ndarray, angle_rad: np.ndarray) -> np.ndarray:
    """(m, 3, 3) products ``R R_k(angle)`` with ``R_k`` the rotation about the local axis ``k``
    (0, 1, 2 for x, y, z; (m,) ints): the two columns other than ``k`` turn by the angle."""
    c, s = np.cos(angle_rad)[:, None], np.sin(angle_rad)[:, None]
    out = R.copy()
    kinds = np.unique(axis_index)
    for k in kinds.tolist():
        rows = slice(None) if len(kinds) == 1 else axis_index == k
        i, j = (k + 1) % 3, (k + 2) % 3
        Ri, Rj, ci, si = R[rows, :, i], R[rows, :, j], c[rows], s[rows]
        out[rows, :, i] = ci * Ri + si * Rj
        out[rows, :, j] = ci * Rj - si * Ri
    return out


def _solve3(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(m, 3) solutions of (m, 3, 3) systems ``A x = b`` by the adjugate (Cramer's rule): many
    tiny systems elementwise instead of one LAPACK call each."""
    a = A.reshape(-1, 9).T
    cofactor = np.array(
        [
            a[4] * a[8] - a[5] * a[7],
            a[2] * a[7] - a[1] * a[8],
            a[1] * a[5] - a[2] * a[4],
            a[5] * a[6] - a[3] * a[8],
            a[0] * a[8] - a[2] * a[6],
            a[2] * a[3] - a[0] * a[5],
            a[3] * a[7] - a[4] * a[6],
            a[1] * a[6] - a[0] * a[7],
            a[0] * a[4] - a[1] * a[3],
        ]
    )
    det = a[0] * cofactor[0] + a[1] * cofactor[3] + a[2] * cofactor[6]
    adjugate = cofactor.T.reshape(-1, 3, 3)
    with np.errstate(divide="ignore", invalid="ignore"):  # a singular system: a rejected step
        return np.einsum("mij,mj->mi", adjugate, b) / det[:, None]


def _axis_columns(R: np.ndarray, axis_index: np.ndarray) -> np.ndarray:
    """(..., 3) columns ``axis_index`` (...) of rotations R (..., 3, 3): the joint axes."""
    index = np.broadcast_to(axis_index[..., None, None], (*R.shape[:-1], 1))
    return np.take_along_axis(R, index, axis=-1)[..., 0]


def _apply(R: np.ndarray, v: np.ndarray) -> np.ndarray:
    """(..., 3) products ``R v`` of stacked matrices and vectors."""
    return np.einsum("...ij,...j->...i", R, v)


@dataclass(frozen=True)
class LegPoses:
    """Base-frame kinematics of N configurations (F feet, D joints per leg, J joints in all).

    Attributes
    ----------
    joint_origin_m, joint_axis
        (N, J, 3) origin [m] and unit rotation axis of every actuated joint.
    feet_m
        (N, F, 3) foot points [m].
    subtree_moment_kg_m
        (N, J, 3) ``sum m_b c_b`` over the bodies moved by each joint [kg m].
    com_m
        (N, 3) centre of mass [m].
    """

    joint_origin_m: np.ndarray
    joint_axis: np.ndarray
    feet_m: np.ndarray
    subtree_moment_kg_m: np.ndarray
    com_m: np.ndarray


@dataclass(frozen=True)
class LegChains:
    """The legs of a robot as arrays (F feet, D revolute joints per leg, J actuated joints).

    Attributes
    ----------
    robot
        The robot.
    leg_joint
        (F, D) index of each leg joint, hip first, into ``robot.joint_names``.
    q_index
        (J,) index of each actuated joint in the configuration vector.
    mount_rotation, mount_m
        (F, 3, 3), (F, 3): base frame to the hip joint's frame before its rotation.
    link_rotation, link_m
        (F, D, 3, 3), (F, D, 3): joint ``d - 1``'s frame to joint ``d``'s before its rotation
        (Pinocchio's joint placement; entry 0 unused).
    axis_index
        (F, D) axis of each leg joint in its own frame: 0, 1, 2 for x, y, z.
    axis_sign
        (F, D) +1 or -1: the joint turns about ``axis_sign * e_axis_index`` (a URDF axis
        ``0 0 -1`` is Pinocchio's unaligned revolute joint about ``-z``).
    foot_m
        (F, 3) foot point in the last joint's frame [m].
    fixed_origin_m, fixed_axis
        (J, 3) base-frame origin and axis of every joint at the stance (valid for joints
        outside the legs, which never move).
    mass_kg, lever_m
        (J,) mass of the body each joint carries and (J, 3) its centre in the joint frame.
    fixed_centre_m
        (J, 3) base-frame centre of each joint's body at the stance (valid outside the legs).
    fixed_moment_kg_m
        (3,) ``sum m_b c_b`` [kg m] over the bodies that never move (the base and the bodies of
        the joints outside the legs), base frame.
    subtree
        (J, J) ``subtree[j, i]``: joint ``i`` moves with joint ``j`` (``i`` in ``j``'s subtree).
    foot_subtree
        (J, F) ``foot_subtree[j, f]``: foot ``f`` moves with joint ``j``.
    subtree_mass_kg
        (J,) mass moved by each joint [kg].
    total_mass_kg
        Mass of the robot [kg].
    lower_rad, upper_rad
        (J,) joint position limits.
    """

    robot: RobotModel
    leg_joint: np.ndarray
    q_index: np.ndarray
    mount_rotation: np.ndarray
    mount_m: np.ndarray
    link_rotation: np.ndarray
    link_m: np.ndarray
    axis_index: np.ndarray
    axis_sign: np.ndarray
    foot_m: np.ndarray
    fixed_origin_m: np.ndarray
    fixed_axis: np.ndarray
    mass_kg: np.ndarray
    lever_m: np.ndarray
    fixed_centre_m: np.ndarray
    fixed_moment_kg_m: np.ndarray
    subtree: np.ndarray
    foot_subtree: np.ndarray
    subtree_mass_kg: np.ndarray
    total_mass_kg: float
    lower_rad: np.ndarray
    upper_rad: np.ndarray

    @property
    def feet(self) -> int:
        return self.leg_joint.shape[0]

    @property
    def depth(self) -> int:
        return self.leg_joint.shape[1]

    # -- forward kinematics -------------------------------------------------------------------
    def _chain(
        self, leg: np.ndarray, angles_rad: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Rotations (m, D, 3, 3), origins (m, D, 3) and feet (m, 3) of m leg configurations.

        ``leg`` (m,) says which leg each row of ``angles_rad`` (m, D) belongs to.
        """
        R, p = self.mount_rotation[leg], self.mount_m[leg]
        rotations, origins = [], []
        for d in range(self.depth):
            if d:
                p = p + _apply(R, self.link_m[leg, d])
                R = R @ self.link_rotation[leg, d]
            R = _turn(R, self.axis_index[leg, d], self.axis_sign[leg, d] * angles_rad[:, d])
            rotations.append(R)
            origins.append(p)
        foot = p + _apply(R, self.foot_m[leg])
        return np.stack(rotations, axis=1), np.stack(origins, axis=1), foot

    def _jacobian(self, leg: np.ndarray, angles_rad: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Feet (m, 3) and foot Jacobians (m, 3, D): column d is ``a_d x (p - o_d)``."""
        rotations, origins, foot = self._chain(leg, angles_rad)
        axes = _axis_columns(rotations, self.axis_index[leg]) * self.axis_sign[leg][..., None]
        columns = np.cross(axes, foot[:, None, :] - origins)
        return foot, np.swapaxes(columns, 1, 2)

    def forward(self, angles_rad: np.ndarray) -> LegPoses:
        """Base-frame kinematics of N configurations given the leg angles (N, F, D) [rad]."""
        N, F, D = angles_rad.shape
        leg = np.tile(np.arange(F), N)
        rotations, origins, feet = self._chain(leg, angles_rad.reshape(N * F, D))
        rotations = rotations.reshape(N, F, D, 3, 3)
        origins = origins.reshape(N, F, D, 3)
        J = len(self.q_index)
        joint_origin = np.broadcast_to(self.fixed_origin_m, (N, J, 3)).copy()
        joint_axis = np.broadcast_to(self.fixed_axis, (N, J, 3)).copy()
        joint_origin[:, self.leg_joint] = origins
        joint_axis[:, self.leg_joint] = (
            _axis_columns(rotations, self.axis_index) * self.axis_sign[..., None]
        )
        # moving bodies: the leg bodies; each one's centre c = o + R lever
        leg_mass = self.mass_kg[self.leg_joint]  # (F, D)
        centres = origins + _apply(rotations, self.lever_m[self.leg_joint])
        moments = np.zeros((N, J, 3))
        moments[:, self.leg_joint] = leg_mass[..., None] * centres
        com = (self.fixed_moment_kg_m + moments.sum(axis=1)) / self.total_mass_kg
        fixed = np.ones(J, dtype=bool)
        fixed[self.leg_joint] = False
        moments[:, fixed] = self.mass_kg[fixed, None] * self.fixed_centre_m[fixed]
        subtree_moment = np.einsum("ji,nik->njk", self.subtree.astype(float), moments)
        return LegPoses(joint_origin, joint_axis, feet.reshape(N, F, 3), subtree_moment, com)

    # -- inverse kinematics -------------------------------------------------------------------
    def solve_legs(
        self, targets_m: np.ndarray, angles_rad: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Every foot to its base-frame target by Levenberg-Marquardt, all at once.

        The same iteration as :func:`legforce.stance.placement._solve_ik` with the base fixed, run
        per
        leg (the legs do not share joints): step ``dq = -J^T (J J^T + lambda I)^-1 r``, accepted
        when it lowers ``|r|^2`` (then ``lambda / 10``), else ``lambda x 10``, until
        ``|r| < 1e-13 m`` or ``lambda > 1e6``.

        Parameters
        ----------
        targets_m
            (N, F, 3) foot targets in the base frame [m].
        angles_rad
            (F, D) starting leg angles (the same for every configuration) [rad].

        Returns
        -------
        angles
            (N, F, D) leg angles [rad].
        gaps
            (N, F) remaining distance of each foot from its target [m].
        iterations
            (N,) iterations of the slowest leg of each configuration.
        """
        N, F, _ = targets_m.shape
        leg = np.tile(np.arange(F), N)
        target = targets_m.reshape(N * F, 3)
        theta = np.repeat(angles_rad[None], N, axis=0).reshape(N * F, self.depth)
        foot, jac = self._jacobian(leg, theta)
        r = foot - target
        error = np.einsum("mi,mi->m", r, r)
        damping = np.full(N * F, 1e-6)
        count = np.zeros(N * F, dtype=int)
        active = np.arange(N * F)
        for _ in range(4 * MAX_NEWTON_ITER):
            keep = (np.sqrt(error[active]) >= _SOLVE_TOL_M) & (damping[active] <= 1e6)
            active, jac = active[keep], jac[keep]
            if not len(active):
                break
            count[active] += 1
            lhs = jac @ np.swapaxes(jac, 1, 2) + damping[active, None, None] * np.eye(3)
            dq = -np.einsum("mij,mi->mj", jac, _solve3(lhs, r[active]))
            trial = theta[active] + dq
            foot_new, jac_new = self._jacobian(leg[active], trial)
            r_new = foot_new - target[active]
            error_new = np.einsum("mi,mi->m", r_new, r_new)
            better = error_new < error[active]
            took = active[better]
            theta[took], r[took], error[took] = trial[better], r_new[better], error_new[better]
            damping[took] = np.maximum(damping[took] / 10.0, 1e-14)
            damping[active[~better]] *= 10.0
            jac = np.where(better[:, None, None], jac_new, jac)
        gaps = np.sqrt(error).reshape(N, F)
        return theta.reshape(N, F, self.depth), gaps, count.reshape(N, F).max(axis=1)

    # -- statics ------------------------------------------------------------------------------
    def static_torques(
        self, poses: LegPoses, forces_N: np.ndarray, gravity: np.ndarray
    ) -> np.ndarray:
        """(N, J) joint torques ``g(q) - sum_i J_i^T f_i`` [N m], base frame.

        For a revolute joint with axis ``a`` through ``o``, ``g_j = -a . sum_b (c_b - o) x m_b g``
        over the bodies it moves and ``(J_i^T f_i)_j = a . ((p_i - o) x f_i)`` for the feet it
        moves: ``tau_j = -a . ((S_j - M_j o) x g + sum_i (p_i - o) x f_i)`` with ``S_j`` the
        subtree's ``sum m_b c_b`` and ``M_j`` its mass, i.e. ``a . M_j`` of
        :meth:`static_wrenches` (same parameters).
        """
        _, moment = self.static_wrenches(poses, forces_N, gravity)
        return np.einsum("njk,njk->nj", poses.joint_axis, moment)

    def static_wrenches(
        self, poses: LegPoses, forces_N: np.ndarray, gravity: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """(N, J, 3) force [N] and moment about the joint origin [N m] that each joint's parent
        exerts on the bodies it moves (:mod:`legforce.robot.joint_loads`), base frame:
        ``F_j = -(M_j g + sum_i f_i)``, ``M_j = -((S_j - M_j o) x g + sum_i (p_i - o) x f_i)``.

        Parameters
        ----------
        poses
            Kinematics of the N configurations (:meth:`forward`).
        forces_N
            (N, F, 3) force of the terrain on each foot (zero for a swing foot), base frame [N].
        gravity
            (N, 3) gravity in the base frame [m/s^2].
        """
        o = poses.joint_origin_m
        weight_arm = poses.subtree_moment_kg_m - self.subtree_mass_kg[:, None] * o
        gravity_moment = np.cross(weight_arm, gravity[:, None, :])
        foot_moment = np.cross(poses.feet_m, forces_N)  # (N, F, 3) p x f about the base origin
        S = self.foot_subtree.astype(float)
        moved_moment = np.einsum("jf,nfk->njk", S, foot_moment)
        moved_force = np.einsum("jf,nfk->njk", S, forces_N)
        total = gravity_moment + moved_moment - np.cross(o, moved_force)
        weight = self.subtree_mass_kg[None, :, None] * gravity[:, None, :]
        return -(weight + moved_force), -total


def leg_chains(robot: RobotModel) -> LegChains | None:
    """The robot's legs as :class:`LegChains`, or ``None`` where the batch does not apply.

    It applies to a free-flyer base with 1-axis revolute joints elsewhere (RX, RY, RZ), legs
    that are disjoint serial chains of equal length ending at their foot frames, and no joint
    outside the legs carried by a leg.
    """
    model = robot.model
    if model.njoints < 3 or model.joints[1].shortname() != "JointModelFreeFlyer":
        return _unsupported(robot, "the root joint is not a free flyer")
    ids = list(range(2, model.njoints))
    signed = [_signed_axis(model, j) for j in ids]
    if any(a is None for a in signed):
        return _unsupported(robot, "a joint is not a revolute joint about a +-x, y or z axis")
    axis_of = [a[0] for a in signed]  # type: ignore[index]
    sign_of = np.array([a[1] for a in signed], dtype=float)  # type: ignore[index]
    index = {j: k for k, j in enumerate(ids)}
    chains = [[model.getJointId(n) for n in foot.leg_joints] for foot in robot.feet]
    depths = {len(c) for c in chains}
    flat = [j for c in chains for j in c]
    if len(depths) != 1 or 0 in depths or len(set(flat)) != len(flat):
        return _unsupported(robot, "the legs are not disjoint chains of equal length")
    for chain, foot in zip(chains, robot.feet, strict=True):
        serial = all(model.parents[b] == a for a, b in itertools.pairwise(chain))
        if not serial or model.frames[foot.frame_id].parentJoint != chain[-1]:
            return _unsupported(robot, f"leg {foot.name} is not a serial chain to its foot")
        lengths = [np.linalg.norm(model.jointPlacements[j].translation) for j in chain[1:]]
        lengths.append(np.linalg.norm(model.frames[foot.frame_id].placement.translation))
        if min(lengths) < ZERO_SEGMENT_M:
            return _unsupported(robot, f"leg {foot.name} has a segment of zero length")
    if any(f.sole_m > 0.0 for f in robot.feet):
        return _unsupported(robot, "a foot's sole is offset from its frame (radius or offset)")
    legs = set(flat)
    for j in ids:
        if j not in legs and any(a in legs for a in _ancestors(model, j)):
            return _unsupported(robot, f"joint {model.names[j]} rides on a leg")
    data = model.createData()
    q0 = robot.q_stance.copy()
    q0[:7] = pin.neutral(model)[:7]
    pin.forwardKinematics(model, data, q0)
    axes = np.eye(3)[axis_of] * sign_of[:, None]
    fixed_rotation = np.array([data.oMi[j].rotation for j in ids])
    fixed_origin = np.array([data.oMi[j].translation for j in ids])
    mass = np.array([model.inertias[j].mass for j in ids])
    lever = np.array([model.inertias[j].lever for j in ids])
    root = model.inertias[1]
    J, F = len(ids), len(chains)
    subtree = np.zeros((J, J), dtype=bool)
    for j in ids:
        subtree[index[j], [index[i] for i in model.subtrees[j]]] = True
    foot_subtree = np.zeros((J, F), dtype=bool)
    for f, chain in enumerate(chains):
        for j in (*_ancestors(model, chain[-1]), chain[-1]):
            if j in index:
                foot_subtree[index[j], f] = True
    mount = [data.oMi[model.parents[c[0]]] * model.jointPlacements[c[0]] for c in chains]
    links = [[model.jointPlacements[j] for j in c] for c in chains]
    fixed = np.array([j not in legs for j in ids])
    centres = fixed_origin + np.einsum("jab,jb->ja", fixed_rotation, lever)
    fixed_moment = root.mass * np.asarray(root.lever) + (mass[fixed, None] * centres[fixed]).sum(0)
    return LegChains(
        robot=robot,
        leg_joint=np.array([[index[j] for j in c] for c in chains]),
        q_index=np.array([model.joints[j].idx_q for j in ids]),
        mount_rotation=np.array([m.rotation for m in mount]),
        mount_m=np.array([m.translation for m in mount]),
        link_rotation=np.array([[m.rotation for m in c] for c in links]),
        link_m=np.array([[m.translation for m in c] for c in links]),
        axis_index=np.array([[axis_of[index[j]] for j in c] for c in chains]),
        axis_sign=np.array([[sign_of[index[j]] for j in c] for c in chains]),
        foot_m=np.array([model.frames[f.frame_id].placement.translation for f in robot.feet]),
        fixed_origin_m=fixed_origin,
        fixed_axis=np.einsum("jab,jb->ja", fixed_rotation, axes),
        mass_kg=mass,
        lever_m=lever,
        fixed_centre_m=centres,
        fixed_moment_kg_m=fixed_moment,
        subtree=subtree,
        foot_subtree=foot_subtree,
        subtree_mass_kg=(subtree * mass).sum(axis=1),
        total_mass_kg=robot.mass,
        lower_rad=np.array([model.lowerPositionLimit[model.joints[j].idx_q] for j in ids]),
        upper_rad=np.array([model.upperPositionLimit[model.joints[j].idx_q] for j in ids]),
    )


def _signed_axis(model: pin.Model, joint_id: int) -> tuple[int, float] | None:
    """``(k, sign)`` of a revolute joint (one coordinate) about ``sign * e_k``, else ``None``."""
    joint = model.joints[joint_id]
    if joint.nq != 1 or joint.nv != 1:
        return None
    try:
        kind, axis = joint_motion(model, joint_id)
    except ValueError:
        return None
    k = int(np.argmax(np.abs(axis)))
    if kind != "revolute" or abs(abs(axis[k]) - 1.0) > 1e-12:
        return None
    return k, float(np.sign(axis[k]))


def _ancestors(model: pin.Model, joint_id: int) -> list[int]:
    out = []
    while model.parents[joint_id] > 0:
        joint_id = model.parents[joint_id]
        out.append(joint_id)
    return out


def _unsupported(robot: RobotModel, reason: str) -> None:
    log.debug("batched kinematics do not apply to robot %s: %s", robot.name, reason)
    return None
