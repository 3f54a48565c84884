"""Incremental stick-slip computation of a stance's elastic structure (non-associated Coulomb).

The independent check of :mod:`legforce.forces.elastic_friction` (issue 11): the load (weight,
external wrench, foothold errors, loads on compliant joints) is applied in ``increments`` equal
steps ``lambda = 1/M .. 1``; in each step every foot is in one of three states:

* ``stick``: it does not move relative to its foothold beyond the slip ``p_i`` it has already
  made, ``s_i(f, u) = p_i`` (3 equations);
* ``slide``: its friction force is on the cone, ``|T_i| = mu_i N_i``, and it slides opposite to
  it, ``s_iT = p_iT - alpha_i T_i / |T_i|`` with ``alpha_i >= 0``, without separating,
  ``s_iN = 0`` (Coulomb's law: the non-associated flow rule);
* ``lift``: no force, ``f_i = 0``, its normal gap ``s_iN >= 0``.

``s_i(f, u) = (P f + lambda q + A^T u)_i`` is the foot's displacement from its foothold in its
contact frame (the compatibility of :mod:`legforce.forces.elastic_friction`), with platform
equilibrium ``A f + lambda w = 0``. Each step is Newton's method on these equations (forces,
platform twist and slip magnitudes as unknowns) with the states of the previous step, then the
states are corrected (a sticking foot outside its cone slides, a sliding foot whose ``alpha``
would be negative sticks, a foot in tension lifts, a lifted foot that would penetrate returns)
until they are consistent; the slips ``p_i`` are then committed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from legforce.beams.structure import StanceStructure
from legforce.core.errors import AnalysisError
from legforce.forces.elastic_friction import ElasticProblem, elastic_problem
from legforce.stance.contacts import ContactSet
from legforce.stance.load import StanceLoad

__all__ = ["StickSlipResult", "solve_stick_slip", "stick_slip"]

#: default number of load increments
INCREMENTS = 50
#: Newton tolerance on the scaled residuals
_TOL = 1e-13
#: a step's scaled Jacobian with a condition number above this is a mechanism
_SINGULAR = 1e12
#: state sets a load step may try before it gives up
_SEARCH_BUDGET = 60
#: Newton iterations per state set, and halvings of a step that does not reduce the residual
_NEWTON_ITERATIONS, _HALVINGS = 30, 12
_STICK, _SLIDE, _LIFT = "stick", "slide", "lift"


@dataclass(frozen=True)
class StickSlipResult:
    """End state of the incremental computation.

    Attributes
    ----------
    forces_contact
        (n, 3) foot forces, contact frames (T1, T2, N) [N].
    platform_twist
        (6,) platform displacement (translation [m], rotation [rad]) about the load's reference.
    states
        Each foot's state at the end.
    slip_m
        (n, 3) each foot's displacement from its foothold (contact frame; normal 0 unless lifted).
    increments
        Load steps taken.
    """

    forces_contact: np.ndarray
    platform_twist: np.ndarray
    states: tuple[str, ...]
    slip_m: np.ndarray
    increments: int


def _residual(
    problem: ElasticProblem, lam: float, z: np.ndarray, states, slip, index, associated: bool
):
    """Residuals and Jacobian of one step (unscaled)."""
    n = problem.size
    m = 3 * n
    f, u = z[:m], z[m : m + 6]
    D = problem.P @ f + lam * problem.q + problem.A.T @ u
    size = len(z)
    r = np.zeros(size)
    J = np.zeros((size, size))
    rows = 0
    for i in range(n):
        block = slice(3 * i, 3 * i + 3)
        if states[i] == _LIFT:
            r[rows : rows + 3] = f[block]
            J[rows : rows + 3, block] = np.eye(3)
        else:
            r[rows : rows + 3] = D[block] - slip[i]
            J[rows : rows + 3, :m] = problem.P[block]
            J[rows : rows + 3, m : m + 6] = problem.A.T[block]
            if states[i] == _SLIDE:
                a = index[i]
                alpha = z[a]
                if associated:  # the cone's normal: separation mu alpha
                    r[rows + 2] -= problem.mu[i] * alpha
                    J[rows + 2, a] = -problem.mu[i]
                T = f[3 * i : 3 * i + 2]
                N = f[3 * i + 2]
                mu = problem.mu[i]
                t_norm = float(np.hypot(*T))
                direction = T / t_norm
                r[rows : rows + 2] += alpha * direction
                # d(alpha T / |T|) / dT = alpha (I - t t^T) / |T|
                J[rows : rows + 2, 3 * i : 3 * i + 2] += (
                    alpha * (np.eye(2) - np.outer(direction, direction)) / t_norm
                )
                J[rows : rows + 2, a] = direction
                r[a] = t_norm - mu * N  # the cone, on row a
                J[a, 3 * i : 3 * i + 2] = direction
                J[a, 3 * i + 2] = -mu
        rows += 3
    r[m : m + 6] = problem.A @ f + lam * problem.w
    J[m : m + 6, :m] = problem.A
    return r, J, D


def _solve_step(problem, lam, z0, states, slip, associated):
    """Newton on one step's equations for fixed states: (z, D) or None."""
    n = problem.size
    m = 3 * n
    sliding = [i for i in range(n) if states[i] == _SLIDE]
    index = {i: m + 6 + k for k, i in enumerate(sliding)}
    z = np.concatenate([z0[: m + 6], np.zeros(len(sliding))])
    W = problem.weight_N
    d_scale = float(np.abs(problem.P).max()) * W
    # scaled unknowns (forces / W, displacements / d_scale) and residual rows
    col = np.concatenate([np.full(m, W), np.full(6, d_scale), np.full(len(sliding), d_scale)])
    row = np.empty(len(z))
    for i in range(n):
        row[3 * i : 3 * i + 3] = W if states[i] == _LIFT else d_scale
    row[m : m + 6] = W
    row[m + 6 :] = W

    def scaled(z):
        r, J, D = _residual(problem, lam, z, states, slip, index, associated)
        return r / row, (J / row[:, None]) * col, D

    for i in sliding:  # a sliding foot needs a tangential force (its direction)
        if np.hypot(*z[3 * i : 3 * i + 2]) == 0.0:
            z[3 * i] = 1e-9 * W
    r, J, D = scaled(z)
    for _ in range(_NEWTON_ITERATIONS):
        norm = float(np.abs(r).max())
        if norm <= _TOL:
            return z, D, index
        if not np.all(np.isfinite(J)) or np.linalg.cond(J) > _SINGULAR:  # a mechanism
            return None
        step = np.linalg.solve(J, -r) * col
        for _ in range(_HALVINGS):  # damped: the sliding directions make the equations kinked
            trial = z + step
            for i in sliding:  # a sliding foot keeps a tangential force (its direction)
                if np.hypot(*trial[3 * i : 3 * i + 2]) == 0.0:
                    trial[3 * i] = 1e-12 * W
            r_trial, J_trial, D_trial = scaled(trial)
            if float(np.abs(r_trial).max()) < norm:
                break
            step = 0.5 * step
        else:
            return None
        z, r, J, D = trial, r_trial, J_trial, D_trial
    return None


