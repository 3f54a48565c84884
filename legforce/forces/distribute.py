"""One entry point for every force method: ``solve(placement, method=...) -> ForceSolution``."""

from __future__ import annotations

import logging
import math
import warnings
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from legforce.beams.structure import StanceStructure, TerrainCompliance, build_structure
from legforce.core.constants import SMALL_ROTATION_RAD
from legforce.core.errors import AnalysisError, InputError, LegforceWarning
from legforce.core.limits import FOOTHOLD_ERROR_MAX_M
from legforce.core.threads import single_blas_thread
from legforce.forces.flexibility import solve_flexibility
from legforce.forces.methods import ELASTIC_METHODS, METHODS
from legforce.forces.solution import ForceSolution
from legforce.robot.joint_loads import BodyWrench, joint_loads
from legforce.robot.platform import load_joint
from legforce.robot.torques import external_generalized_force, feet_jacobian, joint_torques
from legforce.stance.contacts import ContactSet, contact_set
from legforce.stance.load import ExternalLoad, StanceLoad, stance_load
from legforce.stance.placement import Placement

if TYPE_CHECKING:
    from legforce.forces.qp import QpOptions, TorqueLimits

__all__ = [
    "ELASTIC_METHODS",
    "METHODS",
    "RESIDUAL_LIMIT",
    "solve",
    "solve_contacts",
    "torque_limits",
]

log = logging.getLogger(__name__)

#: a solution whose relative equilibrium residual exceeds this is an error, not an answer
RESIDUAL_LIMIT = 1e-6


@single_blas_thread()
def solve_contacts(
    contacts: ContactSet,
    load: StanceLoad,
    structure: StanceStructure | None = None,
    method: str = "flexibility",
    redundants: Sequence[str] | None = None,
    qp: QpOptions | None = None,
    imposed: np.ndarray | None = None,
) -> tuple[np.ndarray, dict[str, object]]:
    """Forces (n, 3) world [N] and diagnostics of one method, without joint torques;
    ``imposed`` (n, 3) the footholds' displacements in their contact frames [m] (the elastic
    methods only)."""
    if method not in METHODS:
        raise InputError(f"unknown force method {method!r} (expected one of: {', '.join(METHODS)})")
    if method in ELASTIC_METHODS and structure is None:
        raise InputError(f"the {method} method needs the legs' structure")
    if imposed is not None and method not in ELASTIC_METHODS:
        raise InputError(
            f"foothold errors need an elastic method ({', '.join(ELASTIC_METHODS)}), not {method}"
        )
    # each method's module is imported where it is used: a run loads the one it solves by
    if method == "flexibility":
        return solve_flexibility(contacts, load, structure, redundants, imposed)  # type: ignore[arg-type]
    if method == "stiffness":
        from legforce.forces.stiffness import solve_stiffness

        return solve_stiffness(contacts, load, structure, imposed)  # type: ignore[arg-type]
    if method == "elastic-friction":
        from legforce.forces.elastic_friction import solve_elastic_friction

        return solve_elastic_friction(contacts, load, structure, imposed)  # type: ignore[arg-type]
    if method == "stick-slip":
        from legforce.forces.stick_slip import solve_stick_slip

        return solve_stick_slip(contacts, load, structure, imposed)  # type: ignore[arg-type]
    if method in ("least-norm", "determinate"):
        from legforce.forces.simple import solve_determinate, solve_least_norm

        simple = solve_least_norm if method == "least-norm" else solve_determinate
        return simple(contacts, load)
    from legforce.forces.qp import solve_qp

    return solve_qp(contacts, load, qp)


def _external_wrench(placement: Placement, load: ExternalLoad | None) -> BodyWrench | None:
    """The external load on the body carrying it (None without a load)."""
    if load is None:
        return None
    joint_id = load_joint(placement.robot, placement.q, load.point, load.module)
    return BodyWrench(joint_id, load.force, load.point, load.moment)


