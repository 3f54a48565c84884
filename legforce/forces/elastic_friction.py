"""Unilateral, friction-limited elastic distribution (issue 11, ``--method elastic-friction``).

The flexibility method pins every support foot: its reactions may pull the ground (``N < 0``)
or ask for more friction than the ground has (``|T| > mu N``). Here the same elastic structure
(the legs' beams, terrain springs, compliant inter-module joints) stands on unilateral,
frictional contacts: a foot that would pull lifts off, a foot whose cone cannot hold it slides.

Formulation (Menabrea / Castigliano: the principle of minimum complementary energy). Over the
statically admissible foot forces ``f`` (contact-frame components, stacked), minimise

    Pi*(f) = 1/2 f^T P f + q^T f    subject to    A f + w = 0,   ||T_i|| <= mu_i N_i,

with ``P = blockdiag(R_i^T C_i R_i) + G k^-1 G^T`` the legs' foot compliances (Mohr integrals,
:meth:`~legforce.beams.structure.LegStructure.compliance`, terrain springs included) plus the
compliant joints' ``M_J^2 / (2 k_J)``, ``q = G k^-1 Q - d`` (``d`` the foothold errors, ``Q`` the
load's generalised forces on the joints), ``A`` the platform equilibrium (seed 001, eq. 8) in
contact components. Without the cones the minimiser is the flexibility (= stiffness) solution:
where it lies inside every cone it is returned as it is. The cone contains ``N >= 0``.

KKT: ``P f + q + A^T u = s`` with ``u`` the platform twist (the multiplier of equilibrium; the
displacement method's unknowns) and ``s_i`` the foot's displacement relative to its foothold:
zero for a sticking foot; for a sliding foot ``s_i = -gamma_i (T_i, -mu_i^2 N_i)``, a slip
``gamma_i mu_i N_i`` opposite to its friction force *and* a separation ``mu_i`` times that
(associated flow: the cone's normal, a dilatancy real Coulomb friction does not have; compare
:mod:`legforce.forces.stick_slip`, the non-associated incremental model); for a lifted foot its
gap. The convex problem is solved by clarabel (second-order cones), its active set (lifted,
sliding feet) then refined by Newton's method on the KKT equations to double precision.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np

from legforce.beams.structure import StanceStructure
from legforce.core.errors import AnalysisError, InfeasibleError, SingularFlexibilityError
from legforce.forces.flexibility import _equilibrium_contact
from legforce.forces.qp import QpOptions, proved_infeasibility
from legforce.stance.contacts import ContactSet
from legforce.stance.load import StanceLoad

__all__ = ["ElasticProblem", "elastic_problem", "solve_elastic_friction"]

log = logging.getLogger(__name__)

#: feet whose normal force is below this fraction of the weight in the conic solution are lifted
LIFT_REL = 1e-7
#: feet whose cone margin mu N - |T| is below this fraction of the weight are sliding
CONE_REL = 1e-7
#: Newton's refinement stops when the KKT residual falls below this (relative)
NEWTON_TOL = 1e-13
#: a pinned (flexibility) solution outside a cone by less than this fraction of the weight is in
#: it (rounding)
INSIDE_REL = 1e-12


@dataclass(frozen=True)
class ElasticProblem:
    """The complementary energy of a stance's structure and its equilibrium (module notes).

    Attributes
    ----------
    P
        (3n, 3n) compliance of the feet, contact-frame components [m/N].
    q
        (3n,) linear term [m] (foothold errors, loads on compliant joints).
    A
        (6, 3n) equilibrium matrix on contact components (``A f + w = 0``).
    w
        (6,) applied wrench about the load's reference [N, N m].
    mu
        (n,) friction coefficients.
    weight_N
        The robot's weight [N] (the tolerances' scale).
    """

    P: np.ndarray
    q: np.ndarray
    A: np.ndarray
    w: np.ndarray
    mu: np.ndarray
    weight_N: float

    @property
    def size(self) -> int:
        return len(self.mu)

    def displacement(self, f: np.ndarray, u: np.ndarray) -> np.ndarray:
        """(n, 3) each foot's displacement relative to its foothold ``P f + q + A^T u`` [m]."""
        return (self.P @ f + self.q + self.A.T @ u).reshape(-1, 3)


