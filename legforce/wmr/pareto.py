"""Pareto dominance and simplex weight vectors for the optimiser (objectives maximised)."""

from __future__ import annotations

import itertools
import math

import numpy as np

from legforce.core.errors import InputError

__all__ = ["pareto_mask", "weight_vectors"]


def weight_vectors(n_weights: int, n_objectives: int) -> np.ndarray:
    """Deterministic, spread weight vectors on the unit simplex.

    One weight vector: the centroid. Two objectives: ``(t, 1 - t)`` for ``t`` evenly spaced
    from 1 to 0. More objectives: the corners of the simplex first, in objective order (when
    ``n_weights >= n_objectives``), then the centroid (the balanced max-min direction, which is
    what "every margin positive" needs), then points of the smallest Das-Dennis lattice with
    enough points, each farthest from those already taken (ties: lattice order).

    Returns
    -------
    (n_weights, n_objectives) float
        Non-negative rows summing to 1.
    """
    if n_weights < 1 or n_objectives < 1:
        raise InputError(
            f"need n_weights >= 1 and n_objectives >= 1, got {n_weights}, {n_objectives}"
        )
    m = n_objectives
    if m == 1:
        return np.ones((n_weights, 1))
    if n_weights == 1:
        return np.full((1, m), 1.0 / m)
    if m == 2:
        t = np.linspace(1.0, 0.0, n_weights)
        return np.column_stack([t, 1.0 - t])
    H = 1
    while math.comb(H + m - 1, m - 1) < n_weights:
        H += 1
    lattice = np.array(
        [c for c in itertools.product(range(H + 1), repeat=m) if sum(c) == H], dtype=float
    )
    lattice /= H
    corners = sorted(np.flatnonzero(lattice.max(axis=1) == 1.0), key=lambda i: lattice[i].argmax())
    chosen = [int(i) for i in corners][: min(m, n_weights)]
    distance = np.full(len(lattice), np.inf)
    for i in chosen:
        distance = np.minimum(distance, np.linalg.norm(lattice - lattice[i], axis=1))
    if len(chosen) < n_weights:  # the centroid next: the balanced direction
        centroid = np.full(m, 1.0 / m)
        lattice = np.vstack([lattice, centroid])
        chosen.append(len(lattice) - 1)
        distance = np.min([np.linalg.norm(lattice - lattice[i], axis=1) for i in chosen], axis=0)
    while len(chosen) < n_weights:
        i = int(np.argmax(distance))
        chosen.append(i)
        distance = np.minimum(distance, np.linalg.norm(lattice - lattice[i], axis=1))
    return lattice[chosen]


def pareto_mask(objectives: np.ndarray) -> np.ndarray:
    """Non-dominated rows of ``objectives`` under maximisation.

    Row ``a`` dominates row ``b`` when ``a >= b`` everywhere and ``a > b`` somewhere; equal rows
    do not dominate each other (both are kept).

    Parameters
    ----------
    objectives
        ``(n, m)`` float, finite.

    Returns
    -------
    (n,) bool
    """
    F = np.asarray(objectives, dtype=float)
    keep = np.ones(len(F), dtype=bool)
    for i in range(len(F)):
        if not keep[i]:
            continue
        dominated_by_row_i = np.all(F[i] >= F, axis=1) & np.any(F[i] > F, axis=1)
        keep &= ~dominated_by_row_i
    return keep
