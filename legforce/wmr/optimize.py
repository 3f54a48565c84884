"""Multi-objective optimisation of a design vector, generic over the evaluator (seed 000, 1.8).

The stair WMR's passive linkage is optimised for the friction margins OF1 .. OF4 (``mu N - F``
[N], to be **maximised**) under geometric constraints (assembly feasible, no sticking, pin
limit) and bounds. This module knows nothing about the physics: it takes any picklable
``evaluate(x: dict[str, float]) -> Evaluation`` and the bounds of ``x``.

Method
------
1. A seeded Latin-hypercube sample of the box is evaluated; its feasible points (all points if
   none is feasible) estimate the ideal ``z_max`` and nadir ``z_min`` of each objective.
2. For each of ``n_weights`` weight vectors ``w`` on the unit simplex (the corners first, then
   spread by farthest-point selection on a simplex lattice), SciPy's
   :func:`scipy.optimize.differential_evolution` minimises the augmented Tchebycheff
   scalarisation of the normalised objectives (maximisation form)

   ``g(x) = max_i w_i d_i(x) + rho sum_i d_i(x)``,
   ``d_i = (z*_i - f_i(x)) / (z_max_i - z_min_i)``, ``z* = z_max + margin (z_max - z_min)``,

   with ``rho =`` :data:`AUGMENTATION_RHO` and ``margin =`` :data:`UTOPIA_MARGIN`. Constraints
   enter by a penalty that ranks every feasible point above every infeasible one: the energy
   is ``g / (1 + |g|)`` (in ``(-1, 1)``, same order as ``g``) when feasible and
   ``1 + violation`` otherwise.
3. Every evaluated point is archived; the Pareto front is the non-dominated feasible subset of
   the whole archive, not only the end points of the DE runs.

Populations are evaluated through a :class:`concurrent.futures.Executor` (DE's ``workers=``
receives a map-like callable built on ``executor.map``), so a process pool, or a Dask or Ray
executor, spreads the evaluations (:func:`legforce.wmr.executors.make_executor` makes a process
pool or a dask.distributed one). The workers return whole :class:`Evaluation` objects; the
map-like callable archives them and hands DE the energies, so DE runs with
``updating="deferred"`` and ``polish=False`` (the only paths on which SciPy calls the objective
through ``workers``; a gradient polish of a penalised max-function would not help anyway).

The same seed gives the same front on any executor, since
``map`` keeps the order and all randomness comes from one :class:`numpy.random.SeedSequence`.
"""

from __future__ import annotations

import logging
import math
import os
import pickle
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from concurrent.futures import Executor, ProcessPoolExecutor
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
from scipy.optimize import differential_evolution
from scipy.stats import qmc

from legforce.core.constants import DE_MIN_POPULATION
from legforce.core.errors import InputError
from legforce.core.progress import Progress, no_progress
from legforce.wmr.pareto import pareto_mask, weight_vectors

__all__ = [
    "ArchivePoint",
    "Evaluation",
    "OptimizationResult",
    "ParetoPoint",
    "initial_sample_size",
    "optimize",
    "planned_evaluations",
]

logger = logging.getLogger(__name__)

#: Weight of the sum term of the augmented Tchebycheff scalarisation [-]: it makes every
#: minimiser properly Pareto optimal (not only weakly).
AUGMENTATION_RHO = 0.01
#: The utopia point lies this fraction of each objective's estimated range beyond its ideal [-].
UTOPIA_MARGIN = 0.1
#: Fewest individuals of a DE population (SciPy's bound for an initial population array).
MIN_POPULATION = DE_MIN_POPULATION


