"""Friction-cone quadratic program for the foot forces (comparison with the force method).

Variables: the foot forces ``f`` (3n, world, scaled by the weight for conditioning).
Equality: platform equilibrium ``A f + w = 0`` (seed 001, eq. 8). Inequalities: Coulomb friction
``|T| <= mu N`` (seed 001, section 3) as an ``inner`` pyramid (k facets inscribed in the cone:
conservative), an ``outer`` pyramid (k facets circumscribing it: optimistic) or the ``exact``
second-order cone (through the conic backend clarabel); normal-force bounds; optionally
joint-torque limits ``|g(q) - sum J_i^T f_i| <= tau_max`` through Pinocchio Jacobians.

Objectives: ``min-force`` (least sum of squared forces), ``min-friction`` (smallest largest
friction use ``T / (mu N)``, by bisection on a common scale of the cones), ``closest`` (the
friction-feasible distribution closest to a reference, by default the flexibility solution).

No verdict rests on a backend's tolerance (:mod:`legforce.forces.certificate`): the backend's
forces are checked in numpy (equilibrium and every constraint to 1e-9 of the weight); where
they fail the check or the backend finds none, clarabel's answer to the same problem is checked
instead, and "infeasible" stands only with a checked Farkas certificate. The least friction of
``min-friction`` and of the infeasibility report is bracketed by such proofs on both sides.
"""

from __future__ import annotations

import logging
import math
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from legforce.core.errors import AnalysisError, InfeasibleError, InputError
from legforce.forces.certificate import (
    FEASIBILITY_TOL,
    SCALE_FLOOR,
    SCALE_MAX,
    ConicProblem,
    Verdict,
    conic_problem,
    least_friction_scale,
    solve_conic,
    verdict,
    violation,
)
from legforce.forces.qp_buffers import Workspace, workspace
from legforce.stance.contacts import ContactSet
from legforce.stance.load import StanceLoad

__all__ = [
    "CONES",
    "DEFAULT_SOLVER",
    "OBJECTIVES",
    "QpOptions",
    "TorqueLimits",
    "installed_solvers",
    "proved_infeasibility",
    "solve_qp",
]

log = logging.getLogger(__name__)

CONES = ("inner", "outer", "exact")
#: the default backend: a dense active-set solver, exact on these small QPs (12-18 variables)
#: and the fastest of the installed ones (README, "QP back ends")
DEFAULT_SOLVER = "daqp"
OBJECTIVES = ("min-force", "min-friction", "closest")
#: solver tolerance on the scaled problem (forces / weight)
QP_TOL = 1e-10
#: daqp's primal feasibility tolerance (its default, 1e-6, leaves constraint violations of
#: 1e-7 of the weight, which the check of every answer then refuses)
DAQP_PRIMAL_TOL = 1e-12
#: backends that want scipy.sparse matrices (the others take dense arrays)
SPARSE_SOLVERS = ("osqp", "scs", "clarabel", "highs", "ecos", "gurobi", "mosek", "cvxopt")


@dataclass(frozen=True)
class TorqueLimits:
    """Linear joint-torque bounds ``lower <= tau_0 - J^T f <= upper``.

    Attributes
    ----------
    names
        Joint names (m).
    jacobian_T
        (m, 3n) rows of ``sum_i J_i^T`` for those joints (world foot forces).
    tau_0
        (m,) gravity torques ``g(q)`` [N m].
    limit
        (m,) symmetric limits ``tau_max`` [N m].
    """

    names: tuple[str, ...]
    jacobian_T: np.ndarray
    tau_0: np.ndarray
    limit: np.ndarray


