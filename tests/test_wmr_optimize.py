"""Multi-objective optimiser on analytic problems with known Pareto fronts (no physics).

All problems are written as maximisation, as the WMR friction margins OF1 .. OF4 are:

* Schaffer N.1, ``max (-x^2, -(x - 2)^2)`` on ``[-5, 5]``: Pareto set ``x in [0, 2]``, front
  ``f2 = -(sqrt(-f1) - 2)^2``, hypervolume w.r.t. ``(-4, -4)`` exactly ``40/3``.
* the same with the constraint ``|x - 1| >= gap`` (violation ``max(0, gap - |x - 1|)``), which
  cuts the middle of the front out;
* ZDT1 (Zitzler, Deb & Thiele 2000) negated: front ``f2 = 1 - sqrt(f1)`` at ``x2 = ... = 0``;
* four objectives ``-|p - a_k|^2`` in the plane: Pareto set = convex hull of the anchors ``a_k``.

The evaluators are module-level functions (or partials of them) so that a process pool can
pickle them.
"""

from __future__ import annotations

import io
import threading
from concurrent.futures import ThreadPoolExecutor
from functools import partial

import numpy as np
import pytest
from scipy.spatial import ConvexHull

from legforce.core.errors import InputError
from legforce.core.progress import terminal_progress
from legforce.wmr.optimize import Evaluation, optimize
from legforce.wmr.pareto import pareto_mask, weight_vectors

SCHAFFER_BOUNDS = {"x": (-5.0, 5.0)}
SCHAFFER_HV = 40.0 / 3.0
ANCHORS = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.2, 0.8]])


def schaffer(x: dict[str, float]) -> Evaluation:
    v = x["x"]
    return Evaluation((-(v**2), -((v - 2.0) ** 2)), info={"x_squared": v**2})


def schaffer_gap(x: dict[str, float], gap: float) -> Evaluation:
    v = x["x"]
    return Evaluation((-(v**2), -((v - 2.0) ** 2)), violation=max(0.0, gap - abs(v - 1.0)))


def zdt1(x: dict[str, float]) -> Evaluation:
    v = np.array(list(x.values()))
    g = 1.0 + 9.0 * v[1:].mean()
    return Evaluation((-v[0], -g * (1.0 - np.sqrt(v[0] / g))))


def anchors4(x: dict[str, float]) -> Evaluation:
    p = np.array([x["u"], x["v"]])
    return Evaluation(tuple(-np.sum((p - ANCHORS) ** 2, axis=1)))


def threads(n: int = 2) -> ThreadPoolExecutor:
    return ThreadPoolExecutor(max_workers=n)


def run(evaluate, bounds, **kwargs):
    with threads() as ex:
        return optimize(evaluate, bounds, executor=ex, **kwargs)


def front(result) -> np.ndarray:
    return np.array([p.objectives for p in result.pareto])


def dominates(rows: np.ndarray, point: np.ndarray) -> np.ndarray:
    """Which of ``rows`` dominate ``point`` (maximisation), written out independently."""
    better_or_equal = np.all(np.greater_equal(rows, point), axis=1)
    return better_or_equal & np.any(np.greater(rows, point), axis=1)


def hypervolume_2d(F: np.ndarray, ref: tuple[float, float]) -> float:
    """Area dominated by the maximisation front ``F`` and dominating ``ref``."""
    F = F[np.all(ref < F, axis=1)]
    F = F[np.argsort(-F[:, 0])]
    area, top = 0.0, ref[1]
    for f1, f2 in F:
        if f2 > top:
            area += (f1 - ref[0]) * (f2 - top)
            top = f2
    return area


@pytest.fixture(scope="module")
def schaffer_result():
    return run(schaffer, SCHAFFER_BOUNDS)