@dataclass(frozen=True)
class Evaluation:
    """What the evaluator says about one design ``x``.

    Parameters
    ----------
    objectives
        Objective values, all to be **maximised** (e.g. OF1 .. OF4, friction margins [N]).
        Must be finite when the point is feasible; may be ``nan`` when it is not (e.g. the
        linkage does not assemble).
    violation
        Total constraint violation, ``>= 0``; ``0`` means feasible. ``inf`` is allowed.
    info
        Anything the evaluator wants to report (forces, configuration, ...); must be picklable.
    """

    objectives: tuple[float, ...]
    violation: float = 0.0
    info: dict[str, object] = field(default_factory=dict)

    def __post_init__(self) -> None:
        objectives = tuple(float(v) for v in self.objectives)
        violation = float(self.violation)
        if not objectives:
            raise InputError("Evaluation.objectives is empty: give at least one objective")
        if math.isnan(violation) or violation < 0.0:
            raise InputError(f"Evaluation.violation must be >= 0 (0 = feasible), got {violation}")
        if violation == 0.0 and not all(math.isfinite(v) for v in objectives):
            raise InputError(
                f"a feasible Evaluation (violation 0) needs finite objectives, got {objectives}; "
                "report a positive violation for points that cannot be evaluated"
            )
        object.__setattr__(self, "objectives", objectives)
        object.__setattr__(self, "violation", violation)

    @property
    def feasible(self) -> bool:
        """``True`` when ``violation == 0``."""
        return self.violation == 0.0


class ArchivePoint(NamedTuple):
    """One evaluated design: ``x`` by name, its objectives and its constraint violation."""

    x: dict[str, float]
    objectives: tuple[float, ...]
    violation: float


class ParetoPoint(NamedTuple):
    """One non-dominated feasible design: ``x`` by name, its objectives and the evaluator's info."""

    x: dict[str, float]
    objectives: tuple[float, ...]
    info: dict[str, object]


@dataclass(frozen=True)
class OptimizationResult:
    """Outcome of :func:`optimize`.

    Attributes
    ----------
    pareto
        Non-dominated feasible points of the archive, sorted by objectives (ascending).
    compromise
        The Pareto point nearest (Euclidean) to the front's ideal point after each objective is
        scaled to ``[0, 1]`` over the front (0 = the front's worst, 1 = its best), sought among
        the points that reach every aspiration level when any does; ``None`` when no feasible
        point was found.
    evaluations
        Number of calls of ``evaluate``.
    archive
        Every distinct evaluated point (duplicates of ``x`` are kept once), in evaluation order.
    seed
        The seed of the run.
    wall_time_s
        Wall-clock time of :func:`optimize` [s].
    weights
        ``(n_weights, n_objectives)`` weight vectors, one DE run each.
    ideal_estimate, nadir_estimate
        Best and worst objective values of the initial sample used for the normalisation.
    """

    pareto: list[ParetoPoint]
    compromise: ParetoPoint | None
    evaluations: int
    archive: tuple[ArchivePoint, ...]
    seed: int
    wall_time_s: float
    weights: np.ndarray
    ideal_estimate: tuple[float, ...]
    nadir_estimate: tuple[float, ...]

    @property
    def archive_size(self) -> int:
        """Number of distinct archived points."""
        return len(self.archive)

    @property
    def feasible_count(self) -> int:
        """Number of feasible archived points."""
        return sum(1 for p in self.archive if p.violation == 0.0)


class _PointEvaluator:
    """Picklable worker-side call: vector -> ``evaluate(dict)`` -> checked :class:`Evaluation`."""

    def __init__(self, evaluate: Callable[[dict[str, float]], Evaluation], names: tuple[str, ...]):
        self.evaluate = evaluate
        self.names = names

    def __call__(self, vector: np.ndarray) -> Evaluation:
        x = {name: float(v) for name, v in zip(self.names, vector, strict=True)}
        result = self.evaluate(x)
        if not isinstance(result, Evaluation):
            raise InputError(
                f"evaluate must return legforce.wmr.optimize.Evaluation, got "
                f"{type(result).__name__} for x = {x}"
            )
        return result


class _EvaluationFailedError(Exception):
    """Carries an evaluator exception through SciPy, which rewraps TypeError and ValueError."""


@dataclass
class _Scalariser:
    """Energy of an evaluation for DE: augmented Tchebycheff with the feasibility penalty."""

    weights: np.ndarray
    utopia: np.ndarray
    scale: np.ndarray

    def __call__(self, ev: Evaluation) -> float:
        if not ev.feasible:
            return 1.0 + min(ev.violation, np.finfo(float).max / 2)
        d = (self.utopia - np.asarray(ev.objectives)) / self.scale
        g = float(np.max(self.weights * d) + AUGMENTATION_RHO * np.sum(d))
        return g / (1.0 + abs(g))


