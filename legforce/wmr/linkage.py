"""The stair WMR's points and their derivatives as functions of the six configuration variables.

The configuration is ``q = (x_C, y_C, theta1, theta2, theta3, theta_b)`` (the wheel-3 axle and
the four angles of seed-math 1.2, [m] and [rad]). Every point of the linkage is
``C + sum_k Rot(q_k) v_k`` over the angles ``k`` (seed-math 1.2's position vectors chained from
C), so its Jacobian is ``d/dq_k Rot(q_k) v = Rot(q_k) (-v_y, v_x)``. This is the fast path of the
quasi-static climb (:mod:`legforce.wmr.march`); :func:`legforce.wmr.design.wmr_pose` is the
readable one and the tests check that both agree.
"""

from __future__ import annotations

import numpy as np

from legforce.wmr.design import WmrDesign, WmrPose, wmr_pose

__all__ = ["POINTS", "Linkage"]

#: the points, in the order of :meth:`Linkage.points`; ``R3`` is pin R reached along link 3
POINTS = ("A", "B", "C", "P", "Q", "R", "S", "G", "R3")


class Linkage:
    """Points ``(9, 2)`` and Jacobians ``(9, 2, 6)`` of a design's linkage (see module notes)."""

    def __init__(self, design: WmrDesign) -> None:
        self.design = design
        L, R = design.L, design.R
        q2 = np.array([L[4], L[3] - R])  # Q - C in link 2
        p1 = np.array([L[4] + L[6] - L[11], L[3] + L[5] - R])  # Q - P in link 1
        d = np.array([L[11] - L[6] - L[10], L[9] - L[5]])  # P - S in the body
        g = np.array([L[2] - L[10], L[1] + L[9] - R])  # G - S in the body
        zero = np.zeros(2)
        # vectors per angle (theta1, theta2, theta3, theta_b), chained from C
        chains = {
            "A": (np.array([L[6], L[5]]) - p1, q2, zero, zero),
            "B": (np.array([L[6] - L[12], L[5]]) - p1, q2, zero, zero),
            "C": (zero, zero, zero, zero),
            "P": (-p1, q2, zero, zero),
            "Q": (zero, q2, zero, zero),
            "R": (zero, np.array([L[8], L[7] - R]), zero, zero),
            "S": (-p1, q2, zero, -d),
            "G": (-p1, q2, zero, g - d),
            "R3": (-p1, q2, np.array([0.0, design.link3_length]), -d),
        }
        self._v = np.array([chains[name] for name in POINTS])  # (9, 4, 2)
        self._v_complex = self._v[:, :, 0] + 1j * self._v[:, :, 1]
        self._unit = np.array([1.0, -1j])  # z * (1, -i) has real part (x, y)
        self._jac_template = np.zeros((len(POINTS), 2, 6))
        self._jac_template[:, 0, 0] = self._jac_template[:, 1, 1] = 1.0
        self._last: tuple[bytes, tuple[np.ndarray, np.ndarray]] | None = None

    def points(self, q: np.ndarray) -> np.ndarray:
        """(9, 2) points [m] in the order of :data:`POINTS` (the last ``q``'s are cached; do not
        modify the returned array)."""
        return self._evaluate(q)[0]

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        """(9, 2, 6) ``d point / d q`` (cached like :meth:`points`)."""
        return self._evaluate(q)[1]

    def _evaluate(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The points and their Jacobian at ``q``, from one set of rotated link vectors: a
        point is ``(x_C, y_C) + sum_i Rot(theta_i) v_i``, so its derivative in ``theta_i`` is
        ``Rot(theta_i) v_i`` turned by 90 degrees."""
        key = q.tobytes()
        if self._last is not None and self._last[0] == key:
            return self._last[1]
        # the link vectors as complex numbers x + iy: rotating by theta is * exp(i theta)
        rotated = self._v_complex * np.exp(1j * q[2:])  # (9, 4)
        pts = (rotated.sum(axis=1)[:, None] * self._unit).real + q[:2]  # (9, 2)
        jac = self._jac_template.copy()  # d/d(x_C, y_C): the identity
        jac[:, 0, 2:] = -rotated.imag
        jac[:, 1, 2:] = rotated.real
        self._last = (key, (pts, jac))
        return pts, jac

    def pose(self, q: np.ndarray) -> WmrPose:
        """The readable :class:`~legforce.wmr.design.WmrPose` of ``q``."""
        x_c, y_c, theta1, theta2, theta3, theta_b = (float(v) for v in q)
        return wmr_pose(self.design, theta1, theta2, theta3, theta_b, np.array([x_c, y_c]))
