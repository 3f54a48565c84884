"""Wall time and peak memory of a command in a fresh process, for the benchmarks."""

from __future__ import annotations

import subprocess
import sys


def fresh_process(command: list[str], repeats: int = 3) -> tuple[float, float]:
    """Best wall time [s] and peak RSS [MB] of ``command`` over ``repeats`` runs.

    Each run goes through its own small ``python -c`` probe so that the RSS is that command's
    alone (a child's ``ru_maxrss`` also counts the image of the parent it was forked from).
    """
    probe = (
        "import resource, subprocess, time; t = time.perf_counter(); "
        f"subprocess.run({command!r}, check=True, capture_output=True); "
        "print(time.perf_counter() - t, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)"
    )
    best, peak = float("inf"), 0.0
    for _ in range(repeats):
        out = subprocess.run(
            [sys.executable, "-c", probe], check=True, capture_output=True, text=True
        )
        wall, rss_kb = out.stdout.split()
        best, peak = min(best, float(wall)), max(peak, float(rss_kb) / 1024.0)
    return best, peak