def _external_torque(placement: Placement, wrench: BodyWrench | None) -> np.ndarray | None:
    """``J_e^T w_e`` of the external load ``wrench`` (None without a load)."""
    if wrench is None:
        return None
    return external_generalized_force(placement.robot, placement.q, *wrench)


def torque_limits(
    placement: Placement, contacts: ContactSet, external: np.ndarray | None = None
) -> TorqueLimits:
    """Joint-torque limits of the support legs, linear in the foot forces (for the QP);
    ``external`` is the (nv,) ``J_e^T w_e`` of an external load, if any."""
    import pinocchio as pin

    from legforce.forces.qp import TorqueLimits

    robot = placement.robot
    model = robot.model
    with robot.scratch_data() as data:
        pin.computeJointJacobians(model, data, placement.q)
        pin.updateFramePlacements(model, data)
        feet = feet_jacobian(robot, data, contacts.names, contacts.points)  # (n, 3, nv)
    jac = feet.reshape(-1, model.nv).T  # (nv, 3n), at the soles
    tau_0 = joint_torques(
        robot,
        placement.q,
        (),
        np.zeros((0, 3)),
        placement.surface.gravity,
        external,
    )
    names = tuple(n for n in robot.joint_names if n in robot.effort_limits)
    rows = [model.joints[model.getJointId(n)].idx_v for n in names]
    return TorqueLimits(
        names=names,
        jacobian_T=jac[rows],
        tau_0=tau_0[rows],
        limit=np.array([robot.effort_limits[n] for n in names]),
    )


@single_blas_thread()
def solve(
    placement: Placement,
    method: str = "flexibility",
    load: ExternalLoad | None = None,
    structure: StanceStructure | None = None,
    terrain_compliance: dict[str, TerrainCompliance] | TerrainCompliance | None = None,
    redundants: Sequence[str] | None = None,
    qp: QpOptions | None = None,
    limit_torques: bool = False,
    foothold_errors: dict[str, Sequence[float]] | None = None,
) -> ForceSolution:
    """Foot forces of a placed stance by ``method``, with friction state, joint torques and
    joint loads (:mod:`legforce.robot.joint_loads`).

    Parameters
    ----------
    placement
        The stance (support feet on the terrain).
    method
        ``flexibility`` (seed 001), ``stiffness``, ``least-norm``, ``determinate``, ``qp``,
        ``elastic-friction`` (the elastic structure on unilateral frictional contacts: a convex
        program, associated flow) or ``stick-slip`` (the same by load increments, Coulomb's
        non-associated law).
    load
        External wrench in addition to the weight (payload, wind).
    structure
        The legs' beam model; built from the placement when needed and not given.
    terrain_compliance
        Terrain springs (one for all contacts, or per foot) for the structural methods.
    redundants
        Redundant reaction components for the flexibility method (default: chosen automatically).
    qp
        Options of the QP method; its ``closest`` objective defaults to the flexibility forces.
    limit_torques
        Add the description's joint-torque limits to the QP.
    foothold_errors
        Foot name -> displacement of its foothold [m] in the contact frame (``t1, t2, n``:
        ``(0, 0, -0.002)`` is a foot standing 2 mm low), for the elastic methods.

    Raises
    ------
    AnalysisError
        The result is not in equilibrium (residual above ``RESIDUAL_LIMIT`` of the weight).
    """
    contacts = contact_set(placement)
    imposed = imposed_displacements(contacts, foothold_errors)
    applied = stance_load(placement, load)
    needs_structure = method in ELASTIC_METHODS or (
        method == "qp"
        and qp is not None
        and qp.objective == "closest"
        and qp.reference_forces is None
    )
    if needs_structure and structure is None:
        structure = build_structure(placement, terrain_compliance)
    wrench = _external_wrench(placement, load)
    external = _external_torque(placement, wrench)
    if method == "qp":
        from legforce.forces.qp import QpOptions

        qp = qp or QpOptions()
        if qp.objective == "closest" and qp.reference_forces is None:
            reference, _ = solve_flexibility(contacts, applied, structure, redundants)  # type: ignore[arg-type]
            qp = QpOptions(**{**qp.__dict__, "reference_forces": reference})
        if limit_torques:
            qp = QpOptions(
                **{**qp.__dict__, "torque_limits": torque_limits(placement, contacts, external)}
            )
    forces, diagnostics = solve_contacts(
        contacts, applied, structure, method, redundants, qp, imposed
    )
    tau = joint_torques(
        placement.robot,
        placement.q,
        contacts.names,
        forces,
        placement.surface.gravity,
        external,
        contacts.points,
    )
    robot = placement.robot
    torques = dict(zip(robot.joint_names, tau[robot.joint_v_indices].tolist(), strict=True))
    diagnostics["base_wrench_residual"] = math.sqrt(tau[:6] @ tau[:6])  # np.linalg.norm's sum
    loads = joint_loads(
        placement.robot,
        placement.q,
        contacts.names,
        forces,
        contacts.points,
        placement.surface.gravity,
        wrench,
    )
    if foothold_errors:  # what the forces were solved with (reports, deflections)
        diagnostics["foothold_errors_m"] = {
            name: [float(v) for v in value] for name, value in foothold_errors.items()
        }
    solution = ForceSolution.build(
        method, contacts, forces, applied, torques, diagnostics, joint_loads=loads
    )
    if not solution.residual.relative <= RESIDUAL_LIMIT:
        raise AnalysisError(
            f"{method}: equilibrium residual {solution.residual.relative:.3g} of the weight "
            f"exceeds "
            f"{RESIDUAL_LIMIT:g} (force {solution.residual.force_N:.3g} N, moment "
            f"{solution.residual.moment_Nm:.3g} N m)"
        )
    _warn_large_rotations(method, diagnostics)
    log.info("%s: %d feet, residual %.2e W", method, len(contacts), solution.residual.relative)
    return solution


