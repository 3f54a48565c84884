"""Quasi-static equilibrium of the stair WMR for any set of wheel contacts and the pin stop.

The bodies, pins and loads are those of seed 000 eqs. (1)-(13) (:mod:`legforce.wmr.kinetics`):
link 1 (moments about P), link 2 (about C), link 3 (about S) and the body (about S); pins P (on
link 1 from the body), Q (on link 1 from link 2), R (on link 2 from link 3), S (on link 3 from
the body); weights ``M_W1 g`` at A and B, ``M_W2 g`` at C, ``M_b g / 2`` at G. A contact of wheel
``w`` with a face has the face's normal ``n`` (inclined on a nosing arc) and the tangent
``t = (n_y, -n_x)`` (forward on a tread, up on a riser). The friction laws follow the seed's
driven-wheel model (eqs. 14, 22, 24): the *climbing* contact, the one whose normal opposes the
forward motion most (the most negative ``n_x``: a riser, else a nosing), has an unknown friction
``F``; every other driven wheel pushes at its Coulomb limit ``F = mu N``. The climbing margin is
the seed's ``mu N - F`` (eq. 22): below zero the climbing wheel needs more friction along its
tangent (up the face) than it has and slips back. The climber's friction may also be negative
(it brakes: the full thrust of the others is more than the climb needs; the seed's Fig. 7 shows
F_W1 falling below zero in state 1, and a MuJoCo simulation with all wheels driven at one speed
agrees). Only when braking would exceed its limit (``F < -mu N``) does the seed's model fail;
legforce then holds the climber at ``F = -mu N`` and finds the fraction ``thrust`` in [-1, 1]
of their Coulomb limit at which the other wheels push (:attr:`ContactForces.thrust`; continuous
with the seed's model, thrust 1, at ``F = -mu N``) [I].
With no contact opposing the motion (all on treads) nothing resists the robot (the seed's
"automatically surmountable" states): the frictions are zero and the system is solved in least
squares (one equation, the whole robot's horizontal balance, is then 0 = 0). The
stop of the limited pin P, when engaged, puts an unknown moment ``M`` on link 1 and ``-M`` on the
body; it can only push link 1 back from the limit, ``M <= 0`` (clockwise).

Beside the seed's law, :func:`solve_cone_forces` finds the distribution of the wheel torques
inside the friction cones with the largest smallest margin (a linear programme) [I]; the march
uses it where the seed's law would make a support or the stop pull (:mod:`legforce.wmr.march`).

Assembled directly as a dense 12-column system for speed; the tests check it against
:class:`legforce.planar.PlanarSystem` (the general assembler) to 1e-12.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
from scipy.linalg import lapack

from legforce.wmr.design import WmrDesign

__all__ = [
    "ContactForces",
    "climbing_contact",
    "equilibrium_defect",
    "hanging_defect",
    "hanging_residual",
    "solve_cone_forces",
    "solve_contact_forces",
    "solve_linear",
]

#: a normal with n_x below this opposes the forward motion (a riser or a nosing arc) [-]
OPPOSING_NORMAL_X = 0.0
#: row order: link 1, link 2, link 3, body; each Fx, Fy, M
BODIES = ("link1", "link2", "link3", "body")
_WHEEL_BODY = {1: 0, 2: 0, 3: 1}  # wheels 1, 2 on link 1, wheel 3 on link 2


def _pin_force_rows() -> np.ndarray:
    """(12, 8) force rows of the pins P, Q, R, S (x, y each): +1 on the body the pin acts on,
    -1 on the body that reacts (P: link 1 / body, Q: link 1 / link 2, R: link 2 / link 3,
    S: link 3 / body); the moment rows are filled per pose."""
    rows = np.zeros((12, 8))
    for column, (on, by) in enumerate(((0, 3), (0, 1), (1, 2), (2, 3))):
        for axis in (0, 1):
            rows[3 * on + axis, 2 * column + axis] = 1.0
            rows[3 * by + axis, 2 * column + axis] = -1.0
    return rows


_PIN_FORCE_ROWS = _pin_force_rows()
#: the equilibrium rows without the body's Fx (row 9)
_WITHOUT_BODY_FX = np.array([r for r in range(12) if r != 9])


@dataclass(frozen=True)
class ContactForces:
    """Forces of one contact set in one pose.

    Attributes
    ----------
    normal_N, friction_N
        (k,) normal force and friction along the contact's tangent ``t = (n_y, -n_x)`` [N].
    climber
        Index of the contact with the unknown friction, or ``None`` (nothing resists).
    margin_N
        ``mu N - F`` of the climber [N] (``nan`` without one), the seed's eq. (22).
    stop_moment_Nm
        The stop's moment on link 1 [N m] (CCW positive; ``0`` when the stop is not engaged).
    pins_N
        (4, 2) forces of pins P, Q, R, S [N] (on link 1, link 1, link 2, link 3).
    residual_N
        Largest absolute equation residual [N or N m].
    thrust
        Fraction of their Coulomb limit at which the non-climbing wheels push (1: the seed's
        model; below 1 when the full thrust would over-drive the robot, 0 with nothing to climb).
    """

    normal_N: np.ndarray
    friction_N: np.ndarray
    climber: int | None
    margin_N: float
    stop_moment_Nm: float
    pins_N: np.ndarray
    residual_N: float
    thrust: float = 1.0
    #: ``"seed"`` (the seed's law, above), ``"cone"`` (:func:`solve_cone_forces`),
    #: ``"drive"`` (:func:`legforce.wmr.drive_law.solve_drive_forces`) or ``"tyre"``
    #: (:func:`legforce.wmr.tyre_law.solve_tyre_forces`)
    law: str = "seed"
    #: with the cone law: the distribution's smallest margin [N] and what limits it,
    #: ``("normal" | "friction", contact index)`` or ``("stop", None)``
    cone_margin_N: float = float("nan")
    binding: tuple[str, int | None] | None = None
    #: with the drive law (:mod:`legforce.wmr.drive_law`): the contacts' rim speeds ``b_j``
    speeds: np.ndarray | None = None
    #: with the tyre law (:mod:`legforce.wmr.tyre_law`): each contact's status and deflection
    tyre: object | None = None

    @property
    def overdriven(self) -> bool:
        """The rear wheels' full Coulomb thrust would over-drive the climb (``thrust < 1``)."""
        return self.climber is not None and self.thrust < 1.0


