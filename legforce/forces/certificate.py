"""Certified friction verdicts: a stance's force distribution proved to exist, or proved not to.

A first-order QP solver at its tolerance can call a feasible stance infeasible, and a bisection on
such answers gives a "needs mu >= X" that is not the minimum (project issue 21: osqp on finely
faceted pyramids). Here no verdict rests on a solver's word. The problem is the QP's constraint
set (:mod:`legforce.forces.qp`) in conic form, in the contact-frame components ``x_i = (T1, T2,
N)_i / W`` of the foot forces:

    A x + s = b,   s in K = {0}^6  x  R+^m  x  SOC_3^n',

rows 0-5 the platform equilibrium (seed 001, eq. 8), then the linear rows ``M x >= r`` (the
friction pyramids' facets ``mu' N - c_j T1 - s_j T2 >= 0``, normal-force bounds, joint-torque
rows), then for the exact cone one second-order cone ``||(T1, T2)|| <= s mu N`` per foot (seed
001, section 3: Coulomb). clarabel (an interior-point conic solver) proposes either a point or a
certificate of infeasibility; numpy then checks it, and only a checked proposal is a verdict:

* **feasible**: a distribution ``x`` whose equilibrium residual is at most
  :data:`FEASIBILITY_TOL` of the weight and which satisfies every inequality to rounding
  (:data:`STRICT_TOL`);
* **infeasible**: a Farkas certificate ``z`` in the dual cone ``K*`` with ``gamma = -b^T z > 0``.
  For any feasible ``x``, ``z^T (b - A x) >= 0`` gives ``r^T x <= -gamma`` with ``r = A^T z``,
  so every distribution has a force component of at least ``gamma / ||r||_1`` times the weight.
  The certificate is accepted when that bound is at least :data:`CERTIFICATE_MIN_BOUND` (no
  distribution with forces below a million times the robot's weight exists: none that a robot
  could carry). ``z`` is first projected onto ``K*`` so that its membership is exact.

The least common friction scale ``s*`` (all coefficients ``s mu_i``) is found by bisection on
such verdicts: a bracket ``low < s* <= high`` with an infeasibility certificate at ``low`` and a
checked distribution at ``high``, to :data:`SCALE_RTOL`.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field

import numpy as np

__all__ = [
    "CERTIFICATE_MIN_BOUND",
    "FEASIBILITY_TOL",
    "SCALE_MAX",
    "ConicProblem",
    "FrictionScale",
    "Verdict",
    "conic_problem",
    "least_friction_scale",
    "point_verdict",
    "proved_scale",
    "solve_conic",
    "verdict",
    "violation",
    "violations",
]

log = logging.getLogger(__name__)

#: a distribution is feasible when its equilibrium residual and constraint violations are at most
#: this fraction of the weight (checked in numpy)
FEASIBILITY_TOL = 1e-9
#: a verdict's distribution satisfies every inequality to this fraction of the weight (after
#: :func:`_polish_point`: rounding on the linear rows; the conic solver's accuracy on the cones),
#: so that the friction scale it proves is not widened by a tolerance
STRICT_TOL = 1e-11
#: rows whose slack is below this (fraction of the weight) count as active in :func:`_polish_point`
ACTIVE_SLACK = 1e-9
#: a Farkas certificate is accepted when it excludes every distribution whose force components are
#: all below this multiple of the weight
CERTIFICATE_MIN_BOUND = 1e6
#: clarabel's tolerances (gap and feasibility, on the scaled problem)
CONIC_TOL = 1e-11
#: the friction-scale bracket is narrowed to this relative width
SCALE_RTOL = 1e-7
#: below this friction scale a stance counts as needing no friction (its forces lie along the
#: normals); the bisection stops there instead of halving towards zero
SCALE_FLOOR = 1e-9
#: the largest friction scale searched: a stance needing more is reported as such
SCALE_MAX = 1e6


@dataclass(frozen=True)
class ConicProblem:
    """The constraints of one stance at one friction scale, in conic form ``A x + s = b``.

    Attributes
    ----------
    A, b
        (m, 3n) and (m,): rows 0-5 equilibrium (zero cone), the next ``linear`` rows in the
        nonnegative cone, then 3 rows per second-order cone ``(s mu N, T1, T2)``.
    linear
        Number of nonnegative rows.
    socs
        Number of second-order cones (n for the exact cone, else 0).
    scale
        The common factor on the friction coefficients the friction rows are written with.
    friction_rows, normal_columns
        The rows whose right side is a friction capacity ``scale mu' N`` (pyramid facets, cone
        heads) and the column of that foot's ``N``: a distribution that breaks them by a little
        satisfies them at a slightly larger scale (:func:`proved_scale`).
    """

    A: np.ndarray
    b: np.ndarray
    linear: int
    socs: int
    scale: float = 1.0
    friction_rows: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    normal_columns: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))

    @property
    def size(self) -> int:
        return self.A.shape[1]


@dataclass(frozen=True)
class Verdict:
    """A proved answer to "does a distribution exist?", or ``feasible is None`` where neither a
    distribution nor a certificate could be checked.

    Attributes
    ----------
    feasible
        True (``x`` checked), False (certificate checked) or None (not proved either way).
    x
        (3n,) scaled contact-frame forces where feasible, else None.
    violation
        Largest equilibrium residual or constraint violation of ``x`` [fraction of the weight].
    bound
        Where infeasible: no distribution has all force components below ``bound`` times the
        weight (``inf``: the certificate is exact).
    scale
        Where feasible: the friction scale ``x`` is proved at (:func:`proved_scale`: the
        problem's, or slightly above it where ``x`` breaks a friction row by rounding).
    """

    feasible: bool | None
    x: np.ndarray | None = None
    violation: float = math.nan
    bound: float = math.nan
    scale: float = math.nan


@dataclass(frozen=True)
class FrictionScale:
    """The least common friction scale ``s*`` of a stance, bracketed by proved verdicts.

    Attributes
    ----------
    low
        A scale proved infeasible (0 where the bracket starts at the floor).
    high
        A scale proved feasible (``inf`` where none up to the searched maximum is).
    x
        (3n,) the checked distribution at ``high`` (None where ``high`` is infinite).
    bound
        The Farkas bound of the certificate at ``low`` (``nan`` where ``low`` is 0).
    """

    low: float
    high: float
    x: np.ndarray | None
    bound: float

    @property
    def width(self) -> float:
        """Relative width of the bracket."""
        return (self.high - self.low) / self.high if math.isfinite(self.high) else math.inf


def conic_problem(
    M: np.ndarray,
    rhs: np.ndarray,
    mu_scaled: np.ndarray | None = None,
    scale: float = 1.0,
    facets: int = 0,
) -> ConicProblem:
    """The conic form of ``M[:6] x = rhs[:6]``, ``M[6:] x >= rhs[6:]`` and, with ``mu_scaled``
    (n,) (the exact cone's ``s mu_i``), ``||(T1, T2)_i|| <= mu_scaled_i N_i``; ``scale`` the
    friction factor they are written with, ``facets`` the pyramid's (rows ``6 + i k + j`` of
    ``M`` are foot i's facets, the QP's layout)."""
    size = M.shape[1]
    foot = np.arange(size // 3)
    friction_rows = 6 + np.arange(len(foot) * facets)
    normal_columns = 3 * np.repeat(foot, facets) + 2
    blocks, rights = [M[:6], -M[6:]], [rhs[:6], -rhs[6:]]
    socs = 0 if mu_scaled is None else len(mu_scaled)
    if socs:
        soc = np.zeros((socs, 3, socs, 3))  # s = -A x in the cone: (mu' N, T1, T2)
        feet = np.arange(socs)
        soc[feet, 0, feet, 2] = -np.asarray(mu_scaled, dtype=float)
        soc[feet, 1, feet, 0] = -1.0
        soc[feet, 2, feet, 1] = -1.0
        blocks.append(soc.reshape(3 * socs, size))
        rights.append(np.zeros(3 * socs))
        friction_rows = len(M) + 3 * foot  # the cone heads
        normal_columns = 3 * foot + 2
    return ConicProblem(
        np.vstack(blocks),
        np.concatenate(rights),
        len(M) - 6,
        socs,
        scale,
        np.asarray(friction_rows, dtype=int),
        np.asarray(normal_columns, dtype=int),
    )


def _clarabel(P, q: np.ndarray, A: np.ndarray, b: np.ndarray, cones: list):
    """One clarabel solve at :data:`CONIC_TOL` (``A x + s = b``, ``s`` in ``cones``)."""
    import clarabel
    import scipy.sparse as sp

    settings = clarabel.DefaultSettings()
    settings.verbose = False
    settings.tol_gap_abs = settings.tol_gap_rel = settings.tol_feas = CONIC_TOL
    settings.tol_infeas_abs = settings.tol_infeas_rel = CONIC_TOL
    solver = clarabel.DefaultSolver(P, q, sp.csc_matrix(A), b, cones, settings)
    return solver.solve()


def _cones(problem: ConicProblem, extra_linear: int = 0) -> list:
    import clarabel

    cones = [clarabel.ZeroConeT(6)]
    if problem.linear + extra_linear:
        cones.append(clarabel.NonnegativeConeT(problem.linear + extra_linear))
    return cones + [clarabel.SecondOrderConeT(3) for _ in range(problem.socs)]


def solve_conic(problem: ConicProblem, q: np.ndarray | None = None) -> np.ndarray | None:
    """The distribution minimising ``1/2 x^T x + q^T x`` (the QP's objectives) by clarabel, or
    None where it found none; not checked here (see :func:`violation`)."""
    import scipy.sparse as sp

    size = problem.size
    result = _clarabel(
        sp.identity(size, format="csc"),
        np.zeros(size) if q is None else q,
        problem.A,
        problem.b,
        _cones(problem),
    )
    x = np.asarray(result.x, dtype=float)
    return x if "Solved" in str(result.status) and np.all(np.isfinite(x)) else None


def _phase_one(problem: ConicProblem) -> tuple[np.ndarray, np.ndarray]:
    """The point of least uniform violation and its dual: minimise ``t`` over ``(x, t)`` with
    every inequality and cone relaxed by ``t`` (the equilibrium kept), ``t >= -1``.

    Always feasible and, near the boundary of feasibility too, well posed for an interior
    point method (a stance problem near that boundary is not). ``t* < 0``: ``x`` is strictly
    feasible; ``t* > 0``: the dual, restricted to the problem's rows, is a Farkas certificate
    (the dual's constraints are ``A^T z = 0`` on ``x`` and a normalisation on ``t``).
    Returns ``(x, z)`` (``z`` over the problem's rows, in its row order).
    """
    import scipy.sparse as sp

    m, size = problem.A.shape
    first = 6 + problem.linear
    relax = np.zeros((m, 1))
    relax[6:first] = -1.0  # M x - r + t >= 0
    relax[first::3] = -1.0  # s mu N + t >= ||T||
    A = np.block([[problem.A[:first], relax[:first]], [np.zeros((1, size)), -np.ones((1, 1))]])
    A = np.vstack([A, np.hstack([problem.A[first:], relax[first:]])])
    b = np.concatenate([problem.b[:first], [1.0], problem.b[first:]])
    q = np.zeros(size + 1)
    q[-1] = 1.0
    result = _clarabel(
        sp.csc_matrix((size + 1, size + 1)), q, A, b, _cones(problem, extra_linear=1)
    )
    z = np.asarray(result.z, dtype=float)
    return np.asarray(result.x, dtype=float)[:size], np.delete(z, first)


def violations(problem: ConicProblem, x: np.ndarray) -> tuple[float, float]:
    """``x``'s largest equilibrium residual and largest inequality (cone, bound, torque)
    violation [fractions of the weight]; ``inf`` for a non-finite ``x``."""
    if not np.all(np.isfinite(x)):
        return math.inf, math.inf
    slack = problem.b - problem.A @ x
    residual = float(np.abs(slack[:6]).max())
    first, worst = 6 + problem.linear, -math.inf
    if problem.linear:
        worst = float(-slack[6:first].min())
    if problem.socs:
        cones = slack[first:].reshape(problem.socs, 3)
        worst = max(worst, float((np.hypot(cones[:, 1], cones[:, 2]) - cones[:, 0]).max()))
    return residual, worst


def _polish_point(problem: ConicProblem, x: np.ndarray) -> np.ndarray:
    """``x`` moved onto its active linear rows (slack below :data:`ACTIVE_SLACK`) and the
    equilibrium by the least change (least squares), where that does not break another row:
    an interior-point answer on a face of the feasible set meets the face only to the solver's
    tolerance. Returns ``x`` unchanged where the move would break a row."""
    if not np.all(np.isfinite(x)) or not problem.linear:
        return x
    first = 6 + problem.linear
    slack = problem.b[:first] - problem.A[:first] @ x
    rows = np.zeros(first, dtype=bool)
    rows[:6] = True
    rows[6:] = slack[6:] < ACTIVE_SLACK
    moved = x + np.linalg.lstsq(problem.A[:first][rows], slack[rows], rcond=None)[0]
    return moved if max(violations(problem, moved)) <= max(violations(problem, x)) else x


def proved_scale(problem: ConicProblem, x: np.ndarray) -> float:
    """The least friction scale, at least the problem's, at which ``x`` meets every friction row
    exactly: a row's demand (``c T`` or ``||T||``) over its capacity ``scale mu' N`` times the
    scale; ``inf`` where a row's demand exceeds a capacity that is not positive."""
    rows, columns = problem.friction_rows, problem.normal_columns
    if not len(rows):
        return problem.scale
    slack = problem.b - problem.A @ x
    capacity = -problem.A[rows, columns] * x[columns]  # scale mu' N
    cone = np.hypot(slack[rows + 1], slack[rows + 2]) if problem.socs else None
    demand = capacity - slack[rows] if cone is None else cone
    over = demand > capacity
    if np.any(over & (capacity <= 0) & (demand > STRICT_TOL)):
        return math.inf
    ratio = np.where(over & (capacity > 0), demand / np.where(capacity > 0, capacity, 1.0), 1.0)
    return problem.scale * max(1.0, float(ratio.max()))


def _other_violation(problem: ConicProblem, x: np.ndarray) -> float:
    """The largest violation of the inequalities that are not friction rows (normal-force
    bounds, torque rows) [fraction of the weight]."""
    first = 6 + problem.linear
    slack = (problem.b - problem.A @ x)[6:first]
    keep = np.ones(problem.linear, dtype=bool)
    facets = problem.friction_rows[problem.friction_rows < first] - 6
    keep[facets] = False
    return float(-slack[keep].min()) if keep.any() else -math.inf


def violation(problem: ConicProblem, x: np.ndarray) -> float:
    """Largest equilibrium residual or constraint violation of ``x`` [fraction of the weight]."""
    return max(violations(problem, x))


def _dual_cone_projection(problem: ConicProblem, z: np.ndarray) -> np.ndarray:
    """``z`` projected onto ``K*``: the equalities' multipliers are free, the linear rows'
    nonnegative, each second-order cone's in the (self-dual) cone."""
    out = np.array(z, dtype=float)
    first = 6 + problem.linear
    np.maximum(out[6:first], 0.0, out=out[6:first])
    if problem.socs:
        cones = out[first:].reshape(problem.socs, 3)
        head, tail = cones[:, 0].copy(), np.hypot(cones[:, 1], cones[:, 2])
        outside = tail > head
        scale = np.where(tail > 0, (head + tail) / (2.0 * np.maximum(tail, 1e-300)), 0.0)
        cones[outside, 1:] *= scale[outside, None]
        cones[outside, 0] = 0.5 * (head[outside] + tail[outside])
        cones[tail <= -head] = 0.0  # in the polar cone: the apex
    return out


#: rounds of :func:`_polish` on a certificate
POLISH_ROUNDS = 5
#: multipliers below this fraction of the largest are dropped from a certificate's support
#: before polishing (an interior-point dual keeps every multiplier slightly positive)
PRUNE_REL = 1e-6


def _support(problem: ConicProblem, z: np.ndarray) -> np.ndarray:
    """Rows whose multiplier may move in :func:`_polish`: the equalities, the linear rows with
    a positive multiplier and every row of a cone whose head is positive."""
    first = 6 + problem.linear
    rows = np.zeros(len(z), dtype=bool)
    rows[:6] = True
    rows[6:first] = z[6:first] > 0
    if problem.socs:
        rows[first:] = np.repeat(z[first::3] > 0, 3)
    return rows


def _prune(problem: ConicProblem, z: np.ndarray) -> np.ndarray:
    """``z`` without the multipliers (linear rows, whole cones) below :data:`PRUNE_REL` of the
    largest."""
    out = z.copy()
    first = 6 + problem.linear
    heads = np.concatenate([out[6:first], out[first::3]])
    if not len(heads):
        return out
    small = PRUNE_REL * np.abs(heads).max()
    out[6:first][out[6:first] < small] = 0.0
    if problem.socs:
        cones = out[first:].reshape(problem.socs, 3)
        cones[cones[:, 0] < small] = 0.0
    return out


def _polish(problem: ConicProblem, z: np.ndarray) -> np.ndarray:
    """``z`` in ``K*`` with ``A^T z`` driven to rounding: the least change of the multipliers on
    their support that cancels ``A^T z`` (least squares), then back into ``K*``, a few times."""
    z = _dual_cone_projection(problem, z)
    for _ in range(POLISH_ROUNDS):
        rows = _support(problem, z)
        residual = problem.A.T @ z
        z[rows] -= np.linalg.lstsq(problem.A[rows].T, residual, rcond=None)[0]
        z = _dual_cone_projection(problem, z)
    return z


def farkas_bound(problem: ConicProblem, z: np.ndarray) -> float:
    """The least force component (a multiple of the weight) that every distribution must have,
    proved by the certificate ``z`` (module notes); 0 where ``z`` proves nothing.

    ``z`` is first polished (:func:`_polish`): in ``K*`` exactly, with ``r = A^T z`` down to
    the rounding; the proof holds for the polished ``z`` whatever the solver's accuracy. The
    better of the polished ``z`` and of the polished ``z`` pruned (:func:`_prune`) counts: both
    are certificates.
    """
    if not np.all(np.isfinite(z)):
        return 0.0
    return max(
        _bound(problem, _polish(problem, _prune(problem, z))), _bound(problem, _polish(problem, z))
    )


def _bound(problem: ConicProblem, z: np.ndarray) -> float:
    """``gamma / ||A^T z||_1`` of a ``z`` in ``K*`` (0 where ``gamma <= 0``), both sums taken
    in extended precision (``numpy.longdouble``) and each widened by its worst-case rounding
    error (terms times the unit roundoff times the sum of the absolute terms), so that the bound
    holds for the exact arithmetic the proof speaks of (``A``, ``b`` and ``z`` as stored)."""
    wide = np.longdouble
    unit = float(np.finfo(wide).eps)
    A, b, zw = problem.A.astype(wide), problem.b.astype(wide), z.astype(wide)
    terms = len(z) + 1
    gamma = -float(b @ zw) - terms * unit * float(np.abs(b) @ np.abs(zw))
    if not gamma > 0:
        return 0.0
    residual = float(np.abs(A.T @ zw).sum()) + terms * unit * float(
        (np.abs(A).T @ np.abs(zw)).sum()
    )
    return math.inf if residual == 0 else gamma / residual


def verdict(problem: ConicProblem) -> Verdict:
    """Does a distribution exist? A proved answer (module notes), or ``feasible=None``.

    The candidates come from the phase-one problem (:func:`_phase_one`): its dual, checked as a
    Farkas certificate, and its point, checked (:func:`proved_scale`: a point that breaks a
    friction row by rounding proves feasibility at the slightly larger scale where it meets it;
    an infeasibility proved at the problem's own scale comes first).
    """
    x, z = _phase_one(problem)
    bound = farkas_bound(problem, z)
    if bound >= CERTIFICATE_MIN_BOUND:
        return Verdict(False, bound=bound)
    found = point_verdict(problem, x)
    if found.feasible is None:
        log.debug("no proof: violation %.3g; certificate bound %.3g", violation(problem, x), bound)
    return found


def least_friction_scale(
    build,
    upper: float = SCALE_MAX,
    low: Verdict | None = None,
    low_scale: float = 0.0,
    guess: tuple[float, float, np.ndarray] | None = None,
) -> FrictionScale:
    """The least common friction scale of a stance in ``(0, upper]``, bracketed by proofs.

    Parameters
    ----------
    build
        ``build(scale) -> ConicProblem``: the stance's constraints with every friction
        coefficient multiplied by ``scale``.
    upper
        The largest scale searched.
    low, low_scale
        A verdict already proved infeasible at ``low_scale`` (skips the search below it).
    guess
        ``(low, high, x)``: a bracket found quickly on a QP backend's answers (unproved, ``x``
        its distribution at ``high``). Where its ends are proved (``x`` checked at ``high``, a
        certificate at ``low``), the search starts from it: two checks instead of a bisection.

    Returns
    -------
    FrictionScale
        ``high = inf`` where even ``upper`` is proved infeasible (``low = upper``) or cannot be
        proved feasible (``low`` the best proved); ``high = SCALE_FLOOR`` where the floor is
        feasible (no friction needed).
    """
    if guess is not None:
        start = _proved_guess(build, guess, low_scale, low)
        if start is not None:
            return _bisect(build, *start)
    top = verdict(build(upper))
    if top.feasible is False:
        return FrictionScale(upper, math.inf, None, top.bound)
    if not top.feasible or top.scale > upper:
        return FrictionScale(low_scale, math.inf, None, math.nan if low is None else low.bound)
    if low is None or low.feasible is not False:
        floor = verdict(build(SCALE_FLOOR))
        if floor.feasible and floor.scale <= SCALE_FLOOR * (1 + SCALE_RTOL):
            return FrictionScale(0.0, floor.scale, floor.x, math.nan)
        low_scale = SCALE_FLOOR if floor.feasible is False else 0.0
        low = floor
    return _bisect(build, low_scale, low.bound, upper, top.x)


def point_verdict(problem: ConicProblem, x: np.ndarray) -> Verdict:
    """``x`` checked as a proof of feasibility (as :func:`verdict` checks its own point):
    ``feasible=True`` at its proved scale, else ``feasible=None``."""
    x = _polish_point(problem, x)
    residual, worst = violations(problem, x)
    if residual <= FEASIBILITY_TOL and _other_violation(problem, x) <= STRICT_TOL:
        scale = proved_scale(problem, x)
        if math.isfinite(scale):
            return Verdict(True, x=x, violation=max(residual, worst), scale=scale)
    return Verdict(None)


def _proved_guess(build, guess, low_scale: float, low: Verdict | None):
    """``(low, bound, high, x)`` for :func:`_bisect` from a guessed bracket whose ends are both
    proved, or None."""
    guess_low, guess_high, x = guess
    top = point_verdict(build(guess_high), x)
    if not top.feasible:
        return None
    # a certificate needs a margin from the boundary: half the bracket's tolerance below it
    guess_low = min(guess_low, top.scale * (1.0 - 0.5 * SCALE_RTOL))
    if guess_low <= low_scale and (low_scale == 0.0 or (low is not None and low.feasible is False)):
        return low_scale, math.nan if low is None else low.bound, top.scale, top.x
    bottom = verdict(build(guess_low))
    if bottom.feasible is not False:
        return None
    return guess_low, bottom.bound, top.scale, top.x


def _bisect(build, low: float, bound: float, high: float, x: np.ndarray | None):
    """Narrow ``(low, high]`` (``low`` proved infeasible, ``high`` feasible with ``x``), down to
    the floor at most. A midpoint proved neither way (an interior-point answer too close to the
    threshold to certify) is stepped around: the bracket's quarter points are tried, each one
    proved narrowing it; the narrowing stops only where neither is proved."""
    while high - low > SCALE_RTOL * high and high > SCALE_FLOOR * (1 + SCALE_RTOL):
        # geometric steps over decades, then halving
        mid = math.sqrt(low * high) if high > 4.0 * low > 0 else 0.5 * (low + high)
        quarters = (low + 0.25 * (high - low), high - 0.25 * (high - low))
        progressed = False
        for trial in (mid, *quarters):
            if not low < trial < high:
                continue
            found = verdict(build(trial))
            if found.feasible is None:
                log.debug(
                    "friction scale %.9g proved neither way; bracket (%.9g, %.9g]", trial, low, high
                )
                continue
            if found.feasible and found.scale < high:
                high, x, progressed = found.scale, found.x, True
            elif not found.feasible:
                low, bound, progressed = trial, found.bound, True
            if progressed and trial == mid:
                break  # a proved midpoint: bisect on
        if not progressed:
            break
    return FrictionScale(low, high, x, bound)
