"""The sizing's deflection step: the sized tubes stiffened until every support foot deflects at
most the limit (:mod:`legforce.design.sizing`'s module notes, "Deflection")."""

from __future__ import annotations

from legforce.core.errors import InfeasibleError
from legforce.core.roots import bracketed_root
from legforce.design.sizing_core import (
    SizingOptions,
    _all_up,
    _bounds,
    _deflections,
    _Evaluation,
    _flex_of,
    _Foot,
    _Group,
    _sizes,
    _tube_of,
)
from legforce.sections.catalogue import TubeSize


def _deflection_size(
    groups: list[_Group],
    design: dict[str, TubeSize],
    governed: dict[str, str],
    evaluation: _Evaluation,
    options: SizingOptions,
) -> dict[str, TubeSize]:
    """``design`` stiffened until every support foot deflects at most the limit (module
    notes), ``governed`` updated; :class:`InfeasibleError` where no design within the bounds
    does."""
    limit = options.max_deflection_m
    if limit is None:
        return design
    worst, _ = _deflections(evaluation, _flex_of(design, options.material))
    if worst <= limit:
        return design
    by_key = {g.key: g for g in groups if g.sized}
    if options.catalogue is not None:
        return _catalogue_stiffen(by_key, design, governed, evaluation, options)
    _, hi = _bounds(options)
    target = limit * (1 - options.band / 2)

    def scaled(factor: float) -> dict[str, TubeSize]:
        return {
            k: _tube_of(by_key[k], min(factor * s.outer_diameter_m, hi), options)
            for k, s in design.items()
        }

    def excess(factor: float) -> float:
        return _deflections(evaluation, _flex_of(scaled(factor), options.material))[0] - target

    top = hi / min(s.outer_diameter_m for s in design.values())
    least, foot = _deflections(evaluation, _flex_of(scaled(top), options.material))
    if least > limit:
        raise _deflection_infeasible(least, foot, options, f"every sized tube at D {hi * 1e3:g} mm")
    factor = top if excess(top) > 0 else bracketed_root(excess, 1.0, top, xtol=1e-12, rtol=1e-12)
    out = scaled(float(factor))
    for k in out:
        if out[k].outer_diameter_m > design[k].outer_diameter_m * (1 + 1e-12):
            governed[k] = "deflection"
    return out


def _deflection_infeasible(
    least: float, foot: _Foot | None, options: SizingOptions, how: str
) -> InfeasibleError:
    where = "" if foot is None else f" ({foot.stance}, foot {foot.foot})"
    return InfeasibleError(
        f"infeasible sizing: no sizing keeps the feet within {options.max_deflection_m:g} m of "
        f"their hips: {how} the largest deflection is {least:.4g} m{where}"
    )


def _catalogue_stiffen(
    by_key: dict[str, _Group],
    design: dict[str, TubeSize],
    governed: dict[str, str],
    evaluation: _Evaluation,
    options: SizingOptions,
) -> dict[str, TubeSize]:
    """One catalogue step up at a time (the group whose step removes the most deflection per
    kilogram added), until the limit is met."""
    assert options.catalogue is not None and options.max_deflection_m is not None
    sizes, material = _sizes(options), options.material  # walls at least the least wall
    design = dict(design)
    rho = material.density_kg_m3
    while True:
        worst, foot = _deflections(evaluation, _flex_of(design, material))
        if worst <= options.max_deflection_m:
            return design
        best = None
        for key, size in design.items():
            stiffer = [s for s in sizes if s.section().I_y_m4 > size.section().I_y_m4]
            if not stiffer:
                continue
            step = min(stiffer, key=lambda s: (s.area_m2, -s.outer_diameter_m))
            trial = {**design, key: step}
            after, _ = _deflections(evaluation, _flex_of(trial, material))
            length = sum(m.length_m for m in by_key[key].members)
            added = max(rho * (step.area_m2 - size.area_m2) * length, 1e-12)
            score = (worst - after) / added
            if best is None or score > best[0]:
                best = (score, key, step)
        if best is not None and best[0] > 0:
            _, key, step = best
            design[key] = step
            governed[key] = "deflection"
            continue
        # no single step helps (two groups' deflections partly cancel): every group one up
        stepped = _all_up(design, sizes)
        if stepped is None:
            raise _deflection_infeasible(
                worst, foot, options, "with the catalogue's stiffest sizes"
            )
        design = stepped
        for key in design:
            governed[key] = "deflection"
