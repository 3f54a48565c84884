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
tangent (up the face) than it has and slips back. When the full thrust would need the climber to
*brake* (``F < 0``: near the top of a nosing, or with the weight already helping), the seed's
model no longer holds; legforce then lets the climber roll free (``F = 0``) and finds the
fraction ``thrust`` in [-1, 1] of their Coulomb limit at which the other wheels push
(:attr:`ContactForces.thrust`; continuous with the seed's model at ``F = 0``, thrust 1) [I]. With no contact opposing the motion (all on treads) nothing resists the
robot (the seed's "automatically surmountable" states): the frictions are zero and the system is
solved in least squares (one equation, the whole robot's horizontal balance, is then 0 = 0). The
stop of the limited pin P, when engaged, puts an unknown moment ``M`` on link 1 and ``-M`` on the
body; it can only push link 1 back from the limit, ``M <= 0`` (clockwise).

Assembled directly as a dense 12-column system for speed; the tests check it against
:class:`legforce.planar.PlanarSystem` (the general assembler) to 1e-12.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from legforce.wmr.design import WmrDesign

__all__ = ["ContactForces", "climbing_contact", "solve_contact_forces"]

#: a normal with n_x below this opposes the forward motion (a riser or a nosing) [-]
OPPOSING_NORMAL_X = -1e-9
#: row order: link 1, link 2, link 3, body; each Fx, Fy, M
BODIES = ("link1", "link2", "link3", "body")
_WHEEL_BODY = {1: 0, 2: 0, 3: 1}  # wheels 1, 2 on link 1, wheel 3 on link 2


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

    @property
    def overdriven(self) -> bool:
        """The full Coulomb thrust of the rear wheels would over-drive the climb (``thrust < 1``)."""
        return self.climber is not None and self.thrust < 1.0


def climbing_contact(normals: np.ndarray) -> int | None:
    """Index of the contact whose normal opposes forward motion most, ``None`` if none does."""
    if len(normals) == 0:
        return None
    i = int(np.argmin(normals[:, 0]))
    return i if normals[i, 0] < OPPOSING_NORMAL_X else None


def _cross(r: np.ndarray, f: np.ndarray) -> float:
    return float(r[0] * f[1] - r[1] * f[0])


class _Assembly:
    """The equilibrium rows of one contact set in one pose, with the rear wheels' thrust
    scalable: ``matrix(thrust)`` has the non-climbing contacts' columns ``n + thrust mu t``."""

    def __init__(self, design, points, wheels, normals, stop, mu) -> None:
        A, B, C, P, Q, Rp, S, G = points[:8]
        k = len(wheels)
        self.k, self.stop = k, stop
        self.climber = climbing_contact(normals)
        self.rolling = self.climber is None
        columns = 8 + k + (0 if self.rolling else 1) + (1 if stop else 0)
        self.columns = columns
        about = np.array((P, C, S, S))
        base = np.zeros((12, columns))
        thrust = np.zeros((12, columns))
        rhs = np.zeros(12)

        def put(target, body, column, force, at, sign=1.0):
            row = 3 * body
            target[row, column] += sign * force[0]
            target[row + 1, column] += sign * force[1]
            r = at - about[body]
            target[row + 2, column] += sign * (r[0] * force[1] - r[1] * force[0])

        ex, ey = (1.0, 0.0), (0.0, 1.0)
        for column, (point, on, by) in enumerate(((P, 0, 3), (Q, 0, 1), (Rp, 1, 2), (S, 2, 3))):
            for axis, unit in enumerate((ex, ey)):
                put(base, on, 2 * column + axis, unit, point)
                put(base, by, 2 * column + axis, unit, point, -1.0)
        axles = {1: A, 2: B, 3: C}
        self.friction_column = 8 + k
        for j, (wheel, n) in enumerate(zip(wheels, normals, strict=True)):
            body = _WHEEL_BODY[wheel]
            at = axles[wheel] - design.R * n
            t = (n[1], -n[0])
            put(base, body, 8 + j, n, at)
            if self.rolling:
                continue
            if j == self.climber:
                put(base, body, self.friction_column, t, at)
            else:
                put(thrust, body, 8 + j, (mu * t[0], mu * t[1]), at)  # F = thrust mu N along t
        if stop:
            base[2, columns - 1] += 1.0  # M on link 1
            base[11, columns - 1] -= 1.0  # -M on the body
        g = design.g
        for body, mass, at in ((0, design.M_W1, A), (0, design.M_W1, B), (1, design.M_W2, C),
                               (3, design.M_b / 2, G)):
            r = at - about[body]
            row = 3 * body
            rhs[row + 1] += mass * g
            rhs[row + 2] += r[0] * mass * g
        self.base, self.thrust, self.rhs = base, thrust, rhs

    def matrix(self, thrust: float) -> np.ndarray:
        return self.base + thrust * self.thrust

    def solve(self, thrust: float) -> np.ndarray:
        mat = self.matrix(thrust)
        if self.rolling:
            solution, *_ = np.linalg.lstsq(mat, self.rhs, rcond=None)
            if np.linalg.matrix_rank(mat) < self.columns:
                raise np.linalg.LinAlgError("contact set cannot carry the loads (rank deficient)")
            return solution
        return np.linalg.solve(mat, self.rhs)


def _thrust_root(assembly: _Assembly, f_full: float) -> tuple[float, np.ndarray]:
    """The thrust fraction in [-1, 1] at which the climber needs no friction (secant, bracketed);
    ``f_full`` is its friction at the full thrust 1 (< 0: over-driven)."""
    fc = assembly.friction_column
    lo, f_lo = 1.0, f_full
    hi = 0.0
    solution = assembly.solve(hi)
    f_hi = solution[fc]
    if f_hi < 0:  # even without thrust the climber must hold the robot back: brake
        hi = -1.0
        solution = assembly.solve(hi)
        f_hi = solution[fc]
        if f_hi < 0:
            return hi, solution
    for _ in range(60):
        x = hi - f_hi * (hi - lo) / (f_hi - f_lo) if f_hi != f_lo else 0.5 * (lo + hi)
        solution = assembly.solve(x)
        fx = solution[fc]
        if abs(fx) < 1e-11 * (1.0 + abs(f_full)) or abs(hi - lo) < 1e-14:
            return x, solution
        if (fx < 0) == (f_lo < 0):
            lo, f_lo = x, fx
            f_hi *= 0.5  # Illinois
        else:
            hi, f_hi = x, fx
            f_lo *= 0.5
    return x, solution


def solve_contact_forces(
    design: WmrDesign,
    points: np.ndarray,
    wheels: tuple[int, ...],
    normals: np.ndarray,
    stop: bool,
    mu: float,
) -> ContactForces:
    """Equilibrium of the four bodies with contacts ``wheels`` (normals ``(k, 2)``) and the stop.

    ``points`` are the linkage points in the order of :data:`legforce.wmr.linkage.POINTS`.
    Raises ``numpy.linalg.LinAlgError`` when the set cannot carry the loads (singular).
    """
    assembly = _Assembly(design, points, wheels, normals, stop, mu)
    k, climber = assembly.k, assembly.climber
    thrust = 0.0 if assembly.rolling else 1.0
    solution = assembly.solve(thrust)
    if not assembly.rolling and solution[assembly.friction_column] < 0:
        thrust, solution = _thrust_root(assembly, float(solution[assembly.friction_column]))
    residual = float(np.max(np.abs(assembly.matrix(thrust) @ solution - assembly.rhs)))
    normal = solution[8 : 8 + k].copy()
    friction = thrust * mu * normal
    margin = float("nan")
    if not assembly.rolling:
        friction[climber] = solution[assembly.friction_column]
        margin = float(mu * normal[climber] - friction[climber])
    return ContactForces(
        normal_N=normal,
        friction_N=friction,
        climber=climber,
        margin_N=margin,
        stop_moment_Nm=float(solution[-1]) if stop else 0.0,
        pins_N=solution[:8].reshape(4, 2).copy(),
        residual_N=residual,
        thrust=float(thrust),
    )
