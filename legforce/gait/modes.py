"""Every failure mode over a gait (issue 22, part 3; ``gait --modes``): each instant's leg-frame
buckling factor and its governing segment and mode (:mod:`legforce.beams.stance_modes`), and
the least of both over the gait. About one buckling analysis per instant (10-30 ms each)."""

from __future__ import annotations

import numpy as np

from legforce.beams.frame_buckling import load_point
from legforce.beams.modes import NOT_CHECKED
from legforce.beams.stance_modes import stance_modes
from legforce.beams.structure import build_structure
from legforce.core.errors import LegforceError
from legforce.core.io import finite_or_none
from legforce.forces import stance_load
from legforce.gait.instant import GaitInstant

__all__ = ["gait_modes"]


def _instant(instant: GaitInstant) -> dict[str, object]:
    """One instant's frame factor, mode and governing segment (or why there are none)."""
    row: dict[str, object] = {"time": instant.time}
    if instant.failure or instant.placement is None:
        return row | {"status": "failed"}
    try:
        structure = build_structure(instant.placement)
        forces = {k: np.asarray(v, dtype=float) for k, v in instant.forces_world_N.items()}
        found = stance_modes(structure, forces, load_point(stance_load(instant.placement)))
    except LegforceError as exc:
        return row | {"status": "unavailable", "reason": str(exc)}
    worst = found.governing()
    return row | {
        "status": "ok",
        "frame_buckling_factor": finite_or_none(found.frame.factor),
        "mode": found.frame.location(),
        "governing": None if worst is None else worst.to_dict(),
    }


def gait_modes(instants: list[GaitInstant]) -> dict[str, object]:
    """gait.json's ``failure_modes``: per instant (:func:`_instant`), the least frame factor
    and the least safety factor over the gait, each with its time."""
    rows = [_instant(i) for i in instants]
    ok = [r for r in rows if r["status"] == "ok"]
    factors = [(r["frame_buckling_factor"], r["time"]) for r in ok
               if r["frame_buckling_factor"] is not None]  # fmt: skip
    safeties = [(r["governing"]["safety"], r["time"], r["governing"]) for r in ok  # type: ignore[index]
                if r["governing"] is not None and r["governing"]["safety"] is not None]  # type: ignore[index]  # fmt: skip
    least_factor = min(factors, key=lambda f: f[0]) if factors else None  # type: ignore[arg-type, return-value]
    least_safety = min(safeties, key=lambda s: s[0]) if safeties else None  # type: ignore[arg-type, return-value]
    return {
        "instants": rows,
        "least_frame_buckling": None
        if least_factor is None
        else {"factor": least_factor[0], "time": least_factor[1]},
        "least_safety": None
        if least_safety is None
        else {"time": least_safety[1], **least_safety[2]},
        "not_checked": NOT_CHECKED,
        "units": {"frame_buckling_factor": "-", "safety": "-", "time": "s"},
    }


def modes_text(document: dict[str, object]) -> str:
    """One line for the command's summary."""
    factor, safety = document["least_frame_buckling"], document["least_safety"]
    parts = []
    if factor is not None:
        parts.append(f"least frame buckling factor {factor['factor']:.4g} at "  # type: ignore[index]
                     f"t = {factor['time']:.4g} s")  # type: ignore[index]  # fmt: skip
    if safety is not None:
        parts.append(f"least safety {safety['safety']:.4g} ({safety['foot']}.{safety['segment']} "  # type: ignore[index]
                     f"{safety['governing_mode']} at t = {safety['time']:.4g} s)")  # type: ignore[index]  # fmt: skip
    return "; ".join(parts) if parts else "no failure mode computed"
