"""Sole design (seed 001 8.3: the optimum shape "is chosen" by the slip and overturning
criteria; the seed gives no dimensions): evaluate soles of one family over the stance phase on
several terrains (flat, a 10 degree slope, over a step edge) and choose the one maximising the
smallest slip margin ``mu N - |T|`` with no tipping and no lift-off.

Candidates: a seeded Latin hypercube sample of the description's bounds
(``sole_design.candidates``), then a bounded Powell search (:func:`scipy.optimize.minimize`)
from the best candidate. A sole is infeasible when the foot tips, lifts off, the linkage cannot
close or the chain locks on some terrain; infeasible soles rank below every feasible one.
"""

from __future__ import annotations

import itertools
import logging
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from legforce.core.errors import DescriptionError, LegforceError
from legforce.leg.ground import ground_of_terrain
from legforce.leg.model import LegMechanism
from legforce.leg.sole import build_sole
from legforce.leg.spec import (
    CircularSoleSpec,
    FlatWithArcsSoleSpec,
    PolynomialSoleSpec,
)
from legforce.leg.step import StepResult, analyse_step
from legforce.terrain.load import load_terrain

__all__ = ["Candidate", "SoleDesign", "design_sole", "write_design"]

log = logging.getLogger(__name__)

_FAMILIES = {
    "circular": CircularSoleSpec,
    "flat_with_arcs": FlatWithArcsSoleSpec,
    "polynomial": PolynomialSoleSpec,
}
#: Score of a sole that fails on some terrain (below every feasible margin) [N].
_INFEASIBLE = -1e6
#: How far [m] each sole parameter of the chosen sole is moved to check its neighbourhood: a
#: manufacturing tolerance of a machined or moulded sole (legforce's choice).
TOLERANCE_M = 0.0005


@dataclass
class Candidate:
    """One sole evaluated: its parameters, per terrain the smallest slip margin [N] (None when
    the step could not be analysed), the flags, and the overall score."""

    params: dict[str, float]
    margins: dict[str, float | None]
    problems: list[str]
    origin: str
    results: list[StepResult] = field(default_factory=list, repr=False)

    @property
    def feasible(self) -> bool:
        return not self.problems

    @property
    def min_slip_margin(self) -> float:
        values = [m for m in self.margins.values() if m is not None]
        return min(values) if values and len(values) == len(self.margins) else float("-inf")

    @property
    def score(self) -> float:
        m = self.min_slip_margin
        if not np.isfinite(m):
            return _INFEASIBLE * 2
        return m if self.feasible else _INFEASIBLE + m

    @property
    def label(self) -> str:
        return ", ".join(f"{k} {v * 1e3:.1f} mm" for k, v in self.params.items())


@dataclass
class SoleDesign:
    family: str
    terrains: list[str]
    bounds: dict[str, tuple[float, float]]
    ranking: list[Candidate]
    evaluations: int
    #: The loading the soles were designed for: the hip load [N] (None: none) and the drives.
    hip_load_N: float | None = None
    drive_joints: tuple[str, ...] = ()
    #: The chosen sole's neighbours (every parameter ``+-`` :data:`TOLERANCE_M`, all corners,
    #: clipped to the bounds), analysed like the candidates: a sole that only works at one
    #: point is not a design.
    neighbours: list[Candidate] = field(default_factory=list)

    @property
    def neighbourhood_min_slip_margin(self) -> float:
        """Smallest slip margin [N] over the chosen sole's neighbours (``-inf``: one fails)."""
        if not self.neighbours:
            return float("nan")
        if not all(c.feasible for c in self.neighbours):
            return float("-inf")
        return min(c.min_slip_margin for c in self.neighbours)

    def table(self) -> str:
        keys = list(self.bounds)
        head = (
            ["rank"]
            + [f"{k} [mm]" for k in keys]
            + [f"{t} [N]" for t in self.terrains]
            + ["min margin [N]", "no tip/lift", "from"]
        )
        lines = [" ".join(f"{h:>14}" for h in head)]
        for i, c in enumerate(self.ranking, 1):
            cells = [str(i)] + [f"{1e3 * c.params[k]:.2f}" for k in keys]
            cells += ["-" if c.margins[t] is None else f"{c.margins[t]:.4g}" for t in self.terrains]
            cells += [f"{c.min_slip_margin:.4g}", "yes" if c.feasible else "no", c.origin]
            lines.append(" ".join(f"{x:>14}" for x in cells))
        return "\n".join(lines)

    def to_json(self) -> dict[str, Any]:
        return {
            "family": self.family,
            "terrains": self.terrains,
            "bounds": {k: list(v) for k, v in self.bounds.items()},
            "evaluations": self.evaluations,
            "hip_load_N": self.hip_load_N,
            "drive_joints": list(self.drive_joints),
            "chosen": self.ranking[0].params,
            "chosen_min_slip_margin_N": self.ranking[0].min_slip_margin
            if np.isfinite(self.ranking[0].min_slip_margin)
            else None,
            "chosen_feasible": self.ranking[0].feasible,
            "neighbourhood": {
                "tolerance_m": TOLERANCE_M,
                "soles": len(self.neighbours),
                "all_feasible": all(c.feasible for c in self.neighbours),
                "min_slip_margin_N": self.neighbourhood_min_slip_margin
                if np.isfinite(self.neighbourhood_min_slip_margin)
                else None,
            },
            "ranking": [
                {
                    "params_m": c.params,
                    "min_slip_margin_N": c.min_slip_margin
                    if np.isfinite(c.min_slip_margin)
                    else None,
                    "per_terrain_min_slip_margin_N": c.margins,
                    "feasible": c.feasible,
                    "problems": c.problems,
                    "origin": c.origin,
                }
                for c in self.ranking
            ],
        }


