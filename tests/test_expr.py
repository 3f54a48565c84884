"""The terrain expression whitelist: what is refused, what is computed, exact derivatives."""

from __future__ import annotations

import time

import numpy as np
import pytest

from legforce.core.errors import DescriptionError
from legforce.terrain.expr import FUNCTIONS, Expression, parse_expression

RNG_SEED = 20240611


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("__import__('os')", "the function '__import__' is not allowed"),
        ("__import__('os').system('true')", "attribute access"),
        ("x.__class__", "attribute access"),
        ("().__class__", "attribute access"),
        ("open('f')", "the function 'open' is not allowed"),
        ("lambda: 1", "lambda"),
        ("x if y else 1", "conditional expressions"),
        ("'x'", "(str) is not allowed"),
        ("b'x'", "(bytes) is not allowed"),
        ("q + x", "unknown name 'q'"),
        ("x[0]", "subscripts"),
        ("x < 1", "comparisons"),
        ("x and y", "boolean operators"),
        ("x ^ 2", "use ** for powers"),
        ("x // 2", "the operator //"),
        ("x % 2", "the operator %"),
        ("~x", "the operator ~"),
        ("not x", "the operator not"),
        ("(x, y)", "tuples"),
        ("[x for x in y]", "comprehensions"),
        ("f'{x}'", "f-strings"),
        ("(z := 1)", "assignment expressions"),
        ("True", "(bool) is not allowed"),
        ("1j", "(complex) is not allowed"),
        ("sin", "must be called"),
        ("sin(x, y)", "takes 1 argument, got 2"),
        ("atan2(x)", "takes 2 arguments, got 1"),
        ("sin(x=1)", "keyword arguments"),
        ("sin(*x)", "starred"),
        ("(lambda: 1)()", "only whitelisted functions called by name"),
        ("x; y", "not a valid expression"),
        ("x +", "not a valid expression"),
        ("1/0", "division by zero"),
        ("9**9**9", "the constant power"),
    ],
)
def test_forbidden_constructs_raise_a_description_error(text: str, expected: str) -> None:
    with pytest.raises(DescriptionError) as info:
        Expression(text, ("x", "y"), source="t.yaml", key_path="z")
    error = info.value
    assert expected in error.problem
    assert error.source == "t.yaml" and error.key_path == "z"
    # the message says what is allowed
    assert "allowed: numbers, the variables x, y" in error.problem
    assert "sin()" in error.problem


def test_variables_of_another_kind_are_unknown() -> None:
    with pytest.raises(DescriptionError, match="unknown name 'z'"):
        Expression("x + z", ("x", "y"))
    with pytest.raises(DescriptionError, match="unknown name 'x'"):
        Expression("u + x", ("u", "v"))


def test_huge_constant_exponent_does_not_hang() -> None:
    start = time.perf_counter()
    expression = Expression("x**(9**9)", ("x",))
    assert time.perf_counter() - start < 5.0
    assert expression.value(1.0) == 1.0


@pytest.mark.parametrize(
    "text",
    ["2" * 2100, "+".join(["x"] * 1100)],
)
def test_overlong_expression_is_refused(text: str) -> None:
    with pytest.raises(DescriptionError, match="longer than"):
        Expression(text, ("x",))


def test_parameter_names_are_checked() -> None:
    with pytest.raises(DescriptionError) as info:
        Expression("a*x", ("x", "y"), {"x": 1.0}, source="s", params_path="params")
    assert info.value.key_path == "params.x" and "reserved" in info.value.problem
    for bad in ("sin", "pi", "e"):
        with pytest.raises(DescriptionError, match="reserved"):
            Expression("x", ("x",), {bad: 1.0})
    with pytest.raises(DescriptionError, match="plain identifier"):
        Expression("x", ("x",), {"a b": 1.0})
    with pytest.raises(DescriptionError, match="finite"):
        Expression("x", ("x",), {"a": float("nan")})
    with pytest.raises(DescriptionError, match="must not start"):
        Expression("x", ("x",), {"__class__": 1.0})


_NUMPY_EQUIVALENTS = [
    ("0.05*sin(2*x)*cos(3*y)", lambda x, y: 0.05 * np.sin(2 * x) * np.cos(3 * y)),
    ("a*x**2 - b*y**3 + 1", lambda x, y: 0.3 * x**2 - 1.7 * y**3 + 1),
    ("-x + +y - 2/3", lambda x, y: -x + y - 2 / 3),
    ("exp(-x**2 - y**2) * tanh(x)", lambda x, y: np.exp(-(x**2) - y**2) * np.tanh(x)),
    ("sqrt(1 + x**2) + log(2 + y**2)", lambda x, y: np.sqrt(1 + x**2) + np.log(2 + y**2)),
    ("atan2(y, x) + atan(x*y)", lambda x, y: np.arctan2(y, x) + np.arctan(x * y)),
    ("asin(x/3) + acos(y/3)", lambda x, y: np.arcsin(x / 3) + np.arccos(y / 3)),
    ("sinh(x) * cosh(y) - tan(x/2)", lambda x, y: np.sinh(x) * np.cosh(y) - np.tan(x / 2)),
    ("abs(x - y)**3 + abs(y)", lambda x, y: np.abs(x - y) ** 3 + np.abs(y)),
    ("pi*e*x**0.5**2", lambda x, y: np.pi * np.e * x ** (0.5**2)),
    ("2**-1 * x", lambda x, y: 0.5 * x),
]
_PARAMS = {"a": 0.3, "b": 1.7}


