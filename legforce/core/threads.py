"""BLAS thread limit around legforce's small-matrix work.

legforce's hot paths factor and solve many tiny systems (the 6x6 basic system, the 12x12
flexibility matrix, Newton and Levenberg-Marquardt steps). A multi-threaded BLAS (OpenBLAS, as
numpy and scipy ship it) gains nothing on such sizes but may hand the call to its thread pool,
whose threads must first be scheduled: on a busy machine a single 6x6 solve then takes up to
milliseconds instead of microseconds (``bench/bench_threads.py``). The public entry points
(:func:`legforce.solve`, :func:`legforce.place`, ...) therefore run under
:class:`single_blas_thread`: every BLAS library loaded in the process (found by threadpoolctl)
is limited to ``CALL_LIMIT`` threads on entry and restored on return, so a program embedding
legforce keeps its own setting outside legforce's calls. Nothing is changed at import.

The limit is process-wide (BLAS thread pools are): while any Python thread is inside a limited
call the BLAS stays limited; it is restored when the last one returns. Nested limited calls
cost a counter increment. Entering an outermost call costs a few microseconds (reading and
setting each library's thread count through threadpoolctl's library controllers, found once;
``threadpoolctl.threadpool_limits`` would re-scan the loaded libraries, ~0.7 ms, on every call).

Set ``legforce.core.threads.CALL_LIMIT = None`` to leave the BLAS threads alone.
"""

from __future__ import annotations

import sys
import threading
from contextlib import ContextDecorator
from typing import Any

__all__ = ["CALL_LIMIT", "blas_libraries", "single_blas_thread"]

#: BLAS threads inside legforce's public calls (None: leave the BLAS threads alone)
CALL_LIMIT: int | None = 1

_lock = threading.Lock()
_depth = 0
_restore: list[tuple[Any, int]] = []
_libraries: list[Any] = []
#: ``len(sys.modules)`` when the BLAS libraries were last looked up (a new module may bring one)
_modules_seen = -1


def blas_libraries() -> list[Any]:
    """threadpoolctl's controllers of the BLAS libraries loaded in the process.

    Looked up again only when modules were imported since the last look-up (an extension module
    may have loaded another BLAS); a look-up costs about a millisecond.
    """
    global _libraries, _modules_seen
    if len(sys.modules) != _modules_seen:
        from threadpoolctl import ThreadpoolController

        _libraries = list(ThreadpoolController().select(user_api="blas").lib_controllers)
        _modules_seen = len(sys.modules)
    return _libraries


class single_blas_thread(ContextDecorator):  # noqa: N801 (used as a decorator, like a function)
    """Context manager and decorator: the BLAS limited to ``CALL_LIMIT`` threads inside.

    Examples
    --------
    >>> from legforce.core.threads import single_blas_thread
    >>> @single_blas_thread()
    ... def many_small_solves(): ...
    """

    def __enter__(self) -> single_blas_thread:
        global _depth
        with _lock:
            _depth += 1
            if _depth == 1 and CALL_LIMIT is not None:
                for library in blas_libraries():
                    threads = library.get_num_threads()
                    if threads is not None and threads != CALL_LIMIT:
                        library.set_num_threads(CALL_LIMIT)
                        _restore.append((library, threads))
        return self

    def __exit__(self, *exc: object) -> None:
        global _depth
        with _lock:
            _depth -= 1
            if _depth == 0:
                while _restore:
                    library, threads = _restore.pop()
                    library.set_num_threads(threads)
