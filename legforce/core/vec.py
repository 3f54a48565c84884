"""Small-vector helpers for hot loops (numpy's general routines cost microseconds a call)."""

from __future__ import annotations

import numpy as np

__all__ = ["cross3"]


def cross3(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross product of two (3,) vectors, or of component-major arrays (3, ...) element by
    element (``np.cross`` is ~10x slower on single vectors)."""
    return np.array(
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    )