@dataclass(frozen=True)
class QpOptions:
    """Options of the QP method (see the module docstring)."""

    solver: str = DEFAULT_SOLVER
    cone: str = "inner"
    facets: int = 8
    objective: str = "min-force"
    normal_min_N: float = 0.0
    normal_max_N: float | None = None
    reference_forces: np.ndarray | None = None
    torque_limits: TorqueLimits | None = None

    def __post_init__(self) -> None:
        if self.cone not in CONES:
            raise InputError(
                f"unknown friction cone {self.cone!r} (expected one of: {', '.join(CONES)})"
            )
        if self.objective not in OBJECTIVES:
            raise InputError(
                f"unknown QP objective {self.objective!r} "
                f"(expected one of: {', '.join(OBJECTIVES)})"
            )
        if self.facets < 3:
            raise InputError(f"a friction pyramid needs at least 3 facets, got {self.facets}")
        if self.normal_min_N < 0 or (
            self.normal_max_N is not None and self.normal_max_N <= self.normal_min_N
        ):
            raise InputError("normal-force bounds need 0 <= min < max")


@lru_cache(maxsize=1)
def _installed() -> tuple[str, ...]:
    import qpsolvers

    return tuple(sorted(qpsolvers.available_solvers))


def installed_solvers() -> list[str]:
    """Names of the QP backends qpsolvers can use on this machine."""
    return list(_installed())


def _check_solver(options: QpOptions) -> None:
    if options.cone == "exact":
        try:
            import clarabel  # noqa: F401
        except ImportError:
            raise InputError(
                "the exact friction cone needs the conic backend clarabel (pip install clarabel)"
            ) from None
        return
    solvers = _installed()
    if options.solver not in solvers:
        raise InputError(
            f"unknown or uninstalled QP solver {options.solver!r} (installed: {', '.join(solvers)})"
        )


def _workspace_for(contacts: ContactSet, options: QpOptions, pyramid: bool) -> Workspace:
    """This thread's constraint buffers for the stance's problem size."""
    n = len(contacts.names)
    limits = options.torque_limits
    return workspace(
        n,
        options.facets if pyramid else 0,
        n if options.normal_max_N is not None else 0,
        0 if limits is None else 2 * len(limits.names),
    )


def _fill_constraints(
    ws: Workspace, contacts: ContactSet, load: StanceLoad, options: QpOptions, cone_scale: float
) -> None:
    """Write the stance into ``ws``: see :func:`_constraints` for the rows."""
    weight = load.weight_N
    shrink = ws.inner_shrink if options.cone == "inner" else 1.0
    ws.write_stance(
        contacts.points,
        contacts.rotations,
        load.reference,
        load.wrench,
        weight,
        contacts.mu,
        shrink * cone_scale,
    )
    ws.write_normal_bounds(weight, options.normal_min_N, options.normal_max_N)
    if ws.m_t:
        _fill_torque_rows(ws, contacts, options.torque_limits, weight)  # type: ignore[arg-type]


def _fill_torque_rows(
    ws: Workspace, contacts: ContactSet, limits: TorqueLimits, weight: float
) -> None:
    """|tau_0 - J^T f| <= limit  <=>  J^T f >= tau_0 - limit  and  -J^T f >= -tau_0 - limit."""
    n, m_t = len(contacts.names), ws.m_t
    R = contacts.rotations
    local = (limits.jacobian_T.reshape(-1, n, 3)[:, :, None, :] @ R[None])[:, :, 0, :]
    local = local.reshape(-1, 3 * n)
    ws.M[-m_t:] = np.vstack([local, -local])
    ws.rhs[-m_t:] = (
        np.concatenate([limits.tau_0 - limits.limit, -limits.tau_0 - limits.limit]) / weight
    )


