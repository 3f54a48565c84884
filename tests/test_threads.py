"""The BLAS thread limit around legforce's public calls (legforce.core.threads): in force inside,
restored after, also on errors and nested calls. No timing here (bench/bench_threads.py)."""

from __future__ import annotations

import importlib

import numpy as np
import pytest
import scipy.linalg  # noqa: F401 (loads scipy's BLAS too: every loaded BLAS is limited)
from threadpoolctl import threadpool_info, threadpool_limits

import legforce.stance.placement_ik as placement_ik
from legforce import place, solve
from legforce.core import threads as legforce_threads
from legforce.core.threads import single_blas_thread

#: the module (``legforce.forces.distribute`` is also the name of the function)
solve_module = importlib.import_module("legforce.forces.distribute")

OUTSIDE = 2


def blas_threads() -> list[int]:
    """Thread counts of every BLAS library loaded in the process."""
    return [lib["num_threads"] for lib in threadpool_info() if lib["user_api"] == "blas"]


@pytest.fixture
def two_blas_threads():
    """Every BLAS set to two threads around the test (the caller's setting, to be kept)."""
    with threadpool_limits(OUTSIDE, user_api="blas"):
        threads = blas_threads()
        if not threads or set(threads) != {OUTSIDE}:
            pytest.skip(f"the BLAS libraries here do not run {OUTSIDE} threads ({threads})")
        yield


def recording(function, seen: list[list[int]]):
    """``function`` that also records the BLAS thread counts at each call."""

    def wrapper(*args, **kwargs):
        seen.append(blas_threads())
        return function(*args, **kwargs)

    return wrapper


def test_solve_runs_on_one_blas_thread_and_restores_the_callers_setting(
    hexapod, slope, monkeypatch, two_blas_threads
):
    placement = place(hexapod, slope)
    seen: list[list[int]] = []
    monkeypatch.setattr(
        solve_module, "solve_flexibility", recording(solve_module.solve_flexibility, seen)
    )
    solution = solve(placement)
    assert seen and all(set(threads) == {1} for threads in seen)
    assert set(blas_threads()) == {OUTSIDE}
    assert abs(sum(f.force[2] for f in solution.feet)) > 0.5 * solution.load.weight_N


def test_place_runs_on_one_blas_thread(hexapod, slope, monkeypatch, two_blas_threads):
    seen: list[list[int]] = []
    monkeypatch.setattr(placement_ik, "_solve_ik", recording(placement_ik._solve_ik, seen))
    place(hexapod, slope)
    assert seen and all(set(threads) == {1} for threads in seen)
    assert set(blas_threads()) == {OUTSIDE}


def test_the_setting_is_restored_when_the_call_raises(
    hexapod, slope, monkeypatch, two_blas_threads
):
    placement = place(hexapod, slope)
    seen: list[list[int]] = []

    def failing(*args, **kwargs):
        seen.append(blas_threads())
        raise RuntimeError("inside the solve")

    monkeypatch.setattr(solve_module, "solve_flexibility", failing)
    with pytest.raises(RuntimeError, match="inside the solve"):
        solve(placement)
    assert seen == [[1] * len(seen[0])]
    assert set(blas_threads()) == {OUTSIDE}


def test_nested_limits_restore_once_at_the_outermost_exit(two_blas_threads):
    with single_blas_thread():
        with single_blas_thread():
            assert set(blas_threads()) == {1}
        assert set(blas_threads()) == {1}  # the inner exit leaves the outer limit in force
    assert set(blas_threads()) == {OUTSIDE}


def test_call_limit_none_leaves_the_blas_alone(monkeypatch, two_blas_threads):
    monkeypatch.setattr(legforce_threads, "CALL_LIMIT", None)
    with single_blas_thread():
        assert set(blas_threads()) == {OUTSIDE}
        np.linalg.solve(np.eye(6), np.ones(6))
    assert set(blas_threads()) == {OUTSIDE}


def test_a_blas_loaded_after_the_first_call_is_found(monkeypatch):
    """The libraries are looked up again once modules were imported since the last look-up."""
    legforce_threads.blas_libraries()
    monkeypatch.setattr(legforce_threads, "_modules_seen", -1)  # as after a new import
    found = {lib.filepath for lib in legforce_threads.blas_libraries()}
    assert found == {lib["filepath"] for lib in threadpool_info() if lib["user_api"] == "blas"}


def _cli_process(code: str, **env: str) -> dict:
    """Run ``code`` in a fresh interpreter (its environment without the BLAS thread variables,
    plus ``env``); its stdout parsed as JSON."""
    import json
    import os
    import subprocess
    import sys

    from legforce.cli import BLAS_THREAD_VARIABLES

    environment = {k: v for k, v in os.environ.items() if k not in BLAS_THREAD_VARIABLES}
    done = subprocess.run(
        [sys.executable, "-c", code], env={**environment, **env}, capture_output=True,
        text=True, check=True, timeout=120,
    )  # fmt: skip
    return json.loads(done.stdout)


_REPORT = (
    "import json, os, sys\n"
    "from threadpoolctl import threadpool_info\n"
    "from legforce.core import threads\n"
    "blas = [i['num_threads'] for i in threadpool_info() if i['user_api'] == 'blas']\n"
    "print(json.dumps({'set': chosen, 'blas': blas, 'limit': threads.CALL_LIMIT,\n"
    "                  'env': os.environ.get('OPENBLAS_NUM_THREADS')}))\n"
)


def test_the_cli_process_starts_its_blas_on_one_thread():
    """Before numpy is imported, with no variable set: OpenBLAS loads with one thread; the
    per-call limit stays on (it holds a BLAS the variables do not reach)."""
    code = "from legforce.cli import one_blas_thread\nchosen = one_blas_thread()\nimport numpy\n"
    out = _cli_process(code + _REPORT)
    assert out["set"] is True and out["env"] == "1" and out["limit"] == 1
    assert out["blas"] and all(n == 1 for n in out["blas"])


def test_the_cli_leaves_a_users_blas_setting_and_a_loaded_numpy_alone():
    code = "from legforce.cli import one_blas_thread\nchosen = one_blas_thread()\nimport numpy\n"
    out = _cli_process(code + _REPORT, OPENBLAS_NUM_THREADS="2")
    assert out["set"] is False and out["env"] == "2" and out["limit"] == 1
    code = "import numpy\nfrom legforce.cli import one_blas_thread\nchosen = one_blas_thread()\n"
    out = _cli_process(code + _REPORT)
    assert out["set"] is False and out["env"] is None and out["limit"] == 1