def elastic_problem(
    contacts: ContactSet,
    load: StanceLoad,
    structure: StanceStructure,
    imposed: np.ndarray | None = None,
) -> ElasticProblem:
    """The stance's :class:`ElasticProblem`; ``imposed`` (n, 3) foothold errors in the contact
    frames [m] (see :func:`~legforce.forces.flexibility.solve_flexibility`)."""
    n = len(contacts)
    R = contacts.rotations
    blocks = np.einsum("nji,njk,nkl->nil", R, structure.compliance_blocks(), R)
    P = np.zeros((3 * n, 3 * n))
    for i in range(n):
        P[3 * i : 3 * i + 3, 3 * i : 3 * i + 3] = blocks[i]
    q = np.zeros(3 * n)
    if structure.joints:  # the springs' complementary energy (M_J = G^T f + Q)
        k = np.array([j.stiffness_Nm_per_rad for j in structure.joints])
        G = np.einsum("nji,njc->nic", R, structure.foot_joint_columns).reshape(3 * n, -1)
        P += (G / k) @ G.T
        q += G @ (load.joint_force_Nm / k)
    if imposed is not None:
        q -= np.asarray(imposed, dtype=float).ravel()
    return ElasticProblem(
        P=0.5 * (P + P.T),
        q=q,
        A=_equilibrium_contact(contacts, load),
        w=np.asarray(load.wrench, dtype=float),
        mu=np.asarray(contacts.mu, dtype=float),
        weight_N=float(load.weight_N),
    )


def _pinned(problem: ElasticProblem) -> tuple[np.ndarray, np.ndarray]:
    """Minimiser without cones (every foot pinned): forces (3n,) and platform twist (6,)."""
    m = problem.size * 3
    kkt = np.zeros((m + 6, m + 6))
    kkt[:m, :m], kkt[:m, m:], kkt[m:, :m] = problem.P, problem.A.T, problem.A
    rhs = np.concatenate([-problem.q, -problem.w])
    try:
        solution = np.linalg.solve(kkt, rhs)
    except np.linalg.LinAlgError:
        raise SingularFlexibilityError(
            "the structure's compliance is singular: a foot is rigid in some direction "
            "(give the legs' axial stiffness EA, or terrain compliance)"
        ) from None
    return solution[:m], solution[m:]


def _cone_margin(problem: ElasticProblem, f: np.ndarray) -> np.ndarray:
    """(n,) ``mu N - |T|`` [N]."""
    local = f.reshape(-1, 3)
    return problem.mu * local[:, 2] - np.hypot(local[:, 0], local[:, 1])


def _conic(problem: ElasticProblem) -> np.ndarray | None:
    """Forces (3n,) of the convex problem by clarabel, or None where it found none."""
    import clarabel
    import scipy.sparse as sp

    n, W = problem.size, problem.weight_N
    scale = float(np.mean(np.diag(problem.P)))
    P = problem.P / scale
    q = problem.q / (W * scale)
    soc = np.zeros((n, 3, n, 3))  # s = -G x in the cone (mu N, T1, T2)
    idx = np.arange(n)
    soc[idx, 0, idx, 2] = -problem.mu
    soc[idx, 1, idx, 0] = -1.0
    soc[idx, 2, idx, 1] = -1.0
    A = np.vstack([problem.A, soc.reshape(3 * n, 3 * n)])
    b = np.concatenate([-problem.w / W, np.zeros(3 * n)])
    cones = [clarabel.ZeroConeT(6)] + [clarabel.SecondOrderConeT(3) for _ in range(n)]
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    settings.tol_gap_abs = settings.tol_gap_rel = settings.tol_feas = 1e-10
    result = clarabel.DefaultSolver(
        sp.csc_matrix(np.triu(P)), q, sp.csc_matrix(A), b, cones, settings
    ).solve()
    if str(result.status) not in ("Solved", "AlmostSolved"):
        log.info("elastic-friction: clarabel ended with %s", result.status)
        return None
    return np.asarray(result.x, dtype=float) * W


def _no_conic_solution(contacts: ContactSet, load: StanceLoad) -> AnalysisError:
    """Why clarabel found no minimiser: the stance proved infeasible on its cones (the least
    friction it needs, :func:`legforce.forces.qp.proved_infeasibility`), or not."""
    report = proved_infeasibility(contacts, load, QpOptions(cone="exact"))
    if report is not None:
        return InfeasibleError(
            f"elastic-friction: no statically admissible forces inside the friction cones: "
            f"{report}",
            friction_scale=report.friction_scale,
        )
    return AnalysisError(
        "elastic-friction: clarabel found no minimum of the complementary energy, though "
        "statically admissible forces inside the friction cones exist (proved)"
    )


@dataclass
class _ActiveSet:
    lifted: set[int]
    sliding: set[int]


