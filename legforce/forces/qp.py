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

import warnings
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.sparse

from legforce.errors import InfeasibleError, InputError
from legforce.forces.contacts import ContactSet, equilibrium_matrix
from legforce.forces.load import StanceLoad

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


def installed_solvers() -> list[str]:
    """Names of the QP backends qpsolvers can use on this machine."""
    import qpsolvers

    return sorted(qpsolvers.available_solvers)


def _check_solver(options: QpOptions) -> None:
    if options.cone == "exact":
        try:
            import clarabel  # noqa: F401
        except ImportError:
            raise InputError(
                "the exact friction cone needs the conic backend clarabel (pip install clarabel)"
            ) from None
        return
    solvers = installed_solvers()
    if options.solver not in solvers:
        raise InputError(
            f"unknown or uninstalled QP solver {options.solver!r} (installed: {', '.join(solvers)})"
        )


def _cone_rows(contacts: ContactSet, scale: np.ndarray, options: QpOptions) -> np.ndarray:
    """(n k, 3n) rows ``d_j . f - mu' (n . f) <= 0`` of the polyhedral friction cones.

    ``mu' = mu cos(pi / k)`` for the inner pyramid (inscribed: its edges lie on the cone),
    ``mu' = mu`` for the outer pyramid (circumscribed: its facets touch the cone).
    """
    k = options.facets
    angles = 2 * np.pi * np.arange(k) / k
    shrink = np.cos(np.pi / k) if options.cone == "inner" else 1.0
    n = len(contacts)
    rows = np.zeros((n * k, 3 * n))
    for i in range(n):
        t1, t2, normal = contacts.rotations[i].T
        directions = np.outer(np.cos(angles), t1) + np.outer(np.sin(angles), t2)
        rows[i * k : (i + 1) * k, 3 * i : 3 * i + 3] = (
            directions - shrink * scale[i] * contacts.mu[i] * normal
        )
    return rows


def _normal_rows(
    contacts: ContactSet, options: QpOptions, weight: float
) -> tuple[np.ndarray, np.ndarray]:
    n = len(contacts)
    G, h = [], []
    for i in range(n):
        row = np.zeros(3 * n)
        row[3 * i : 3 * i + 3] = contacts.normals[i]
        G.append(-row)
        h.append(-options.normal_min_N / weight)
        if options.normal_max_N is not None:
            G.append(row)
            h.append(options.normal_max_N / weight)
    return np.array(G), np.array(h)


def _torque_rows(options: QpOptions, weight: float) -> tuple[np.ndarray, np.ndarray]:
    limits = options.torque_limits
    if limits is None or len(limits.names) == 0:
        return np.zeros((0, 0)), np.zeros(0)
    # lower <= tau_0 - J^T f <= upper  <=>  -J^T f <= upper - tau_0,  J^T f <= tau_0 + limit
    G = np.vstack([-limits.jacobian_T, limits.jacobian_T])
    h = np.concatenate([limits.limit - limits.tau_0, limits.tau_0 + limits.limit]) / weight
    return G, h


def _objective(
    contacts: ContactSet, options: QpOptions, weight: float
) -> tuple[np.ndarray, np.ndarray]:
    size = 3 * len(contacts)
    P = np.eye(size)
    if options.objective == "closest":
        if options.reference_forces is None:
            raise InputError("the 'closest' QP objective needs reference forces")
        return P, -np.asarray(options.reference_forces, dtype=float).ravel() / weight
    return P, np.zeros(size)


def _solve_polyhedral(
    contacts: ContactSet, load: StanceLoad, options: QpOptions, cone_scale: np.ndarray
) -> np.ndarray | None:
    import qpsolvers

    weight = load.weight_N
    A = equilibrium_matrix(contacts.points, load.reference)
    b = -load.wrench / weight
    P, q = _objective(contacts, options, weight)
    G_parts, h_parts = (
        [_cone_rows(contacts, cone_scale, options)],
        [np.zeros(len(contacts) * options.facets)],
    )
    G_n, h_n = _normal_rows(contacts, options, weight)
    G_parts.append(G_n)
    h_parts.append(h_n)
    G_t, h_t = _torque_rows(options, weight)
    if len(h_t):
        G_parts.append(G_t)
        h_parts.append(h_t)
    G, h = np.vstack(G_parts), np.concatenate(h_parts)
    kwargs: dict[str, object] = {}
    if options.solver == "osqp":
        kwargs = {
            "eps_abs": QP_TOL,
            "eps_rel": QP_TOL,
            "polishing": True,
            "max_iter": 100000,
            "verbose": False,
        }
    elif options.solver in ("proxqp", "piqp", "clarabel"):
        kwargs = {"eps_abs": QP_TOL, "eps_rel": 0.0} if options.solver != "clarabel" else {}
    if options.solver in SPARSE_SOLVERS:
        P, G, A = (scipy.sparse.csc_matrix(m) for m in (P, G, A))
    with warnings.catch_warnings():
        # osqp 1.x announces a change of its raise_error default on every solve
        warnings.simplefilter("ignore", PendingDeprecationWarning)
        # an infeasible problem (e.g. inside the friction bisection) is answered by None
        warnings.filterwarnings("ignore", category=UserWarning, module="qpsolvers")
        x = qpsolvers.solve_qp(P, q, G, h, A, b, solver=options.solver, **kwargs)
    return None if x is None else x.reshape(-1, 3) * weight


def _solve_exact(
    contacts: ContactSet, load: StanceLoad, options: QpOptions, cone_scale: np.ndarray
) -> np.ndarray | None:
    import clarabel
    import scipy.sparse as sp

    weight = load.weight_N
    n = len(contacts)
    A_eq = equilibrium_matrix(contacts.points, load.reference)
    b_eq = -load.wrench / weight
    P, q = _objective(contacts, options, weight)
    G_n, h_n = _normal_rows(contacts, options, weight)
    G_t, h_t = _torque_rows(options, weight)
    soc_rows = []
    for i in range(n):
        t1, t2, normal = contacts.rotations[i].T
        block = np.zeros((3, 3 * n))
        block[0, 3 * i : 3 * i + 3] = -cone_scale[i] * contacts.mu[i] * normal
        block[1, 3 * i : 3 * i + 3] = -t1
        block[2, 3 * i : 3 * i + 3] = -t2
        soc_rows.append(block)
    linear = [G_n] + ([G_t] if len(h_t) else [])
    A = np.vstack([A_eq, *linear, *soc_rows])
    b = np.concatenate([b_eq, h_n, h_t, np.zeros(3 * n)])
    cones = [clarabel.ZeroConeT(6), clarabel.NonnegativeConeT(len(h_n) + len(h_t))]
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
    return np.asarray(result.x).reshape(-1, 3) * weight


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