def _constraints(
    contacts: ContactSet,
    load: StanceLoad,
    options: QpOptions,
    cone_scale: float = 1.0,
    pyramid: bool = True,
) -> tuple[np.ndarray, np.ndarray]:
    """All constraints on ``x`` in one array: rows 0-5 ``M x = r``, the other rows ``M x >= r``.

    The variables ``x`` are the contact-frame components ``(T1, T2, N) / W`` of every foot force
    (``f_i = W R_i x_i``), so the friction pyramids are the same rows for every stance:
    ``mu' N - cos(2 pi j / k) T1 - sin(2 pi j / k) T2 >= 0`` with ``mu' = s mu cos(pi / k)`` for
    the inner pyramid (inscribed: its edges lie on the cone) and ``mu' = s mu`` for the outer one
    (circumscribed: its facets touch the cone), ``s`` the common ``cone_scale``; then
    ``N >= N_min``, optionally ``-N >= -N_max``, and the torque rows. Rows 0-5 are the platform
    equilibrium ``sum R_i x_i = -F / W``, ``sum r_i x R_i x_i = -M / W`` (seed 001, eq. 8).
    Without ``pyramid`` (exact cone, given to the conic solver separately) the friction rows are
    left out. Everything is written in place into this thread's buffers (see
    :mod:`legforce.forces.qp_buffers`): the arrays are overwritten by the next call.
    """
    ws = _workspace_for(contacts, options, pyramid)
    _fill_constraints(ws, contacts, load, options, cone_scale)
    return ws.M, ws.rhs


def _reference_term(contacts: ContactSet, options: QpOptions, weight: float) -> np.ndarray | None:
    """Linear cost ``q`` of the ``closest`` objective (``None`` for ``q = 0``: min-force)."""
    if options.objective != "closest":
        return None
    if options.reference_forces is None:
        raise InputError("the 'closest' QP objective needs reference forces")
    reference = contacts.to_contact(np.asarray(options.reference_forces, dtype=float))
    return -reference.ravel() / weight


def _objective(
    contacts: ContactSet, options: QpOptions, weight: float
) -> tuple[np.ndarray, np.ndarray]:
    """``1/2 x^T x + q^T x``: the sum of squared forces (rotation invariant), or the distance to
    reference forces (``closest``), in contact-frame components scaled by the weight.

    Fresh arrays (the backends called through qpsolvers may keep or modify them)."""
    size = 3 * len(contacts)
    q = _reference_term(contacts, options, weight)
    return np.eye(size), np.zeros(size) if q is None else q


def _quadprog(ws: Workspace, q: np.ndarray | None) -> np.ndarray | None:
    """quadprog on the buffers: min 1/2 x^T P x - a^T x  s.t.  C^T x >= b, first 6 equalities."""
    import quadprog

    # a copy of the Hessian: the buffer must stay the identity even where quadprog factorises
    # G in place (0.1.14 does not; the copy costs well under a microsecond)
    a = -ws.zeros if q is None else -q
    try:
        return quadprog.solve_qp(ws.hessian.copy(), a, ws.M.T, ws.rhs, 6)[0]
    except ValueError:  # "constraints are inconsistent, no solution"
        return None


def _daqp(ws: Workspace, q: np.ndarray | None) -> np.ndarray | None:
    """daqp on the buffers: ``rhs <= M x <= upper``, rows 0-5 equalities (``sense`` 5).

    daqp leaves its arguments untouched (checked for daqp 0.11: neither the Hessian nor ``sense``
    is modified; the comparisons with fresh arrays in ``tests/test_qp_hot_path.py`` would show a
    change), so the workspace's arrays are passed as they are.
    """
    import daqp

    f = ws.zeros if q is None else q
    x, _, exitflag, _ = daqp.solve(
        ws.hessian, f, ws.M, ws.upper, ws.rhs, ws.sense, primal_tol=DAQP_PRIMAL_TOL
    )
    return x if exitflag > 0 else None


#: dense active-set backends called directly on the hot path (others go through qpsolvers)
_NATIVE: dict[str, Callable[[Workspace, np.ndarray | None], np.ndarray | None]] = {
    "quadprog": _quadprog,
    "daqp": _daqp,
}