def _check_bounds(leg: LegMechanism) -> tuple[str, dict[str, tuple[float, float]], dict]:
    design = leg.spec.sole_design
    if design is None:
        raise DescriptionError(leg.source, "sole_design", "missing: the family and its bounds")
    model = _FAMILIES[design.family]
    base = leg.spec.foot.sole
    numeric = [
        n for n, f in model.model_fields.items() if f.annotation in (float,) or n != "family"
    ]
    for name, (lo, hi) in design.bounds.items():
        if name not in model.model_fields or name == "family":
            raise DescriptionError(
                leg.source,
                f"sole_design.bounds.{name}",
                f"not a parameter of the {design.family} family (expected one of: "
                f"{', '.join(numeric)})",
            )
        if not lo < hi:
            raise DescriptionError(
                leg.source, f"sole_design.bounds.{name}", f"need low < high, got [{lo}, {hi}]"
            )
    if base.family != design.family:
        raise DescriptionError(
            leg.source,
            "sole_design.family",
            f"{design.family} differs from foot.sole's {base.family}: the parameters not "
            "bounded are taken from foot.sole, so the families must match",
        )
    return design.family, dict(design.bounds), base.model_dump()


def _evaluate(leg, grounds: dict, base, params, origin) -> Candidate:
    """One sole on every ground (``grounds``: the description's terrain entry -> its ground;
    the margins are keyed by the entry, as the table's and the CSV's columns are)."""
    margins: dict[str, float | None] = dict.fromkeys(grounds)
    problems: list[str] = []
    try:
        spec = _FAMILIES[base["family"]].model_validate({**base, **params})
        sole = build_sole(spec, leg.source)
    except (DescriptionError, ValueError) as exc:
        return Candidate(params, margins, [f"invalid sole ({exc})"], origin)
    lo, hi = sole.lam_range
    candidate_leg = leg.with_sole(sole, float(np.clip(leg.lam_start, lo, hi)))
    results = []
    for entry, g in grounds.items():
        try:
            r = analyse_step(candidate_leg, g)
        except LegforceError as exc:
            problems.append(f"{entry}: {str(exc).split(': ', 1)[-1]}")
            continue
        margins[entry] = float(np.min(r.slip_margin))
        if np.any(r.tips):
            problems.append(f"{entry}: tips")
        if np.any(r.lifts_off):
            problems.append(f"{entry}: lifts off")
        results.append(r)
    return Candidate(params, margins, problems, origin, results)