class _Archive:
    """Map-like callable for DE's ``workers=``: evaluates through the executor, archives every
    point, reports progress and returns the energies of the current scalarisation."""

    def __init__(self, executor: Executor, progress: Progress, total: int) -> None:
        self.executor = executor
        self.progress = progress
        self.total = total
        self.evaluations = 0
        self.points: dict[bytes, tuple[np.ndarray, Evaluation]] = {}
        self.n_objectives: int | None = None
        self.scalariser: _Scalariser | None = None
        self.failure: BaseException | None = None

    def evaluate(self, func: Callable[[np.ndarray], Evaluation], vectors: Iterable) -> list:
        xs = [np.array(v, dtype=float) for v in vectors]
        kwargs = {}
        if isinstance(self.executor, ProcessPoolExecutor):
            kwargs["chunksize"] = max(1, len(xs) // (4 * (os.cpu_count() or 1)))
        try:
            results = list(self.executor.map(func, xs, **kwargs))
        except Exception as e:
            self.failure = e
            raise _EvaluationFailedError from e
        for x, ev in zip(xs, results, strict=True):
            if self.n_objectives is None:
                self.n_objectives = len(ev.objectives)
            elif len(ev.objectives) != self.n_objectives:
                self.failure = InputError(
                    f"evaluate returned {len(ev.objectives)} objectives at x = {x.tolist()}, "
                    f"but {self.n_objectives} before: the number of objectives must not change"
                )
                raise _EvaluationFailedError
            self.points.setdefault(x.tobytes(), (x, ev))
        self.evaluations += len(xs)
        self.progress(min(self.evaluations, self.total), self.total)
        return results

    def __call__(self, func: Callable[[np.ndarray], Evaluation], vectors: Iterable) -> list[float]:
        assert self.scalariser is not None
        return [self.scalariser(ev) for ev in self.evaluate(func, vectors)]


def _check_bounds(bounds: Mapping[str, tuple[float, float]]) -> tuple[tuple[str, ...], np.ndarray]:
    if not isinstance(bounds, Mapping) or not bounds:
        raise InputError("bounds is empty: give at least one design variable as name: (lo, hi)")
    names, limits = [], []
    for name, pair in bounds.items():
        if not isinstance(name, str):
            raise InputError(f"bounds: variable names must be strings, got {name!r}")
        try:
            lo, hi = (float(v) for v in pair)
        except (TypeError, ValueError) as e:
            raise InputError(
                f"bounds[{name!r}] must be a pair (lo, hi) of numbers, got {pair!r}"
            ) from e
        if not (math.isfinite(lo) and math.isfinite(hi)):
            raise InputError(f"bounds[{name!r}] must be finite, got ({lo}, {hi})")
        if lo >= hi:
            raise InputError(f"bounds[{name!r}]: need lo < hi, got ({lo}, {hi})")
        names.append(name)
        limits.append((lo, hi))
    return tuple(names), np.array(limits)


def initial_sample_size(n_variables: int, population: int, initial_samples: int | None) -> int:
    """Designs of the initial Latin-hypercube sample: ``initial_samples`` if given, else
    ``max(2 * population, 10 * n_variables)``."""
    if initial_samples is not None:
        return initial_samples
    return max(2 * population, 10 * n_variables)


def planned_evaluations(
    n_variables: int,
    n_weights: int,
    population: int,
    generations: int,
    initial_samples: int | None = None,
    start_design: bool = True,
) -> int:
    """Designs :func:`optimize` evaluates at most: the initial sample, the start design, and
    ``population * (generations + 1)`` per weight vector (its DE run)."""
    initial = initial_sample_size(n_variables, population, initial_samples)
    return initial + int(start_design) + n_weights * population * (generations + 1)


def _check_counts(n_weights: int, population: int, generations: int, initial: int) -> None:
    for label, value, least in (
        ("n_weights", n_weights, 1),
        ("population", population, MIN_POPULATION),
        ("generations", generations, 1),
        ("initial_samples", initial, 2),
    ):
        if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < least:
            raise InputError(f"{label} must be an integer >= {least}, got {value!r}")


def _normalisation(evs: list[Evaluation]) -> tuple[np.ndarray, np.ndarray]:
    """Ideal and nadir estimates from the initial sample (feasible points if any)."""
    pool = [e for e in evs if e.feasible]
    if not pool:
        pool = [e for e in evs if all(math.isfinite(v) for v in e.objectives)]
        logger.warning(
            "no feasible point in the initial sample of %d; normalising by %s",
            len(evs),
            "its finite points" if pool else "unit ranges",
        )
    if not pool:
        m = len(evs[0].objectives)
        return np.ones(m), np.zeros(m)
    F = np.array([e.objectives for e in pool])
    return F.max(axis=0), F.min(axis=0)


def optimize(
    evaluate: Callable[[dict[str, float]], Evaluation],
    bounds: Mapping[str, tuple[float, float]],
    *,
    n_weights: int = 8,
    population: int = 16,
    generations: int = 30,
    seed: int = 0,
    executor: Executor | None = None,
    progress: Progress | None = None,
    initial_samples: int | None = None,
    start_design: Mapping[str, float] | None = None,
    aspiration: Sequence[float] | None = None,
) -> OptimizationResult:
    """Pareto front of ``evaluate`` over the box ``bounds`` (all objectives maximised).

    Parameters
    ----------
    evaluate
        ``evaluate(x) -> Evaluation`` with ``x`` a dict ``name -> value``. A module-level
        function or a :func:`functools.partial` of one, so that a process pool can pickle it.
    bounds
        ``name -> (lo, hi)`` with ``lo < hi``, finite; the order of the keys is the order of
        the design vector.
    n_weights
        Number of weight vectors, i.e. of DE runs (see :func:`weight_vectors`).
    population
        DE population size per run (individuals, not SciPy's per-variable multiplier), >= 5.
    generations
        DE generations per run (``maxiter``). DE runs with ``tol = 0``, so a run evaluates
        ``population * (generations + 1)`` points unless its energies become all equal.
    seed
        Seed of every random choice (Latin hypercubes and DE).
    executor
        Evaluates the populations through ``executor.map``, which must keep the order of its
        inputs (every :class:`concurrent.futures.Executor` does; Dask's ``client.get_executor()``
        too). Default: a :class:`~concurrent.futures.ProcessPoolExecutor` created and shut down
        here. See :func:`legforce.wmr.executors.make_executor`.
    progress
        ``progress(done, total)`` after each batch of evaluations; see
        :func:`legforce.core.progress.terminal_progress`.
    start_design
        A design to evaluate with the initial sample (e.g. the base design), so that the result
        is never worse than it: it joins the archive and, when feasible, the Pareto front.
    initial_samples
        Size of the Latin-hypercube sample that estimates the objective ranges; default
        ``max(2 * population, 10 * len(bounds))``.
    aspiration
        Level each objective should reach (e.g. 0 for a friction margin: below it the robot
        slides). The compromise is chosen among the Pareto points reaching all of them, when
        any does; the front itself is unchanged.

    Returns
    -------
    OptimizationResult

    Raises
    ------
    InputError
        Bad bounds or counts, an unpicklable ``evaluate`` for a process pool, or an evaluator
        that breaks the :class:`Evaluation` contract. Exceptions raised by ``evaluate`` itself
        propagate unchanged.
    """
    start = time.perf_counter()
    names, limits = _check_bounds(bounds)
    n_initial = initial_sample_size(len(names), population, initial_samples)
    _check_counts(n_weights, population, generations, n_initial)
    if executor is None or isinstance(executor, ProcessPoolExecutor):
        try:
            pickle.dumps(evaluate)
        except Exception as e:
            raise InputError(
                "evaluate must be picklable for a process pool (a module-level function or a "
                f"functools.partial of one): {e}"
            ) from e
    total = planned_evaluations(
        len(names), n_weights, population, generations, n_initial, start_design is not None
    )
    report = progress if progress is not None else no_progress
    own = executor is None
    pool = ProcessPoolExecutor() if own else executor
    assert pool is not None
    seeds = np.random.SeedSequence(seed).spawn(n_weights + 1)
    archive = _Archive(pool, report, total)
    func = _PointEvaluator(evaluate, names)
    lo, hi = limits[:, 0], limits[:, 1]
    try:
        sample = qmc.scale(qmc.LatinHypercube(d=len(names), rng=seeds[0]).random(n_initial), lo, hi)
        if start_design is not None:
            missing = sorted(set(names) - set(start_design))
            if missing:
                raise InputError(f"start design lacks {', '.join(missing)}")
            first = np.clip([start_design[n] for n in names], lo, hi)
            sample = np.vstack([first, sample])
        ideal, nadir = _normalisation(archive.evaluate(func, sample))
        scale = np.where(ideal - nadir > 0.0, ideal - nadir, np.maximum(np.abs(ideal), 1.0))
        weights = weight_vectors(n_weights, len(ideal))
        for k, w in enumerate(weights):
            archive.scalariser = _Scalariser(w, ideal + UTOPIA_MARGIN * scale, scale)
            rng = np.random.default_rng(seeds[k + 1])
            init = qmc.scale(qmc.LatinHypercube(d=len(names), rng=rng).random(population), lo, hi)
            res = differential_evolution(
                func,
                limits,
                maxiter=generations,
                init=init,
                tol=0.0,
                atol=0.0,
                rng=rng,
                polish=False,
                updating="deferred",
                workers=archive,
            )
            logger.info(
                "weights %s: %d generations, best energy %.6g", w.round(3), res.nit, res.fun
            )
    except _EvaluationFailedError:
        assert archive.failure is not None
        raise archive.failure from None
    finally:
        if own:
            pool.shutdown()
    if archive.evaluations < total:
        report(total, total)
    return _result(
        archive, names, weights, ideal, nadir, seed, time.perf_counter() - start, aspiration
    )


def _compromise(pareto: list[ParetoPoint], aspiration: Sequence[float] | None) -> ParetoPoint:
    """The point nearest the front's ideal in ``[0, 1]``-scaled objectives, among those that
    reach ``aspiration`` when any does (see :class:`OptimizationResult`)."""
    P = np.array([p.objectives for p in pareto])
    best, worst = P.max(axis=0), P.min(axis=0)
    span = np.where(best > worst, best - worst, 1.0)
    distance = np.linalg.norm((best - P) / span, axis=1)
    if aspiration is not None:
        reached = np.all(np.asarray(aspiration, dtype=float) <= P, axis=1)
        if reached.any():
            distance = np.where(reached, distance, np.inf)
    return pareto[int(np.argmin(distance))]


def _result(
    archive: _Archive,
    names: tuple[str, ...],
    weights: np.ndarray,
    ideal: np.ndarray,
    nadir: np.ndarray,
    seed: int,
    wall_time_s: float,
    aspiration: Sequence[float] | None = None,
) -> OptimizationResult:
    entries = list(archive.points.values())
    feasible = [(x, ev) for x, ev in entries if ev.feasible]
    pareto: list[ParetoPoint] = []
    compromise = None
    if feasible:
        F = np.array([ev.objectives for _, ev in feasible])
        kept = [feasible[i] for i in np.flatnonzero(pareto_mask(F))]
        kept.sort(key=lambda p: (p[1].objectives, tuple(p[0])))
        pareto = [
            ParetoPoint(dict(zip(names, x.tolist(), strict=True)), ev.objectives, ev.info)
            for x, ev in kept
        ]
        compromise = _compromise(pareto, aspiration)
    return OptimizationResult(
        pareto=pareto,
        compromise=compromise,
        evaluations=archive.evaluations,
        archive=tuple(
            ArchivePoint(dict(zip(names, x.tolist(), strict=True)), ev.objectives, ev.violation)
            for x, ev in entries
        ),
        seed=seed,
        wall_time_s=wall_time_s,
        weights=weights,
        ideal_estimate=tuple(ideal.tolist()),
        nadir_estimate=tuple(nadir.tolist()),
    )
