"""Vectorised flexibility method over many stances (seed 001, eq. 9), as numpy arrays.

The Mohr integrals of two load cases on a leg are a bilinear form of their foot forces,
``delta_ab = f_a^T C f_b``, with the leg's foot compliance ``C`` in closed form
(:func:`~legforce.beams.structure.foot_compliance`). So ``delta = B^T C B`` with ``B`` the
basic-system reactions of the unit load cases: the flexibility method's kernel
(:func:`~legforce.forces.flexibility.load_cases`, ``mohr_of_cases``, ``canonical_solve``) runs
over the stacked stances (:mod:`legforce.beams.stacked`) in chunks, with a handful of einsums and
batched LAPACK calls and no Python loop over stances, legs or segments.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from legforce.beams.stacked import StanceArrays, stack_stances
from legforce.beams.structure import foot_compliance, skew, springs_world
from legforce.forces.flexibility import canonical_solve, load_cases, mohr_of_cases

__all__ = [
    "FlexibilityBatch",
    "compliance_world",
    "equilibrium_batch",
    "flexibility_batch",
    "flexibility_many",
    "flexibility_solve",
]


def _soa(vectors: np.ndarray) -> np.ndarray:
    """(N, n, s, 3) -> (3, s, N, n) contiguous: long inner loops for the elementwise kernels."""
    return np.ascontiguousarray(np.transpose(vectors, (3, 2, 0, 1)))


def compliance_world(arrays: StanceArrays) -> np.ndarray:
    """(N, n, 3, 3) foot compliances in world axes [m/N]: the Mohr integrals in closed form
    (:func:`~legforce.beams.structure.foot_compliance`, on component-major arrays
    (3, segments, N, n) so that every operation is one long elementwise loop)."""
    flexibility = np.transpose(arrays.flexibility, (1, 0, 2))[:, None]  # (s, 1, n, 3)
    axial = np.transpose(arrays.axial)[:, None]  # (s, 1, n)
    foot = np.transpose(arrays.foot_points, (2, 0, 1))[:, None]  # (3, 1, N, n)
    return foot_compliance(
        _soa(arrays.starts), _soa(arrays.ends), _soa(arrays.y_axes), foot, flexibility, axial
    )


def _terrain_world(arrays: StanceArrays) -> np.ndarray:
    """(N, n, 3, 3) terrain-spring compliances in world axes."""
    return springs_world(arrays.rotations, arrays.terrain)


def equilibrium_batch(arrays: StanceArrays) -> np.ndarray:
    """(N, 6, 3n) equilibrium matrices ``A f + w = 0`` on world force components."""
    N, n = arrays.foot_points.shape[:2]
    arms = arrays.foot_points - arrays.reference[:, None, :]
    A = np.zeros((N, 6, n, 3))
    A[:, 0, :, 0] = A[:, 1, :, 1] = A[:, 2, :, 2] = 1.0
    A[:, 3:] = np.moveaxis(skew(arms), 1, 2)  # (N, 3, n, 3)
    return A.reshape(N, 6, 3 * n)


#: stances per chunk: small enough for the temporaries to stay in cache (bench/bench_forces.py)
CHUNK = 512


def _chunk(arrays: StanceArrays, start: int, stop: int) -> StanceArrays:
    fields = {}
    for name in StanceArrays.__dataclass_fields__:
        value = getattr(arrays, name)
        per_stance = name not in ("flexibility", "axial", "terrain")
        fields[name] = value[start:stop] if per_stance else value
    return StanceArrays(**fields)


@dataclass(frozen=True)
class FlexibilityBatch:
    """Flexibility-method results of a batch of N stances with n feet.

    Attributes
    ----------
    forces
        (N, n, 3) forces of the terrain on the feet, world [N].
    redundant_values
        (N, 3n - 6) the redundants ``X``.
    basic
        (6,) basic-system reaction components (world ``x, y, z`` per foot).
    equilibrium_rcond
        (N,) smallest over largest singular value of the equilibrium matrix ``A`` (near 0: the
        feet are a mechanism).
    basic_condition
        (N,) condition number of the basic-system matrix ``A[:, basic]``.
    delta_condition
        (N,) condition number of the flexibility matrix ``delta_ij``.
    """

    forces: np.ndarray
    redundant_values: np.ndarray
    basic: np.ndarray
    equilibrium_rcond: np.ndarray
    basic_condition: np.ndarray
    delta_condition: np.ndarray


def flexibility_solve(
    arrays: StanceArrays,
    basic: np.ndarray | None = None,
    chunk: int = CHUNK,
    conditioning: bool = True,
) -> FlexibilityBatch:
    """Foot forces of every stance by the flexibility method, with the conditioning of each.

    Parameters
    ----------
    arrays
        The batch.
    basic
        (6,) indices of the basic-system reaction components (world ``x, y, z`` per foot);
        default: chosen by column-pivoted QR on the first stance.
    chunk
        Stances per chunk of the computation.
    conditioning
        Compute the three condition measures (three small SVDs per stance, about 3/4 of the
        time); without it they are NaN.
    """
    if basic is None:
        import scipy.linalg

        first = equilibrium_batch(_chunk(arrays, 0, 1))[0]
        basic = np.sort(scipy.linalg.qr(first, pivoting=True, mode="r")[1][:6])
    parts = [
        _flexibility_chunk(_chunk(arrays, k, k + chunk), basic, conditioning)
        for k in range(0, len(arrays), chunk)
    ]
    forces, x, rcond, basic_condition, delta_condition = (
        np.concatenate([p[i] for p in parts]) for i in range(5)
    )
    return FlexibilityBatch(forces, x, basic, rcond, basic_condition, delta_condition)


def flexibility_batch(
    arrays: StanceArrays, basic: np.ndarray | None = None, chunk: int = CHUNK
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Foot forces of every stance by the flexibility method (:func:`flexibility_solve`).

    Returns
    -------
    forces
        (N, n, 3) forces of the terrain on the feet, world [N].
    redundant_values
        (N, 3n - 6) the redundants ``X``.
    basic
        (6,) the basic components used.
    """
    result = flexibility_solve(arrays, basic, chunk, conditioning=False)
    return result.forces, result.redundant_values, result.basic