def test_schaffer_front_matches_the_analytic_one(schaffer_result):
    r = schaffer_result
    xs = np.array([p.x["x"] for p in r.pareto])
    # dominated points can survive only where the archive holds no better point next to them
    assert xs.min() > -0.01 and xs.max() < 2.01
    F = front(r)
    np.testing.assert_allclose(F.max(axis=0), [0.0, 0.0], atol=1e-4)  # both extremes reached
    np.testing.assert_allclose(F[:, 1], -((np.sqrt(-F[:, 0]) - 2.0) ** 2), atol=1e-6)
    assert np.max(np.diff(np.sort(xs))) < 0.1  # no hole in the front
    assert hypervolume_2d(F, (-4.0, -4.0)) == pytest.approx(SCHAFFER_HV, rel=5e-3)
    assert r.pareto[0].info == {"x_squared": pytest.approx(r.pareto[0].x["x"] ** 2)}


def test_pareto_is_the_non_dominated_feasible_subset_of_the_archive(schaffer_result):
    r = schaffer_result
    assert r.evaluations == 2 * 16 + 8 * 16 * 31
    assert 0 < r.archive_size <= r.evaluations
    A = np.array([a.objectives for a in r.archive if a.violation == 0.0])
    P = front(r)
    for p in P:  # nothing in the archive dominates a reported point
        assert not np.any(dominates(A, p))
    on_front = {tuple(p) for p in P}
    for a in A:  # every other feasible archive point is dominated by a reported one
        if tuple(a) not in on_front:
            assert np.any(dominates(P, a))
    for p in r.pareto:  # re-evaluation agrees and is feasible
        again = schaffer(p.x)
        assert again.violation == 0.0 and again.objectives == p.objectives


def test_compromise_is_the_knee_of_the_symmetric_front(schaffer_result):
    c = schaffer_result.compromise
    assert c is not None and c in schaffer_result.pareto
    assert c.x["x"] == pytest.approx(1.0, abs=0.05)


def test_compromise_reaches_the_aspiration_levels():
    """With f1 >= -0.25 asked for (x in [-0.5, 0.5]), the compromise leaves the knee (x = 1) for
    the nearest point of the front that reaches it; unreachable levels change nothing."""
    from legforce.wmr.optimize import _compromise

    r = run(schaffer, SCHAFFER_BOUNDS)
    c = _compromise(r.pareto, (-0.25, -np.inf))
    assert c.objectives[0] >= -0.25
    reaching = [p for p in r.pareto if p.objectives[0] >= -0.25]
    assert c.x["x"] == pytest.approx(max(p.x["x"] for p in reaching))
    assert _compromise(r.pareto, (1.0, 1.0)) == r.compromise
    asked = run(schaffer, SCHAFFER_BOUNDS, aspiration=(-0.25, -np.inf))
    assert asked.compromise == c and asked.pareto == r.pareto


def test_constraint_cuts_the_middle_of_the_front():
    gap = 0.5
    r = run(partial(schaffer_gap, gap=gap), SCHAFFER_BOUNDS)
    xs = np.array([p.x["x"] for p in r.pareto])
    assert np.all(np.abs(xs - 1.0) >= gap)  # only feasible points, none from the cut
    assert xs.min() > -0.01 and xs.max() < 2.01
    # both pieces, each spanning its ends: [0, 0.5] and [1.5, 2]
    left, right = np.sort(xs[xs < 1.0]), np.sort(xs[xs > 1.0])
    assert left[0] == pytest.approx(0.0, abs=0.01) and left[-1] == pytest.approx(0.5, abs=0.01)
    assert right[0] == pytest.approx(1.5, abs=0.01) and right[-1] == pytest.approx(2.0, abs=0.01)
    assert r.feasible_count < r.archive_size  # infeasible points were archived, not reported
    for p in r.pareto:
        assert schaffer_gap(p.x, gap).violation == 0.0


def test_zdt1_front_is_close_to_the_analytic_one():
    bounds = {"x1": (0.0, 1.0), "x2": (0.0, 1.0)}
    r = run(zdt1, bounds, generations=60)
    f1, f2 = -front(r).T
    distance = f2 - (1.0 - np.sqrt(f1))  # >= 0 everywhere; 0 on the true front
    assert np.all(distance >= -1e-12)
    assert np.median(distance) < 1e-3
    assert f1.min() < 1e-3 and f2.min() < 1e-2  # both extremes (0, 1) and (1, 0)
    assert np.max(np.diff(np.sort(f1))) < 0.1