def _call_qpsolvers(solver: str, P: np.ndarray, q: np.ndarray, M: np.ndarray, rhs: np.ndarray):
    """Any other backend through qpsolvers (``G x <= h``, ``A x = b``)."""
    import qpsolvers

    kwargs: dict[str, object] = {}
    if solver == "osqp":
        kwargs = {"eps_abs": QP_TOL, "eps_rel": QP_TOL, "polishing": True, "max_iter": 100000}
    elif solver in ("proxqp", "piqp"):
        kwargs = {"eps_abs": QP_TOL, "eps_rel": 0.0}
    elif solver == "clarabel":
        kwargs = {"tol_gap_abs": QP_TOL, "tol_gap_rel": QP_TOL, "tol_feas": QP_TOL}
    A, b, G, h = M[:6], rhs[:6], -M[6:], -rhs[6:]
    if solver in SPARSE_SOLVERS:
        import scipy.sparse  # lazy: not on the daqp / quadprog paths (a third of a CLI start)

        P, G, A = (scipy.sparse.csc_matrix(m) for m in (P, G, A))
    with warnings.catch_warnings():
        # osqp 1.x announces a change of its raise_error default on every solve
        warnings.simplefilter("ignore", PendingDeprecationWarning)
        # an infeasible problem (e.g. inside the friction bisection) is answered by None
        warnings.filterwarnings("ignore", category=UserWarning, module="qpsolvers")
        return qpsolvers.solve_qp(P, q, G, h, A, b, solver=solver, **kwargs)


def _backend_x(
    contacts: ContactSet, load: StanceLoad, options: QpOptions, cone_scale: float
) -> np.ndarray | None:
    """The chosen backend's scaled contact-frame forces (3n,) of the pyramid QP with friction
    coefficients ``cone_scale * mu`` (not yet checked), or None where it found none."""
    q = _reference_term(contacts, options, load.weight_N)
    ws = _workspace_for(contacts, options, pyramid=True)
    _fill_constraints(ws, contacts, load, options, cone_scale)
    native = _NATIVE.get(options.solver)
    if native is not None:
        x = native(ws, q)
        return None if x is None else np.array(x, dtype=float)
    P = np.eye(ws.M.shape[1])
    x = _call_qpsolvers(options.solver, P, np.zeros(len(P)) if q is None else q, ws.M, ws.rhs)
    return None if x is None else np.array(x, dtype=float)  # own copy: some are read-only


def _problem(
    contacts: ContactSet,
    load: StanceLoad,
    options: QpOptions,
    cone_scale: float,
    friction: bool = True,
) -> ConicProblem:
    """The stance's constraints in conic form (:mod:`legforce.forces.certificate`), with every
    friction coefficient times ``cone_scale``; without ``friction``, no friction constraint
    (unlimited friction)."""
    pyramid = options.cone != "exact"
    M, rhs = _constraints(contacts, load, options, cone_scale, pyramid=pyramid and friction)
    exact = friction and not pyramid
    facets = options.facets if pyramid and friction else 0
    return conic_problem(M, rhs, cone_scale * contacts.mu if exact else None, cone_scale, facets)


def _world(contacts: ContactSet, load: StanceLoad, x: np.ndarray) -> np.ndarray:
    """(n, 3) world forces [N] of scaled contact-frame components ``x`` (3n,)."""
    return contacts.to_world(x.reshape(-1, 3) * load.weight_N)


def _checked_backend(
    contacts: ContactSet, load: StanceLoad, options: QpOptions, cone_scale: float
) -> tuple[np.ndarray | None, ConicProblem, float]:
    """The backend's answer where numpy confirms it (equilibrium and every constraint to
    :data:`FEASIBILITY_TOL` of the weight), the problem, and the answer's violation."""
    problem = _problem(contacts, load, options, cone_scale)
    if options.cone == "exact":  # the conic backend is the certified path itself
        return None, problem, math.nan
    x = _backend_x(contacts, load, options, cone_scale)
    worst = math.inf if x is None else violation(problem, x)
    return (x if worst <= FEASIBILITY_TOL else None), problem, worst


