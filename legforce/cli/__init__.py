"""Command-line interface: ``legforce COMMAND ...`` (or ``python cli.py``, ``python -m legforce``).

One module per command group: ``catalog`` (robots, terrains, export-urdf, schema), ``stance``
(place, solve, compare, report, stability, overturn), ``gait``, ``wmr``; ``common`` holds what
they share and ``app`` the top-level parser and the error handling.

A CLI process runs its BLAS on one thread from the start (:func:`one_blas_thread`).
"""

from __future__ import annotations

import os
import sys
from collections.abc import Sequence

__all__ = ["main", "one_blas_thread"]

#: the thread-count variables of the BLAS libraries numpy and scipy ship with (OpenBLAS) or may
#: be built against (MKL)
BLAS_THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


def one_blas_thread() -> bool:
    """Start the process's BLAS with one thread, where nothing chose otherwise; True if so.

    legforce's calls limit the BLAS to one thread anyway (:mod:`legforce.core.threads`: its
    matrices are small); a CLI process that starts with one never creates the others, whose
    waiting spins cost about a fifth of ``legforce solve ... --json``'s CPU (0.1 s of 0.6 s,
    measured 2026-12-25 on this project's 2-core machine). Only before numpy is imported (the
    variables are read when the BLAS loads) and only where the user set none of the variables;
    the process pools of ``wmr optimize`` inherit the setting with the environment. The
    per-call limit stays on: it is what holds any other BLAS (one these variables do not
    reach) to one thread.
    """
    if "numpy" in sys.modules or any(name in os.environ for name in BLAS_THREAD_VARIABLES):
        return False
    for name in BLAS_THREAD_VARIABLES:
        os.environ[name] = "1"
    return True


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI (:func:`legforce.cli.app.main`), its BLAS on one thread where it can."""
    one_blas_thread()
    from legforce.cli.app import main as run

    return run(argv)
