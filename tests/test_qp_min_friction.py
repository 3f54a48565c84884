"""The min-friction QP objective and the infeasibility report on stances with payloads.

Regression: on ``wavy`` with a payload, ``min-friction`` reported "infeasible, needs mu >=
1.4e-07" (its bisection halved the friction scale towards zero on a stance whose forces can all
lie along the normals, then re-solved at a scale where the solver said "infeasible") or ended in
a traceback (the re-solve returned nothing); ``closest`` shared the infeasibility report's bug.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from legforce import load_robot, load_terrain, place, solve
from legforce.core.errors import InfeasibleError
from legforce.forces import ExternalLoad, QpOptions


@pytest.fixture(scope="module")
def wavy_stance():
    return place(load_robot("hexapod"), load_terrain("wavy"))


def _qp(stance, objective: str, load: ExternalLoad | None):
    options = {"qp": QpOptions(objective=objective)}
    if load is not None:
        options["load"] = load
    return solve(stance, "qp", **options)


def _payload(fx: float, fy: float, fz: float, x: float, y: float) -> ExternalLoad:
    return ExternalLoad(force=np.array([fx, fy, fz]), point=np.array([x, y, 0.1]))


@pytest.mark.parametrize("x", [-0.35, 0.0])
def test_min_friction_is_feasible_where_min_force_is(wavy_stance, x):
    load = _payload(0.0, 0.0, -50.0, x, 0.0)
    by_force = _qp(wavy_stance, "min-force", load)
    by_friction = _qp(wavy_stance, "min-friction", load)
    weight = by_force.load.weight_N
    assert by_friction.residual.relative < 1e-6
    assert by_friction.max_friction_use <= by_force.max_friction_use + 1e-6
    # every foot force lies (almost) along its normal on this stance: no friction is needed
    assert max(f.T for f in by_friction.feet) < 1e-6 * weight
    assert by_friction.diagnostics["friction_scale"] <= 1e-6


def test_closest_objective_answers_on_a_payload_stance(wavy_stance):
    solution = _qp(wavy_stance, "closest", _payload(0.0, 0.0, -50.0, -0.35, 0.0))
    assert solution.residual.relative < 1e-6
    assert all(np.isfinite(f.N) for f in solution.feet)


@given(
    fx=st.floats(-20, 20),
    fy=st.floats(-20, 20),
    fz=st.floats(-60, 0),
    x=st.floats(-0.35, 0.35),
    y=st.floats(-0.1, 0.1),
)
def test_property_min_friction_never_worse_than_min_force(wavy_stance, fx, fy, fz, x, y):
    load = _payload(fx, fy, fz, x, y)
    try:
        by_force = _qp(wavy_stance, "min-force", load)
    except InfeasibleError:
        with pytest.raises(InfeasibleError):
            _qp(wavy_stance, "min-friction", load)
        return
    by_friction = _qp(wavy_stance, "min-friction", load)
    assert by_friction.residual.relative < 1e-6
    assert by_friction.max_friction_use <= by_force.max_friction_use * (1 + 1e-5) + 1e-6


@pytest.mark.parametrize("band_rtol", [0.0, 1e-6, 3e-5])
def test_the_friction_bracket_steps_around_an_unprovable_midpoint(monkeypatch, band_rtol):
    """Near the threshold an interior-point answer can be proved neither way: the bisection
    tries the bracket's quarter points and narrows on, to the width of that band (the code of
    commit ef3114e stopped at the first such midpoint, 1e-4 wide on a hexapod on rubble)."""
    from legforce.forces import certificate

    threshold = 3.0833500888

    def fake_verdict(scale: float) -> certificate.Verdict:
        if abs(scale - threshold) <= band_rtol * threshold:
            return certificate.Verdict(None)
        if scale > threshold:
            return certificate.Verdict(True, x=np.array([scale]), scale=scale)
        return certificate.Verdict(False, bound=1.0)

    monkeypatch.setattr(certificate, "verdict", fake_verdict)
    low, high = 3.08315433, 3.08355131  # the bracket where the old code stopped
    found = certificate._bisect(lambda s: s, low, 1.0, high, np.array([high]))
    assert found.low < threshold <= found.high
    width = found.high - found.low
    assert width <= max(certificate.SCALE_RTOL, 2.5 * band_rtol) * threshold, width
    assert found.x[0] == found.high  # the distribution proved at the bracket's top