def design_sole(leg: LegMechanism, seed: int = 0) -> SoleDesign:
    """Rank soles of the description's ``sole_design`` family by their smallest slip margin."""
    from scipy.optimize import minimize
    from scipy.stats import qmc

    family, bounds, base = _check_bounds(leg)
    names = list(bounds)
    lo = np.array([bounds[n][0] for n in names])
    hi = np.array([bounds[n][1] for n in names])
    terrains = list(leg.spec.sole_design.terrains)  # type: ignore[union-attr]
    grounds = {t: ground_of_terrain(load_terrain(t)) for t in terrains}
    count = leg.spec.sole_design.candidates  # type: ignore[union-attr]
    sample = qmc.LatinHypercube(len(names), seed=seed).random(count)
    evaluated: list[Candidate] = [
        _evaluate(leg, grounds, base, {n: base[n] for n in names}, "description")
    ]
    for row in qmc.scale(sample, lo, hi):
        evaluated.append(
            _evaluate(leg, grounds, base, dict(zip(names, map(float, row), strict=True)), "sample")
        )
    best = max(evaluated, key=lambda c: c.score)
    span = hi - lo

    def objective(u: np.ndarray) -> float:
        params = dict(zip(names, map(float, lo + np.clip(u, 0.0, 1.0) * span), strict=True))
        c = _evaluate(leg, grounds, base, params, "optimum")
        evaluated.append(c)
        return -c.score

    start = (np.array([best.params[n] for n in names]) - lo) / span
    minimize(
        objective,
        start,
        method="Powell",
        bounds=[(0.0, 1.0)] * len(names),
        options={"xtol": 1e-3, "ftol": 1e-6, "maxfev": 60},
    )
    optimum = max(
        (c for c in evaluated if c.origin == "optimum"), key=lambda c: c.score, default=None
    )
    shown = [c for c in evaluated if c.origin != "optimum"]
    if optimum is not None:
        shown.append(optimum)
    ranking = sorted(shown, key=lambda c: c.score, reverse=True)
    chosen = ranking[0].params
    neighbours = [
        _evaluate(leg, grounds, base, params, "neighbour")
        for params in _neighbourhood(chosen, bounds, TOLERANCE_M)
    ]
    log.info("sole design: %d evaluations", len(evaluated) + len(neighbours))
    return SoleDesign(
        family,
        terrains,
        bounds,
        ranking,
        len(evaluated),
        leg.hip_load_N,
        leg.drive_joints,
        neighbours,
    )


def _neighbourhood(
    params: dict[str, float], bounds: dict[str, tuple[float, float]], tolerance_m: float
) -> list[dict[str, float]]:
    """Every corner of the box ``params +- tolerance_m`` (each parameter clipped to its bounds;
    corners that clipping merges with ``params`` itself left out)."""
    corners = []
    for signs in itertools.product((-1.0, 1.0), repeat=len(params)):
        corner = {
            k: float(np.clip(v + s * tolerance_m, *bounds[k]))
            for (k, v), s in zip(params.items(), signs, strict=True)
        }
        if corner != params and corner not in corners:
            corners.append(corner)
    return corners


def write_design(design: SoleDesign, folder: Path) -> None:
    """``sole_design.json``, ``sole_ranking.csv`` and ``sole_margins.png`` (slip margins over
    the step for the best and the worst analysable soles) into ``folder``."""
    from legforce.core.io import save_figure_atomic, to_json, write_atomic
    from legforce.core.text import csv_text
    from legforce.leg.plots import margins_figure

    folder.mkdir(parents=True, exist_ok=True)
    write_atomic(folder / "sole_design.json", to_json(design.to_json()))
    keys = list(design.bounds)
    header = ["rank", *(f"{k} [m]" for k in keys), *(f"{t} [N]" for t in design.terrains)]
    rows = [[*header, "min_slip_margin [N]", "feasible", "from"]]
    for i, c in enumerate(design.ranking, 1):
        cells = [str(i), *(f"{c.params[k]:.6g}" for k in keys)]
        cells += ["" if c.margins[t] is None else f"{c.margins[t]:.6g}" for t in design.terrains]
        cells += [f"{c.min_slip_margin:.6g}", str(c.feasible).lower(), c.origin]
        rows.append(cells)
    write_atomic(folder / "sole_ranking.csv", csv_text(rows))
    complete = [c for c in design.ranking if len(c.results) == len(design.terrains)]
    shown = {}
    if complete:
        shown[f"best: {complete[0].label}"] = complete[0].results
        if len(complete) > 1:
            shown[f"worst: {complete[-1].label}"] = complete[-1].results
        save_figure_atomic(margins_figure(shown), folder / "sole_margins.png")
    else:
        from legforce.core.plotting import pyplot

        fig = pyplot().figure()
        fig.text(0.1, 0.5, "no sole could be analysed on every terrain")
        save_figure_atomic(fig, folder / "sole_margins.png")
