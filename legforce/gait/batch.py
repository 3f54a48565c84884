"""The gait-cycle analysis of many instants at once (the batched path of ``analyse_plan``).

For each chunk of instants of a :class:`~legforce.gait.plan.GaitPlan`:

1. leg inverse kinematics of every foot of every instant, all at once
   (:meth:`~legforce.stance.chains.LegChains.solve_legs`, started from the stance angles);
2. forward kinematics, centre of mass and contact frames (:meth:`Surface.query_many`);
3. per support set, the flexibility method (:func:`~legforce.forces.batch.flexibility_solve`),
   the equilibrium residual, the friction state and the margins ``ssm`` and ``energy``
   (:func:`~legforce.stability.margins.support_margins_batch`);
4. the joint loads and torques ``tau = g(q) - sum J^T f``
   (:meth:`~legforce.stance.chains.LegChains.static_wrenches`, split by
   :func:`~legforce.robot.joint_loads.split_wrench`) and, per support segment with a section, the
   utilisation (:func:`~legforce.beams.utilisation.segment_utilisation_many`);

then one :class:`~legforce.gait.instant.GaitInstant` per instant, with the fields, flags and
numbers of
the one-instant path. An instant that does not clear every test of that path by a margin (the
``BATCH_*`` constants: a foot that does not reach, a joint at its limit, fewer than three support
feet, a near-mechanism, an ill-conditioned system, a residual, collinear feet, a terrain query
that fails) is handed to :func:`legforce.gait.instant.analyse_instant` from the joint angles of the
last
placed instant, as the one-instant path does: reach failures, strict or flagged, and their
messages are that path's own.

The one-instant path starts each inverse kinematics from the previous instant's angles, this
one from the stance; both stop at 1e-13 m, so on the same leg posture branch the angles agree
to about 1e-12 rad. ``Placement.iterations`` counts the batch's iterations (of the slowest leg).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from legforce.beams.stacked import StanceArrays
from legforce.beams.structure import segment_name, y_axes
from legforce.beams.utilisation import segment_utilisation_many
from legforce.core.constants import (
    BATCH_BASIC_CONDITION,
    BATCH_CONDITION_MARGIN,
    BATCH_HULL_TIE_M,
    BATCH_IK_GAP_M,
    BATCH_LIMIT_MARGIN_RAD,
    BATCH_RESIDUAL,
    BATCH_SEGMENT_M,
    JOINT_LIMIT_TOL_RAD,
    PLACEMENT_TOL_M,
)
from legforce.core.errors import LegforceError
from legforce.core.progress import Progress
from legforce.forces.batch import flexibility_solve
from legforce.forces.flexibility import MECHANISM_RCOND, SINGULAR_RCOND
from legforce.forces.solution import UNLOADED_FORCE_REL, contact_states
from legforce.gait.instant import GaitInstant, analyse_instant, instant_flags
from legforce.gait.plan import GaitPlan
from legforce.robot.joint_loads import JointLoads, split_wrench
from legforce.robot.model import RobotModel
from legforce.stability.margins import support_margins_batch
from legforce.stance.chains import LegChains, LegPoses, leg_chains
from legforce.stance.placement import FootPlacement, Placement
from legforce.terrain.surface import ContactFrame, Surface, tangent_frames

__all__ = ["BatchModel", "analyse_batched", "batch_model"]

log = logging.getLogger(__name__)

#: instants per chunk (progress is reported after each)
CHUNK = 500


@dataclass(frozen=True)
class BatchModel:
    """A robot ready for the batched analysis.

    Attributes
    ----------
    robot, chains
        The robot and its legs as arrays.
    foot_names, joint_names
        The robot's foot and actuated joint names.
    flexibility
        (F, D, 3) ``1/GI_x, 1/EI_y, 1/EI_z`` of every leg segment [1/(N m^2)].
    axial
        (F, D) ``1/EA`` (0: axially rigid) [1/N].
    foot_mu
        (F,) foot friction coefficients.
    effort_index, effort_limit_Nm
        (E,) joints with a torque limit (index into ``robot.joint_names``) and the limits.
    """

    robot: RobotModel
    chains: LegChains
    foot_names: tuple[str, ...]
    joint_names: tuple[str, ...]
    flexibility: np.ndarray
    axial: np.ndarray
    foot_mu: np.ndarray
    effort_index: np.ndarray
    effort_limit_Nm: np.ndarray


def batch_model(robot: RobotModel) -> BatchModel | None:
    """The batch's view of ``robot``, or ``None`` where the batch does not apply (legs that
    are not disjoint revolute chains, legs without beam sections, or compliant inter-module
    joints: the batch's flexibility method assumes a rigid platform)."""
    if robot.joint_stiffness:
        log.debug("robot %s: compliant inter-module joints; one instant at a time", robot.name)
        return None
    chains = leg_chains(robot)
    if chains is None:
        return None
    if any(len(f.sections) != chains.depth for f in robot.feet):
        log.debug("robot %s: a leg has no beam sections; one instant at a time", robot.name)
        return None
    stiffness = [[s.stiffness() for s in f.sections] for f in robot.feet]
    flexibility = [
        [[1 / float(s["GI_x"]), 1 / float(s["EI_y"]), 1 / float(s["EI_z"])] for s in leg]
        for leg in stiffness
    ]
    axial = [[0.0 if s["EA"] is None else 1 / float(s["EA"]) for s in leg] for leg in stiffness]
    names = robot.joint_names
    return BatchModel(
        robot=robot,
        chains=chains,
        foot_names=robot.foot_names,
        joint_names=names,
        flexibility=np.array(flexibility),
        axial=np.array(axial),
        foot_mu=np.array([f.mu for f in robot.feet]),
        effort_index=np.array([names.index(n) for n in robot.effort_limits], dtype=int),
        effort_limit_Nm=np.array(list(robot.effort_limits.values()), dtype=float),
    )