def _newton(
    problem: ElasticProblem, f: np.ndarray, active: _ActiveSet
) -> tuple[np.ndarray, np.ndarray, dict[int, float]] | None:
    """KKT of the active set solved by Newton from ``f``: forces, twist and each sliding foot's
    multiplier ``gamma`` (``g_i = (|T|^2 - mu^2 N^2) / 2 = 0``); None if it does not converge."""
    n = problem.size
    free = [i for i in range(n) if i not in active.lifted]
    rows = np.array([3 * i + k for i in free for k in range(3)], dtype=int)
    sliding = sorted(active.sliding - active.lifted)
    P, q, A = problem.P[np.ix_(rows, rows)], problem.q[rows], problem.A[:, rows]
    m, s = len(rows), len(sliding)
    where = {i: 3 * free.index(i) for i in sliding}
    x = f[rows].copy()
    metric = np.ones(3)

    def gradients(x: np.ndarray) -> np.ndarray:
        g = np.zeros((m, s))
        for c, i in enumerate(sliding):
            j = where[i]
            metric[2] = -(problem.mu[i] ** 2)
            g[j : j + 3, c] = metric * x[j : j + 3]
        return g

    # multipliers from stationarity at the starting forces (least squares)
    Dg = gradients(x)
    lsq = np.linalg.lstsq(np.hstack([A.T, Dg]), -(P @ x + q), rcond=None)[0]
    u, gamma = lsq[:6], lsq[6:]
    scale_f = problem.weight_N
    scale_r = float(np.abs(P).max()) * scale_f
    for _ in range(40):
        Dg = gradients(x)
        r1 = P @ x + q + A.T @ u + Dg @ gamma
        r2 = A @ x + problem.w
        r3 = np.array(
            [
                0.5 * (Dg[where[i] : where[i] + 3, c] @ x[where[i] : where[i] + 3])
                for c, i in enumerate(sliding)
            ]
        )
        if (
            np.abs(r1).max() <= NEWTON_TOL * scale_r
            and np.abs(r2).max() <= NEWTON_TOL * scale_f
            and (s == 0 or np.abs(r3).max() <= NEWTON_TOL * scale_f**2)
        ):
            return _expand(n, rows, x), u, {i: float(gamma[c]) for c, i in enumerate(sliding)}
        H = P.copy()
        for c, i in enumerate(sliding):
            j = where[i]
            metric[2] = -(problem.mu[i] ** 2)
            H[j : j + 3, j : j + 3] += gamma[c] * np.diag(metric)
        jac = np.zeros((m + 6 + s, m + 6 + s))
        jac[:m, :m], jac[:m, m : m + 6], jac[:m, m + 6 :] = H, A.T, Dg
        jac[m : m + 6, :m] = A
        jac[m + 6 :, :m] = Dg.T
        try:
            step = np.linalg.solve(jac, -np.concatenate([r1, r2, r3]))
        except np.linalg.LinAlgError:
            return None
        x, u, gamma = x + step[:m], u + step[m : m + 6], gamma + step[m + 6 :]
    return None


def _expand(n: int, rows: np.ndarray, x: np.ndarray) -> np.ndarray:
    f = np.zeros(3 * n)
    f[rows] = x
    return f


def _consistent(
    problem: ElasticProblem,
    f: np.ndarray,
    u: np.ndarray,
    gamma: dict[int, float],
    active: _ActiveSet,
) -> bool:
    """Whether a refined active-set solution satisfies every KKT sign condition; else the set is
    updated (a foot added to or removed from the lifted / sliding sets)."""
    W = problem.weight_N
    local = f.reshape(-1, 3)
    margin = _cone_margin(problem, f)
    gap = problem.displacement(f, u)
    changed = False
    for i in range(problem.size):
        if i in active.lifted:
            s_t, s_n = np.hypot(gap[i, 0], gap[i, 1]), gap[i, 2]
            # a lifted foot's displacement from its foothold must be in the dual cone
            if problem.mu[i] * s_t > s_n + 1e-9 * (abs(s_n) + s_t + 1e-12):
                active.lifted.discard(i)
                changed = True
        elif i in active.sliding:
            if local[i, 2] < -LIFT_REL * W:
                active.sliding.discard(i)
                active.lifted.add(i)
                changed = True
            elif gamma[i] < 0.0:
                active.sliding.discard(i)
                changed = True
        elif local[i, 2] < -LIFT_REL * W:
            active.lifted.add(i)
            changed = True
        elif margin[i] < -CONE_REL * W:
            active.sliding.add(i)
            changed = True
    return not changed


