"""Every failure mode of a stance's leg segments (issue 22, part 3): the leg frame's buckling
(:mod:`legforce.beams.frame_buckling`) and each segment's modes with it
(:mod:`legforce.beams.modes`), for ``solve --json`` and the report.

A segment given by stiffnesses only (no section by shape and material) has no stresses: it is
listed as unchecked by name, and is in the frame's buckling only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from legforce.beams.frame_buckling import FrameBuckling, frame_buckling
from legforce.beams.internal import segment_forces
from legforce.beams.modes import (
    MIN_WALL_M,
    MODES,
    NOT_CHECKED,
    ModeSafeties,
    RowSections,
    least_safeties,
    local_wall_stress,
    row_safeties,
    wall_thickness,
)
from legforce.beams.structure import StanceStructure
from legforce.core.io import finite_or_none

__all__ = ["SegmentModes", "StanceModes", "stance_modes"]


@dataclass(frozen=True)
class SegmentModes:
    """One segment's safety factor in each mode (``None``: the mode is unchecked for its
    section; ``modes`` ``None``: no section by shape, every mode unchecked)."""

    foot: str
    segment: str
    modes: dict[str, float | None] | None
    governing_mode: str | None
    safety: float | None
    wall_m: float | None
    wall_ok: bool | None

    def to_dict(self) -> dict[str, object]:
        return {
            "foot": self.foot,
            "segment": self.segment,
            "checked": self.modes is not None,
            # null: never reached (inf), unless the mode is in unchecked_modes
            "modes": None
            if self.modes is None
            else {k: finite_or_none(v) if v is not None else None for k, v in self.modes.items()},
            "unchecked_modes": list(MODES)
            if self.modes is None
            else [k for k, v in self.modes.items() if v is None],
            "governing_mode": self.governing_mode,
            "safety": finite_or_none(self.safety) if self.safety is not None else None,
            "wall_m": self.wall_m,
            "wall_ok": self.wall_ok,
        }


@dataclass(frozen=True)
class StanceModes:
    """The frame's buckling and every support segment's modes."""

    frame: FrameBuckling
    segments: tuple[SegmentModes, ...]
    min_wall_m: float

    @property
    def unchecked(self) -> list[str]:
        """``LF.upper``, ...: the segments without a section by shape."""
        return [f"{s.foot}.{s.segment}" for s in self.segments if s.modes is None]

    def governing(self) -> SegmentModes | None:
        """The checked segment of least safety factor (``None``: none is checked)."""
        checked = [s for s in self.segments if s.safety is not None]
        return min(checked, key=lambda s: s.safety) if checked else None  # type: ignore[arg-type, return-value]

    def to_dict(self) -> dict[str, object]:
        worst = self.governing()
        return {
            "units": {"safety": "-", "wall_m": "m", "factor": "-"},
            "modes": list(MODES),
            "min_wall_m": self.min_wall_m,
            "frame_buckling": self.frame.to_dict(),
            "segments": [s.to_dict() for s in self.segments],
            "governing": None if worst is None else worst.to_dict(),
            "unchecked": self.unchecked,
            "not_checked": NOT_CHECKED,
        }


def _segments_safeties(checked: list, frame_factor: float, min_wall_m: float) -> list[ModeSafeties]:
    """Each checked ``(leg, segment, rows)``'s :class:`ModeSafeties`, the stations of every
    segment in one :func:`~legforce.beams.modes.row_safeties` (one bisection per mode for the
    stance)."""
    if not checked:
        return []
    parts = [RowSections.of(seg.section, seg.material, len(rows)) for _, seg, rows in checked]
    stacked = np.concatenate([rows for *_, rows in checked])
    found = row_safeties(RowSections.concatenate(parts), stacked, frame_factor)
    splits = np.cumsum([len(rows) for *_, rows in checked])[:-1]
    by_segment = {mode: np.split(values, splits) for mode, values in found.items()}
    return [
        least_safeties(
            {mode: split[k] for mode, split in by_segment.items()},
            frame_factor,
            local_wall_stress(seg.section, seg.material) is not None,
            wall_thickness(seg.section),
            min_wall_m,
        )
        for k, (_, seg, _) in enumerate(checked)
    ]


def stance_modes(
    structure: StanceStructure,
    forces_world: dict[str, np.ndarray],
    load_point: np.ndarray | None,
    min_wall_m: float = MIN_WALL_M,
) -> StanceModes:
    """The frame's buckling under the stance's foot forces and every support segment's modes
    (module notes).

    Raises
    ------
    MechanismError
        The leg frame is a mechanism (:func:`~legforce.beams.frame_buckling.frame_buckling`).
    """
    forces = np.array([forces_world[leg.foot] for leg in structure.legs], dtype=float)
    frame = frame_buckling(structure, forces, load_point)
    checked = [
        (leg, segment, segment_forces(leg.foot, segment, leg.foot_point, force).resultants)
        for leg, force in zip(structure.legs, forces, strict=True)
        for segment in leg.segments
        if segment.section is not None and segment.material is not None
    ]
    found = iter(_segments_safeties(checked, frame.factor, min_wall_m))
    out = []
    for leg in structure.legs:
        for segment in leg.segments:
            if segment.section is None or segment.material is None:
                out.append(SegmentModes(leg.foot, segment.name, None, None, None, None, None))
                continue
            modes = next(found)
            mode, safety = modes.governing
            out.append(
                SegmentModes(
                    leg.foot,
                    segment.name,
                    dict(modes.by_mode),
                    mode,
                    safety if math.isfinite(safety) else math.inf,
                    modes.wall_m,
                    modes.wall_ok,
                )
            )
    return StanceModes(frame, tuple(out), min_wall_m)