def test_four_objectives_pareto_set_is_the_convex_hull_of_the_anchors():
    r = run(anchors4, {"u": (-1.0, 2.0), "v": (-1.0, 2.0)})
    assert r.weights.shape == (8, 4)
    pts = np.array([[p.x["u"], p.x["v"]] for p in r.pareto])
    F = front(r)
    hull = ConvexHull(ANCHORS)
    outside = (pts @ hull.equations[:, :2].T + hull.equations[:, 2]).max(axis=1) > 1e-9
    # With four objectives the region that dominates a point just outside the hull is a thin
    # lens, so a finite archive keeps some of them; each is nearly dominated (additive epsilon
    # indicator, objective range ~2) by a reported point inside.
    assert 0 < outside.sum() < len(pts)
    eps = [np.min(np.max(f - F[~outside], axis=1)) for f in F[outside]]
    assert max(eps) < 0.05
    # the inside points cover the hull ...
    probe = np.random.default_rng(0).random((500, 2))
    probe = probe[(probe @ hull.equations[:, :2].T + hull.equations[:, 2]).max(axis=1) < 0]
    gaps = np.linalg.norm(probe[:, None, :] - pts[None, ~outside, :], axis=2).min(axis=1)
    assert gaps.max() < 0.1
    # ... and each anchor (the extreme of one objective) is reached
    np.testing.assert_array_less(-F.max(axis=0), 1e-3)


def test_same_seed_same_front_on_any_executor_and_other_seed_differs():
    kw = {"n_weights": 3, "population": 8, "generations": 6}
    evaluate = partial(schaffer_gap, gap=0.3)
    a = run(evaluate, SCHAFFER_BOUNDS, seed=7, **kw)
    b = run(evaluate, SCHAFFER_BOUNDS, seed=7, **kw)
    with ThreadPoolExecutor(max_workers=1) as one:
        c = optimize(evaluate, SCHAFFER_BOUNDS, seed=7, executor=one, **kw)
    d = optimize(evaluate, SCHAFFER_BOUNDS, seed=7, **kw)  # default process pool
    other = run(evaluate, SCHAFFER_BOUNDS, seed=8, **kw)
    assert a.pareto == b.pareto == c.pareto == d.pareto
    assert a.archive == d.archive and a.compromise == d.compromise and a.seed == 7
    assert a.pareto != other.pareto


def test_default_process_pool_runs_a_partial():
    r = optimize(
        partial(schaffer_gap, gap=0.5),
        SCHAFFER_BOUNDS,
        n_weights=2,
        population=8,
        generations=4,
        seed=1,
    )
    assert r.evaluations == 16 + 2 * 8 * 5
    assert r.pareto and all(abs(p.x["x"] - 1.0) >= 0.5 for p in r.pareto)
    assert r.wall_time_s > 0.0


def test_progress_counts_every_evaluation():
    calls: list[tuple[int, int]] = []
    r = run(
        schaffer,
        SCHAFFER_BOUNDS,
        n_weights=2,
        population=6,
        generations=3,
        progress=lambda d, t: calls.append((d, t)),
    )
    total = 12 + 2 * 6 * 4
    assert calls[-1] == (total, total) and r.evaluations == total
    assert all(t == total for _, t in calls)
    assert [d for d, _ in calls] == sorted({d for d, _ in calls})  # strictly increasing


