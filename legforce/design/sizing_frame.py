"""The sizing's frame step (issue 22, part 3): the sized tubes stiffened, by one common factor on
their diameters, until the leg frame of every stance buckles above the safety factor and every
sized segment meets it against member buckling, and in yield and local wall buckling with its
moments amplified by the frame's factor (:mod:`legforce.beams.modes`).

The frame's buckling factor grows with every segment's bending stiffness; at a fixed D/t (or
wall) each sized tube's stiffness grows with its diameter, so the least common factor is found
by Brent's method on the margin (each evaluation one buckling analysis per stance, at the
forces of the evaluation, as the stress step works at fixed forces; the fixed point re-solves).
The buckling factor must reach the safety factor times ``1 + FRAME_RTOL``: the finite
elements' estimate lies above the exact factor by less than that
(:mod:`legforce.beams.frame_buckling`). A heuristic for the least mass, like the deflection
step; where even every sized tube at the largest diameter does not reach it, the sizing is
infeasible, naming what governs.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from legforce.beams.frame_buckling import FrameBuckling, frame_buckling
from legforce.beams.modes import member_buckling_safety
from legforce.beams.structure import StanceStructure
from legforce.core.errors import InfeasibleError
from legforce.design.sizing_core import (
    SizingOptions,
    StanceFrame,
    _all_up,
    _bounds,
    _Evaluation,
    _Group,
    _Rows,
    _rows,
    _safeties,
    _sizes,
    _tube_of,
)
from legforce.sections.catalogue import TubeSize
from legforce.sections.materials import Material

__all__ = ["FRAME_RTOL", "frame_size", "frame_verified", "trial_buckling"]

#: the buckling factor must reach the safety factor times 1 + FRAME_RTOL (module notes)
FRAME_RTOL = 1e-3
#: buckling factors (and ratios) within this (relative) of each other tie: mirror-image stances'
#: factors differ by rounding, which must not decide which stance the sizing follows (else the
#: sizing differs from one machine's BLAS to another's)
TIE_RTOL = 1e-9


def _below(value: float, least: float) -> bool:
    """``value`` is below ``least`` by more than a tie (:data:`TIE_RTOL`; anything finite is
    below ``inf``)."""
    return value < least - TIE_RTOL * abs(least) if math.isfinite(least) else value < least


def _ranked(labels: list[str], buckling: dict[str, FrameBuckling]) -> list[str]:
    """``labels`` by increasing buckling factor; factors that tie (within :data:`TIE_RTOL` of
    the first of their run) kept in the order of ``labels``."""
    by_factor = sorted(labels, key=lambda k: buckling[k].factor)
    ranked: list[str] = []
    while by_factor:
        first = buckling[by_factor[0]].factor
        tied = [k for k in by_factor if not _below(first, buckling[k].factor)]
        ranked += sorted(tied, key=labels.index)
        by_factor = by_factor[len(tied) :]
    return ranked


def trial_structure(
    structure: StanceStructure,
    design: dict[str, TubeSize],
    key_of: dict[tuple[str, str], str],
    material: Material,
) -> StanceStructure:
    """``structure`` with every sized segment the tube of ``design`` (same geometry)."""
    E, G = material.E_Pa, material.G_Pa
    legs = []
    for leg in structure.legs:
        segments = []
        for segment in leg.segments:
            key = key_of.get((leg.foot, segment.name))
            if key in design:
                section = design[key].section()  # type: ignore[index]
                segment = dataclasses.replace(
                    segment,
                    EI_y=E * section.I_y_m4,
                    EI_z=E * section.I_z_m4,
                    GI_x=G * section.J_m4,
                    EA=E * section.A_m2,
                    section=section,
                    material=material,
                )
            segments.append(segment)
        legs.append(dataclasses.replace(leg, segments=tuple(segments)))
    return dataclasses.replace(structure, legs=tuple(legs))


def trial_buckling(
    frames: list[StanceFrame],
    design: dict[str, TubeSize],
    key_of: dict[tuple[str, str], str],
    material: Material,
) -> dict[str, FrameBuckling]:
    """Each stance's frame buckling with the tubes of ``design``, at the stance's forces."""
    return {
        f.label: frame_buckling(
            trial_structure(f.structure, design, key_of, material), f.forces_world, f.load_point
        )
        for f in frames
    }


def _least(
    groups: list[_Group],
    design: dict[str, TubeSize],
    buckling: dict[str, FrameBuckling],
    evaluation: _Evaluation,
    options: SizingOptions,
    labels: set[str] | None = None,
) -> tuple[float, str]:
    """The least ratio to its requirement of a frame factor (over ``S (1 + FRAME_RTOL)``) or of
    a sized group's safety (over ``S``) in member buckling, and in yield and local wall
    buckling with the moments amplified by the trial's frame factors; and what it is."""
    worst, what = math.inf, "nothing"
    for label, found in buckling.items():
        ratio = found.factor / (options.safety * (1 + FRAME_RTOL))
        if _below(ratio, worst):
            worst, what = ratio, f"frame buckling ({label}: factor {found.factor:.4g})"
    for group in groups:
        if not group.sized:
            continue
        rows = _rows(evaluation, group.key)
        if labels is not None:
            rows = _only(rows, labels)
        if not rows.stance:
            continue
        factors = np.array([buckling[label].factor for label in rows.stance])
        section = design[group.key].section()
        checks = {
            "member buckling": member_buckling_safety(
                section, options.material, rows.resultants[:, 0], factors
            ),
            "yield or local wall with second-order moments": _safeties(
                section, options.material, rows, factors
            ),
        }
        for mode, safety in checks.items():
            ratio = float(np.min(safety)) / options.safety
            if _below(ratio, worst):
                worst = ratio
                what = f"{mode} of segment {group.key} (safety {ratio * options.safety:.4g})"
    return worst, what