def imposed_displacements(
    contacts: ContactSet, errors: dict[str, Sequence[float]] | None
) -> np.ndarray | None:
    """(n, 3) foothold displacements in the contact frames [m] of ``errors`` (foot name ->
    ``(t1, t2, n)``; ``None`` without any), checked (a foot in support, 3 finite numbers
    within :data:`FOOTHOLD_ERROR_MAX_M`)."""
    if not errors:
        return None
    imposed = np.zeros((len(contacts), 3))
    for name, value in errors.items():
        if name not in contacts.names:
            raise InputError(
                f"foothold error on foot {name}, which is not in support (support: "
                f"{', '.join(contacts.names)})"
            )
        row = np.asarray(value, dtype=float)
        if row.shape != (3,) or not np.all(np.isfinite(row)):
            raise InputError(
                f"foothold error of {name} must be 3 finite numbers [m] (t1, t2, n), got {value!r}"
            )
        if np.abs(row).max() > FOOTHOLD_ERROR_MAX_M:
            raise InputError(
                f"foothold error of {name} is {np.abs(row).max():g} m; the linear model takes "
                f"at most {FOOTHOLD_ERROR_MAX_M:g} m"
            )
        imposed[contacts.names.index(name)] = row
    return imposed


def _warn_large_rotations(method: str, diagnostics: dict[str, object]) -> None:
    """Warn when a compliant inter-module joint turns beyond the small-rotation hypothesis."""
    rotations: dict[str, float] = diagnostics.get("joint_rotations_rad", {})  # type: ignore[assignment]
    large = {name: phi for name, phi in rotations.items() if abs(phi) > SMALL_ROTATION_RAD}
    if large:
        listed = ", ".join(f"{name} {phi:+.3f} rad" for name, phi in large.items())
        warnings.warn(
            f"{method}: inter-module springs turn {listed}, beyond the small-rotation "
            f"hypothesis ({SMALL_ROTATION_RAD} rad) of the linear model; the forces are "
            "indicative only (stiffer springs or more support feet)",
            LegforceWarning,
            stacklevel=3,
        )
