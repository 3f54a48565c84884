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

import functools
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


@functools.cache
def _combos(k: int) -> tuple[list[tuple[str, ...]], np.ndarray]:
    """The assignments of ``k`` contacts with at least one rolling (in
    ``itertools.product`` order) and their (m, k) signs: 0 roll, +1 push, -1 brake."""
    combos = [c for c in itertools.product((ROLL, PUSH, BRAKE), repeat=k) if ROLL in c]
    signs = np.array([[_SIGN[s] for s in c] for c in combos], dtype=float).reshape(-1, k)
    signs.flags.writeable = False
    return combos, signs


def _regular(matrices: np.ndarray) -> np.ndarray:
    """The indices of the (m, n, n) ``matrices`` whose smallest singular value exceeds 1e-12
    of their largest. A matrix is taken as regular without its singular values where ``|M|_F
    |M^-1|_F < 1e12`` (a bound above its condition number); the rest, and all where one is
    singular to LU, are judged by their singular values (a third of the cost of the SVDs)."""
    try:
        inverses = np.linalg.inv(matrices)
    except np.linalg.LinAlgError:
        unsure = np.arange(len(matrices))
    else:
        bound = np.linalg.norm(matrices, axis=(1, 2)) * np.linalg.norm(inverses, axis=(1, 2))
        unsure = np.flatnonzero(~(bound < 1e12))
    regular = np.ones(len(matrices), dtype=bool)
    if len(unsure):
        sigma = np.linalg.svd(matrices[unsure], compute_uv=False)
        regular[unsure] = sigma[:, -1] > 1e-12 * sigma[:, 0]
    return np.flatnonzero(regular)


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
    combos, signs = _combos(k)  # (m,) statuses and (m, k) their signs, 0 where rolling
    roll = signs == 0.0
    # rolling: F_j = trial0_j + shares_j x (x: the column 8 + k); sliding: F_j = sign mu N_j
    matrices = np.repeat(base[None], len(combos), axis=0)
    matrices[:, :, 8 + k] += (roll * shares) @ tangents.T
    matrices[:, :, 8 : 8 + k] += mu * signs[:, None, :] * tangents[None]
    rhs = assembly.rhs[None] - (roll * trial0) @ tangents.T
    regular = _regular(matrices)
    if not len(regular):
        raise np.linalg.LinAlgError("no assignment of the tyres has a regular equilibrium")
    x = np.linalg.solve(matrices[regular], rhs[regular][..., None])[..., 0]
    normal = x[:, 8 : 8 + k]
    trial = trial0 + shares * x[:, 8 + k, None]
    limit = mu * np.maximum(normal, 0.0)
    sign = signs[regular]
    friction = np.where(sign == 0, trial, sign * mu * normal)
    violation = np.max(np.where(sign == 0, np.abs(trial) - limit, limit - sign * trial), axis=1)
    tol = _CONSISTENT_REL * design.half_weight
    consistent = violation <= tol
    if status0 is None:
        changes = np.zeros(len(regular))
    else:
        if len(status0) != k:
            raise ValueError(f"status0 names {len(status0)} contacts, the set has {k}")
        changes = (sign != [_SIGN[s] for s in status0]).sum(axis=1)
    # the best: consistent first, then no pulling support (the march's lift-off), the fewest
    # changes, the most rolling wheels, the least violation; the first of equals
    pulls = np.any(normal < -tol, axis=1)
    order = np.lexsort(
        (
            violation,
            np.where(consistent, -roll[regular].sum(axis=1), 0),
            np.where(consistent, changes, 0),
            consistent & pulls,
            ~consistent,
        )
    )
    best = order[0]
    i, x, friction, violation = regular[best], x[best], friction[best], float(violation[best])
    combo = combos[i]
    normal = x[8 : 8 + k]
    if violation <= tol:
        margin = max(mu * normal[j] - abs(friction[j]) for j in range(k) if combo[j] == ROLL)
    else:
        margin = -violation
    residual = float(np.max(np.abs(matrices[i] @ x - rhs[i])))
    return Assignment(combo, x, friction, float(margin), float(x[8 + k]), residual, k, stop)
