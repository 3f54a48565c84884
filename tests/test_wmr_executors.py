"""The optimiser on Dask (dask.distributed) against the process pool, and the executor's input
errors (``legforce.wmr.executors``, ``legforce wmr optimize --executor/--scheduler``).

One 2-worker LocalCluster (worker processes, one thread each) serves the module, reached by its
address as ``--scheduler`` reaches a remote one; a fresh ``wmr optimize --executor dask`` starts
its own LocalCluster in the last test. Identity: the
same seed gives the same Pareto front (x and objectives), archive and compromise on Dask as on
a 2-process pool, for an analytic constrained problem (exactly) and for a small run of the real
stair-WMR evaluator (to 1e-12 relative).
"""

from __future__ import annotations

import json
import math
import sys
from concurrent.futures import ProcessPoolExecutor
from functools import partial

import numpy as np
import pytest
from helpers import run_cli, run_installed

pytest.importorskip("distributed", reason="dask.distributed not installed (legforce[dask])")

from legforce.core.errors import InputError
from legforce.wmr.executors import make_executor
from legforce.wmr.optimize import Evaluation, optimize

BOUNDS = {"x": (-5.0, 5.0), "y": (-1.0, 1.0)}
#: A closed port on this machine: connecting to it is refused, so Dask retries until its timeout.
UNREACHABLE = "tcp://127.0.0.1:1"


def ring(x: dict[str, float], gap: float) -> Evaluation:
    """Schaffer N.1 in x with a penalty in y, the middle of the front cut out (|x - 1| >= gap)."""
    v, w = x["x"], x["y"]
    objectives = (-(v**2) - w**2, -((v - 2.0) ** 2) - math.sin(3.0 * w) ** 2)
    return Evaluation(objectives, violation=max(0.0, gap - abs(v - 1.0)), info={"y": w})


def exploding(x: dict[str, float]) -> Evaluation:
    """``ring`` without a gap, raising above x = 4."""
    if x["x"] > 4.0:
        raise ValueError(f"evaluator failed at x = {x['x']:.3f}")
    return ring(x, 0.0)


def never_feasible(x: dict[str, float], **_: object) -> Evaluation:
    """Stands in for evaluate_design (it takes base= and profile=): no design is feasible."""
    return Evaluation((math.nan,) * 4, violation=1.0 + abs(x["L1"]))


@pytest.fixture(scope="module")
def scheduler():
    """Address of a running 2-worker cluster (worker processes, one thread each)."""
    import logging

    from distributed import LocalCluster

    with LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        dashboard_address=None,
        silence_logs=logging.ERROR,
    ) as cluster:
        yield cluster.scheduler_address


@pytest.fixture(scope="module")
def dask_executor(scheduler):
    """The optimiser's executor on that cluster, reached as ``--scheduler ADDRESS`` reaches it."""
    with make_executor("dask", scheduler) as executor:
        yield executor


def same_front(a, b, rtol: float = 0.0) -> None:
    assert len(a.pareto) == len(b.pareto) > 0
    for p, q in zip(a.pareto, b.pareto, strict=True):
        assert p.x.keys() == q.x.keys()
        np.testing.assert_allclose(list(p.x.values()), list(q.x.values()), rtol=rtol, atol=0.0)
        np.testing.assert_allclose(p.objectives, q.objectives, rtol=rtol, atol=0.0)


def test_same_seed_same_front_on_dask_as_on_the_process_pool(dask_executor):
    kw = {"n_weights": 3, "population": 8, "generations": 6, "seed": 11}
    evaluate = partial(ring, gap=0.4)
    on_dask = optimize(evaluate, BOUNDS, executor=dask_executor, **kw)
    with ProcessPoolExecutor(max_workers=2) as pool:
        on_pool = optimize(evaluate, BOUNDS, executor=pool, **kw)
    same_front(on_dask, on_pool)
    assert on_dask.pareto == on_pool.pareto  # exactly, info included
    assert on_dask.archive == on_pool.archive and on_dask.compromise == on_pool.compromise
    assert on_dask.evaluations == on_pool.evaluations == max(2 * 8, 10 * 2) + 3 * 8 * 7
    assert on_dask.feasible_count < on_dask.archive_size  # the constraint was active
    other = optimize(evaluate, BOUNDS, executor=dask_executor, **{**kw, "seed": 12})
    assert other.pareto != on_dask.pareto  # the comparison above can fail


