"""The friction law of wheels driven at one speed through compliant tyres: several wheels may
roll at once [I] (legforce's; issue 26, item 2).

Every wheel of seed 000's robot is turned by its own speed-controlled motor, all at one rim
speed relative to their links (:mod:`legforce.wmr.drive_law`). Each contact ``j`` has a
tangential spring of stiffness ``k_t`` [N/m] (the tyre's tread and contact patch) in series
with Coulomb friction (elastic-perfectly-plastic, history dependent):

    ``F_j = clip(k_t delta_j, -mu N_j, +mu N_j)``

along the face's tangent ``t_j = (n_y, -n_x)``, ``delta_j`` the tyre's tangential deflection.
Over an increment of the robot's motion every rim advances by the common commanded travel
``dr`` (unknown, set by equilibrium) while the contact needs ``ds_j`` to roll without slip
(``ds_j = t_j . dA_j + R dtheta_link``, the integral of the drive law's ``b_j``): while the
spring is elastic ``d delta_j = dr - ds_j``; at the limit it slides and its deflection stays
at ``+-mu N_j / k_t``. One increment from the previous pose (friction ``F0_j``) is solved by
the implicit return mapping: for every assignment of the contacts to *roll* (elastic, ``F_j =
F0_j + k_t (dr - ds_j)``), *push* (``F_j = +mu N_j``) or *brake* (``F_j = -mu N_j``) the
equilibrium of the four bodies (pins, normals, the stop, and ``dr`` for the one friction
unknown of the other laws) is linear; the assignment is consistent when every rolling contact
is inside its cone and every sliding one's trial force ``F0_j + k_t (dr - ds_j)`` is past its
limit on its side. Where several are consistent (at a change of status) the one with the
fewest changes from the previous pose's status is taken (one with no pulling support first),
then the one with the most rolling wheels. None: every wheel would slide and no commanded
travel can move the robot on, the robot stalls. Wheels that roll do so with micro-slip (their
springs strain); as ``k_t`` grows the rolling wheels' ``ds_j`` must agree, so one wheel rolls
and the law tends to the drive law (:func:`legforce.wmr.drive_law.solve_drive_forces`; the
tests check it).

:data:`TYRE_STIFFNESS_N_PER_M` is legforce's choice, not the paper's (which gives none): the
tangential stiffness of an elastic contact patch (Mindlin), ``k_t = 8 G* a``, ``G* = G / (2 -
nu)``, with a 60 Shore A rubber tread (``G`` about 1.2 MPa, ``nu`` 0.5) on a rigid stair and a
patch radius ``a`` of 3-10 mm under the robot's 10-30 N per wheel: 2e4-6e4 N/m, so 3e4 N/m.
The verdicts' sensitivity to it is measured over 3e3-3e5 N/m (docs/wmr.md).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from legforce.wmr.contact_statics import ContactForces, _Assembly
from legforce.wmr.design import WmrDesign

__all__ = [
    "TYRE_STIFFNESS_N_PER_M",
    "Assignment",
    "TyreState",
    "solve_assignments",
    "solve_tyre_forces",
]

#: the tyre's tangential stiffness [N/m] (module notes: legforce's choice)
TYRE_STIFFNESS_N_PER_M = 3.0e4

#: a contact's status: elastic (it rolls, with micro-slip), or sliding at +mu N or -mu N
ROLL, PUSH, BRAKE = "roll", "push", "brake"
_SIGN = {ROLL: 0.0, PUSH: 1.0, BRAKE: -1.0}
#: a consistency check passes within this fraction of the half weight [-]
_CONSISTENT_REL = 1e-9


@dataclass(frozen=True)
class TyreState:
    """The tyres of one pose (contact order of the set).

    Attributes
    ----------
    status
        Per contact ``"roll"`` (elastic: it rolls), ``"push"`` (slides, ``F = +mu N``: its
        drive outruns it) or ``"brake"`` (slides, ``F = -mu N``: the motion drags it).
    deflection_m
        (k,) tangential deflection ``F / k_t`` [m].
    rim_travel_m
        The common rim travel ``dr`` over the increment from the previous pose [m].
    margin_N
        The stall margin [N]: the largest ``mu N - |F|`` of a rolling contact (zero when the
        last one reaches its limit); negative (the least violation of any assignment) where
        no assignment is consistent: the robot stalls.
    stiffness_N_per_m
        ``k_t`` [N/m].
    """

    status: tuple[str, ...]
    deflection_m: np.ndarray
    rim_travel_m: float
    margin_N: float
    stiffness_N_per_m: float

    @property
    def rolling(self) -> tuple[int, ...]:
        return rolling(self.status)

    def to_dict(self) -> dict[str, object]:
        """The climb JSON's ``tyre`` block of a pose."""
        return {
            "status": list(self.status),
            "deflection_m": [float(v) for v in self.deflection_m],
            "rim_travel_m": self.rim_travel_m,
            "stall_margin_N": self.margin_N,
            "stiffness_N_per_m": self.stiffness_N_per_m,
        }