def analyse_batched(
    model: BatchModel,
    surface: Surface,
    plan: GaitPlan,
    strict_reach: bool,
    progress: Progress,
) -> list[GaitInstant]:
    """Every instant of ``plan`` by the flexibility method, :data:`CHUNK` instants at a time
    (module docstring)."""
    robot, n, chunk = model.robot, len(plan.times_s), CHUNK
    instants: list[GaitInstant] = []
    last_q: np.ndarray | None = None  # configuration of the last placed instant
    alone = 0
    for start in range(0, n, chunk):
        index = np.arange(start, min(n, start + chunk))
        try:
            done = _analyse_chunk(model, surface, plan, index)
        except LegforceError as exc:  # e.g. a terrain query: the one-instant path says where
            log.debug("batched chunk at instant %d failed (%s)", start, exc)
            done = {}
        for k in index.tolist():
            if k in done:
                instant, q = done[k]
            else:
                alone += 1
                angles = None if last_q is None else robot.joint_angles(last_q)
                instant, q = analyse_instant(
                    robot, surface, plan, k, angles, "flexibility", strict_reach
                )
            instants.append(instant)
            if q is not None:
                last_q = q
        progress(len(instants), n)
    log.info("gait: %d instants batched, %d analysed one at a time", n - alone, alone)
    return instants


@dataclass(frozen=True)
class _Kinematics:
    """The placed instants of a chunk (``M`` of them), world frame."""

    rows: np.ndarray  # (M,) index into the plan
    q: np.ndarray  # (M, nq)
    rotation: np.ndarray  # (M, 3, 3) base
    feet_m: np.ndarray  # (M, F, 3)
    joint_origin_m: np.ndarray  # (M, J, 3)
    joint_axis: np.ndarray  # (M, J, 3)
    com_m: np.ndarray  # (M, 3)
    iterations: np.ndarray  # (M,)
    poses: LegPoses  # base frame


