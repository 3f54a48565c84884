"""Small-vector helpers for hot loops (numpy's general routines cost microseconds a call)."""

from __future__ import annotations

import numpy as np

__all__ = ["angle_deg", "cross3", "skew"]


def cross3(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross product of two (3,) vectors, or of component-major arrays (3, ...) element by
    element (``np.cross`` is ~10x slower on single vectors)."""
    return np.array(
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    )


#: ``skew(v).ravel() == v @ _SKEW``: the cross-product matrices of many vectors in one product
_SKEW = np.zeros((3, 9))
for _i, _j, _k in ((0, 1, 2), (1, 2, 0), (2, 0, 1)):
    # (v x b)_i = v_j b_k - v_k b_j
    _SKEW[_j, 3 * _i + _k], _SKEW[_k, 3 * _i + _j] = 1.0, -1.0


def skew(v: np.ndarray) -> np.ndarray:
    """(..., 3, 3) cross-product matrices: ``skew(a) @ b == a x b`` (one matrix product for
    any number of vectors)."""
    v = np.asarray(v, dtype=float)
    return (v @ _SKEW).reshape(*v.shape[:-1], 3, 3)


def angle_deg(a: np.ndarray, b: np.ndarray) -> float:
    """The angle between unit vectors ``a`` and ``b`` [deg] (a contact normal's tilt from the
    vertical: ``angle_deg(normal, up)``)."""
    return float(np.degrees(np.arccos(np.clip(float(np.dot(a, b)), -1.0, 1.0))))
