"""Brent's method of legforce.core.roots against scipy's brentq (an independent
implementation), on closed forms and on random brackets of random smooth functions."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import brentq

from legforce.core.errors import AnalysisError
from legforce.core.roots import EPS, bracketed_root


@pytest.mark.parametrize(
    ("f", "a", "b", "root"),
    [
        (lambda x: x * x - 2.0, 0.0, 2.0, math.sqrt(2.0)),
        (lambda x: math.cos(x) - x, 0.0, 1.0, 0.7390851332151607),
        (lambda x: x**3, -1.0, 2.0, 0.0),  # a triple root: bisection carries it
        (lambda x: math.exp(x) - 1e-3, -20.0, 5.0, math.log(1e-3)),
        (lambda x: 1.0 if x > 0.3 else -1.0, 0.0, 1.0, 0.3),  # a step: the bracket shrinks on it
    ],
)
def test_closed_forms(f, a, b, root):
    found = bracketed_root(f, a, b, xtol=1e-14)
    assert abs(found - root) <= 1e-13 + 8 * EPS * abs(root)


@settings(max_examples=200, deadline=None)
@given(
    st.floats(0.1, 10.0), st.floats(-3.0, 3.0), st.floats(0.01, 5.0), st.floats(-2.0, 2.0),
    st.floats(0.1, 4.0), st.floats(0.1, 4.0),
)  # fmt: skip
def test_agrees_with_scipy_brentq(k, shift, w, c, left, right):
    """A monotone smooth function with one root in a random bracket: both methods find it to
    the tolerance they are given."""

    def f(x: float) -> float:
        # f' >= k / 2 > 0: one root, at shift
        return k * (x - shift) + 0.5 * k * c / (1.0 + abs(c)) * math.sin(w * (x - shift)) / w

    a, b = shift - left, shift + right
    ours = bracketed_root(f, a, b, xtol=1e-13, rtol=4 * EPS)
    theirs = brentq(f, a, b, xtol=1e-13, rtol=4 * EPS)
    assert abs(ours - theirs) <= 2e-13 + 8 * EPS * abs(theirs)
    assert abs(ours - shift) <= 2e-13 + 8 * EPS * abs(shift)


def test_refuses_what_does_not_bracket_a_root():
    with pytest.raises(AnalysisError, match="do not bracket"):
        bracketed_root(lambda x: x * x + 1.0, -1.0, 1.0)
    with pytest.raises(AnalysisError, match="do not bracket"):
        bracketed_root(lambda x: math.nan, -1.0, 1.0)
    assert bracketed_root(lambda x: x, 0.0, 1.0) == 0.0  # an end that is a root