def rolling(status: tuple[str, ...]) -> tuple[int, ...]:
    """Indices of the rolling contacts of a pose's ``status``."""
    return tuple(j for j, s in enumerate(status) if s == ROLL)


def solve_tyre_forces(
    design: WmrDesign,
    points: np.ndarray,
    wheels: tuple[int, ...],
    normals: np.ndarray,
    stop: bool,
    mu: float,
    stiffness_N_per_m: float,
    friction0_N: np.ndarray,
    slip_m: np.ndarray,
    status0: tuple[str, ...] | None = None,
) -> ContactForces:
    """Equilibrium of one increment of the tyre law (module notes).

    Parameters
    ----------
    design, points, wheels, normals, stop, mu
        The set in the pose at the increment's end (as :func:`solve_drive_forces`).
    stiffness_N_per_m
        ``k_t`` [N/m].
    friction0_N
        (k,) each contact's friction at the increment's start [N] (0 for a new contact).
    slip_m
        (k,) the rim travel ``ds_j`` each contact needs over the increment to roll [m].
    status0
        The contacts' status at the start (``None``: none preferred).

    Returns
    -------
    ContactForces
        ``law`` ``"tyre"``, ``climber`` ``None``, ``margin_N`` the stall margin
        (:attr:`TyreState.margin_N`, also in ``tyre``). Raises ``numpy.linalg.LinAlgError``
        when no assignment has a regular equilibrium.
    """
    kt = float(stiffness_N_per_m)
    trial0 = np.asarray(friction0_N, dtype=float) - kt * np.asarray(slip_m, dtype=float)
    found = solve_assignments(
        design, points, wheels, normals, stop, mu, trial0, np.ones(len(wheels)), status0
    )
    state = TyreState(
        found.status, found.friction_N / kt, float(found.shared / kt), found.margin_N, kt
    )
    return found.forces("tyre", state)


@dataclass(frozen=True)
class Assignment:
    """The consistent (or least violating) assignment of :func:`solve_assignments`."""

    status: tuple[str, ...]
    solution: np.ndarray
    friction_N: np.ndarray
    margin_N: float
    shared: float
    residual_N: float
    k: int
    stop: bool

    def forces(self, law: str, state) -> ContactForces:
        x = self.solution
        return ContactForces(
            normal_N=x[8 : 8 + self.k].copy(),
            friction_N=self.friction_N,
            climber=None,
            margin_N=self.margin_N,
            stop_moment_Nm=float(x[-1]) if self.stop else 0.0,
            pins_N=x[:8].reshape(4, 2).copy(),
            residual_N=self.residual_N,
            thrust=float("nan"),
            law=law,
            tyre=state,
        )