def test_same_seed_same_front_with_the_real_evaluator(dask_executor):
    """15 whole climbs of designs within 3 % of the shipped one over one stair (a front exists:
    the start design climbs it), per executor."""
    from legforce.wmr.climb import StairCase
    from legforce.wmr.design import load_wmr
    from legforce.wmr.evaluate import default_bounds, evaluate_design

    base = load_wmr("stair_wmr_optimized")
    evaluate = partial(evaluate_design, base=base, cases=[StairCase(0.15, 0.26, 0.7, 1)])
    kw = {
        "n_weights": 1,
        "population": 5,
        "generations": 1,
        "initial_samples": 4,
        "seed": 3,
        "start_design": {
            **{f"L{k}": base.L[k] for k in range(1, 13)},
            "theta_max": float(np.degrees(base.theta_max)),
        },
    }
    bounds = default_bounds(base, 0.03)
    on_dask = optimize(evaluate, bounds, executor=dask_executor, **kw)
    with ProcessPoolExecutor(max_workers=2) as pool:
        on_pool = optimize(evaluate, bounds, executor=pool, **kw)
    assert on_dask.evaluations == on_pool.evaluations == 1 + 4 + 1 * 5 * 2
    assert on_dask.pareto, "the start design climbs the stair: a front exists"
    same_front(on_dask, on_pool, rtol=1e-12)
    assert on_dask.feasible_count == on_pool.feasible_count
    assert on_dask.compromise.x.keys() == on_pool.compromise.x.keys()


def test_evaluator_errors_on_a_dask_worker_surface_unchanged(dask_executor):
    # a Latin hypercube of 16 over [-5, 5] puts one point in [4.375, 5]: the initial sample fails
    with pytest.raises(ValueError, match="evaluator failed at x = 4"):
        optimize(exploding, BOUNDS, executor=dask_executor, population=8, n_weights=1)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"kind": "ray"}, r"executor 'ray': unknown; expected one of process, dask"),
        (
            {"kind": "process", "scheduler": "tcp://127.0.0.1:8786"},
            r"a Dask scheduler needs --executor dask, not process",
        ),
        (
            {"kind": "dask", "scheduler": "tcp://127.0.0.1:8786", "workers": 2},
            r"--workers 2 with --scheduler tcp://127.0.0.1:8786",
        ),
        ({"kind": "dask", "workers": 0}, r"workers must be an integer >= 1, got 0"),
        ({"kind": "dask", "scheduler": "localhost:8786"}, r"'localhost:8786': not a Dask address"),
        ({"kind": "dask", "scheduler": "foo://h:1"}, r"unknown scheme 'foo' \(known: .*tcp"),
        ({"kind": "dask", "scheduler": "tcp://h:port:x"}, r"'tcp://h:port:x': no host:port"),
        ({"kind": "dask", "scheduler": "tcp://h:99999"}, r"'tcp://h:99999': bad host or port"),
        ({"kind": "dask", "scheduler": "tcp://:8786"}, r"'tcp://:8786': bad host or port"),
    ],
)
def test_bad_executor_arguments(kwargs, message):
    with pytest.raises(InputError, match=message), make_executor(**kwargs):
        pytest.fail("make_executor accepted bad arguments")


def test_unreachable_scheduler_is_an_input_error():
    with (
        pytest.raises(
            InputError, match=rf"cannot reach the Dask scheduler at {UNREACHABLE} within 0.5 s"
        ),
        make_executor("dask", UNREACHABLE, connect_timeout_s=0.5),
    ):
        pytest.fail("connected to a closed port")


