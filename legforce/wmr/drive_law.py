"""The friction law of wheels driven at one speed: each wheel's Coulomb friction opposes its own
slip, and one wheel rolls [I] (legforce's; the law MuJoCo's velocity-driven wheels follow).

Every wheel of seed 000's robot is turned by its own speed-controlled motor, all at one speed
relative to their links (and so are ``legforce wmr simulate``'s velocity actuators). Along the
quasi-static motion ``dq/du`` of a contact set (one degree of freedom) the rim of wheel ``j``
must turn at ``b_j du/dt`` relative to its link to roll without slipping,

    ``b_j = t_j . dA_j/du + R dtheta_link(j)/du``

(:func:`rim_speeds`: ``A_j`` the axle, ``t_j = (n_y, -n_x)`` the face's tangent, ``theta_link``
the absolute angle of the wheel's link: link 1 for wheels 1 and 2, link 2 for wheel 3). With the
common drive turning every rim at ``d``, wheel ``j`` slips at ``(b_j - d) du/dt``: a wheel with
``b_j < d`` is outrun by its drive and pushes (``F_j = +mu N_j`` along ``t_j``), one with
``b_j > d`` is dragged and brakes (``F_j = -mu N_j``). The drive speed settles where one wheel,
the *roller* ``r``, rolls (``d = b_r``) with its friction from equilibrium inside its cone,
``|F_r| <= mu N_r`` (:func:`solve_drive_forces`). With the climbing contact rolling and the
fastest (the largest ``b``), every other wheel pushes: the seed's law (eqs. 14, 22, 24). When
the roller's friction reaches a limit it slides, and the roll passes to the wheel next to it in
``b`` (:func:`next_rollers`: up if it spins, ``F_r = +mu N_r``, the drive then outrunning it,
``d > b_r``; down if it is dragged, ``d < b_r``); when no
wheel can roll the robot stalls. A wheel whose ``b_j`` crosses ``b_r`` reverses its friction:
the forces jump there (Coulomb friction); the march locates the crossing (a ``reversal``).
Where every wheel moves with the roller (a pure translation, as at the end of a nosing arc)
the roll is shared and the law does not fix the frictions; the march passes such a point at
once (a handover follows).
"""

from __future__ import annotations

import numpy as np

from legforce.wmr.contact_statics import ContactForces, _Assembly, solve_linear
from legforce.wmr.design import WmrDesign

__all__ = ["next_rollers", "rim_speeds", "slip_signs", "solve_drive_forces"]

_AXLE_ROW = {1: 0, 2: 1, 3: 2}  # rows of A, B, C in the linkage points
_LINK_ANGLE = {1: 2, 2: 2, 3: 3}  # the wheel's link's angle in q: theta1, theta1, theta2


def rim_speeds(
    design: WmrDesign,
    jacobian: np.ndarray,
    wheels: tuple[int, ...],
    normals: np.ndarray,
    tangent: np.ndarray,
) -> np.ndarray:
    """``b_j`` (module notes) of each contact along the motion ``tangent`` (``dq/du``), from the
    linkage Jacobian ``(9, 2, 6)``."""
    out = np.empty(len(wheels))
    for j, (wheel, n) in enumerate(zip(wheels, normals, strict=True)):
        along = np.array([n[1], -n[0]]) @ jacobian[_AXLE_ROW[wheel]] @ tangent
        out[j] = along + design.R * tangent[_LINK_ANGLE[wheel]]
    return out


def slip_signs(speeds: np.ndarray, roller: int) -> np.ndarray:
    """``-sign(b_j - b_r)``: +1 for a wheel its drive outruns (it pushes), -1 for one the motion
    drags (it brakes), 0 for the roller."""
    signs = np.where(speeds <= speeds[roller], 1.0, -1.0)
    signs[roller] = 0.0
    return signs


def solve_drive_forces(
    design: WmrDesign,
    points: np.ndarray,
    wheels: tuple[int, ...],
    normals: np.ndarray,
    stop: bool,
    mu: float,
    signs: np.ndarray,
    roller: int,
    speeds: np.ndarray | None = None,
) -> ContactForces:
    """Equilibrium with contact ``roller`` rolling (its friction unknown) and every other one
    at ``F_j = signs[j] mu N_j`` (:func:`slip_signs`; ``speeds``, the ``b_j``, are kept in the
    result for the march's events).

    ``climber`` of the result is the roller and ``margin_N`` its distance from sliding,
    ``mu N_r - |F_r|`` [N] (negative: this wheel cannot roll here). Raises
    ``numpy.linalg.LinAlgError`` when singular.
    """
    assembly = _Assembly(design, points, wheels, normals, stop, mu, free=roller)
    signs = np.array(signs, dtype=float)
    signs[roller] = 0.0
    matrix = assembly.signed_matrix(signs)
    solution = solve_linear(matrix, assembly.rhs)
    friction = signs * mu * solution[8 : 8 + assembly.k]
    friction[roller] = solution[assembly.friction_column]
    margin = float(mu * solution[8 + roller] - abs(friction[roller]))
    return assembly.result(matrix, solution, friction, margin, law="drive", speeds=speeds)


def next_rollers(speeds: np.ndarray, roller: int | None, friction_sign: float) -> list[int]:
    """The contacts to try as the roller, in order: without a ``roller``, from the fastest
    (largest ``b``) down; after ``roller`` slid with its friction at ``friction_sign mu N``,
    the wheels above it in ``b`` from the nearest (it spins, ``+1``: the drive outruns it, so
    the new roller's ``b`` is the larger) or below it (dragged, ``-1``: the drive lags it),
    then the rest. Either way the wheel that slid keeps its friction's sign with the new
    roller (``slip_signs``): the direction is the one consistent with its slip (the two
    were swapped before issue 26: the slid wheel's friction then reversed at once)."""
    order = [int(j) for j in np.argsort(-speeds, kind="stable")]
    if roller is None:
        return order
    b = speeds[roller]
    below = [j for j in order if j != roller and speeds[j] <= b]
    above = [j for j in reversed(order) if j != roller and speeds[j] > b]
    first = above if friction_sign > 0 else below
    return first + [j for j in order if j not in first and j != roller]