def _analyse_chunk(
    model: BatchModel, surface: Surface, plan: GaitPlan, index: np.ndarray
) -> dict[int, tuple[GaitInstant, np.ndarray]]:
    """The instants of ``index`` that the batch can vouch for, by plan index."""
    kin = _place(model, plan, index)
    if not len(kin.rows):
        return {}
    contacts = _contacts(model, surface, kin.feet_m)
    support = plan.support[kin.rows]
    M, F = support.shape
    statics = _Statics.empty(M, F)
    for mask in np.unique(support, axis=0):
        rows = np.flatnonzero(np.all(support == mask, axis=1))
        _support_set(model, surface, kin, rows, np.flatnonzero(mask), contacts, statics)
    gravity_base = np.einsum("mji,j->mi", kin.rotation, surface.gravity)
    forces_base = np.einsum("mji,mfj->mfi", kin.rotation, statics.forces)
    force, moment = model.chains.static_wrenches(kin.poses, forces_base, gravity_base)
    parts = np.stack(split_wrench(force, moment, kin.poses.joint_axis), axis=-1)  # (M, J, 4)
    good = statics.good & np.all(np.isfinite(parts), axis=(1, 2))
    return _instants(model, surface, plan, kin, contacts, statics, parts, good)


def _base_rotations(quaternions: np.ndarray) -> np.ndarray:
    """(N, 3, 3) rotations of (N, 4) quaternions ``(x, y, z, w)`` (Eigen's formula)."""
    x, y, z, w = quaternions.T
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
            np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
            np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
        ],
        axis=1,
    )


def _place(model: BatchModel, plan: GaitPlan, index: np.ndarray) -> _Kinematics:
    """Leg inverse kinematics of the instants of ``index``; keeps those placed with a margin."""
    robot, chains = model.robot, model.chains
    q = np.repeat(robot.q_stance[None], len(index), axis=0)
    q[:, :3] = plan.base_world_m[index]
    for row, R in zip(q, plan.base_rotation[index], strict=True):
        row[3:7] = pin.Quaternion(np.asarray(R, dtype=float)).coeffs()
    rotation, base = _base_rotations(q[:, 3:7]), q[:, :3]
    targets = np.einsum("nji,nfj->nfi", rotation, plan.targets_world_m[index] - base[:, None])
    leg_q = chains.q_index[chains.leg_joint]  # (F, D)
    angles, gaps, iterations = chains.solve_legs(targets, robot.q_stance[leg_q])
    q[:, leg_q] = angles
    joints = q[:, chains.q_index]
    band = JOINT_LIMIT_TOL_RAD - BATCH_LIMIT_MARGIN_RAD
    within = np.all(
        (joints >= chains.lower_rad - band) & (joints <= chains.upper_rad + band), axis=1
    )
    keep = (
        (gaps.max(axis=1) <= BATCH_IK_GAP_M)
        & within
        & (plan.support[index].sum(axis=1) >= 3)
        & np.all(np.isfinite(q), axis=1)
    )
    poses = chains.forward(angles[keep])
    R, p = rotation[keep], base[keep]

    def world(points: np.ndarray) -> np.ndarray:
        return np.einsum("mij,mkj->mki", R, points) + p[:, None]

    return _Kinematics(
        rows=index[keep],
        q=q[keep],
        rotation=R,
        feet_m=world(poses.feet_m),
        joint_origin_m=world(poses.joint_origin_m),
        joint_axis=np.einsum("mij,mkj->mki", R, poses.joint_axis),
        com_m=np.einsum("mij,mj->mi", R, poses.com_m) + p,
        iterations=iterations[keep],
        poses=poses,
    )


@dataclass(frozen=True)
class _Contacts:
    """Every foot of the placed instants of a chunk on the terrain (M instants, F feet)."""

    point_m: np.ndarray  # (M, F, 3) closest surface point
    rotation: np.ndarray  # (M, F, 3, 3) contact frame, columns t1, t2, n
    t1: np.ndarray  # (M, F, 3) the columns, contiguous
    t2: np.ndarray
    normal: np.ndarray
    signed_m: np.ndarray  # (M, F) signed distance of the foot
    terrain_mu: np.ndarray  # (M, F) the terrain's friction coefficient
    mu: np.ndarray  # (M, F) min(foot, terrain)