def _only(rows: _Rows, labels: set[str]) -> _Rows:
    """The rows of the stances ``labels``."""
    keep = np.array([label in labels for label in rows.stance], dtype=bool)
    return _Rows(
        rows.resultants[keep],
        tuple(np.array(rows.stance, dtype=object)[keep]),
        tuple(np.array(rows.foot, dtype=object)[keep]),
        rows.s_m[keep],
        rows.factors()[keep],
    )


def frame_verified(
    groups: list[_Group], design: dict[str, TubeSize], evaluation: _Evaluation,
    options: SizingOptions,
) -> bool:  # fmt: skip
    """The design's own frames (the evaluation's robot) meet the frame and member checks."""
    worst, _ = _least(groups, design, evaluation.buckling, evaluation, options)
    return worst >= 1.0


def frame_size(
    groups: list[_Group],
    design: dict[str, TubeSize],
    governed: dict[str, str],
    evaluation: _Evaluation,
    options: SizingOptions,
    key_of: dict[tuple[str, str], str],
) -> dict[str, TubeSize]:
    """``design`` with its sized tubes scaled up until the frame and member checks are met
    (module notes), ``governed`` updated; :class:`InfeasibleError` where no design within the
    bounds does.

    Each group's diameter grows as ``k`` to the power of its share of the least stance's
    buckling mode (relative to the largest): the groups that bend in the mode grow, the others
    little or not; where even the mode's groups at the largest diameter do not suffice, every
    group grows by the common factor ``k``. The least ``k`` is searched either way."""
    material = options.material
    target = 1.0 + options.band / 2

    now = trial_buckling(evaluation.frames, design, key_of, material)
    worst, _ = _least(groups, design, now, evaluation, options)
    if worst >= target:
        return design
    by_key = {g.key: g for g in groups if g.sized}
    critical = _critical_frames(evaluation.frames, now)
    for _ in range(len(evaluation.frames) + 1):
        labels = {f.label for f in critical}

        def margin(trial, frames=critical, labels=labels):
            """The margin over the critical stances only (rows of the others left out)."""
            buckling = trial_buckling(frames, trial, key_of, material)
            worst, what = _least(groups, trial, buckling, evaluation, options, labels)
            return worst, what, buckling

        if options.catalogue is not None:
            out = _catalogue_frame(by_key, design, governed, margin, options)
        else:
            out = _scaled_design(design, now, margin, by_key, key_of, options, worst, target)
        full = trial_buckling(evaluation.frames, out, key_of, material)
        if _least(groups, out, full, evaluation, options)[0] >= 1.0:
            break
        # another stance's frame governs at the new design: search again with it too
        critical = [f for f in evaluation.frames if f.label in labels or full[f.label].factor
                    <= CRITICAL_RATIO * min(b.factor for b in full.values())]  # fmt: skip
        if {f.label for f in critical} == labels:
            critical = list(evaluation.frames)
    else:  # the last search had every stance: its result is checked on every stance
        raise AssertionError("unreachable: the frame step's stances did not settle")
    for k in out:
        if out[k].outer_diameter_m > design[k].outer_diameter_m * (1 + 1e-12):
            governed[k] = "frame buckling"
    return out


def _scaled_design(design, now, margin, by_key, key_of, options: SizingOptions, worst: float,
                   target: float) -> dict[str, TubeSize]:  # fmt: skip
    """The continuous sizing's frame step (:func:`frame_size`): the least ``k`` of the mode's
    weights, else of a common factor."""
    _, hi = _bounds(options)
    what, buckling = "nothing", now
    for weights in (_mode_weights(design, now, key_of), dict.fromkeys(design, 1.0)):
        scaled = _scaling(design, weights, by_key, hi, options)
        top = max((hi / design[k].outer_diameter_m) ** (1 / w) for k, w in weights.items() if w)
        best, what, buckling = margin(scaled(top))
        if best < 1.0:
            continue  # the mode's groups at the bound do not suffice: every group grows
        if best < target:
            return scaled(top)
        factor = _least_factor(lambda k, scaled=scaled: margin(scaled(k))[0], worst, best, top,
                               target, options.band)  # fmt: skip
        return scaled(factor)
    raise _frame_infeasible(what, buckling, f"every sized tube at D {hi * 1e3:g} mm")