class _Tty(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_terminal_progress_draws_only_on_a_tty(capsys):
    plain = io.StringIO()
    terminal_progress(plain)(3, 10)
    terminal_progress()(3, 10)  # stderr is captured by pytest: not a TTY
    assert plain.getvalue() == "" and capsys.readouterr().err == ""
    tty = _Tty()
    draw = terminal_progress(tty, width=10)
    draw(5, 10)
    draw(10, 10)
    text = tty.getvalue()
    assert text.startswith("\r[#####-----] 5/10  50.0%")
    assert text.endswith("\r[##########] 10/10 100.0%\n") and text.count("\n") == 1


def test_pareto_mask_and_weight_vectors():
    F = np.array([[1.0, 1.0], [1.0, 1.0], [2.0, 0.0], [0.5, 0.5], [2.0, -1.0], [0.0, 3.0]])
    assert pareto_mask(F).tolist() == [True, True, True, False, False, True]
    np.testing.assert_allclose(weight_vectors(3, 2), [[1.0, 0.0], [0.5, 0.5], [0.0, 1.0]])
    W = weight_vectors(8, 4)
    np.testing.assert_allclose(W.sum(axis=1), 1.0)
    np.testing.assert_allclose(W[:4], np.eye(4))  # the corners first
    assert len({tuple(w) for w in W}) == 8 and np.all(W >= 0.0)
    np.testing.assert_allclose(weight_vectors(1, 3), [[1 / 3, 1 / 3, 1 / 3]])


@pytest.mark.parametrize(
    ("bounds", "message"),
    [
        ({}, "bounds is empty"),
        ({"x": (1.0, 1.0)}, r"bounds\['x'\]: need lo < hi, got \(1.0, 1.0\)"),
        ({"x": (0.0, 1.0), "y": (2.0, -2.0)}, r"bounds\['y'\]: need lo < hi"),
        ({"x": (0.0, float("inf"))}, r"bounds\['x'\] must be finite"),
        ({"x": (0.0,)}, r"bounds\['x'\] must be a pair"),
        ({"x": "ab"}, r"bounds\['x'\] must be a pair"),
    ],
)
def test_bad_bounds(bounds, message):
    with pytest.raises(InputError, match=message):
        run(schaffer, bounds)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"population": 4}, "population must be an integer >= 5, got 4"),
        ({"n_weights": 0}, "n_weights must be an integer >= 1"),
        ({"generations": 0}, "generations must be an integer >= 1"),
        ({"generations": 2.5}, "generations must be an integer"),
    ],
)
def test_bad_counts(kwargs, message):
    with pytest.raises(InputError, match=message):
        run(schaffer, SCHAFFER_BOUNDS, **kwargs)


def test_unpicklable_evaluate_for_a_process_pool():
    with pytest.raises(InputError, match="evaluate must be picklable"):
        optimize(lambda x: schaffer(x), SCHAFFER_BOUNDS)


def test_bad_evaluations():
    with pytest.raises(InputError, match="violation must be >= 0"):
        Evaluation((1.0,), violation=-1.0)
    with pytest.raises(InputError, match="violation must be >= 0"):
        Evaluation((1.0,), violation=float("nan"))
    with pytest.raises(InputError, match="objectives is empty"):
        Evaluation(())
    with pytest.raises(InputError, match=r"feasible Evaluation .* needs finite objectives"):
        Evaluation((1.0, float("nan")))
    assert not Evaluation((float("nan"),), violation=float("inf")).feasible


def _not_an_evaluation(x):
    return (x["x"],)


class _Flaky:
    """Evaluator that breaks its contract (or raises) after ``after`` calls, during DE."""

    def __init__(self, after: int, failure: str) -> None:
        self.after, self.failure, self.calls = after, failure, 0
        self.lock = threading.Lock()

    def __call__(self, x):
        with self.lock:
            self.calls += 1
            late = self.calls > self.after
        if late and self.failure == "raise":
            raise ValueError("evaluator failed")
        if late and self.failure == "count":
            return Evaluation((1.0, 2.0, 3.0))
        return schaffer(x)


def test_evaluator_contract_breaches_and_errors_surface():
    with pytest.raises(InputError, match=r"evaluate must return .*Evaluation, got tuple"):
        run(_not_an_evaluation, SCHAFFER_BOUNDS)
    with pytest.raises(InputError, match=r"returned 3 objectives .* but 2 before"):
        run(_Flaky(40, "count"), SCHAFFER_BOUNDS)
    # SciPy would turn a ValueError inside the map into a RuntimeError about the map's form
    with pytest.raises(ValueError, match="evaluator failed"):
        run(_Flaky(40, "raise"), SCHAFFER_BOUNDS)