@pytest.mark.parametrize(("text", "reference"), _NUMPY_EQUIVALENTS)
def test_allowed_expressions_match_numpy(text: str, reference) -> None:
    rng = np.random.default_rng(RNG_SEED)
    x, y = rng.uniform(0.1, 1.4, 20), rng.uniform(-1.4, 1.4, 20)
    expression = Expression(text, ("x", "y"), _PARAMS)
    np.testing.assert_allclose(expression.value(x, y), reference(x, y), rtol=1e-13, atol=1e-14)
    for xi, yi in zip(x[:3], y[:3], strict=True):
        value = expression.value(float(xi), float(yi))
        assert isinstance(value, float)
        assert value == pytest.approx(reference(xi, yi), rel=1e-13, abs=1e-14)


@pytest.mark.parametrize(("text", "reference"), _NUMPY_EQUIVALENTS)
def test_derivatives_match_central_differences(text: str, reference) -> None:
    rng = np.random.default_rng(RNG_SEED + 1)
    expression = Expression(text, ("x", "y"), _PARAMS)
    h = 1e-5
    for _ in range(5):
        point = np.array([rng.uniform(0.2, 1.3), rng.uniform(-1.3, 1.3)])
        if abs(point[0] - point[1]) < 0.05 or abs(point[1]) < 0.05:
            continue  # keep away from the kinks of abs
        gradient, hessian = expression.gradient(*point), expression.hessian(*point)
        for i in range(2):
            e_i = np.eye(2)[i] * h
            fd = (reference(*(point + e_i)) - reference(*(point - e_i))) / (2 * h)
            assert gradient[i] == pytest.approx(fd, rel=1e-7, abs=1e-8)
            fd_row = (expression.gradient(*(point + e_i)) - expression.gradient(*(point - e_i))) / (
                2 * h
            )
            np.testing.assert_allclose(hessian[i], fd_row, rtol=1e-6, atol=1e-7)
        np.testing.assert_allclose(hessian, hessian.T, rtol=1e-14, atol=1e-14)


def test_derivatives_of_three_variables_and_shapes() -> None:
    expression = Expression("x*y*z + z**2", ("x", "y", "z"))
    x = np.array([1.0, 2.0])
    value, gradient, hessian = expression.derivatives(x, 3.0, 0.5)
    np.testing.assert_allclose(value, x * 3.0 * 0.5 + 0.25)
    assert gradient.shape == (3, 2) and hessian.shape == (3, 3, 2)
    np.testing.assert_allclose(gradient[:, 1], [1.5, 1.0, 2.0 * 3.0 + 1.0])
    np.testing.assert_allclose(hessian[:, :, 0], [[0, 0.5, 3], [0.5, 0, 1], [3, 1, 2]])


def test_constant_expression_broadcasts() -> None:
    expression = Expression(0, ("u", "v"))
    assert expression.value(1.0, 2.0) == 0.0
    assert expression.value(np.zeros(4), 1.0).shape == (4,)
    assert expression.gradient(np.zeros(4), 1.0).shape == (2, 4)


def test_abs_derivatives_are_taken_almost_everywhere() -> None:
    expression = Expression("abs(x)", ("x",))
    assert expression.gradient(-2.0)[0] == -1.0
    assert expression.gradient(3.0)[0] == 1.0
    assert expression.hessian(3.0)[0, 0] == 0.0


def test_parameters_are_substituted() -> None:
    expression = Expression("a*x + b", ("x",), {"a": 2.0, "b": -1.0})
    assert expression.value(3.0) == 5.0
    symbolic, symbols = parse_expression("a*x", ("x",), {"a": 2.0})
    assert symbolic.free_symbols == set(symbols)


def test_whitelist_contains_only_differentiable_functions() -> None:
    # min/max and other non-smooth helpers are deliberately absent (abs is the one exception)
    assert set(FUNCTIONS) == {
        "sin",
        "cos",
        "tan",
        "asin",
        "acos",
        "atan",
        "atan2",
        "sinh",
        "cosh",
        "tanh",
        "exp",
        "log",
        "sqrt",
        "abs",
    }