def solve_assignments(
    design: WmrDesign,
    points: np.ndarray,
    wheels: tuple[int, ...],
    normals: np.ndarray,
    stop: bool,
    mu: float,
    trial0_N: np.ndarray,
    shares: np.ndarray,
    status0: tuple[str, ...] | None = None,
) -> Assignment:
    """The friction of every contact either elastic, ``F_j = trial0_j + shares_j x`` with one
    unknown ``x`` shared by the set (the tyre law: ``shares`` 1, ``x = k_t dr``; the servo law
    of :mod:`legforce.wmr.servo_law`: ``shares_j = -K b_j``, ``x`` the progress rate), or
    sliding at ``+-mu N_j``; the consistent assignment (module notes' rules), else the least
    violating one. Raises ``numpy.linalg.LinAlgError`` when none has a regular equilibrium."""
    assembly = _Assembly(design, points, wheels, normals, stop, mu)
    k = len(wheels)
    columns = 8 + k + 1 + int(stop)
    base = np.zeros((12, columns))
    base[:, : 8 + k] = assembly.base[:, : 8 + k]
    if stop:
        base[:, -1] = assembly.base[:, -1]
    tangents = assembly.tangents  # (12, k)
    trial0 = np.asarray(trial0_N, dtype=float)
    shares = np.asarray(shares, dtype=float)
    combos = [c for c in itertools.product((ROLL, PUSH, BRAKE), repeat=k) if ROLL in c]
    matrices = np.repeat(base[None], len(combos), axis=0)
    rhs = np.repeat(assembly.rhs[None], len(combos), axis=0)
    for i, combo in enumerate(combos):
        for j, status in enumerate(combo):
            if status == ROLL:  # F_j = trial0_j + shares_j x (x: the column 8 + k)
                matrices[i, :, 8 + k] += shares[j] * tangents[:, j]
                rhs[i] -= trial0[j] * tangents[:, j]
            else:
                matrices[i, :, 8 + j] += _SIGN[status] * mu * tangents[:, j]
    sigma = np.linalg.svd(matrices, compute_uv=False)
    regular = sigma[:, -1] > 1e-12 * sigma[:, 0]
    if not regular.any():
        raise np.linalg.LinAlgError("no assignment of the tyres has a regular equilibrium")
    solutions = np.full((len(combos), columns), np.nan)
    solutions[regular] = np.linalg.solve(matrices[regular], rhs[regular][..., None])[..., 0]
    tol = _CONSISTENT_REL * design.half_weight
    best, best_key = None, None
    for i in np.flatnonzero(regular):
        x, combo = solutions[i], combos[i]
        normal = x[8 : 8 + k]
        trial = trial0 + shares * x[8 + k]
        limit = mu * np.maximum(normal, 0.0)
        signs = np.array([_SIGN[s] for s in combo])
        friction = np.where(signs == 0, trial, signs * mu * normal)
        violation = float(
            np.max(np.where(signs == 0, np.abs(trial) - limit, limit - signs * trial))
        )
        changes = 0 if status0 is None else sum(a != b for a, b in zip(combo, status0, strict=True))
        rolling = sum(s == ROLL for s in combo)
        pulls = bool(np.any(normal < -tol))  # a pulling support: the march's lift-off
        if violation <= tol:
            key = (0, pulls, changes, -rolling, violation)
        else:
            key = (1, 0, 0, 0, violation)
        if best_key is None or key < best_key:
            best, best_key = (i, x, friction, violation), key
    i, x, friction, violation = best
    combo = combos[i]
    normal = x[8 : 8 + k]
    if violation <= tol:
        margin = max(mu * normal[j] - abs(friction[j]) for j in range(k) if combo[j] == ROLL)
    else:
        margin = -violation
    residual = float(np.max(np.abs(matrices[i] @ x - rhs[i])))
    return Assignment(combo, x, friction, float(margin), float(x[8 + k]), residual, k, stop)