def _contacts(model: BatchModel, surface: Surface, feet_m: np.ndarray) -> _Contacts:
    """Closest points, contact frames, signed distances and friction of every foot
    (``Surface.contact`` of each)."""
    M, F, _ = feet_m.shape
    closest, normals, signed = surface.query_many(feet_m.reshape(-1, 3))
    frames = tangent_frames(normals).reshape(M, F, 3, 3)
    terrain_mu = surface.mu_many(closest).reshape(M, F)
    columns = [np.ascontiguousarray(frames[..., j]) for j in range(3)]
    return _Contacts(
        closest.reshape(M, F, 3), frames, *columns, signed.reshape(M, F), terrain_mu,
        np.minimum(model.foot_mu, terrain_mu),
    )  # fmt: skip


@dataclass(frozen=True)
class _Statics:
    """Forces, friction state, residuals and margins of the placed instants of a chunk."""

    forces: np.ndarray  # (M, F, 3) world [N], zero for swing feet
    normal_N: np.ndarray  # (M, F)
    slip: np.ndarray  # (M, F) bool
    lift_off: np.ndarray  # (M, F) bool
    ssm_m: np.ndarray  # (M,)
    energy_J: np.ndarray  # (M,)
    residual: np.ndarray  # (M,) relative
    good: np.ndarray  # (M,) clear of every threshold of the one-instant path
    utilisation: np.ndarray  # (M,) worst sigma_vm / allowable (NaN: no stressed segment)
    critical: np.ndarray  # (M, 2) foot and depth of that segment (-1: none)

    @classmethod
    def empty(cls, M: int, F: int) -> _Statics:
        nan = np.full(M, np.nan)
        return cls(np.zeros((M, F, 3)), np.zeros((M, F)), np.zeros((M, F), dtype=bool),
                   np.zeros((M, F), dtype=bool), nan.copy(), nan.copy(), nan.copy(),
                   np.zeros(M, dtype=bool), nan.copy(),
                   np.full((M, 2), -1, dtype=int))  # fmt: skip


