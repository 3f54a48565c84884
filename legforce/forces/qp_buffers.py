"""Preallocated constraint buffers of the friction-cone QP: the per-stance hot path.

The QP variables are the contact-frame components ``x_i = (T1, T2, N)_i / W`` of the foot forces
(``f_i = W R_i x_i``), so every row but the six equilibrium rows, the friction slopes and the
torque rows is the same for every stance. A :class:`Workspace` holds, for one problem size and
one thread, the constraint array with those constant rows written once, and views into it
through which a stance is written with a handful of numpy calls:

* the equilibrium rows: the lever arms ``r_i = p_i - c`` (one subtraction), the stacked
  (6, 3) blocks ``[I; skew(r_i)]`` (one product with a constant map: every entry is a single
  signed term, so exact) and the blocks ``[R_i; skew(r_i) R_i]`` (one stacked matrix product,
  written straight into the constraint array through a strided view). The moment rows are
  the same ``skew(r) @ R`` products as in the straightforward construction, to the bit;
* the right-hand sides ``-w / W`` of the equalities: one division, into the lower and the
  upper bounds at once (two rows of one buffer);
* the slopes ``mu' N`` of the friction rows: one multiplication and one broadcast copy into a
  strided view of the constraint array;
* the normal-force bounds: rewritten only when they change.

Nothing is cached between stances: every stance-dependent entry is rewritten on every call.
"""

from __future__ import annotations

import threading

import numpy as np
from numpy.lib.stride_tricks import as_strided

__all__ = ["ARM_MAP", "Workspace", "workspace"]

#: (row, column, lever component, sign) of the nonzero entries of ``skew(r)``
_SKEW_ENTRIES = (
    (0, 1, 2, -1.0),
    (0, 2, 1, 1.0),
    (1, 0, 2, 1.0),
    (1, 2, 0, -1.0),
    (2, 0, 1, -1.0),
    (2, 1, 0, 1.0),
)


def _arm_map() -> np.ndarray:
    """(4, 18) ``K`` with ``([1, r] @ K).reshape(6, 3) == [I; skew(r)]``.

    ``skew(r) @ v == r x v``. Every entry of the product is one signed term (``1`` or ``+-r_j``)
    plus exact zeros, so it equals the directly assembled matrix to the bit.
    """
    K = np.zeros((4, 6, 3))
    K[0, :3, :] = np.eye(3)
    for row, col, component, sign in _SKEW_ENTRIES:
        K[1 + component, 3 + row, col] = sign
    return K.reshape(4, 18)


#: the constant map from ``[1, r]`` to the (6, 3) block ``[I; skew(r)]``
ARM_MAP = _arm_map()


def _template(n: int, k: int, n_max: int, m_t: int) -> np.ndarray:
    """(m, 3n) constant part of the constraint array (friction directions, normal bounds)."""
    m = 6 + n * k + n + n_max + m_t
    template = np.zeros((m, n, 3))
    feet = np.arange(n)
    if k:
        angles = 2 * np.pi * np.arange(k) / k
        rows = 6 + np.arange(n * k)
        cone_feet = np.repeat(feet, k)
        template[rows, cone_feet, 0] = -np.tile(np.cos(angles), n)
        template[rows, cone_feet, 1] = -np.tile(np.sin(angles), n)
    first = 6 + n * k
    template[first + feet, feet, 2] = 1.0
    if n_max:
        template[first + n + feet, feet, 2] = -1.0
    return template.reshape(m, 3 * n)


def _slope_view(M: np.ndarray, n: int, k: int) -> np.ndarray:
    """(n, k) writeable view of the ``N`` coefficients of the friction rows of ``M``.

    Friction row ``6 + i k + j`` (foot i, facet j) has its ``N`` coefficient in column ``3 i + 2``.
    """
    size, item = M.shape[1], M.itemsize
    return as_strided(
        M.reshape(-1)[6 * size + 2 :],
        shape=(n, k),
        strides=((k * size + 3) * item, size * item),
        writeable=True,
    )