def _refine(problem: ElasticProblem, f: np.ndarray):
    """Active set from the conic solution, then Newton; ``None`` if no consistent set."""
    W = problem.weight_N
    local = f.reshape(-1, 3)
    margin = _cone_margin(problem, f)
    active = _ActiveSet(
        lifted={i for i in range(problem.size) if local[i, 2] < LIFT_REL * W},
        sliding={i for i in range(problem.size) if margin[i] < CONE_REL * W},
    )
    active.sliding -= active.lifted
    for _ in range(2 * problem.size + 2):
        refined = _newton(problem, f, active)
        if refined is None:
            return None
        f_new, u, gamma = refined
        if _consistent(problem, f_new, u, gamma, active):
            return f_new, u, active
    return None


def _multiplier(problem: ElasticProblem, f: np.ndarray, lifted: set[int]) -> np.ndarray:
    """Platform twist from stationarity on the feet that are not lifted (least squares)."""
    rows = np.array([3 * i + k for i in range(problem.size) if i not in lifted for k in range(3)])
    return np.linalg.lstsq(problem.A[:, rows].T, -(problem.P @ f + problem.q)[rows], rcond=None)[0]


def solve_elastic_friction(
    contacts: ContactSet,
    load: StanceLoad,
    structure: StanceStructure,
    imposed: np.ndarray | None = None,
) -> tuple[np.ndarray, dict[str, object]]:
    """Foot forces (n, 3) world [N] of the unilateral, frictional elastic stance, and
    diagnostics (module notes): each foot's ``contact_state`` (``stick``, ``slide``, ``lift``),
    its displacement relative to the foothold ``slip_m`` (contact frame t1, t2, n [m]),
    the platform twist ``platform_displacement``, the complementary energy [J], and
    ``mechanism``: the feet left loaded do not hold the platform in every direction (e.g. two
    feet: the robot balances on the line between them; the twist is then one of many)."""
    problem = elastic_problem(contacts, load, structure, imposed)
    f, u = _pinned(problem)
    W = problem.weight_N
    local = f.reshape(-1, 3)
    pinned_holds = bool(
        np.all(_cone_margin(problem, f) >= -INSIDE_REL * W) and np.all(local[:, 2] >= 0.0)
    )
    active = _ActiveSet(set(), set())
    refined = True
    if not pinned_holds:
        f_conic = _conic(problem)
        if f_conic is None:
            raise _no_conic_solution(contacts, load)
        result = _refine(problem, f_conic)
        if result is None:  # degenerate active set (a foot at the cone's apex): clarabel's
            log.info("elastic-friction: Newton refinement did not settle; conic solution kept")
            f, refined = f_conic, False
            local = f.reshape(-1, 3)
            active = _ActiveSet(
                lifted={i for i in range(problem.size) if local[i, 2] < LIFT_REL * W},
                sliding={
                    i for i in range(problem.size) if _cone_margin(problem, f)[i] < CONE_REL * W
                },
            )
            u = _multiplier(problem, f, active.lifted)
        else:
            f, u, active = result
    forces = contacts.to_world(f.reshape(-1, 3))
    gap = problem.displacement(f, u)
    states = [
        "lift" if i in active.lifted else "slide" if i in active.sliding else "stick"
        for i in range(problem.size)
    ]
    for i, state in enumerate(states):  # a sticking foot has no displacement from its foothold
        if state == "stick":
            gap[i] = 0.0
    loaded = [i for i in range(problem.size) if i not in active.lifted]
    columns = [3 * i + k for i in loaded for k in range(3)]
    rank = int(np.linalg.matrix_rank(problem.A[:, columns], tol=1e-9)) if loaded else 0
    if rank < 6:
        log.warning(
            "elastic-friction: the loaded feet %s leave the platform a mechanism: the robot "
            "balances on them (neutral equilibrium)",
            ", ".join(contacts.names[i] for i in loaded),
        )
    diagnostics: dict[str, object] = {
        "pinned_solution_holds": pinned_holds,
        "mechanism": rank < 6,
        "refined": refined,
        "contact_states": dict(zip(contacts.names, states, strict=True)),
        "slip_m": {name: gap[i].tolist() for i, name in enumerate(contacts.names)},
        "platform_displacement": u.tolist(),
        "complementary_energy_J": float(0.5 * f @ problem.P @ f + problem.q @ f),
        "flow_rule": "associated (a sliding foot separates by mu times its slip)",
        "redundant_count": 3 * len(contacts) - 6,
    }
    return forces, diagnostics