def _stance_arrays(
    model: BatchModel,
    surface: Surface,
    kin: _Kinematics,
    rows: np.ndarray,
    feet: np.ndarray,
    frames: np.ndarray,
) -> tuple[StanceArrays, np.ndarray]:
    """The stances of ``rows`` (support ``feet``) as arrays, and their shortest segment [m]."""
    leg = model.chains.leg_joint[feet]  # (n, D)
    foot_points = kin.feet_m[rows][:, feet]  # (m, n, 3)
    points = np.concatenate([kin.joint_origin_m[rows][:, leg], foot_points[:, :, None]], axis=2)
    starts, ends = points[:, :, :-1], points[:, :, 1:]
    length = np.linalg.norm(ends - starts, axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        x_axis = (ends - starts) / length[..., None]
    axes = kin.joint_axis[rows][:, leg]  # (m, n, D, 3)
    distal = np.concatenate([axes[:, :, 1:], axes[:, :, -1:]], axis=2)
    weight = model.robot.mass * np.asarray(surface.gravity, dtype=float)
    arrays = StanceArrays(
        foot_points=foot_points,
        rotations=frames[rows][:, feet],
        starts=starts,
        ends=ends,
        y_axes=y_axes(axes, x_axis, distal),
        flexibility=model.flexibility[feet],
        axial=model.axial[feet],
        terrain=np.zeros((len(feet), 3)),
        wrench=np.repeat(np.concatenate([weight, np.zeros(3)])[None], len(rows), axis=0),
        reference=kin.com_m[rows],
    )
    return arrays, length.min(axis=(1, 2))


def _support_set(
    model: BatchModel,
    surface: Surface,
    kin: _Kinematics,
    rows: np.ndarray,
    feet: np.ndarray,
    contacts: _Contacts,
    out: _Statics,
) -> None:
    """Forces, friction state, residual and margins of the instants ``rows`` that share the
    support ``feet``, written into ``out``."""
    arrays, shortest = _stance_arrays(model, surface, kin, rows, feet, contacts.rotation)
    try:
        with np.errstate(all="ignore"):
            solved = flexibility_solve(arrays)
    except np.linalg.LinAlgError:  # an exactly singular stance: left to the one-instant path
        log.debug("support %s: singular batched system", feet.tolist())
        return
    forces = solved.forces  # (m, n, 3)
    local = np.einsum("mnji,mnj->mni", arrays.rotations, forces)  # (T1, T2, N)
    tangential = np.hypot(local[..., 0], local[..., 1])
    mu = contacts.mu[rows][:, feet]
    weight_N = model.robot.mass * float(np.linalg.norm(surface.gravity))
    ssm, height, undecided = support_margins_batch(
        arrays.foot_points, arrays.reference, surface.gravity, kin.rotation[rows][:, :, 0],
        BATCH_HULL_TIE_M,
    )  # fmt: skip
    residual = _residual(arrays, forces, weight_N)
    good = (
        (solved.equilibrium_rcond > 2 * MECHANISM_RCOND * BATCH_CONDITION_MARGIN)
        & (solved.basic_condition < BATCH_BASIC_CONDITION)
        & (1.0 / solved.delta_condition > SINGULAR_RCOND * BATCH_CONDITION_MARGIN)
        & (shortest > BATCH_SEGMENT_M)
        & (residual <= BATCH_RESIDUAL)
        & ~undecided
        & np.all(np.isfinite(forces), axis=(1, 2))
        & np.isfinite(ssm)
        & np.isfinite(height)
    )
    block = (rows[:, None], feet)
    zero_N = UNLOADED_FORCE_REL * np.maximum(weight_N, np.abs(forces).sum(axis=(1, 2)))
    state = contact_states(local[..., 2], tangential, mu, zero_N[:, None])
    out.forces[block], out.normal_N[block] = forces, state.normal_N
    out.slip[block], out.lift_off[block] = state.slip, state.lift_off
    out.ssm_m[rows], out.energy_J[rows] = ssm, weight_N * height
    out.residual[rows], out.good[rows] = residual, good
    out.utilisation[rows], out.critical[rows] = _utilisation(model, arrays, forces, feet)


def _utilisation(
    model: BatchModel, arrays: StanceArrays, forces: np.ndarray, feet: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """(m,) worst utilisation of the support segments with a section (NaN: none) and (m, 2)
    the foot (index into the robot's feet) and depth of that segment (-1: none)."""
    m = len(forces)
    worst, which = np.full(m, np.nan), np.full((m, 2), -1, dtype=int)
    for j, f in enumerate(feet.tolist()):
        for d, spec in enumerate(model.robot.feet[f].sections):
            section, material = spec.beam_section(), spec.beam_material()
            if section is None or material is None:
                continue
            use = segment_utilisation_many(
                section, material.allowable_Pa, arrays.starts[:, j, d], arrays.ends[:, j, d],
                arrays.y_axes[:, j, d], arrays.foot_points[:, j], forces[:, j],
            )  # fmt: skip
            larger = ~(use <= worst)  # NaN (none yet) or larger; the first of equals stays
            worst[larger], which[larger] = use[larger], (f, d)
    return worst, which


def _residual(arrays: StanceArrays, forces: np.ndarray, weight_N: float) -> np.ndarray:
    """(m,) relative equilibrium residuals, as ``legforce.forces.solution.equilibrium_residual``."""
    arm = arrays.foot_points - arrays.reference[:, None]
    force_N = np.linalg.norm(forces.sum(axis=1) + arrays.wrench[:, :3], axis=1)
    moment_Nm = np.linalg.norm(np.cross(arm, forces).sum(axis=1) + arrays.wrench[:, 3:], axis=1)
    scale = np.maximum(np.maximum(weight_N, np.linalg.norm(arrays.wrench[:, :3], axis=1)), 1e-300)
    return np.maximum(force_N, moment_Nm / np.linalg.norm(arm, axis=-1).max(axis=1)) / scale


def _instants(
    model: BatchModel,
    surface: Surface,
    plan: GaitPlan,
    kin: _Kinematics,
    contacts: _Contacts,
    statics: _Statics,
    parts: np.ndarray,
    good: np.ndarray,
) -> dict[int, tuple[GaitInstant, np.ndarray]]:
    """The :class:`GaitInstant` (and configuration) of every ``good`` placed instant; ``parts``
    (M, J, 4) the joint loads (axial, radial, tilting, torque: the joint torque, ``a . M_j`` as
    :meth:`~legforce.stance.chains.LegChains.static_torques`)."""
    support = plan.support[kin.rows]
    torques = parts[..., 3]
    kinds = ("revolute",) * len(model.joint_names)  # the batch's joints (leg_chains)
    effort = np.abs(torques[:, model.effort_index]) / model.effort_limit_Nm
    ratio = effort.max(axis=1) if effort.shape[1] else np.zeros(len(torques))
    signed, terrain_mu, mu = (
        a.tolist() for a in (contacts.signed_m, contacts.terrain_mu, contacts.mu)
    )
    normal, slip, lift = (a.tolist() for a in (statics.normal_N, statics.slip, statics.lift_off))
    out = {}
    for m in np.flatnonzero(good).tolist():
        on = support[m].tolist()
        feet = []
        for i, (name, onground) in enumerate(zip(model.foot_names, on, strict=True)):
            point, n, t1, t2 = (a[m, i] for a in (contacts.point_m, contacts.normal, contacts.t1,
                                                  contacts.t2))  # fmt: skip
            contact = ContactFrame(point, n, t1, t2, terrain_mu[m][i], signed[m][i])
            feet.append(FootPlacement(name, onground, kin.feet_m[m, i], contact, mu[m][i]))
            if not onground and signed[m][i] < -PLACEMENT_TOL_M:
                log.warning("swing foot %s is %.3g m inside the terrain", name, -signed[m][i])
        placement = Placement(
            model.robot, surface, kin.q[m], tuple(feet),
            max(abs(d) for d, s_ in zip(signed[m], on, strict=True) if s_), "targets",
            int(kin.iterations[m]),
        )  # fmt: skip
        names = [n for n, s_ in zip(model.foot_names, on, strict=True) if s_]
        normals = {n: normal[m][i] for i, n in enumerate(model.foot_names) if on[i]}
        slips = {n: slip[m][i] for i, n in enumerate(model.foot_names) if on[i]}
        lifts = {n: lift[m][i] for i, n in enumerate(model.foot_names) if on[i]}
        ssm, r = float(statics.ssm_m[m]), float(ratio[m])
        k = int(kin.rows[m])
        use = None if np.isnan(statics.utilisation[m]) else float(statics.utilisation[m])
        f, d = statics.critical[m].tolist()
        critical = None if use is None else f"{model.foot_names[f]}.{segment_name(model.robot, d)}"
        out[k] = (
            GaitInstant(
                float(plan.times_s[k]), tuple(names), placement, ssm, float(statics.energy_J[m]),
                normals, slips, r, float(statics.residual[m]),
                tuple(instant_flags(ssm, slips, r, lifts, (use, critical))),
                dict(zip(model.joint_names, torques[m].tolist(), strict=True)),
                tuple(kin.com_m[m].tolist()), utilisation=use, critical_segment=critical,
                forces_world_N={n: tuple(statics.forces[m, i].tolist())
                                for i, n in enumerate(model.foot_names) if on[i]},
                joint_loads=JointLoads(model.joint_names, kinds, parts[m]),
            ),
            kin.q[m],
        )  # fmt: skip
    return out