def _violations(problem, z, D, states, index, slip, associated) -> list[tuple[int, str]]:
    """The violated state conditions of a step's solution, largest first: (foot, new state).

    One change at a time (the largest violation, in force units: a displacement through the
    foot's normal compliance) keeps the state search from oscillating when feet interact."""
    n = problem.size
    f = z[: 3 * n].reshape(-1, 3)
    tol = 1e-12 * problem.weight_N
    found = []
    for i in range(n):
        compliance = problem.P[3 * i + 2, 3 * i + 2]
        if states[i] in (_STICK, _SLIDE):
            found.append((-f[i, 2], i, _LIFT))
        if states[i] == _STICK:  # beyond its cone: it slides, or (if that fails) lifts
            excess = float(np.hypot(f[i, 0], f[i, 1])) - problem.mu[i] * f[i, 2]
            found += [(excess, i, _SLIDE), (excess, i, _LIFT)]
        if states[i] == _SLIDE:
            found.append((-z[index[i]] / compliance, i, _STICK))
        if states[i] == _LIFT and associated:  # its motion in the dual cone, s_N >= mu |s_T|
            moved = D[3 * i : 3 * i + 3] - slip[i]
            excess = problem.mu[i] * float(np.hypot(moved[0], moved[1])) - moved[2]
            found += [(excess / compliance, i, _STICK), (excess / compliance, i, _SLIDE)]
        elif states[i] == _LIFT:  # above the ground
            below = -D[3 * i + 2] / compliance
            found += [(below, i, _STICK), (below, i, _SLIDE)]
    return [(i, state) for amount, i, state in sorted(found, reverse=True) if amount > tol]