#: the stances re-analysed while the frame step searches: at most this many of the least factors
CRITICAL_FRAMES = 8
#: ... each within this ratio of the least
CRITICAL_RATIO = 3.0


def _critical_frames(frames: list[StanceFrame], now: dict[str, FrameBuckling]) -> list[StanceFrame]:
    """The stances whose frames buckle first at the current design: the search re-analyses
    only these, and widens the set where the result fails on another stance."""
    by_label = {f.label: f for f in frames}
    ranked = [by_label[k] for k in _ranked(list(by_label), now)]
    least = now[ranked[0].label].factor if ranked else math.inf
    return [f for f in ranked[:CRITICAL_FRAMES] if now[f.label].factor <= CRITICAL_RATIO * least]


def _mode_weights(
    design: dict[str, TubeSize], buckling: dict[str, FrameBuckling],
    key_of: dict[tuple[str, str], str],
) -> dict[str, float]:  # fmt: skip
    """Each sized group's share of the least stance's buckling mode over the largest share
    (1 for the group that bends most, 0 for a group out of the mode; all 1 where no sized
    group bends in it). Stances whose factors tie with the least (mirror images) add their
    shares: the weights do not depend on which of them rounding puts first."""
    ranked = _ranked(list(buckling), buckling)
    least = buckling[ranked[0]].factor
    shares = dict.fromkeys(design, 0.0)
    for label in ranked:
        if _below(least, buckling[label].factor):
            break
        for segment in buckling[label].segments:
            key = key_of.get((segment.foot, segment.segment))
            if key in shares:
                shares[key] += segment.share
    top = max(shares.values())
    if not top > 0:
        return dict.fromkeys(design, 1.0)
    return {k: v / top for k, v in shares.items()}


def _scaling(design, weights, by_key, hi: float, options: SizingOptions):
    """``k -> design`` with each group's diameter times ``k`` to its weight, capped at ``hi``."""

    def scaled(factor: float) -> dict[str, TubeSize]:
        return {
            k: _tube_of(by_key[k], min(factor ** weights[k] * s.outer_diameter_m, hi), options)
            for k, s in design.items()
        }

    return scaled


def _least_factor(
    ratio, at_one: float, at_top: float, top: float, target: float, band: float
) -> float:
    """The least ``k`` in ``[1, top]`` with ``ratio(k) >= target`` (``ratio`` increasing, below
    ``target`` at 1, at least ``target`` at ``top``), to within ``band / 2`` of ``target``: a
    secant on ``log ratio`` over ``log k`` (a buckling factor grows as ``k^4`` at fixed D/t),
    kept inside its bracket by bisection (in ``log k``)."""
    lo, hi = (0.0, math.log(at_one)), (math.log(top), math.log(at_top))
    goal, tolerance = math.log(target), math.log1p(band / 2)
    for _ in range(60):
        if hi[1] - goal <= tolerance or hi[0] - lo[0] < 1e-12:
            break
        slope = (hi[1] - lo[1]) / (hi[0] - lo[0]) if hi[0] > lo[0] else 4.0
        x = lo[0] + (goal + 0.5 * tolerance - lo[1]) / slope if slope > 0 else math.nan
        if not (lo[0] < x < hi[0]):
            x = 0.5 * (lo[0] + hi[0])
        value = math.log(max(ratio(math.exp(x)), 1e-300))
        if value >= goal:
            hi = (x, value)
        else:
            lo = (x, value)
    return math.exp(hi[0])


def _catalogue_frame(by_key, design, governed, margin, options: SizingOptions):
    """One catalogue step up for every sized group at a time (their next stiffer size), until
    the checks are met."""
    sizes = _sizes(options)
    design = dict(design)
    while True:
        worst, what, buckling = margin(design)
        if worst >= 1.0:
            return design
        stepped = _all_up(design, sizes)
        if stepped is None:
            raise _frame_infeasible(what, buckling, "with the catalogue's stiffest sizes")
        design = stepped
        for key in design:
            governed[key] = "frame buckling"


def _frame_infeasible(what: str, buckling: dict[str, FrameBuckling], how: str) -> InfeasibleError:
    label = _ranked(list(buckling), buckling)[0]
    mode = buckling[label].location()
    return InfeasibleError(
        f"infeasible sizing: {how}, {what} stays below the safety factor (the frame's mode, "
        f"{label}: {mode}; a segment kept as given, without a section, may govern: give it a "
        "section, a stiffer material or a lower --safety)"
    )
