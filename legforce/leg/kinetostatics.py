"""Kinetostatics with inertia (seed 001 eqs. (28)-(30)): d'Alembert loads ``F_ij = -m_j a_Gj``,
``M_ij = -I_Gj phi_j''`` and the weights on links 1, 2 and the foot; the planar assembler
(:class:`legforce.planar.PlanarSystem`) solves, per instant, for the pin forces R01 (hip on AB),
R12 (AB on BC), R32 (foot on BC), the ground's N and T on the foot at P, and the drive moments
(M01 at A, M12 at B, M23 at C; the pins not driven carry none).

Counting (derived): A's motion and phi1(t) are prescribed and the foot rolls, so the chain has
no freedom and its 3 bodies give 9 equations. Without a hip load the unknowns are R01 (2),
R12 (2), R32 (2), N, T and one drive moment. With a hip load (the body's share of weight
pressing on the hip, ``LegMechanism.hip_load_N``) R01's vertical component is known,
``R01_y = -hip_load_N``, its horizontal component stays unknown (the body and the other legs
supply it), and two joints are driven: again 9 unknowns.

Moment rows are written about A (link 1), B (link 2, as eq. (29)) and C (the foot, as eq. (30)).
Power (derived): the hip, moving with A's prescribed velocity, and the drives are the only
sources of work (P does not move: rolling without slip; the pins' forces cancel in pairs), so
``R01 . v_A + sum_drives M omega_rel = d/dt (kinetic + potential energy)``; with a hip load
``R01 = (R01_x, -hip_load_N)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from legforce.core.errors import InputError
from legforce.leg.kinematics import LegKinematics
from legforce.leg.model import LegMechanism
from legforce.planar import Body, Contact, Load, Pin, PlanarSystem

__all__ = ["DRIVE_NAMES", "LegForces", "batched_system", "instant_system", "solve_forces"]

_BODIES = ("AB", "BC", "foot")
#: The seed's names of the drive moments by joint: M01 on AB from the hip, M12 on BC from AB,
#: M23 on the foot from BC.
DRIVE_NAMES: dict[str, str] = {"A": "M01", "B": "M12", "C": "M23"}


def instant_system(leg: LegMechanism, kin: LegKinematics, i: int, inertia: bool = True):
    """The :class:`PlanarSystem` of instant ``i`` (eqs. (28)-(30)); ``inertia=False`` leaves the
    d'Alembert loads out (pure statics)."""
    pos, _, acc = kin.com(leg)
    point = {"A": kin.A[:, i], "B": kin.B[:, i], "C": kin.C[:, i]}
    bodies = [Body(n, tuple(point[p])) for n, p in zip(_BODIES, "ABC", strict=True)]
    drives = leg.drive_joints
    hip_y = None if leg.hip_load_N is None else -leg.hip_load_N
    pins = [
        Pin("A", "AB", None, tuple(point["A"]), torque="A" in drives, known_y=hip_y),
        Pin("B", "BC", "AB", tuple(point["B"]), torque="B" in drives),
        Pin("C", "BC", "foot", tuple(point["C"]), torque="C" in drives),
    ]
    contact = Contact(
        "P",
        "foot",
        tuple(kin.P[:, i]),
        normal=tuple(kin.normal[:, i]),
        tangent=tuple(kin.tangent[:, i]),
        law="unknown",
        mu=leg.mu,
    )
    loads = []
    for j, body in enumerate(leg.links):
        G = tuple(pos[j][:, i])
        loads.append(Load.weight(_BODIES[j], G, body.mass, g=leg.gravity, name=f"W{j + 1}"))
        if inertia:
            loads.append(
                Load.inertia(
                    _BODIES[j],
                    G,
                    body.mass,
                    tuple(acc[j][:, i]),
                    body.inertia,
                    kin.ddphi[j, i],
                    name=f"Fi{j + 1}",
                )
            )
    return PlanarSystem(bodies=bodies, pins=pins, contacts=[contact], loads=loads)