def _flexibility_chunk(
    arrays: StanceArrays, basic: np.ndarray, conditioning: bool
) -> tuple[np.ndarray, ...]:
    A = equilibrium_batch(arrays)
    N = A.shape[0]
    r = A.shape[2] - 6
    cases = load_cases(A, arrays.wrench, basic)  # the one-stance method's kernel, world components
    compliance = compliance_world(arrays)
    if np.any(arrays.terrain):
        compliance = compliance + _terrain_world(arrays)
    mohr = mohr_of_cases(cases, compliance)  # delta_ij (and delta_i0 in column 0) = B^T C B
    x, reactions = canonical_solve(cases, mohr)  # the canonical equations (9)
    A_basic = A[:, :, basic]
    if not conditioning:
        nan = np.full(N, np.nan)
        return reactions.reshape(N, -1, 3), x, nan, nan, nan
    singular = np.linalg.svd(A, compute_uv=False)
    delta_condition = np.linalg.cond(mohr[:, 1:, 1:]) if r else np.ones(N)
    return (
        reactions.reshape(N, -1, 3),
        x,
        singular[:, -1] / singular[:, 0],
        np.linalg.cond(A_basic),
        delta_condition,
    )


def flexibility_many(placements: list, load: object | None = None) -> np.ndarray:
    """(N, n, 3) flexibility forces of many stances of one robot with the same support feet.

    A convenience over :func:`stack_stances` and :func:`flexibility_batch` for a gait or a
    parameter sweep; ``load`` is an optional :class:`~legforce.stance.load.ExternalLoad` applied
    to every stance. Robots with compliant inter-module joints fall back to one
    :func:`~legforce.forces.flexibility.solve_flexibility` per stance (the batch assumes a rigid
    platform).
    """
    from legforce.beams.structure import build_structure
    from legforce.stance.contacts import contact_set
    from legforce.stance.load import stance_load

    items = [(contact_set(p), stance_load(p, load), build_structure(p)) for p in placements]
    if any(structure.joints for _, _, structure in items):  # compliant joints: not batched
        from legforce.forces.flexibility import solve_flexibility

        return np.array([solve_flexibility(*item)[0] for item in items])
    return flexibility_batch(stack_stances(items))[0]