def solve_linear(matrix: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """``matrix^-1 rhs`` by LAPACK's ``gesv`` (a third of ``numpy.linalg.solve``'s overhead on
    these small systems; least squares for a tall matrix); raises
    ``numpy.linalg.LinAlgError`` when singular."""
    if matrix.shape[0] != matrix.shape[1]:  # a two-support set: least squares
        solution, *_ = np.linalg.lstsq(matrix, rhs, rcond=None)
        return solution
    _, _, solution, info = lapack.dgesv(matrix, rhs)
    if info != 0 or not np.isfinite(solution).all():
        raise np.linalg.LinAlgError("singular matrix")
    return solution


def climbing_contact(normals: np.ndarray) -> int | None:
    """Index of the contact whose normal opposes forward motion most, ``None`` if none does."""
    if len(normals) == 0:
        return None
    i = int(np.argmin(normals[:, 0]))
    return i if normals[i, 0] < OPPOSING_NORMAL_X else None


class _Assembly:
    """The equilibrium rows of one contact set in one pose, with the rear wheels' thrust
    scalable: ``matrix(thrust)`` has the non-climbing contacts' columns ``n + thrust mu t``."""

    def __init__(self, design, points, wheels, normals, stop, mu, free=None) -> None:
        pts = points.tolist()
        A, B, C, P, Q, Rp, S, G = pts[:8]
        k = len(wheels)
        self.k, self.stop, self.mu = k, stop, mu
        # the contact with the unknown friction: the climbing one, or ``free`` (the drive law's
        # rolling wheel, :mod:`legforce.wmr.drive_law`)
        self.climber = climbing_contact(normals)
        self.rolling = self.climber is None
        if free is not None and not self.rolling:
            self.climber = free
        columns = 8 + k + (0 if self.rolling else 1) + (1 if stop else 0)
        self.columns = columns
        about = (P, C, S, S)
        base = np.zeros((12, columns))
        thrust = np.zeros((12, columns))
        rhs = np.zeros(12)
        base[:, :8] = _PIN_FORCE_ROWS
        for column, (point, on, by) in enumerate(((P, 0, 3), (Q, 0, 1), (Rp, 1, 2), (S, 2, 3))):
            for body, sign in ((on, 1.0), (by, -1.0)):
                ax, ay = about[body]
                base[3 * body + 2, 2 * column] = -sign * (point[1] - ay)
                base[3 * body + 2, 2 * column + 1] = sign * (point[0] - ax)
        axles = (None, A, B, C)
        R = design.R
        self.friction_column = 8 + k
        #: (12, k) the rows of a unit friction along each contact's tangent
        self.tangents = np.zeros((12, k))
        for j, (wheel, n) in enumerate(zip(wheels, normals.tolist(), strict=True)):
            body = _WHEEL_BODY[wheel]
            row = 3 * body
            axle = axles[wheel]
            nx, ny = n
            rx, ry = axle[0] - R * nx - about[body][0], axle[1] - R * ny - about[body][1]
            base[row, 8 + j] = nx
            base[row + 1, 8 + j] = ny
            base[row + 2, 8 + j] = rx * ny - ry * nx
            tx, ty = ny, -nx
            self.tangents[row : row + 3, j] = tx, ty, rx * ty - ry * tx
            if self.rolling:
                continue
            if j == self.climber:
                column = self.friction_column
                base[row, column], base[row + 1, column] = tx, ty
                base[row + 2, column] = rx * ty - ry * tx
            else:  # F = thrust mu N along t
                thrust[row, 8 + j] = mu * tx
                thrust[row + 1, 8 + j] = mu * ty
                thrust[row + 2, 8 + j] = mu * (rx * ty - ry * tx)
        if stop:
            base[2, columns - 1] = 1.0  # M on link 1
            base[11, columns - 1] = -1.0  # -M on the body
        g = design.g
        for body, mass, at in (
            (0, design.M_W1, A),
            (0, design.M_W1, B),
            (1, design.M_W2, C),
            (3, design.M_b / 2, G),
        ):
            row = 3 * body
            rhs[row + 1] += mass * g
            rhs[row + 2] += (at[0] - about[body][0]) * mass * g
        self.base, self.thrust, self.rhs = base, thrust, rhs

    def brake(self, solution: np.ndarray) -> float:
        """``F + mu N`` of the climber [N]: below zero its friction would have to brake the
        robot harder than its Coulomb limit allows."""
        return float(solution[self.friction_column] + self.mu * solution[8 + self.climber])

    def brake_rate(self, matrix: np.ndarray, solution: np.ndarray) -> float:
        """``d(F + mu N)/d thrust`` at ``solution`` (``-w^T M^-1 B x``)."""
        y = solve_linear(matrix, self.thrust @ solution)
        return -float(y[self.friction_column] + self.mu * y[8 + self.climber])

    def matrix(self, thrust: float) -> np.ndarray:
        return self.base + thrust * self.thrust

    def signed_matrix(self, signs: np.ndarray) -> np.ndarray:
        """The non-free contacts at ``F_j = signs[j] mu N_j`` (+1 push, -1 brake)."""
        column = np.ones(self.columns)
        column[8 : 8 + self.k] = signs
        return self.base + self.thrust * column

    def result(self, matrix, solution, friction, margin, **extra) -> ContactForces:
        """The :class:`ContactForces` of a solution of ``matrix x = rhs`` (every law's layout:
        the pins' forces, the ``k`` normal forces, ..., the stop's moment last)."""
        return ContactForces(
            normal_N=solution[8 : 8 + self.k].copy(),
            friction_N=friction,
            climber=self.climber,
            margin_N=margin,
            stop_moment_Nm=float(solution[-1]) if self.stop else 0.0,
            pins_N=solution[:8].reshape(4, 2).copy(),
            residual_N=float(np.max(np.abs(matrix @ solution - self.rhs))),
            **extra,
        )

    def solve(self, thrust: float) -> np.ndarray:
        mat = self.matrix(thrust)
        if self.rolling and self.columns == 11:
            # nothing horizontal acts on the robot: the body's Fx row is the negative sum of
            # the others' (the whole robot's 0 = 0); the other eleven rows are square
            return solve_linear(mat[_WITHOUT_BODY_FX], self.rhs[_WITHOUT_BODY_FX])
        if self.rolling or self.columns < 12:
            solution, *_ = np.linalg.lstsq(mat, self.rhs, rcond=None)
            if np.linalg.matrix_rank(mat) < self.columns:
                raise np.linalg.LinAlgError("contact set cannot carry the loads (rank deficient)")
            return solution
        return solve_linear(mat, self.rhs)


#: a thrust root closer than this to a pole of the brake function is the pole's [-]
_POLE_TOL = 1e-9
#: |F + mu N| below this relative to the solution's size counts as zero (the root's polish)
_BRAKE_TOL_REL = 1e-11


@dataclass(frozen=True)
class _BrakeCurve:
    """``F + mu N`` of the climber (:meth:`_Assembly.brake`) as an exact function of the
    thrust fraction ``lam``: only the non-climbing contacts' columns of the equilibrium matrix
    scale with ``lam`` (``M(lam) = M0 + (lam - lam0) T``, ``T`` of rank ``r <= 2``), so by the
    Woodbury identity ``brake(lam) = P(d) / Q(d)``, ``d = lam - lam0``, with ``Q(d) =
    det(I + d A)`` and ``P`` polynomials of degree ``<= r`` (``A = E^T M0^-1 T_J``, the
    ``r x r`` block of the thrust columns ``J``). Its roots and poles (where ``M(lam)`` is
    singular and ``F`` changes sign through infinity) follow in closed form [I]."""

    lam0: float
    numerator: np.ndarray  # P's coefficients, highest power first (numpy.roots order)
    denominator: np.ndarray  # Q's

    def roots_and_poles(self) -> tuple[list[float], list[float]]:
        """Real thrust values where ``brake = 0`` (not at a pole), and where it has a pole
        (the equilibrium matrix is singular), each ascending."""
        poles = _real_roots(self.denominator)
        roots = [
            d
            for d in _real_roots(self.numerator)
            if not any(abs(d - p) <= _POLE_TOL * (1 + abs(d)) for p in poles)
        ]
        return [self.lam0 + d for d in roots], [self.lam0 + d for d in poles]

    def __call__(self, lam: float) -> float:
        """``F + mu N`` at the thrust ``lam`` (the tests check it against direct solves)."""
        d = lam - self.lam0
        return float(np.polyval(self.numerator, d) / np.polyval(self.denominator, d))


def _real_roots(coefficients: np.ndarray) -> list[float]:
    """Real roots of a polynomial of degree <= 2 (highest power first), in closed form;
    leading coefficients below 1e-14 of the largest are dropped (a degree lost)."""
    c = [float(v) for v in coefficients]
    scale = max(abs(v) for v in c)
    while len(c) > 1 and abs(c[0]) <= 1e-14 * scale:
        c = c[1:]
    if len(c) == 1:
        return []
    if len(c) == 2:
        return [-c[1] / c[0]]
    a, b, cc = c
    disc = b * b - 4 * a * cc
    if disc < 0:
        return []
    q = -0.5 * (b + np.copysign(disc**0.5, b))  # the stable form (no cancellation)
    return sorted({q / a, cc / q} if q != 0 else {0.0})


def _brake_curve(assembly: _Assembly) -> _BrakeCurve | None:
    """The :class:`_BrakeCurve` of ``assembly``, expanded about a thrust where the matrix is
    regular (1, else 0, else -1); ``None`` when it is singular at all three."""
    columns = [8 + j for j in range(assembly.k) if j != assembly.climber]
    w = np.zeros(assembly.columns)
    w[assembly.friction_column] = 1.0
    w[8 + assembly.climber] = assembly.mu
    for lam0 in (1.0, 0.0, -1.0):
        try:
            lu, piv, info = lapack.dgetrf(assembly.matrix(lam0))[:3]
            if info != 0:
                continue
            x0 = lapack.dgetrs(lu, piv, assembly.rhs)[0]
        except ValueError:
            continue
        if not np.isfinite(x0).all():
            continue
        b0 = float(w @ x0)
        if not columns:
            return _BrakeCurve(lam0, np.array([b0]), np.array([1.0]))
        z = lapack.dgetrs(lu, piv, assembly.thrust[:, columns])[0]  # (12, r)
        g, c, block = w @ z, x0[columns], z[columns, :]
        if len(columns) == 1:
            a = float(block[0, 0])
            numerator = np.array([b0 * a - float(g[0] * c[0]), b0])
            denominator = np.array([a, 1.0])
        else:  # r = 2: adj(I + d A) = (1 + d tr A) I - d A
            tr, det = float(np.trace(block)), float(np.linalg.det(block))
            gc, gac = float(g @ c), float(g @ block @ c)
            numerator = np.array([b0 * det - tr * gc + gac, b0 * tr - gc, b0])
            denominator = np.array([det, tr, 1.0])
        return _BrakeCurve(lam0, numerator, denominator)
    return None


def _thrust_branch(assembly: _Assembly, hint: float) -> tuple[float, np.ndarray]:
    """The thrust fraction on the branch continuous with ``hint`` (the previous pose's; 1 for
    a new set) and its solution.

    From the roots and poles of :class:`_BrakeCurve`, exactly: with ``hint < 1``, the root of
    ``F + mu N = 0`` nearest to ``hint`` with no pole between them (the climber braking at its
    limit; the branch followed), or the seed's full thrust 1 if that root has moved past 1
    and ``F + mu N >= 0`` there. Otherwise (a new set, or the followed root lost): the full
    thrust while the climber's friction is within its braking limit at 1 and no root lies in
    [-1, 1] (or the hint is 1); else the root in [-1, 1] nearest to ``hint``; ``-1`` (the
    wheels brake at their limit) when there is none and the full thrust fails."""
    curve = _brake_curve(assembly)
    if curve is None:
        raise np.linalg.LinAlgError("contact set cannot carry the loads at any thrust")
    roots, poles = curve.roots_and_poles()
    full = _full_thrust(assembly)

    def pole_between(a: float, b: float) -> bool:
        return any(min(a, b) < p < max(a, b) for p in poles)

    if hint < 1.0:
        followed = [r for r in roots if not pole_between(hint, r)]
        if followed:
            r = min(followed, key=lambda r: abs(r - hint))
            if -1.0 <= r <= 1.0:
                return _polish(assembly, r)
            if r > 1.0 and full is not None and assembly.brake(full) >= 0:
                return 1.0, full
    inside = [r for r in roots if -1.0 <= r <= 1.0]
    full_ok = full is not None and assembly.brake(full) >= 0
    if full_ok and (not inside or hint >= 1.0) and not pole_between(min(hint, 1.0), 1.0):
        return 1.0, full
    if not inside:
        return (1.0, full) if full_ok else (-1.0, assembly.solve(-1.0))
    return _polish(assembly, min(inside, key=lambda r: abs(r - hint)))


def _full_thrust(assembly: _Assembly) -> np.ndarray | None:
    try:
        return assembly.solve(1.0)
    except np.linalg.LinAlgError:
        return None


def _polish(assembly: _Assembly, lam: float) -> tuple[float, np.ndarray]:
    """The solution at the root ``lam`` of ``F + mu N``, refined by Newton's method until
    ``|F + mu N|`` is at rounding level (the closed-form root is already within a few ulps)."""
    for _ in range(4):
        mat = assembly.matrix(lam)
        solution = solve_linear(mat, assembly.rhs)
        fx = assembly.brake(solution)
        if abs(fx) <= _BRAKE_TOL_REL * (1.0 + float(np.max(np.abs(solution)))):
            break
        slope = assembly.brake_rate(mat, solution)
        if slope == 0 or not np.isfinite(slope):
            break
        lam = float(np.clip(lam - fx / slope, -1.0, 1.0))
    return lam, solution


def equilibrium_defect(
    design: WmrDesign,
    points: np.ndarray,
    wheels: tuple[int, ...],
    normals: np.ndarray,
    stop: bool,
    mu: float,
    reference: np.ndarray | None = None,
) -> tuple[float, np.ndarray]:
    """How far a set with fewer unknowns than equations (two supports, the pin free: the
    linkage *hangs*) is from equilibrium: ``w . b / |b|`` for the unit left null vector ``w``
    of the equilibrium matrix (zero exactly when some forces balance the loads), with ``w``'s
    sign aligned to ``reference``. Uses the seed's thrust (1) for a set with a climber.
    Returns ``(defect, w)``."""
    defect, w, _ = hanging_defect(design, points, wheels, normals, stop, mu, reference)
    return defect, w


def hanging_defect(
    design: WmrDesign,
    points: np.ndarray,
    wheels: tuple[int, ...],
    normals: np.ndarray,
    stop: bool,
    mu: float,
    reference: np.ndarray | None = None,
) -> tuple[float, np.ndarray, np.ndarray]:
    """:func:`equilibrium_defect` and the least-squares forces ``x`` (``A x ~ b``): the
    defect's derivative along a motion is ``w . (db - dA x) / |b|`` less ``defect d|b| / |b|``
    (from ``w^T A = 0``: the change of ``w`` lies in the range of ``A``), so it needs only
    the loads' residual :func:`hanging_residual` of the fixed ``x``, no new null vector."""
    assembly, mat = _hanging_system(design, points, wheels, normals, stop, mu)
    u, sigma, vt = np.linalg.svd(mat, full_matrices=True)
    rank = int(np.sum(sigma > 1e-12 * sigma[0]))
    forces = vt[:rank].T @ ((u[:, :rank].T @ assembly.rhs) / sigma[:rank])
    null = u[:, rank:]
    if assembly.rolling:  # the whole robot's horizontal balance is 0 = 0: project it out
        trivial = np.zeros(12)
        trivial[0::3] = 0.5
        null = null - np.outer(trivial, trivial @ null)
        norms = np.linalg.norm(null, axis=0)
        null = null[:, norms > 1e-8]
    if null.shape[1] == 0:
        return 0.0, np.zeros(12), forces
    w = null[:, 0] / np.linalg.norm(null[:, 0])
    flip = float(w @ reference) < 0 if reference is not None else w[int(np.argmax(np.abs(w)))] < 0
    if flip:
        w = -w
    scale = float(np.linalg.norm(assembly.rhs))
    return float(w @ assembly.rhs) / scale, w, forces


def hanging_residual(
    design: WmrDesign,
    points: np.ndarray,
    wheels: tuple[int, ...],
    normals: np.ndarray,
    stop: bool,
    mu: float,
    forces: np.ndarray,
) -> tuple[np.ndarray, float] | None:
    """``(b - A x, |b|)``: the equilibrium residual of the fixed forces ``x`` of a hanging
    set (:func:`hanging_defect`) in the pose ``points``, and the loads' size; ``None`` where
    the pose has other unknowns than ``x`` (a climbing contact appears or goes)."""
    assembly, mat = _hanging_system(design, points, wheels, normals, stop, mu)
    if mat.shape[1] != len(forces):
        return None
    return assembly.rhs - mat @ forces, float(np.linalg.norm(assembly.rhs))


def _hanging_system(design, points, wheels, normals, stop, mu) -> tuple[_Assembly, np.ndarray]:
    """The assembly of a hanging set and its matrix at the seed's thrust (none to climb: 0)."""
    assembly = _Assembly(design, points, wheels, normals, stop, mu)
    return assembly, assembly.matrix(0.0 if assembly.rolling else 1.0)


def solve_contact_forces(
    design: WmrDesign,
    points: np.ndarray,
    wheels: tuple[int, ...],
    normals: np.ndarray,
    stop: bool,
    mu: float,
    thrust_hint: float = 1.0,
) -> ContactForces:
    """Equilibrium of the four bodies with contacts ``wheels`` (normals ``(k, 2)``) and the stop.

    ``points`` are the linkage points in the order of :data:`legforce.wmr.linkage.POINTS`;
    ``thrust_hint`` the previous pose's thrust fraction (the branch to follow). Raises
    ``numpy.linalg.LinAlgError`` when the set cannot carry the loads (singular).
    """
    assembly = _Assembly(design, points, wheels, normals, stop, mu)
    k, climber = assembly.k, assembly.climber
    if assembly.rolling or assembly.columns < 12:
        # nothing to climb (no friction), or two supports: their equilibrium condition (the
        # march's) is that of the seed's full thrust
        thrust = 0.0 if assembly.rolling else 1.0
        solution = assembly.solve(thrust)
    else:
        thrust, solution = 1.0, None
        if thrust_hint >= 1.0:
            try:
                solution = assembly.solve(1.0)
            except np.linalg.LinAlgError:
                solution = None  # singular at full thrust: the branch search decides
        if solution is None or assembly.brake(solution) < 0 or thrust_hint < 1.0:
            thrust, solution = _thrust_branch(assembly, thrust_hint)
    normal = solution[8 : 8 + k]
    friction = thrust * mu * normal
    margin = float("nan")
    if not assembly.rolling:
        friction[climber] = solution[assembly.friction_column]
        margin = float(mu * normal[climber] - friction[climber])
    return assembly.result(
        assembly.matrix(thrust), solution, friction, margin, thrust=float(thrust)
    )


def solve_cone_forces(
    design: WmrDesign,
    points: np.ndarray,
    wheels: tuple[int, ...],
    normals: np.ndarray,
    stop: bool,
    mu: float,
) -> ContactForces:
    """Equilibrium with the wheel torques redistributed inside the friction cones [I].

    Every wheel of seed 000's robot has its own motor (the seed's fabrication notes), so the
    frictions need not follow the seed's law (rear wheels at ``mu N``): any ``F_j`` with
    ``|F_j| <= mu N_j`` can be commanded. This solves the linear programme

        maximise ``t``  subject to  equilibrium (the 12 rows of the four bodies),
        ``N_j >= t``, ``mu N_j - |F_j| >= t`` and, with the stop engaged, ``-M / L11 >= t``,

    whose optimum ``t*`` [N] (:attr:`ContactForces.cone_margin_N`) is the distance of the set
    from losing a contact, slipping or pulling at the stop, over *all* distributions: the set
    holds quasi-statically exactly when ``t* >= 0``. The distribution returned is the LP's (the
    one with the largest smallest margin; not unique in general, so its individual forces are
    a choice, not a prediction). :attr:`ContactForces.binding` names the constraint whose dual
    is largest: what fails first when ``t*`` falls through zero. ``margin_N`` is the climbing
    contact's ``mu N - F`` in that distribution. Solved by :func:`_max_min` (the vertices of
    the reduced programme; the tests check it against scipy's HiGHS on the general assembler).
    Raises ``numpy.linalg.LinAlgError`` when the programme fails (no equilibrium at all).
    """
    assembly = _Assembly(design, points, wheels, normals, stop, mu)
    k = assembly.k
    blocks = [assembly.base[:, :8], assembly.base[:, 8 : 8 + k], assembly.tangents]
    if stop:
        blocks.append(assembly.base[:, -1:])
    equality = np.hstack(blocks)
    n = equality.shape[1]
    # the margins as rows of the unknowns: N_j, mu N_j - F_j, mu N_j + F_j (, -M / L11)
    margins, kinds = [], []
    for j in range(k):
        for kind, f_sign in (("normal", 0.0), ("friction", -1.0), ("friction", 1.0)):
            row = np.zeros(n)
            row[8 + j] = 1.0 if kind == "normal" else mu
            row[8 + k + j] = f_sign
            margins.append(row)
            kinds.append((kind, j))
    if stop:
        row = np.zeros(n)
        row[n - 1] = -1.0 / design.L[11]
        margins.append(row)
        kinds.append(("stop", None))
    x, t_star, duals = _max_min(equality, assembly.rhs, np.array(margins), 10 * design.half_weight)
    friction = x[8 + k : 8 + 2 * k].copy()
    climber = assembly.climber
    margin = float("nan") if climber is None else float(mu * x[8 + climber] - friction[climber])
    return assembly.result(
        equality,
        x,
        friction,
        margin,
        thrust=float("nan"),
        law="cone",
        cone_margin_N=t_star,
        binding=kinds[int(np.argmax(duals))],
    )


_COMBINATIONS: dict[tuple[int, int], np.ndarray] = {}


def _max_min(
    equality: np.ndarray, rhs: np.ndarray, margins: np.ndarray, bound: float
) -> tuple[np.ndarray, float, np.ndarray]:
    """``max t`` over ``x`` with ``equality x = rhs`` and ``margins x >= t`` (``t <= bound``):
    ``(x, t*, duals)``, the duals one per margin row (the largest names what limits ``t*``).

    The equality leaves ``x = x0 + Z z`` with ``z`` of a few dimensions (2, or 3 with the stop),
    so the programme lives in ``(z, t)``: its optimum is a vertex where ``dim + 1`` of the
    constraints are active, and all of them are enumerated at once (a batched solve of a few
    hundred 3x3 or 4x4 systems: far below the overhead of a general LP solver on this size).
    """
    x0, *_ = np.linalg.lstsq(equality, rhs, rcond=None)
    _, sigma, vt = np.linalg.svd(equality)
    rank = int(np.sum(sigma > 1e-12 * sigma[0]))
    basis = vt[rank:].T  # (n, m)
    m = basis.shape[1]
    a = np.vstack([margins @ basis, np.zeros((1, m))])  # the last row: t <= bound
    c = np.append(margins @ x0, bound)
    rows = np.hstack([a, -np.ones((len(c), 1))])  # rows . (z, t) >= -c
    if m == 0:
        t_star = float(np.min(c))
        duals = (c[:-1] == t_star).astype(float)
        return x0, t_star, duals
    key = (len(c), m + 1)
    if key not in _COMBINATIONS:
        _COMBINATIONS[key] = np.array(list(itertools.combinations(range(len(c)), m + 1)))
    combos = _COMBINATIONS[key]
    systems = rows[combos]  # (p, m + 1, m + 1)
    regular = np.abs(np.linalg.det(systems)) > 1e-12
    combos, systems = combos[regular], systems[regular]
    points = np.linalg.solve(systems, -c[combos][..., None])[..., 0]  # (p, m + 1)
    slack = points @ rows.T + c  # (p, rows)
    feasible = np.all(slack >= -1e-11 * bound, axis=1)
    if not np.any(feasible):
        raise np.linalg.LinAlgError("the cone programme has no vertex")
    best = int(np.flatnonzero(feasible)[np.argmax(points[feasible, -1])])
    z, t_star = points[best, :-1], float(points[best, -1])
    # KKT: sum lambda_i (a_i, -1) = (0, -1) over the active rows, lambda >= 0
    target = np.zeros(m + 1)
    target[-1] = -1.0
    active = systems[best]
    lam = np.linalg.solve(active.T, target)
    duals = np.zeros(len(c))
    duals[combos[best]] = lam
    x = x0 + basis @ z
    return x, min(t_star, float(np.min(margins @ x))), duals[:-1]