def _step(problem, lam, z, start, committed, associated):
    """One load step from the states ``start`` and slips ``committed`` of the previous one: the
    consistent states (depth-first over the violations, largest first, never a state set twice),
    the step's solution, its displacements ``D`` and slips; None if there are none."""
    seen: set[tuple[str, ...]] = set()
    budget = [_SEARCH_BUDGET]

    def slips(states, landing):
        """Slips of a state set: the committed ones; a foot lifted at the step's start that
        lands does so where it is (``landing``, tangential; its normal as committed, which is 0
        for Coulomb)."""
        trial = committed.copy()
        for i, position in landing.items():
            if states[i] != _LIFT:
                trial[i, :2] = position
        return trial

    def search(states, z, landing, depth):
        key = tuple(states)
        if key in seen or depth > 4 * problem.size + 4 or budget[0] <= 0:
            return None
        seen.add(key)
        budget[0] -= 1
        trial_slip = slips(states, landing)
        solved = _solve_step(problem, lam, z, states, trial_slip, associated)
        if solved is None:
            return None
        z_new, D, index = solved
        changes = _violations(problem, z_new, D, states, index, trial_slip, associated)
        if not changes:
            return states, z_new, D, trial_slip
        # one change at a time, largest first; then pairs (two feet that must change together,
        # e.g. two sliding at once where either alone has no solution)
        singles = [[c] for c in changes]
        pairs = [[a, b] for k, a in enumerate(changes) for b in changes[k + 1 :] if a[0] != b[0]]
        for group in singles + pairs:
            nxt, lands = list(states), dict(landing)
            for i, state in group:
                nxt[i] = state
                if states[i] == _LIFT and start[i] == _LIFT:
                    lands[i] = D[3 * i : 3 * i + 2].copy()
            found = search(nxt, z_new[: len(z)], lands, depth + 1)
            if found is not None:
                return found
        return None

    return search(list(start), z, {}, 0)


def stick_slip(
    problem: ElasticProblem, increments: int = INCREMENTS, associated: bool = False
) -> StickSlipResult:
    """The incremental stick-slip computation of ``problem`` (module notes); ``associated``
    makes a sliding foot separate by ``mu`` times its slip (the convex formulation's flow rule,
    for checking it), instead of Coulomb's ``s_iN = 0``."""
    if increments < 1:
        raise ValueError("increments must be >= 1")
    n = problem.size
    m = 3 * n
    states = [_STICK] * n
    slip = np.zeros((n, 3))
    z = np.zeros(m + 6)
    for k in range(1, increments + 1):
        found = _step(problem, k / increments, z, states, slip, associated)
        if found is None:
            raise AnalysisError(
                f"stick-slip: no consistent contact states at load step {k} of {increments}: "
                "Coulomb friction finds no stance on these contacts that is not a mechanism "
                "(e.g. a robot left balancing on a line of feet); elastic-friction answers"
            )
        states, z_new, D, slip = found
        z = z_new[: m + 6]
        slip = slip.copy()
        for i in range(n):  # commit the slips (and a lifted foot's position)
            if states[i] in (_SLIDE, _LIFT):
                slip[i] = D[3 * i : 3 * i + 3]
            if states[i] == _SLIDE and not associated:  # on the ground (D_N is rounding)
                slip[i, 2] = 0.0
    f = z[:m].reshape(-1, 3)
    return StickSlipResult(
        forces_contact=f.copy(),
        platform_twist=z[m : m + 6].copy(),
        states=tuple(states),
        slip_m=slip.copy(),
        increments=increments,
    )


def solve_stick_slip(
    contacts: ContactSet,
    load: StanceLoad,
    structure: StanceStructure,
    imposed: np.ndarray | None = None,
    increments: int = INCREMENTS,
    associated: bool = False,
) -> tuple[np.ndarray, dict[str, object]]:
    """Foot forces (n, 3) world [N] of the incremental stick-slip computation and diagnostics:
    ``contact_states``, ``slip_m`` (contact frame [m]), ``platform_displacement``,
    ``increments``."""
    problem = elastic_problem(contacts, load, structure, imposed)
    result = stick_slip(problem, increments, associated)
    diagnostics: dict[str, object] = {
        "contact_states": dict(zip(contacts.names, result.states, strict=True)),
        "slip_m": {n: result.slip_m[i].tolist() for i, n in enumerate(contacts.names)},
        "platform_displacement": result.platform_twist.tolist(),
        "increments": result.increments,
        "flow_rule": "associated (a sliding foot separates by mu times its slip)"
        if associated
        else "non-associated (Coulomb: a sliding foot keeps contact)",
    }
    return contacts.to_world(result.forces_contact), diagnostics