def _solve_at(
    contacts: ContactSet,
    load: StanceLoad,
    options: QpOptions,
    cone_scale: float,
    diagnostics: dict[str, object],
) -> np.ndarray | None:
    """Scaled forces (3n,) of the QP at ``cone_scale``, checked; None where the stance is
    proved infeasible there. The chosen backend answers first; where its answer fails the check
    (or it has none), clarabel's answer to the same problem, checked, stands in."""
    x, problem, worst = _checked_backend(contacts, load, options, cone_scale)
    if x is not None:
        return x
    x = solve_conic(problem, _reference_term(contacts, options, load.weight_N))
    if x is not None and violation(problem, x) <= FEASIBILITY_TOL:
        _note_fallback(options, worst, diagnostics)
        return x
    found = verdict(problem)
    if found.feasible is None:
        raise AnalysisError(
            "qp: neither a foot-force distribution nor a proof that none exists could be "
            f"checked ({options.cone} cone; {_backend_name(options)} and clarabel)"
        )
    if found.feasible:
        log.warning(
            "qp: no backend minimised the %s objective to a checked answer; the forces are a "
            "checked distribution, not the optimum",
            options.objective,
        )
        diagnostics["fallback"] = "a checked distribution (the objective is not minimised)"
    return found.x


def _note_fallback(options: QpOptions, worst: float, diagnostics: dict[str, object]) -> None:
    """Say that clarabel's answer stands in for the chosen backend's (none for the exact cone,
    whose backend is clarabel)."""
    if options.cone == "exact":
        return
    what = "no answer" if math.isinf(worst) else f"an answer off by {worst:.2g} W"
    log.warning(
        "qp: %s gave %s on a feasible problem; the forces are clarabel's (checked)",
        options.solver,
        what,
    )
    diagnostics["fallback"] = f"clarabel ({options.solver}: {what})"


def _backend_name(options: QpOptions) -> str:
    return "clarabel" if options.cone == "exact" else options.solver


def solve_qp(
    contacts: ContactSet, load: StanceLoad, options: QpOptions | None = None
) -> tuple[np.ndarray, dict[str, object]]:
    """Foot forces (n, 3) world [N] by the friction-cone QP, and diagnostics.

    Every verdict is proved (:mod:`legforce.forces.certificate`): the forces returned satisfy
    equilibrium and every constraint to :data:`FEASIBILITY_TOL` of the weight, checked in
    numpy, whichever backend found them; "infeasible" comes with a Farkas certificate, and the
    friction it names is the least one, bracketed by proofs on both sides.

    Raises
    ------
    InputError
        Unknown solver (the message lists the installed ones), cone or objective.
    InfeasibleError
        No distribution satisfies the constraints; the message gives the least friction
        coefficient that would make the stance feasible and the foot that needs it.
    AnalysisError
        Neither a distribution nor its impossibility could be proved.
    """
    options = options or QpOptions()
    _check_solver(options)
    diagnostics: dict[str, object] = {
        "solver": _backend_name(options),
        "cone": options.cone,
        "facets": options.facets if options.cone != "exact" else None,
        "objective": options.objective,
    }
    if options.objective == "min-friction":
        x = _least_friction(contacts, load, options, diagnostics)
    else:
        x = _solve_at(contacts, load, options, 1.0, diagnostics)
        if x is None:
            raise _infeasible(contacts, load, options, 1.0)
    return _world(contacts, load, x), diagnostics


def proved_infeasibility(
    contacts: ContactSet, load: StanceLoad, options: QpOptions
) -> InfeasibleError | None:
    """The proved report (as :func:`solve_qp` raises it) where no distribution satisfies the
    constraints of ``options`` at the given friction; None where one exists (proved).

    Raises
    ------
    AnalysisError
        Neither could be proved.
    """
    found = verdict(_problem(contacts, load, options, 1.0))
    if found.feasible is None:
        raise AnalysisError(
            f"neither a foot-force distribution nor a proof that none exists could be checked "
            f"({options.cone} cone)"
        )
    return None if found.feasible else _infeasible(contacts, load, options, 1.0)