@dataclass(frozen=True)
class LegForces:
    """Per instant (n,) or (2, n): ``R01, R12, R32`` [N] world (with a hip load ``R01[1]`` is
    the known ``-hip_load_N``); ``N, T`` [N] (T along the ground tangent, forward);
    ``drives`` (k, n) [N m] the drive moments of ``drive_joints`` (k = 1 or 2; M01 on AB from
    the hip, M12 on BC from AB, M23 on the foot from BC); ``body_residual`` (3, 3, n) per body
    (Fx, Fy [N], M [N m]); ``residual_scale`` (3, n) the size of the loads per body;
    ``drive_power`` (all drives), ``hip_power``, ``energy_rate`` [W]."""

    R01: np.ndarray
    R12: np.ndarray
    R32: np.ndarray
    N: np.ndarray
    T: np.ndarray
    drives: np.ndarray
    drive_joints: tuple[str, ...]
    hip_load_N: float | None
    body_residual: np.ndarray
    residual_scale: np.ndarray
    drive_power: np.ndarray
    hip_power: np.ndarray
    energy_rate: np.ndarray
    kinetic_energy: np.ndarray
    potential_energy: np.ndarray

    def moment(self, joint: str) -> np.ndarray:
        """(n,) drive moment [N m] at ``joint`` (``"A"``, ``"B"`` or ``"C"``)."""
        if joint not in self.drive_joints:
            raise InputError(f"joint {joint!r} is not driven (driven: {list(self.drive_joints)})")
        return self.drives[self.drive_joints.index(joint)]

    @property
    def drive(self) -> np.ndarray:
        """(n,) the one drive moment [N m] of a one-drive leg."""
        if len(self.drive_joints) != 1:
            raise InputError(
                f"{len(self.drive_joints)} driven joints ({', '.join(self.drive_joints)}): use "
                "moment(joint) or drives"
            )
        return self.drives[0]

    @property
    def power_residual(self) -> np.ndarray:
        """(n,) ``drive + hip power - d/dt(KE + PE)`` [W]."""
        return self.drive_power + self.hip_power - self.energy_rate


def _energies(leg: LegMechanism, kin: LegKinematics):
    pos, vel, acc = kin.com(leg)
    ke = np.zeros(kin.t.size)
    pe = np.zeros(kin.t.size)
    rate = np.zeros(kin.t.size)
    for j, body in enumerate(leg.links):
        v, a = vel[j], acc[j]
        ke += 0.5 * body.mass * (v[0] ** 2 + v[1] ** 2) + 0.5 * body.inertia * kin.dphi[j] ** 2
        pe += body.mass * leg.gravity * pos[j][1]
        rate += body.mass * (v[0] * a[0] + v[1] * a[1]) + body.inertia * kin.dphi[j] * kin.ddphi[j]
        rate += body.mass * leg.gravity * v[1]
    return ke, pe, rate


def _cross(r: np.ndarray, f: np.ndarray) -> np.ndarray:
    return r[0] * f[1] - r[1] * f[0]


def batched_system(leg: LegMechanism, kin: LegKinematics, inertia: bool = True):
    """The systems of :func:`instant_system` at all n instants at once: ``A`` (n, 9, 9) and
    ``b`` (n, 9), rows and columns in the assembler's default order (bodies AB, BC, foot, each
    Fx, Fy, M; unknowns F_P, N_P, A.x, A.y, B.x, B.y, C.x, C.y with each drive's ``.M`` after
    its pin's forces; with a hip load A.y is known and goes to ``b``). Built term by term as
    :meth:`PlanarSystem.assemble` does."""
    n = kin.t.size
    drives, hip_load = leg.drive_joints, leg.hip_load_N
    unknowns = ["F_P", "N_P"]
    for p in "ABC":
        known_y = p == "A" and hip_load is not None
        unknowns += [f"{p}.x"] + ([] if known_y else [f"{p}.y"])
        unknowns += [f"{p}.M"] if p in drives else []
    col = {u: j for j, u in enumerate(unknowns)}
    A = np.zeros((n, 9, 9))
    b = np.zeros((n, 9))
    origin = {0: kin.A, 1: kin.B, 2: kin.C}
    point = {"A": kin.A, "B": kin.B, "C": kin.C}
    ones, zeros = np.ones(n), np.zeros(n)
    ex, ey = np.stack([ones, zeros]), np.stack([zeros, ones])

    def add(body: int, unknown: str | None, force: np.ndarray, at: np.ndarray, couple=0.0):
        m = _cross(at - origin[body], force) + couple
        entries = np.stack([force[0], force[1], m], axis=-1)
        if unknown is None:
            b[:, 3 * body : 3 * body + 3] -= entries
        else:
            A[:, 3 * body : 3 * body + 3, col[unknown]] += entries

    add(2, "F_P", kin.tangent, kin.P)
    add(2, "N_P", kin.normal, kin.P)
    for p, body, other in (("A", 0, None), ("B", 1, 0), ("C", 1, 2)):
        for sign, owner in ((1.0, body), (-1.0, other)):
            if owner is None:
                continue
            add(owner, f"{p}.x", sign * ex, point[p])
            if p == "A" and hip_load is not None:
                add(owner, None, sign * -hip_load * ey, point[p])
            else:
                add(owner, f"{p}.y", sign * ey, point[p])
            if p in drives:
                add(owner, f"{p}.M", 0.0 * ex, point[p], sign * ones)
    pos, _, acc = kin.com(leg)
    for j, link in enumerate(leg.links):
        add(j, None, np.stack([zeros, -link.mass * leg.gravity * ones]), pos[j])
        if inertia:
            add(j, None, -link.mass * acc[j], pos[j], -link.inertia * kin.ddphi[j])
    return A, b, unknowns


