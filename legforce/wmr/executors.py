"""Executors for :func:`legforce.wmr.optimize.optimize`: a process pool or Dask (dask.distributed).

:func:`make_executor` is a context manager that yields a :class:`concurrent.futures.Executor`
(or ``None``: :func:`~legforce.wmr.optimize.optimize` then makes its own process pool) and
releases what it started on exit.

* ``"process"``: a :class:`~concurrent.futures.ProcessPoolExecutor` of ``workers`` processes
  (``None`` when ``workers`` is not given).
* ``"dask"``: the concurrent.futures face of a :class:`dask.distributed.Client`
  (``client.get_executor(pure=False)``), connected to the scheduler at ``scheduler``
  (``tcp://host:8786``; its workers need legforce installed, the same version) or, without one,
  to a :class:`dask.distributed.LocalCluster` of ``workers`` (default
  :data:`DEFAULT_DASK_WORKERS`) single-threaded worker processes, no dashboard, started here
  and shut down on exit.

``map`` of either keeps the order of its inputs, so the same seed gives the same front on both.
dask is imported only when asked for: the core install does not need it
(``pip install "legforce[dask]"``).
"""

from __future__ import annotations

import asyncio
import logging
from collections.abc import Iterator
from concurrent.futures import Executor, ProcessPoolExecutor
from contextlib import contextmanager
from typing import Any

from legforce.core.errors import InputError

__all__ = [
    "CONNECT_TIMEOUT_S",
    "DEFAULT_DASK_WORKERS",
    "EXECUTORS",
    "check_scheduler_address",
    "make_executor",
]

logger = logging.getLogger(__name__)

#: Executor kinds :func:`make_executor` knows.
EXECUTORS = ("process", "dask")
#: Worker processes of a LocalCluster when ``workers`` is not given.
DEFAULT_DASK_WORKERS = 2
#: How long to wait for a Dask scheduler to answer [s].
CONNECT_TIMEOUT_S = 5.0
#: Level of the LocalCluster's own loggers (its start-up and shut-down chatter is INFO/WARNING).
DASK_LOG_LEVEL = logging.ERROR
_INSTALL_HINT = 'pip install "legforce[dask]"'


@contextmanager
def make_executor(
    kind: str = "process",
    scheduler: str | None = None,
    workers: int | None = None,
    *,
    connect_timeout_s: float = CONNECT_TIMEOUT_S,
) -> Iterator[Executor | None]:
    """The executor of an optimisation run, shut down (with what it started) on exit.

    Parameters
    ----------
    kind
        ``"process"`` or ``"dask"``.
    scheduler
        Address of a running Dask scheduler (``tcp://host:8786``); only with ``kind="dask"``.
        Without it, ``"dask"`` starts a LocalCluster.
    workers
        Processes of the pool or of the LocalCluster; not with ``scheduler`` (the cluster has
        its own workers).
    connect_timeout_s
        How long to wait for the scheduler [s].

    Yields
    ------
    Executor or None
        ``None`` for ``"process"`` without ``workers`` (optimize's default pool).

    Raises
    ------
    InputError
        Unknown ``kind``, ``scheduler`` with ``"process"``, ``workers`` with ``scheduler``, a
        malformed or unreachable address, or dask not installed.
    """
    if kind not in EXECUTORS:
        raise InputError(f"executor {kind!r}: unknown; expected one of {', '.join(EXECUTORS)}")
    if scheduler is not None and kind != "dask":
        raise InputError(
            f"--scheduler {scheduler}: a Dask scheduler needs --executor dask, not {kind}"
        )
    if workers is not None and (isinstance(workers, bool) or workers < 1):
        raise InputError(f"workers must be an integer >= 1, got {workers!r}")
    if kind == "process":
        pool = ProcessPoolExecutor(max_workers=workers) if workers is not None else None
        try:
            yield pool
        finally:
            if pool is not None:
                pool.shutdown()
        return
    if scheduler is not None and workers is not None:
        raise InputError(
            f"--workers {workers} with --scheduler {scheduler}: the scheduler's cluster has its "
            "own workers; give one or the other"
        )
    distributed = _import_distributed()
    if scheduler is not None:
        with _remote_client(distributed, scheduler, connect_timeout_s) as client:
            yield client.get_executor(pure=False)
    else:
        with _local_client(distributed, workers or DEFAULT_DASK_WORKERS) as client:
            yield client.get_executor(pure=False)


def _import_distributed() -> Any:
    try:
        import distributed
    except ImportError as exc:
        raise InputError(
            f"--executor dask needs dask.distributed, which is not installed ({exc}): "
            f"{_INSTALL_HINT}"
        ) from None
    return distributed


def check_scheduler_address(address: str) -> str:
    """``address`` if it is a Dask address ``scheme://host:port`` with a known scheme.

    Raises
    ------
    InputError
        Malformed address (the message says what is expected).
    """
    from distributed.comm.addressing import parse_address, parse_host_port
    from distributed.comm.registry import backends

    expected = "expected scheme://host:port, e.g. tcp://127.0.0.1:8786"
    try:
        scheme, location = parse_address(address, strict=True)
    except (TypeError, ValueError):
        raise InputError(f"--scheduler {address!r}: not a Dask address; {expected}") from None
    if scheme not in backends:
        raise InputError(
            f"--scheduler {address!r}: unknown scheme {scheme!r} (known: "
            f"{', '.join(sorted(backends))}); {expected}"
        )
    if scheme in ("tcp", "tls", "ws", "wss"):
        try:
            host, port = parse_host_port(location)
        except (TypeError, ValueError):
            raise InputError(f"--scheduler {address!r}: no host:port; {expected}") from None
        if not host or not 0 < int(port) < 65536:
            raise InputError(f"--scheduler {address!r}: bad host or port; {expected}")
    return address


def _probe(address: str, timeout_s: float) -> None:
    """Open and close one comm to ``address`` (dask's handshake included), or raise
    :class:`InputError`. Done before the Client so that a failed Client never exists (its
    finaliser would print a traceback at exit)."""
    from distributed.comm import connect

    async def touch() -> None:
        comm = await connect(address, timeout=timeout_s)
        await comm.close()

    try:
        asyncio.run(touch())
    except OSError:
        raise InputError(
            f"--scheduler: cannot reach the Dask scheduler at {address} within {timeout_s:g} s"
        ) from None
    except Exception as exc:
        raise InputError(
            f"--scheduler: {address} does not answer as a Dask scheduler "
            f"({type(exc).__name__}: {exc})"
        ) from None


@contextmanager
def _remote_client(distributed: Any, address: str, timeout_s: float) -> Iterator[Any]:
    check_scheduler_address(address)
    _probe(address, timeout_s)
    try:
        client = distributed.Client(address, timeout=timeout_s, set_as_default=False)
    except OSError:
        raise InputError(
            f"--scheduler: cannot reach the Dask scheduler at {address} within {timeout_s:g} s"
        ) from None
    logger.info("connected to the Dask scheduler at %s", address)
    try:
        yield client
    finally:
        client.close()


@contextmanager
def _local_client(distributed: Any, workers: int) -> Iterator[Any]:
    cluster = distributed.LocalCluster(
        n_workers=workers,
        threads_per_worker=1,
        processes=True,
        dashboard_address=None,
        silence_logs=DASK_LOG_LEVEL,
    )
    try:
        client = distributed.Client(cluster, set_as_default=False)
        logger.info("started a Dask LocalCluster of %d worker processes", workers)
        try:
            yield client
        finally:
            client.close()
    finally:
        cluster.close()