def _least_friction(
    contacts: ContactSet, load: StanceLoad, options: QpOptions, diagnostics: dict[str, object]
) -> np.ndarray:
    """Scaled forces at the least common friction scale ``s* <= 1`` (its bracket in
    ``diagnostics``): the backend's distribution there where it checks, else clarabel's
    answer to the QP there, else the proof's distribution (at the least friction the
    distribution is nearly unique)."""
    bracket = least_friction_scale(
        _builder(contacts, load, options),
        upper=1.0,
        guess=_guess(contacts, load, options, 0.0, 1.0),
    )
    if not math.isfinite(bracket.high):
        raise _infeasible(contacts, load, options, bracket.low)
    diagnostics["friction_scale"] = bracket.high
    diagnostics["friction_scale_proved_infeasible"] = bracket.low
    x, problem, _ = _checked_backend(contacts, load, options, bracket.high)
    if x is None:
        x = solve_conic(problem, _reference_term(contacts, options, load.weight_N))
        if x is None or violation(problem, x) > FEASIBILITY_TOL:
            x = bracket.x
    return x  # type: ignore[return-value]


def _builder(contacts: ContactSet, load: StanceLoad, options: QpOptions):
    """``scale -> ConicProblem`` of the stance (:func:`_problem`)."""
    return lambda scale: _problem(contacts, load, options, scale)


#: the relative width of the quick bracket on the backend's answers (:func:`_guess`)
GUESS_RTOL = 1e-9


def _guess(
    contacts: ContactSet, load: StanceLoad, options: QpOptions, low: float, high: float
) -> tuple[float, float, np.ndarray] | None:
    """A quick, unproved bracket ``(low, high, x)`` of the least friction scale in
    ``(low, high]`` by bisection on the chosen backend's answers (a pyramid backend answers in
    tens of microseconds; the proofs then check only its two ends); None for the exact cone or
    where the backend has no answer at ``high``."""
    if options.cone == "exact":
        return None
    x = _backend_x(contacts, load, options, high)
    if x is None:
        return None
    floor = _backend_x(contacts, load, options, SCALE_FLOOR)
    if floor is not None:
        return 0.0, SCALE_FLOOR, floor
    low = max(low, SCALE_FLOOR)
    while high - low > GUESS_RTOL * high:
        mid = math.sqrt(low * high) if high > 4.0 * low else 0.5 * (low + high)
        trial = _backend_x(contacts, load, options, mid)
        if trial is None:
            low = mid
        else:
            high, x = mid, trial
    return low, high, x


def _infeasible(
    contacts: ContactSet, load: StanceLoad, options: QpOptions, proved_low: float
) -> InfeasibleError:
    """The proved report of an infeasible stance (``proved_low``: a scale already proved
    infeasible): the least friction that makes it feasible, or that none does."""
    build = _builder(contacts, load, options)
    bracket = least_friction_scale(
        build,
        upper=SCALE_MAX,
        low=Verdict(False),
        low_scale=proved_low,
        guess=_guess(contacts, load, options, proved_low, SCALE_MAX),
    )
    cone = f"{options.cone} cone" + (
        f", {options.facets} facets" if options.cone != "exact" else ""
    )
    if math.isfinite(bracket.high):
        shown, x = _shown_scale(build, bracket)
        use = _cone_use(x.reshape(-1, 3), contacts.mu, options)
        return InfeasibleError(
            f"the stance is infeasible with the given friction ({cone}): "
            f"{_feet_at_limit(contacts.names, use, contacts.mu, shown)}; all friction "
            f"coefficients must grow by a factor {shown:.4g} (proved: a distribution exists "
            f"at {shown:.4g}, none at {_floor_digits(bracket.low):.4g})",
            friction_scale=(bracket.low, min(shown, bracket.high)),
        )
    if bracket.low < SCALE_MAX:
        return InfeasibleError(
            f"the stance is infeasible with the given friction ({cone}), and the least friction "
            "it needs could not be proved (the problem is too ill-conditioned)",
            friction_scale=(bracket.low, math.inf),
        )
    unlimited = verdict(_problem(contacts, load, options, 1.0, friction=False))
    if unlimited.feasible is False:
        return InfeasibleError(
            "no foot-force distribution exists even with unlimited friction: the normal-force "
            "bounds or joint-torque limits cannot be met (proved by a Farkas certificate)",
            friction_scale=(math.inf, math.inf),
        )
    return InfeasibleError(
        f"the stance is infeasible with the given friction ({cone}): it needs friction "
        f"coefficients more than {SCALE_MAX:g} times the given ones (proved), or a foot "
        "that carries a tangential force with no normal force",
        friction_scale=(SCALE_MAX, math.inf),
    )


