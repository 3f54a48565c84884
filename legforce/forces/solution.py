"""The result of every force method: forces, friction use, residual, torques, diagnostics."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from legforce.core.io import finite_or_none
from legforce.robot.joint_loads import JointLoads
from legforce.stance.contacts import ContactSet, equilibrium_matrix
from legforce.stance.load import StanceLoad

#: foot-force components smaller than this fraction of the load (the weight, or the sum of the
#: foot forces' magnitudes if larger) are rounding, counted as zero: a QP leaves unloaded feet at
#: N = -1e-15, which must be neither lift-off nor slip (legforce's choice: far below any
#: physical force, far above double rounding of the equilibrium)
UNLOADED_FORCE_REL = 1e-9

__all__ = [
    "ContactStates",
    "EquilibriumResidual",
    "FootForce",
    "ForceSolution",
    "contact_states",
    "foot_state",
]


@dataclass(frozen=True)
class EquilibriumResidual:
    """How far a force distribution is from platform equilibrium.

    Attributes
    ----------
    force_N
        Norm of the force imbalance [N].
    moment_Nm
        Norm of the moment imbalance about the centre of mass [N m].
    relative
        ``max(force_N, moment_Nm / arm) / weight`` with ``arm`` the largest foot distance from
        the centre of mass: the imbalance as a fraction of the weight.
    """

    force_N: float
    moment_Nm: float
    relative: float

    def to_dict(self) -> dict[str, float]:
        return {"force_N": self.force_N, "moment_Nm": self.moment_Nm, "relative": self.relative}


class ContactStates(NamedTuple):
    """Friction state of feet (arrays of the same shape, e.g. (n,) or (instants, n))."""

    normal_N: np.ndarray  # the normal force [N], 0 where it is rounding (|N| <= zero_N)
    unloaded: np.ndarray  # no force at all: |N| and T both within rounding of zero
    slip: np.ndarray  # pressing (N >= 0) with a tangential force beyond mu N
    lift_off: np.ndarray  # in tension (N < 0): the terrain would have to pull


def contact_states(
    normal_N: np.ndarray, tangential_N: np.ndarray, mu: np.ndarray, zero_N: np.ndarray | float
) -> ContactStates:
    """Lift-off, slip and unloaded feet from their normal and tangential forces [N].

    Components within ``zero_N`` (``UNLOADED_FORCE_REL`` of the load: rounding) count as zero,
    so that a foot a solver left at ``N = -1e-15, T = 0`` is unloaded, neither lift-off nor
    slip. The one rule of :meth:`ForceSolution.build` and of the batched gait analysis.
    """
    normal_N = np.asarray(normal_N, dtype=float)
    tangential_N = np.asarray(tangential_N, dtype=float)
    zero_N = np.asarray(zero_N, dtype=float)
    small = np.abs(normal_N) <= zero_N
    unloaded = small & (tangential_N <= zero_N)
    normal = np.where(small, 0.0, normal_N)
    # beyond the cone by more than rounding: a foot the elastic-friction methods put on its cone
    # has T = mu N to the last bits, which is holding, not slipping
    slip = ~unloaded & (normal >= 0.0) & (tangential_N > mu * normal + zero_N)
    return ContactStates(normal, unloaded, slip, normal < 0.0)


@dataclass(frozen=True)
class FootForce:
    """The force of the terrain on one foot and its friction state.

    Attributes
    ----------
    name
        Foot name.
    point, normal
        (3,) contact point [m] and outward unit normal.
    force
        (3,) force, world [N].
    N
        Normal part ``f . n`` [N] (negative: the terrain would have to pull).
    T
        Magnitude of the tangential part [N]; ``T1``, ``T2`` its components along t1, t2.
    mu
        Friction coefficient of the contact.
    friction_use
        ``T / (mu N)`` (``inf`` when ``N <= 0`` with a tangential force; 0 for an unloaded foot,
        whose ``N`` and ``T`` are both within ``UNLOADED_FORCE_REL`` of the load and count as
        zero).
    mu_required
        Smallest friction coefficient that holds the foot, ``T / N`` (``inf`` when ``N <= 0``).
    slip
        The foot presses (``N >= 0``) but friction cannot hold it: ``T > mu N`` (at ``N = 0``
        any tangential force slips). A foot in tension is lift-off, not slip.
    lift_off
        ``N < 0``: the terrain would have to pull the foot down; the foot lifts off (the
        solution holds only if the foot were glued).
    contact_state
        For the methods on unilateral frictional contacts (``elastic-friction``,
        ``stick-slip``): ``stick``, ``slide`` (on its cone, sliding) or ``lift`` (off the
        ground); ``None`` for the methods whose feet are pinned.
    moved_m
        For the same methods: the foot's displacement from its foothold in its contact frame
        ``(t1, t2, n)`` [m] (the slip along the ground and the gap); ``None`` otherwise.
    """

    name: str
    point: np.ndarray
    normal: np.ndarray
    force: np.ndarray
    N: float
    T: float
    T1: float
    T2: float
    mu: float
    friction_use: float
    mu_required: float
    slip: bool
    lift_off: bool
    contact_state: str | None = None
    moved_m: tuple[float, float, float] | None = None

    @property
    def slip_m(self) -> float | None:
        """Tangential slip [m] (``None``: a pinned method)."""
        return None if self.moved_m is None else float(np.hypot(*self.moved_m[:2]))

    @property
    def gap_m(self) -> float | None:
        """Separation from the foothold along the normal [m] (``None``: a pinned method)."""
        return None if self.moved_m is None else float(self.moved_m[2])

    @property
    def status(self) -> str:
        """``LIFT-OFF``, ``slip``, ``unloaded`` (no force at all) or ``ok``; for the methods on
        unilateral frictional contacts (``contact_state`` given) ``slides`` (on its cone, sliding)
        and ``lifted`` (off the ground) are results, not violations."""
        if self.lift_off:
            return "LIFT-OFF"
        if self.slip:
            return "slip"
        if self.contact_state == "slide":
            return "slides"
        if self.contact_state == "lift":
            return "lifted"
        return "unloaded" if self.N == 0.0 and self.T == 0.0 else "ok"

    def to_dict(self) -> dict[str, object]:
        return {
            "name": self.name,
            "point": self.point.tolist(),
            "normal": self.normal.tolist(),
            "force": self.force.tolist(),
            "N": self.N,
            "T": self.T,
            "T1": self.T1,
            "T2": self.T2,
            "mu": self.mu,
            "friction_use": finite_or_none(self.friction_use),
            "mu_required": finite_or_none(self.mu_required),
            "slip": self.slip,
            "lift_off": self.lift_off,
            **({} if self.contact_state is None else {"contact_state": self.contact_state}),
        }


@dataclass(frozen=True)
class ForceSolution:
    """Foot forces of a stance by one method.

    Attributes
    ----------
    method
        One of :data:`legforce.forces.METHODS`.
    contacts
        The support contacts.
    forces_world
        (n, 3) force of the terrain on each foot, world [N].
    load
        The applied load (weight and external wrench).
    feet
        Per-foot forces and friction state.
    residual
        Equilibrium residual.
    joint_torques
        Joint name -> torque [N m] (``tau = g(q) - sum J^T f``), when a placement was given.
    diagnostics
        Method-specific: redundant count and components, condition numbers, solver, cone, ...
    joint_loads
        What every joint transmits, axial, radial, tilting and torque
        (:mod:`legforce.robot.joint_loads`), in ``joint_torques``' order, when a placement was
        given.
    """

    method: str
    contacts: ContactSet
    forces_world: np.ndarray
    load: StanceLoad
    feet: tuple[FootForce, ...]
    residual: EquilibriumResidual
    joint_torques: dict[str, float] = field(default_factory=dict)
    diagnostics: dict[str, object] = field(default_factory=dict)
    joint_loads: JointLoads = field(default_factory=JointLoads)

    @classmethod
    def build(
        cls,
        method: str,
        contacts: ContactSet,
        forces_world: np.ndarray,
        load: StanceLoad,
        joint_torques: dict[str, float] | None = None,
        diagnostics: dict[str, object] | None = None,
        *,
        joint_loads: JointLoads | None = None,
    ) -> ForceSolution:
        """Derive normal and tangential parts, friction use and the residual from the forces."""
        forces_world = np.asarray(forces_world, dtype=float).reshape(len(contacts), 3)
        local = contacts.to_contact(forces_world)
        zero_N = UNLOADED_FORCE_REL * max(load.weight_N, float(np.abs(forces_world).sum()))
        tangential = np.hypot(local[:, 0], local[:, 1])
        state = contact_states(local[:, 2], tangential, contacts.mu, zero_N)
        local = np.where(state.unloaded[:, None], 0.0, local)
        local[:, 2] = state.normal_N
        tangential = np.where(state.unloaded, 0.0, tangential)
        states = (diagnostics or {}).get("contact_states", {})
        moved = (diagnostics or {}).get("slip_m", {})
        normal_N, tangential_N, mu = local[:, 2].tolist(), tangential.tolist(), contacts.mu.tolist()
        t1s, t2s = local[:, 0].tolist(), local[:, 1].tolist()
        unloaded, slip, lift = state.unloaded.tolist(), state.slip.tolist(), state.lift_off.tolist()
        normals = contacts.normals
        feet = []
        for k, name in enumerate(contacts.names):
            n_force, t_force = normal_N[k], tangential_N[k]
            if n_force > 0:
                use, required = t_force / (mu[k] * n_force), t_force / n_force
            else:
                use = required = 0.0 if unloaded[k] else math.inf
            feet.append(
                FootForce(
                    name=name,
                    point=contacts.points[k],
                    normal=normals[k],
                    force=forces_world[k],
                    N=n_force,
                    T=t_force,
                    T1=t1s[k],
                    T2=t2s[k],
                    mu=mu[k],
                    friction_use=use,
                    mu_required=required,
                    slip=slip[k],
                    lift_off=lift[k],
                    contact_state=states.get(name),  # type: ignore[union-attr]
                    moved_m=None if name not in moved else tuple(map(float, moved[name])),  # type: ignore[operator,index]
                )
            )
        return cls(
            method=method,
            contacts=contacts,
            forces_world=forces_world,
            load=load,
            feet=tuple(feet),
            residual=equilibrium_residual(contacts, forces_world, load),
            joint_torques=dict(joint_torques or {}),
            diagnostics=dict(diagnostics or {}),
            joint_loads=joint_loads or JointLoads(),
        )

    @property
    def forces_world_by_foot(self) -> dict[str, np.ndarray]:
        """Foot name -> (3,) force of the terrain on the foot, world [N]."""
        return dict(zip(self.contacts.names, self.forces_world, strict=True))

    @property
    def max_friction_use(self) -> float:
        return max(f.friction_use for f in self.feet)

    @property
    def any_slip(self) -> bool:
        """Some pressing foot needs more friction than it has (``T > mu N``, ``N >= 0``); feet in
        tension are not counted here but in :attr:`any_lift_off`."""
        return any(f.slip for f in self.feet)

    @property
    def any_lift_off(self) -> bool:
        """Some foot is in tension (``N < 0``): the terrain would have to pull it."""
        return any(f.lift_off for f in self.feet)

    def to_dict(self) -> dict[str, object]:
        out: dict[str, object] = {
            "method": self.method,
            "weight": self.load.weight_N,
            "com": self.load.com.tolist(),
            "applied_force": self.load.force.tolist(),
            "applied_moment_about_com": self.load.moment.tolist(),
            "external_load": None if self.load.external is None else self.load.external.to_dict(),
            "feet": [f.to_dict() for f in self.feet],
            "equilibrium_residual": self.residual.to_dict(),
            "joint_torques": self.joint_torques,
            "joint_loads": self.joint_loads.to_list(),
            "diagnostics": self.diagnostics,
        }
        if self.load.parts:  # compliant inter-module joints: the load split by module
            out["module_loads"] = [part.to_dict() for part in self.load.parts]
        return out


def equilibrium_residual(
    contacts: ContactSet, forces_world: np.ndarray, load: StanceLoad
) -> EquilibriumResidual:
    """Imbalance ``A f + w`` of the platform (seed 001, eq. 8)."""
    imbalance = (
        equilibrium_matrix(contacts.points, load.reference) @ forces_world.ravel() + load.wrench
    )
    arms = contacts.points - load.reference
    arm = math.sqrt(float(np.einsum("ij,ij->i", arms, arms).max()))
    force, moment = imbalance[:3], imbalance[3:]
    force_n, moment_nm = math.sqrt(force @ force), math.sqrt(moment @ moment)
    scale = max(load.weight_N, math.sqrt(load.force @ load.force), 1e-300)
    return EquilibriumResidual(force_n, moment_nm, max(force_n, moment_nm / arm) / scale)


def foot_state(foot: FootForce) -> str:
    """``"lift-off"`` (the foot in tension), ``"slip"`` (``T > mu N``) or ``"ok"`` (holding, or
    unloaded) for a foot result: the colour classes of the friction-use plot."""
    if foot.lift_off:
        return "lift-off"
    return "slip" if foot.slip else "ok"
