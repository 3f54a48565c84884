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
"""

from __future__ import annotations

import threading
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import scipy.sparse

from legforce.errors import InfeasibleError, InputError
from legforce.forces.contacts import ContactSet
from legforce.forces.load import StanceLoad
from legforce.structure import skew

__all__ = ["CONES", "OBJECTIVES", "QpOptions", "TorqueLimits", "installed_solvers", "solve_qp"]

CONES = ("inner", "outer", "exact")
OBJECTIVES = ("min-force", "min-friction", "closest")
#: solver tolerance on the scaled problem (forces / weight)
QP_TOL = 1e-10
#: backends that want scipy.sparse matrices (the others take dense arrays)
SPARSE_SOLVERS = ("osqp", "scs", "clarabel", "highs", "ecos", "gurobi", "mosek", "cvxopt")
#: relative accuracy of the friction-use bisection
BISECTION_TOL = 1e-6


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

    solver: str = "osqp"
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


@dataclass(frozen=True)
class _Layout:
    """Constant parts of the constraint array for n feet and k facets (contact-frame variables)."""

    template: np.ndarray  # (m, 3n): friction directions, normal-bound rows
    slope_index: np.ndarray  # flat indices of the N entries of the friction rows
    slope_foot: np.ndarray  # the foot of each friction row


@lru_cache(maxsize=64)
def _layout(n: int, k: int, n_max: int, m_t: int) -> _Layout:
    m = 6 + n * k + n + n_max + m_t
    template = np.zeros((m, n, 3))
    feet = np.arange(n)
    if k:
        angles = 2 * np.pi * np.arange(k) / k
        rows = 6 + np.arange(n * k)
        cone_feet = np.repeat(feet, k)
        template[rows, cone_feet, 0] = -np.tile(np.cos(angles), n)
        template[rows, cone_feet, 1] = -np.tile(np.sin(angles), n)
        slope_index = (rows * 3 * n + 3 * cone_feet + 2).astype(np.intp)
    else:
        slope_index, cone_feet = np.zeros(0, dtype=np.intp), np.zeros(0, dtype=np.intp)
    first = 6 + n * k
    template[first + feet, feet, 2] = 1.0
    if n_max:
        template[first + n + feet, feet, 2] = -1.0
    return _Layout(template.reshape(m, 3 * n), slope_index, cone_feet)


_WORKSPACES = threading.local()


def _workspace(layout: _Layout) -> tuple[np.ndarray, np.ndarray]:
    """This thread's constraint buffers for ``layout``, reused from stance to stance.

    Every entry that depends on the stance is rewritten by :func:`_constraints`; the constant
    entries come from the template once. Callers must not keep the arrays across calls.
    """
    cache = getattr(_WORKSPACES, "cache", None)
    if cache is None:
        cache = _WORKSPACES.cache = {}
    key = id(layout)
    if key not in cache:
        cache[key] = (layout, layout.template.copy(), np.zeros(layout.template.shape[0]))
    return cache[key][1], cache[key][2]


def _constraints(
    contacts: ContactSet,
    load: StanceLoad,
    options: QpOptions,
    cone_scale: np.ndarray,
    pyramid: bool = True,
) -> tuple[np.ndarray, np.ndarray]:
    """All constraints on ``x`` in one array: rows 0-5 ``M x = r``, the other rows ``M x >= r``.

    The variables ``x`` are the contact-frame components ``(T1, T2, N) / W`` of every foot force
    (``f_i = W R_i x_i``), so the friction pyramids are the same rows for every stance:
    ``mu' N - cos(2 pi j / k) T1 - sin(2 pi j / k) T2 >= 0`` with ``mu' = mu cos(pi / k)`` for the
    inner pyramid (inscribed: its edges lie on the cone) and ``mu' = mu`` for the outer one
    (circumscribed: its facets touch the cone); then ``N >= N_min``, optionally
    ``-N >= -N_max``, and the torque rows. Rows 0-5 are the platform equilibrium
    ``sum R_i x_i = -F / W``, ``sum r_i x R_i x_i = -M / W`` (seed 001, eq. 8). Without
    ``pyramid`` (exact cone, given to the conic solver separately) the friction rows are left
    out. Everything is written in place into one buffer: this is the QP hot path.
    """
    weight = load.weight_N
    n, k = len(contacts), options.facets if pyramid else 0
    n_max = n if options.normal_max_N is not None else 0
    limits = options.torque_limits
    m_t = 0 if limits is None else 2 * len(limits.names)
    layout = _layout(n, k, n_max, m_t)
    M, rhs = _workspace(layout)
    m = M.shape[0]
    R = contacts.rotations
    equilibrium = M[:6].reshape(6, n, 3)
    equilibrium[:3] = R.transpose(1, 0, 2)
    equilibrium[3:] = (skew(contacts.points - load.reference) @ R).transpose(1, 0, 2)
    rhs[:6] = load.wrench / -weight
    if k:
        shrink = np.cos(np.pi / k) if options.cone == "inner" else 1.0
        M.reshape(-1)[layout.slope_index] = (shrink * cone_scale * contacts.mu)[layout.slope_foot]
    first = 6 + n * k
    rhs[first : first + n] = options.normal_min_N / weight
    if n_max:
        rhs[first + n : first + 2 * n] = -options.normal_max_N / weight  # type: ignore[operator]
    if m_t:
        assert limits is not None
        # |tau_0 - J^T f| <= limit  <=>  J^T f >= tau_0 - limit  and  -J^T f >= -tau_0 - limit
        local = (limits.jacobian_T.reshape(-1, n, 3)[:, :, None, :] @ R[None])[:, :, 0, :]
        local = local.reshape(-1, 3 * n)
        M[m - m_t :] = np.vstack([local, -local])
        rhs[m - m_t :] = (
            np.concatenate([limits.tau_0 - limits.limit, -limits.tau_0 - limits.limit]) / weight
        )
    return M, rhs


def _objective(
    contacts: ContactSet, options: QpOptions, weight: float
) -> tuple[np.ndarray, np.ndarray]:
    """``1/2 x^T x + q^T x``: the sum of squared forces (rotation invariant), or the distance to
    reference forces (``closest``), in contact-frame components scaled by the weight."""
    size = 3 * len(contacts)
    P = np.eye(size)  # fresh: quadprog factorises its Hessian in place
    if options.objective == "closest":
        if options.reference_forces is None:
            raise InputError("the 'closest' QP objective needs reference forces")
        reference = contacts.to_contact(np.asarray(options.reference_forces, dtype=float))
        return P, -reference.ravel() / weight
    return P, np.zeros(size)


def _quadprog(P: np.ndarray, q: np.ndarray, M: np.ndarray, rhs: np.ndarray) -> np.ndarray | None:
    import quadprog

    try:  # quadprog: min 1/2 x^T P x - a^T x  s.t.  C^T x >= b, the first meq rows equalities
        return quadprog.solve_qp(P, -q, M.T, rhs, 6)[0]
    except ValueError:  # "constraints are inconsistent, no solution"
        return None


@lru_cache(maxsize=64)
def _daqp_sense(m: int) -> np.ndarray:
    sense = np.zeros(m, dtype=np.intc)
    sense[:6] = 5  # equality
    return sense


def _daqp(P: np.ndarray, q: np.ndarray, M: np.ndarray, rhs: np.ndarray) -> np.ndarray | None:
    import daqp

    upper = np.full(len(rhs), 1e30)
    upper[:6] = rhs[:6]
    x, _, exitflag, _ = daqp.solve(P, q, M, upper, rhs, _daqp_sense(len(rhs)).copy())
    return x if exitflag > 0 else None


#: dense active-set backends called directly on the hot path (others go through qpsolvers)
_NATIVE = {"quadprog": _quadprog, "daqp": _daqp}


def _call_backend(solver: str, P: np.ndarray, q: np.ndarray, M: np.ndarray, rhs: np.ndarray):
    if solver in _NATIVE:
        return _NATIVE[solver](P, q, M, rhs)
    import qpsolvers

    kwargs: dict[str, object] = {}
    if solver == "osqp":
        kwargs = {"eps_abs": QP_TOL, "eps_rel": QP_TOL, "polishing": True, "max_iter": 100000}
    elif solver in ("proxqp", "piqp"):
        kwargs = {"eps_abs": QP_TOL, "eps_rel": 0.0}
    A, b, G, h = M[:6], rhs[:6], -M[6:], -rhs[6:]
    if solver in SPARSE_SOLVERS:
        P, G, A = (scipy.sparse.csc_matrix(m) for m in (P, G, A))
    with warnings.catch_warnings():
        # osqp 1.x announces a change of its raise_error default on every solve
        warnings.simplefilter("ignore", PendingDeprecationWarning)
        # an infeasible problem (e.g. inside the friction bisection) is answered by None
        warnings.filterwarnings("ignore", category=UserWarning, module="qpsolvers")
        return qpsolvers.solve_qp(P, q, G, h, A, b, solver=solver, **kwargs)


def _solve_polyhedral(
    contacts: ContactSet, load: StanceLoad, options: QpOptions, cone_scale: np.ndarray
) -> np.ndarray | None:
    P, q = _objective(contacts, options, load.weight_N)
    M, rhs = _constraints(contacts, load, options, cone_scale)
    x = _call_backend(options.solver, P, q, M, rhs)
    return None if x is None else contacts.to_world(np.asarray(x).reshape(-1, 3) * load.weight_N)


def _solve_exact(
    contacts: ContactSet, load: StanceLoad, options: QpOptions, cone_scale: np.ndarray
) -> np.ndarray | None:
    import clarabel
    import scipy.sparse as sp

    weight = load.weight_N
    n = len(contacts)
    P, q = _objective(contacts, options, weight)
    M, rhs = _constraints(contacts, load, options, cone_scale, pyramid=False)
    soc = np.zeros((n, 3, n, 3))  # s = -A x in the cone: (mu' N, T1, T2)
    diagonal = np.arange(n)
    soc[diagonal, 0, diagonal, 2] = -(cone_scale * contacts.mu)
    soc[diagonal, 1, diagonal, 0] = -1.0
    soc[diagonal, 2, diagonal, 1] = -1.0
    # clarabel: A x + s = b, s in cones; equalities then nonnegative rows (-M x + s = -rhs)
    A = np.vstack([M[:6], -M[6:], soc.reshape(3 * n, 3 * n)])
    b = np.concatenate([rhs[:6], -rhs[6:], np.zeros(3 * n)])
    h_lin = rhs[6:]
    cones = [clarabel.ZeroConeT(6), clarabel.NonnegativeConeT(len(h_lin))]
    cones += [clarabel.SecondOrderConeT(3) for _ in range(n)]
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    settings.tol_gap_abs = settings.tol_gap_rel = settings.tol_feas = QP_TOL
    solver = clarabel.DefaultSolver(
        sp.csc_matrix(np.triu(P)), q, sp.csc_matrix(A), b, cones, settings
    )
    result = solver.solve()
    if str(result.status) not in ("Solved", "AlmostSolved"):
        return None
    return contacts.to_world(np.asarray(result.x).reshape(-1, 3) * weight)


def solve_qp(
    contacts: ContactSet, load: StanceLoad, options: QpOptions | None = None
) -> tuple[np.ndarray, dict[str, object]]:
    """Foot forces (n, 3) world [N] by the friction-cone QP, and diagnostics.

    Raises
    ------
    InputError
        Unknown solver (the message lists the installed ones), cone or objective.
    InfeasibleError
        No distribution satisfies the constraints; the message gives the smallest friction
        coefficient that would make the stance feasible and the foot that needs it.
    """
    options = options or QpOptions()
    _check_solver(options)
    solve: Callable = _solve_exact if options.cone == "exact" else _solve_polyhedral
    unit = np.ones(len(contacts))
    diagnostics: dict[str, object] = {
        "solver": "clarabel" if options.cone == "exact" else options.solver,
        "cone": options.cone,
        "facets": options.facets if options.cone != "exact" else None,
        "objective": options.objective,
    }
    if options.objective == "min-friction":
        scale = _smallest_cone_scale(contacts, load, options, solve, upper=1.0)
        if scale is None:
            raise _infeasible(contacts, load, options, solve)
        forces = solve(contacts, load, options, unit * scale * (1 + 10 * BISECTION_TOL))
        diagnostics["friction_scale"] = scale
    else:
        forces = solve(contacts, load, options, unit)
    if forces is None:
        raise _infeasible(contacts, load, options, solve)
    return forces, diagnostics


def _smallest_cone_scale(contacts, load, options, solve, upper: float) -> float | None:
    """Smallest common factor s of the friction coefficients with a feasible QP (bisection)."""
    unit = np.ones(len(contacts))
    if solve(contacts, load, options, unit * upper) is None:
        return None
    low, high = 0.0, upper
    while high - low > BISECTION_TOL * high:
        mid = 0.5 * (low + high)
        if solve(contacts, load, options, unit * mid) is None:
            low = mid
        else:
            high = mid
    return high


def _infeasible(contacts, load, options, solve) -> InfeasibleError:
    relaxed = QpOptions(**{**options.__dict__, "objective": "min-force"})
    scale = _smallest_cone_scale(contacts, load, relaxed, solve, upper=1e3)
    if scale is None:
        return InfeasibleError(
            "no foot-force distribution exists even with unlimited friction: the normal-force "
            "bounds or joint-torque limits cannot be met"
        )
    forces = solve(
        contacts, load, relaxed, np.ones(len(contacts)) * scale * (1 + 10 * BISECTION_TOL)
    )
    local = contacts.to_contact(forces)
    use = np.hypot(local[:, 0], local[:, 1]) / np.maximum(local[:, 2], 1e-300) / contacts.mu
    worst = int(np.argmax(use))
    needed = scale * contacts.mu[worst]
    return InfeasibleError(
        f"the stance is infeasible with the given friction ({options.cone} cone): foot "
        f"{contacts.names[worst]} needs mu >= {needed:.4g} (has {contacts.mu[worst]:.4g}); "
        f"all friction coefficients must grow by a factor {scale:.4g}"
    )
