"""Denavit-Hartenberg matrices (seed 001, seed-math 2.2) and rigid-placement helpers."""

from __future__ import annotations

import numpy as np

__all__ = ["UICKER_Q", "dh_matrix", "pose_matrix", "rpy_matrix"]

#: Uicker's derivative operator of a revolute DH matrix: dA/dtheta = Q A (seed-math 2.2).
UICKER_Q = np.array(
    [[0.0, -1.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0]]
)


def dh_matrix(theta: float, d: float, a: float, alpha: float) -> np.ndarray:
    """(4, 4) standard DH matrix ``A = Rz(theta) Tz(d) Tx(a) Rx(alpha)``.

    Parameters
    ----------
    theta, alpha
        Joint angle and link twist [rad].
    d, a
        Link offset and link length [m].
    """
    ct, st, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
    return np.array(
        [
            [ct, -st * ca, st * sa, a * ct],
            [st, ct * ca, -ct * sa, a * st],
            [0.0, sa, ca, d],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def rpy_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """(3, 3) rotation ``Rz(yaw) Ry(pitch) Rx(roll)`` (URDF's fixed-axis convention) [rad]."""
    cr, sr, cp, sp, cy, sy = (
        np.cos(roll),
        np.sin(roll),
        np.cos(pitch),
        np.sin(pitch),
        np.cos(yaw),
        np.sin(yaw),
    )
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def pose_matrix(xyz: np.ndarray | tuple[float, ...], rpy_rad: tuple[float, ...]) -> np.ndarray:
    """(4, 4) homogeneous matrix of a translation ``xyz`` [m] and roll-pitch-yaw [rad]."""
    out = np.eye(4)
    out[:3, :3] = rpy_matrix(*rpy_rad)
    out[:3, 3] = xyz
    return out