def test_dask_not_installed_says_what_to_install(monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed -> ImportError
    with pytest.raises(InputError, match=r'pip install "legforce\[dask\]"'), make_executor("dask"):
        pytest.fail("dask imported although absent")
    with make_executor("process", None, 1) as pool:  # the process pool does not need dask
        assert isinstance(pool, ProcessPoolExecutor)


CLI = [
    "wmr",
    "optimize",
    "stair_wmr_optimized",
    "--stair",
    "stairs",
    "--spread",
    "0.03",
    *("--risers", "3", "--treads", "0.26", "--mus", "0.7", "--flight-steps", "1"),
]
TINY = ["--weights", "1", "--population", "5", "--generations", "1", "--initial", "2"]


def test_cli_unreachable_scheduler_one_line_exit_2(tmp_path, capsys):
    code, out, err = run_cli(capsys, *CLI, "-o", str(tmp_path / "o"), "--scheduler", UNREACHABLE)
    assert code == 2 and out == ""
    assert err == (
        "legforce wmr optimize: error: --scheduler: cannot reach the Dask scheduler at "
        f"{UNREACHABLE} within 5 s\n"
    )
    assert not (tmp_path / "o" / "pareto.json").exists()


@pytest.mark.parametrize(
    ("options", "message"),
    [
        (["--executor", "process", "--scheduler", "tcp://h:8786"], "needs --executor dask"),
        (["--scheduler", "tcp://h:8786", "--workers", "2"], "--workers 2 with --scheduler"),
        (["--scheduler", "h:8786"], "'h:8786': not a Dask address; expected scheme://host:port"),
        (["--executor", "ray"], "argument --executor: invalid choice: 'ray'"),
    ],
)
def test_cli_bad_executor_options_one_line_exit_2(tmp_path, capsys, options, message):
    code, _, err = run_cli(capsys, *CLI, "-o", str(tmp_path / "o"), *options)
    assert code == 2 and err.count("\n") == 1 and message in err
    assert err.startswith("legforce wmr optimize: error: ")


def test_cli_no_feasible_design_on_a_scheduler_exits_1_with_the_hint(
    tmp_path, capsys, monkeypatch, scheduler
):
    """The Dask workers unpickle the stand-in evaluator from this module (same sys.path)."""
    import legforce.wmr.evaluate

    monkeypatch.setattr(legforce.wmr.evaluate, "evaluate_design", never_feasible)
    folder = tmp_path / "o"
    code, out, err = run_cli(capsys, *CLI, "-o", str(folder), *TINY, "--scheduler", scheduler)
    assert code == 1 and "Pareto front 0 designs" in out
    hint = [line for line in err.splitlines() if "no feasible design" in line]
    assert len(hint) == 1 and "--population" in hint[0] and "--spread" in hint[0]
    doc = json.loads((folder / "pareto.json").read_text())
    assert doc["executor"] == "dask" and doc["feasible"] == 0 and doc["pareto"] == []
    assert doc["evaluations"] == 2 + 1 + 5 * 2 and doc["hint"] in hint[0]


def test_cli_on_a_local_cluster_as_a_user_runs_it(tmp_path):
    """A fresh interpreter: the LocalCluster's start and shut-down leave stderr to legforce."""
    folder = tmp_path / "o"
    done = run_installed(*CLI, "-o", str(folder), *TINY, "--executor", "dask")
    assert done.returncode == 0, done.stderr
    assert "Traceback" not in done.stderr
    assert all(line.startswith("legforce wmr optimize: ") for line in done.stderr.splitlines())
    doc = json.loads((folder / "pareto.json").read_text())
    assert doc["executor"] == "dask" and doc["pareto"] and doc["feasible"] >= len(doc["pareto"])
    assert (folder / "compromise.yaml").is_file()
