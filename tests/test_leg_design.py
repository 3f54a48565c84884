"""Sole design: the ranking, the chosen sole re-analysed independently, the files written."""

from __future__ import annotations

import json

import numpy as np
import pytest

from legforce.core.errors import DescriptionError
from legforce.leg.design import design_sole, write_design
from legforce.leg.model import leg_from_dict
from legforce.leg.sole import build_sole
from legforce.leg.spec import CircularSoleSpec
from legforce.leg.step import analyse_step
from tests.leg_fixtures import ground, leg_data


@pytest.fixture(scope="module")
def design():
    data = leg_data()
    data["sole_design"]["candidates"] = 4
    data["step"]["instants"] = 31
    return leg_from_dict(data), design_sole(leg_from_dict(data))


def test_ranking_is_ordered_and_the_choice_re_analyses(design, tmp_path):
    leg, result = design
    scores = [c.score for c in result.ranking]
    assert scores == sorted(scores, reverse=True)
    best = result.ranking[0]
    assert best.feasible
    lo_hi = result.bounds
    for name, value in best.params.items():
        assert lo_hi[name][0] <= value <= lo_hi[name][1]
    # independent re-analysis of the chosen sole, terrain by terrain
    spec = CircularSoleSpec.model_validate({**leg.spec.foot.sole.model_dump(), **best.params})
    chosen = leg.with_sole(build_sole(spec, "<test>"))
    margins = [np.min(analyse_step(chosen, ground(t)).slip_margin) for t in result.terrains]
    assert min(margins) == pytest.approx(best.min_slip_margin, rel=1e-12)
    # the optimiser does at least as well as every sample
    assert best.min_slip_margin >= max(
        c.min_slip_margin for c in result.ranking if c.feasible and c.origin != "optimum"
    )
    write_design(result, tmp_path)
    assert {p.name for p in tmp_path.iterdir()} == {
        "sole_design.json",
        "sole_ranking.csv",
        "sole_margins.png",
    }
    data = json.loads((tmp_path / "sole_design.json").read_text())
    assert data["hip_load_N"] == 49.05 and data["drive_joints"] == ["A", "B"]
    assert data["chosen"] == best.params


def test_bounds_must_name_the_family_parameters():
    data = leg_data()
    data["sole_design"]["bounds"] = {"diameter": [0.1, 0.2]}
    with pytest.raises(DescriptionError, match=r"sole_design\.bounds\.diameter"):
        design_sole(leg_from_dict(data))


def test_the_chosen_soles_neighbourhood_is_analysed_independently(design):
    """Each corner of the box +-0.5 mm around the chosen sole, re-analysed terrain by terrain,
    gives the recorded neighbourhood minimum."""
    from legforce.leg.design import TOLERANCE_M

    leg, result = design
    best = result.ranking[0].params
    assert len(result.neighbours) == 2 ** len(best) or any(
        v in result.bounds[k]
        for k, v in best.items()  # a parameter at its bound: fewer corners
    )
    margins = []
    for neighbour in result.neighbours:
        corner = neighbour.params
        assert all(
            abs(corner[k] - best[k]) == pytest.approx(TOLERANCE_M, rel=1e-9)
            or corner[k] in result.bounds[k]
            for k in best
        )
        spec = CircularSoleSpec.model_validate({**leg.spec.foot.sole.model_dump(), **corner})
        moved = leg.with_sole(build_sole(spec, "<test>"))
        margins += [np.min(analyse_step(moved, ground(t)).slip_margin) for t in result.terrains]
    assert min(margins) == pytest.approx(result.neighbourhood_min_slip_margin, rel=1e-12)