def _shown_scale(build, bracket) -> tuple[float, np.ndarray]:
    """The friction factor a report shows (4 significant digits) and a distribution there: the
    factor nearest the bracket's top where it is proved feasible (2.5, not 2.501, where the
    least factor is 2.5 and the bracket ends at 2.5000001), else the top rounded up."""
    nearest = float(f"{bracket.high:.4g}")
    if nearest >= bracket.high:
        return nearest, bracket.x
    if nearest > bracket.low:
        found = verdict(build(nearest))
        if found.feasible:
            return nearest, found.x
    return _ceil_digits(bracket.high), bracket.x


def _cone_use(local: np.ndarray, mu: np.ndarray, options: QpOptions) -> np.ndarray:
    """(n,) the friction scale at which each foot's cone is tight for forces ``local`` (n, 3)
    (T1, T2, N): ``|T| / (mu N)`` for the exact cone, the largest facet's ratio for a pyramid."""
    normal = np.maximum(local[:, 2], 1e-300) * mu
    if options.cone == "exact":
        return np.hypot(local[:, 0], local[:, 1]) / normal
    k = options.facets
    angles = 2 * np.pi * np.arange(k) / k
    along = local[:, :1] * np.cos(angles) + local[:, 1:2] * np.sin(angles)
    shrink = np.cos(np.pi / k) if options.cone == "inner" else 1.0
    return along.max(axis=1) / (shrink * normal)


def _ceil_digits(value: float, digits: int = 4) -> float:
    """``value`` rounded up to ``digits`` significant digits (a friction that suffices)."""
    if not value > 0 or not math.isfinite(value):
        return value
    unit = 10.0 ** (math.floor(math.log10(value)) - digits + 1)
    return math.ceil(value / unit * (1.0 - 1e-12)) * unit


def _floor_digits(value: float, digits: int = 4) -> float:
    """``value`` rounded down to ``digits`` significant digits (a friction that does not)."""
    if not value > 0 or not math.isfinite(value):
        return value
    unit = 10.0 ** (math.floor(math.log10(value)) - digits + 1)
    return math.floor(value / unit * (1.0 + 1e-12)) * unit


#: feet whose friction use is within this fraction of the largest count as at the limit
TIE_RTOL = 1e-5


def _feet_at_limit(names, use: np.ndarray, mu: np.ndarray, scale: float) -> str:
    """ "foot X needs mu >= a (has b)" for the foot at its cone limit, or every foot there when
    several are (on a plane all are): naming one of equals would hang on rounding."""
    at_limit = [i for i in range(len(use)) if use[i] >= use.max() * (1.0 - TIE_RTOL)]
    need = [_ceil_digits(scale * mu[i]) for i in range(len(mu))]
    if len(at_limit) == 1:
        (i,) = at_limit
        return f"foot {names[i]} needs mu >= {need[i]:.4g} (has {mu[i]:.4g})"
    feet = ", ".join(names[i] for i in at_limit)
    if len({float(mu[i]) for i in at_limit}) == 1:
        i = at_limit[0]
        return f"feet {feet} need mu >= {need[i]:.4g} (have {mu[i]:.4g})"
    each = ", ".join(f"{names[i]} >= {need[i]:.4g} (has {mu[i]:.4g})" for i in at_limit)
    return f"feet need mu: {each}"