def _solve_batched(leg: LegMechanism, kin: LegKinematics, inertia: bool):
    A, b, unknowns = batched_system(leg, kin, inertia)
    x = np.linalg.solve(A, b[..., None])[..., 0]
    residual = (np.einsum("nij,nj->ni", A, x) - b).reshape(-1, 3, 3).transpose(1, 2, 0)
    scale = (np.einsum("nij,nj->ni", np.abs(A), np.abs(x)) + np.abs(b)).reshape(-1, 3, 3)
    values = {u: x[:, j] for j, u in enumerate(unknowns)}
    return values, residual, scale.max(axis=2).T


def _solve_planar(leg: LegMechanism, kin: LegKinematics, inertia: bool):
    n = kin.t.size
    values: dict[str, np.ndarray] = {}
    residual = np.empty((3, 3, n))
    scale = np.empty((3, n))
    for i in range(n):
        solution = instant_system(leg, kin, i, inertia).solve()
        for name, value in solution.values.items():
            values.setdefault(name, np.empty(n))[i] = value
        big = np.abs(solution.A) @ np.abs(solution.x) + np.abs(solution.b)
        scale[:, i] = big.reshape(3, 3).max(axis=1)
        for k, name in enumerate(_BODIES):
            residual[k, :, i] = solution.body_residuals[name]
    return values, residual, scale


def solve_forces(
    leg: LegMechanism, kin: LegKinematics, inertia: bool = True, method: str = "batched"
) -> LegForces:
    """Solve eqs. (28)-(30) at every instant.

    ``method="planar"`` builds and solves one :class:`PlanarSystem` per instant (its checks
    included); ``"batched"`` assembles the same systems for all instants at once
    (:func:`batched_system`, equal to the assembler's coefficient by coefficient, tested) and
    solves them in one call: about 100 times faster. The per-body residuals are those of the
    solution in either case.
    """
    if method == "planar":
        v, residual, scale = _solve_planar(leg, kin, inertia)
    elif method == "batched":
        v, residual, scale = _solve_batched(leg, kin, inertia)
    else:
        raise ValueError(f"method must be 'batched' or 'planar', got {method!r}")
    hip_load = leg.hip_load_N
    n = kin.t.size
    R01y = v["A.y"] if hip_load is None else np.full(n, -hip_load)
    moments = []
    for joint in leg.drive_joints:
        m = v[f"{joint}.M"]
        # C.M is the couple on BC from the foot; M23 (on the foot from BC) is its opposite
        moments.append(-m if joint == "C" else m)
    drives = np.stack(moments)
    omega = {"A": kin.dphi[0], "B": kin.dphi[1] - kin.dphi[0], "C": kin.dphi[2] - kin.dphi[1]}
    drive_power = sum(m * omega[j] for m, j in zip(drives, leg.drive_joints, strict=True))
    R01 = np.stack([v["A.x"], R01y])
    ke, pe, rate = _energies(leg, kin)
    return LegForces(
        R01=R01,
        R12=np.stack([v["B.x"], v["B.y"]]),
        R32=np.stack([v["C.x"], v["C.y"]]),
        N=v["N_P"],
        T=v["F_P"],
        drives=drives,
        drive_joints=leg.drive_joints,
        hip_load_N=hip_load,
        body_residual=residual,
        residual_scale=scale,
        drive_power=np.asarray(drive_power),
        hip_power=R01[0] * kin.dA[0] + R01[1] * kin.dA[1],
        energy_rate=rate,
        kinetic_energy=ke,
        potential_energy=pe,
    )