class Workspace:
    """Constraint buffers of one problem size ``(n, k, n_max, m_t)``, reused from stance to stance.

    Attributes
    ----------
    n, k, n_max, m_t
        Feet, pyramid facets (0: no friction rows), upper normal bounds (0 or n), torque rows.
    M, rhs
        (m, 3n) constraints and (m,) right-hand sides: rows 0-5 ``M x = rhs``, the others
        ``M x >= rhs``.
    upper
        (m,) upper bounds for two-sided backends: ``rhs`` on the equalities, 1e30 elsewhere.
    sense
        (m,) daqp constraint kinds (5: equality, 0: inequality).
    hessian
        (3n, 3n) identity, the Hessian of every objective (not to be modified by backends).
    zeros
        (3n,) zeros, the linear cost term of min-force (not to be modified).
    inner_shrink
        ``cos(pi / k)``, the slope factor of the inscribed pyramid.
    bounds_key
        The ``(weight, N_min, N_max)`` the normal-bound right-hand sides hold.

    Callers must not keep the arrays across calls: the next stance overwrites them.
    """

    def __init__(self, n: int, k: int, n_max: int, m_t: int) -> None:
        self.n, self.k, self.n_max, self.m_t = n, k, n_max, m_t
        self.M = _template(n, k, n_max, m_t)
        m, size = self.M.shape
        self._bounds = np.zeros((2, m))  # rows: lower (rhs), upper
        self._bounds[1, 6:] = 1e30
        self.rhs, self.upper = self._bounds
        self._equality_bounds = self._bounds[:, :6]
        self.sense = np.zeros(m, dtype=np.intc)
        self.sense[:6] = 5
        self.hessian = np.eye(size)
        self.zeros = np.zeros(size)
        self.inner_shrink = float(np.cos(np.pi / k)) if k else 1.0
        self._slopes = _slope_view(self.M, n, k)
        self._slope_column = np.empty((n, 1))
        self._slope_values = self._slope_column[:, 0]
        self._slope_broadcast = np.broadcast_to(self._slope_column, (n, k))
        self._arms = np.ones((n, 4))  # [1, r_x, r_y, r_z]
        self._lever = self._arms[:, 1:]
        self._blocks = np.empty((n, 6, 3))  # [I; skew(r_i)]
        self._blocks_flat = self._blocks.reshape(n, 18)
        self._equilibrium = self.M[:6].reshape(6, n, 3).transpose(1, 0, 2)  # (n, 6, 3) view
        self.bounds_key: tuple[float, float, float | None] | None = None

    def write_stance(
        self,
        points: np.ndarray,
        rotations: np.ndarray,
        reference: np.ndarray,
        wrench: np.ndarray,
        weight: float,
        mu: np.ndarray,
        slope_factor: float,
    ) -> None:
        """Every stance-dependent entry but the torque rows, in six numpy calls.

        Rows 0-5 ``sum R_i x_i = -F / W``, ``sum (p_i - c) x R_i x_i = -M / W``: lever arms,
        ``[I; skew(r_i)]``, their products with the frames (into ``M``), the right-hand sides
        (into the lower and upper bounds at once). Friction rows: ``N`` coefficient
        ``mu_i * slope_factor`` for every facet of foot i.
        """
        np.subtract(points, reference, out=self._lever)
        np.dot(self._arms, ARM_MAP, out=self._blocks_flat)
        np.matmul(self._blocks, rotations, out=self._equilibrium)
        np.divide(wrench, -weight, out=self._equality_bounds)
        if self.k:
            np.multiply(mu, slope_factor, out=self._slope_values)
            np.copyto(self._slopes, self._slope_broadcast)

    def write_normal_bounds(
        self, weight: float, normal_min: float, normal_max: float | None
    ) -> None:
        """Right-hand sides ``N_min / W`` (and ``-N_max / W``), rewritten only when they change."""
        key = (weight, normal_min, normal_max)
        if key == self.bounds_key:
            return
        n, first = self.n, 6 + self.n * self.k
        self.rhs[first : first + n] = normal_min / weight
        if self.n_max:
            assert normal_max is not None
            self.rhs[first + n : first + 2 * n] = -normal_max / weight
        self.bounds_key = key


class _PerThread(threading.local):
    """Each thread's workspaces, by problem size."""

    def __init__(self) -> None:
        self.cache: dict[tuple[int, int, int, int], Workspace] = {}


_LOCAL = _PerThread()


def workspace(n: int, k: int, n_max: int, m_t: int) -> Workspace:
    """This thread's :class:`Workspace` for the problem size (created on first use)."""
    cache = _LOCAL.cache
    key = (n, k, n_max, m_t)
    found = cache.get(key)
    if found is None:
        found = cache[key] = Workspace(n, k, n_max, m_t)
    return found
