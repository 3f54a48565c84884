"""Safe arithmetic expressions for analytic terrains (explicit, parametric, implicit).

A terrain file gives its surface as text, e.g. ``z: "0.05*sin(2*x)*cos(3*y)"``. That text is
parsed with :func:`ast.parse` (``mode="eval"``) and the syntax tree is walked node by node. Only
these constructs are accepted:

* numeric constants (int or float; not bool, complex or strings);
* the variables the caller allows (``x, y`` for explicit, ``u, v`` for parametric, ``x, y, z``
  for implicit), the constants ``pi`` and ``e``, and the user parameters of the ``params:`` key;
* the binary operators ``+ - * / **`` and the unary operators ``+ -``;
* calls, by name and with positional arguments only, of the functions in :data:`FUNCTIONS`.

Anything else (attribute access, subscripts, lambdas, comparisons, conditionals, strings,
unknown names, keyword arguments, ...) raises :class:`~legforce.core.errors.DescriptionError` naming
the construct and listing what is allowed.

Bounds (:mod:`legforce.core.limits`): at most ``EXPRESSION_MAX_CHARS`` characters,
``EXPRESSION_MAX_NODES`` syntax-tree nodes nested at most ``EXPRESSION_MAX_DEPTH`` deep; every
first derivative at most ``EXPRESSION_MAX_GRADIENT_NODES`` sympy nodes and every second one at
most ``EXPRESSION_MAX_DERIVATIVE_NODES`` (the cost of differentiating and compiling grows with
them). Integer literals beyond 2**53 become floats (a literal beyond the float range is refused).

Real values only. An expression that sympy reduces to a non-real or infinite constant
(``sqrt(-1)``, ``log(-1)``, ``log(0)``) is refused at load, as is one whose derivatives do.
Where the expression depends on the variables its domain is checked where it is evaluated: a
value or derivative outside its real domain at the evaluated point (``sqrt(x - 100)`` at
``x = 0``) comes out of numpy as NaN (real inputs, real constants: never complex) or infinite,
and the terrain raises :class:`~legforce.core.errors.TerrainInputError`
naming the expression and the point (exit code 2 from the CLI). Sampling the domain at load
instead would refuse surfaces that are fine where the robot stands and still miss narrow bad
regions, so it is not done.

Security note: the user's string is never given to ``eval``, ``exec``, :func:`sympy.sympify` or
:func:`sympy.parse_expr` (``sympify`` uses ``eval``). The sympy expression is built directly from
the validated syntax tree, differentiated exactly with :func:`sympy.diff`, and compiled with
:func:`sympy.lambdify`. The code ``lambdify`` generates comes from sympy's printer of that
validated tree, not from the user's text.
"""

from __future__ import annotations

import ast
import keyword
import math
from collections.abc import Callable, Mapping, Sequence

import numpy as np
import sympy

from legforce.core.constants import EXPRESSION_MAX_CHARS, EXPRESSION_MAX_INTEGER_EXPONENT
from legforce.core.errors import DescriptionError
from legforce.core.limits import (
    EXPRESSION_MAX_DEPTH,
    EXPRESSION_MAX_DERIVATIVE_NODES,
    EXPRESSION_MAX_GRADIENT_NODES,
    EXPRESSION_MAX_NODES,
)

__all__ = ["CONSTANTS", "FUNCTIONS", "Expression", "parse_expression"]

#: Whitelisted function name -> (sympy function, number of positional arguments).
FUNCTIONS: dict[str, tuple[Callable[..., sympy.Expr], int]] = {
    "sin": (sympy.sin, 1),
    "cos": (sympy.cos, 1),
    "tan": (sympy.tan, 1),
    "asin": (sympy.asin, 1),
    "acos": (sympy.acos, 1),
    "atan": (sympy.atan, 1),
    "atan2": (sympy.atan2, 2),
    "sinh": (sympy.sinh, 1),
    "cosh": (sympy.cosh, 1),
    "tanh": (sympy.tanh, 1),
    "exp": (sympy.exp, 1),
    "log": (sympy.log, 1),
    "sqrt": (sympy.sqrt, 1),
    "abs": (sympy.Abs, 1),
}

#: Named constants every expression may use.
CONSTANTS: dict[str, sympy.Expr] = {"pi": sympy.pi, "e": sympy.E}

_BINARY_OPS: dict[type[ast.operator], tuple[str, Callable[[sympy.Expr, sympy.Expr], sympy.Expr]]]
_BINARY_OPS = {
    ast.Add: ("+", lambda a, b: a + b),
    ast.Sub: ("-", lambda a, b: a - b),
    ast.Mult: ("*", lambda a, b: a * b),
    ast.Div: ("/", lambda a, b: a / b),
}

_OPERATOR_SYMBOLS: dict[type[ast.AST], str] = {
    ast.FloorDiv: "//",
    ast.Mod: "%",
    ast.MatMult: "@",
    ast.BitXor: "^ (use ** for powers)",
    ast.BitAnd: "&",
    ast.BitOr: "|",
    ast.LShift: "<<",
    ast.RShift: ">>",
    ast.Invert: "~",
    ast.Not: "not",
}

_CONSTRUCT_NAMES: dict[type[ast.AST], str] = {
    ast.Attribute: "attribute access (a.b)",
    ast.Subscript: "subscripts (a[i])",
    ast.Lambda: "lambda functions",
    ast.IfExp: "conditional expressions (a if c else b)",
    ast.Compare: "comparisons (<, ==, ...)",
    ast.BoolOp: "boolean operators (and, or)",
    ast.Tuple: "tuples",
    ast.List: "lists",
    ast.Set: "sets",
    ast.Dict: "dictionaries",
    ast.ListComp: "comprehensions",
    ast.SetComp: "comprehensions",
    ast.DictComp: "comprehensions",
    ast.GeneratorExp: "generator expressions",
    ast.JoinedStr: "f-strings",
    ast.NamedExpr: "assignment expressions (:=)",
    ast.Starred: "starred arguments (*a)",
    ast.Await: "await",
    ast.Yield: "yield",
    ast.YieldFrom: "yield",
    ast.Slice: "slices",
}


#: Longest part of an expression quoted in an error message [characters].
_SHOWN_CHARS = 120


def _allowed_text(variables: Sequence[str], params: Mapping[str, float]) -> str:
    names = ", ".join(variables) or "none"
    param_text = f"the parameters {', '.join(params)}, " if params else ""
    functions = ", ".join(f"{name}()" for name in FUNCTIONS)
    return (
        f"allowed: numbers, the variables {names}, the constants pi and e, {param_text}"
        f"the operators + - * / ** and unary + -, and the functions {functions}"
    )


class _Builder:
    """Turns a validated :mod:`ast` tree into a sympy expression (one instance per parse)."""

    def __init__(
        self,
        symbols: Mapping[str, sympy.Symbol],
        params: Mapping[str, float],
        source: str,
        key_path: str,
        text: str,
    ) -> None:
        self.symbols = symbols
        self.params = params
        self.source = source
        self.key_path = key_path
        self.text = text

    def fail(self, problem: str) -> DescriptionError:
        allowed = _allowed_text(list(self.symbols), self.params)
        shown = self.text if len(self.text) <= _SHOWN_CHARS else self.text[:_SHOWN_CHARS] + "..."
        return DescriptionError(
            self.source, self.key_path, f"in expression {shown!r}: {problem}; {allowed}"
        )

    def build(self, node: ast.AST) -> sympy.Expr:
        if isinstance(node, ast.Expression):
            return self.build(node.body)
        if isinstance(node, ast.Constant):
            return self._constant(node)
        if isinstance(node, ast.Name):
            return self._name(node)
        if isinstance(node, ast.BinOp):
            return self._binary(node)
        if isinstance(node, ast.UnaryOp):
            return self._unary(node)
        if isinstance(node, ast.Call):
            return self._call(node)
        construct = _CONSTRUCT_NAMES.get(type(node), f"the construct {type(node).__name__}")
        raise self.fail(f"not allowed: {construct}")

    def _constant(self, node: ast.Constant) -> sympy.Expr:
        value = node.value
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self.fail(f"the constant {value!r} ({type(value).__name__}) is not allowed")
        if isinstance(value, int):
            if abs(value) <= 2**53:
                return sympy.Integer(value)
            try:
                return sympy.Float(float(value))
            except OverflowError:
                raise self.fail(
                    f"the integer constant of {len(str(abs(value)))} digits exceeds the float range"
                ) from None
        if not math.isfinite(value):
            raise self.fail(f"the constant {value!r} is not finite")
        return sympy.Float(value)

    def _name(self, node: ast.Name) -> sympy.Expr:
        name = node.id
        if name in self.symbols:
            return self.symbols[name]
        if name in self.params:
            return sympy.Float(self.params[name])
        if name in CONSTANTS:
            return CONSTANTS[name]
        if name in FUNCTIONS:
            raise self.fail(f"the function {name} must be called, e.g. {name}(...)")
        raise self.fail(f"unknown name {name!r}")

    def _binary(self, node: ast.BinOp) -> sympy.Expr:
        op_type = type(node.op)
        if op_type is ast.Pow:
            return self._power(self.build(node.left), self.build(node.right))
        if op_type not in _BINARY_OPS:
            symbol = _OPERATOR_SYMBOLS.get(op_type, op_type.__name__)
            raise self.fail(f"the operator {symbol} is not allowed")
        left, right = self.build(node.left), self.build(node.right)
        if op_type is ast.Div and right.is_zero:
            raise self.fail("division by zero")
        return _BINARY_OPS[op_type][1](left, right)

    def _power(self, base: sympy.Expr, exponent: sympy.Expr) -> sympy.Expr:
        """``base ** exponent`` without exact big-integer arithmetic (``9**9**9`` must not hang)."""
        if base.is_Number and exponent.is_Number:
            try:
                folded = float(base) ** float(exponent)
            except (OverflowError, ZeroDivisionError) as exc:
                raise self.fail(f"the constant power {base}**{exponent} fails ({exc})") from None
            if isinstance(folded, complex) or not math.isfinite(folded):
                raise self.fail(f"the constant power {base}**{exponent} is not a finite real")
            return sympy.Float(folded)
        if exponent.is_Integer and abs(int(exponent)) > EXPRESSION_MAX_INTEGER_EXPONENT:
            exponent = sympy.Float(int(exponent))
        return base**exponent

    def _unary(self, node: ast.UnaryOp) -> sympy.Expr:
        operand = self.build(node.operand)
        if isinstance(node.op, ast.UAdd):
            return operand
        if isinstance(node.op, ast.USub):
            return -operand
        symbol = _OPERATOR_SYMBOLS.get(type(node.op), type(node.op).__name__)
        raise self.fail(f"the operator {symbol} is not allowed")

    def _call(self, node: ast.Call) -> sympy.Expr:
        if isinstance(node.func, ast.Attribute):
            raise self.fail(f"not allowed: {_CONSTRUCT_NAMES[ast.Attribute]}")
        if not isinstance(node.func, ast.Name):
            raise self.fail("only whitelisted functions called by name are allowed")
        name = node.func.id
        if name not in FUNCTIONS:
            raise self.fail(f"the function {name!r} is not allowed")
        if node.keywords:
            raise self.fail(f"keyword arguments in {name}() are not allowed")
        function, arity = FUNCTIONS[name]
        if len(node.args) != arity:
            plural = "s" if arity != 1 else ""
            raise self.fail(f"{name}() takes {arity} argument{plural}, got {len(node.args)}")
        return function(*(self.build(arg) for arg in node.args))


def _check_params(
    params: Mapping[str, float], variables: Sequence[str], source: str, params_path: str
) -> dict[str, float]:
    checked: dict[str, float] = {}
    reserved = set(variables) | set(CONSTANTS) | set(FUNCTIONS)
    for name, value in params.items():
        where = f"{params_path}.{name}" if params_path else name
        if not isinstance(name, str) or not name.isidentifier() or keyword.iskeyword(name):
            raise DescriptionError(source, where, "a parameter name must be a plain identifier")
        if name.startswith("_"):
            raise DescriptionError(source, where, "a parameter name must not start with '_'")
        if name in reserved:
            raise DescriptionError(
                source,
                where,
                f"the parameter name {name!r} is reserved (a variable, pi, e or a function name)",
            )
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise DescriptionError(source, where, f"a parameter must be a number, got {value!r}")
        if not math.isfinite(value):
            raise DescriptionError(source, where, f"a parameter must be finite, got {value!r}")
        checked[name] = float(value)
    return checked


def parse_expression(
    text: str | float,
    variables: Sequence[str],
    params: Mapping[str, float] | None = None,
    *,
    source: str = "<expression>",
    key_path: str = "",
    params_path: str = "params",
) -> tuple[sympy.Expr, tuple[sympy.Symbol, ...]]:
    """Parse ``text`` through the whitelist into a sympy expression.

    Parameters
    ----------
    text
        The expression (a bare number is accepted too, e.g. ``zeta: 0`` in YAML).
    variables
        Names of the free variables, in argument order.
    params
        User parameters, name -> value; they are substituted as numbers.
    source, key_path
        File and key of the expression, for error messages.
    params_path
        Key path of the parameter mapping, for error messages.

    Returns
    -------
    (expression, symbols)
        The sympy expression and the real symbols of ``variables``, in order.

    Raises
    ------
    DescriptionError
        Syntax error, forbidden construct, unknown name or bad parameter.
    """
    checked = _check_params(params or {}, variables, source, params_path)
    if isinstance(text, bool) or not isinstance(text, str | int | float):
        raise DescriptionError(source, key_path, f"expected an expression string, got {text!r}")
    text = text if isinstance(text, str) else repr(text)
    if len(text) > EXPRESSION_MAX_CHARS:
        raise DescriptionError(
            source, key_path, f"the expression is longer than {EXPRESSION_MAX_CHARS} characters"
        )
    symbols = {name: sympy.Symbol(name, real=True) for name in variables}
    builder = _Builder(symbols, checked, source, key_path, text)
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except (SyntaxError, ValueError, MemoryError, RecursionError) as exc:
        reason = exc.msg if isinstance(exc, SyntaxError) else str(exc) or type(exc).__name__
        raise builder.fail(f"not a valid expression ({reason})") from None
    _check_tree(tree, builder)
    try:
        expression = builder.build(tree)
    except RecursionError:
        raise builder.fail("the expression is nested too deeply") from None
    if not isinstance(expression, sympy.Expr) or expression.has(sympy.zoo, sympy.nan):
        raise builder.fail("the expression is undefined (e.g. a constant division by zero)")
    _check_real(expression, builder, "the expression")
    return expression, tuple(symbols.values())


def _check_tree(tree: ast.AST, builder: _Builder) -> None:
    """Refuse a syntax tree with more than ``EXPRESSION_MAX_NODES`` nodes or nested deeper than
    ``EXPRESSION_MAX_DEPTH`` (walked iteratively)."""
    count, stack = 0, [(tree, 0)]
    while stack:
        node, depth = stack.pop()
        count += 1
        if depth > EXPRESSION_MAX_DEPTH:
            raise builder.fail(
                f"the expression is nested deeper than {EXPRESSION_MAX_DEPTH} levels"
            )
        if count > EXPRESSION_MAX_NODES:
            raise builder.fail(f"the expression has more than {EXPRESSION_MAX_NODES} terms")
        stack.extend((child, depth + 1) for child in ast.iter_child_nodes(node))


def _check_real(expression: sympy.Expr, builder: _Builder, what: str) -> None:
    """Refuse an expression holding the imaginary unit or an infinity (``sqrt(-1)``, ``log(0)``)."""
    if expression.has(sympy.I):
        raise builder.fail(
            f"{what} is not real (it contains the imaginary unit, e.g. from sqrt or log of a "
            "negative constant); expected a real expression"
        )
    if expression.has(sympy.oo, -sympy.oo, sympy.zoo, sympy.nan):
        raise builder.fail(f"{what} is infinite or undefined (e.g. log(0)); expected finite")


def _node_count_exceeds(expression: sympy.Expr, limit: int) -> bool:
    """Whether the sympy tree of ``expression`` has more than ``limit`` nodes (stops counting
    once over)."""
    for count, _ in enumerate(sympy.preorder_traversal(expression), start=1):
        if count > limit:
            return True
    return False


def _almost_everywhere(derivative: sympy.Expr) -> sympy.Expr:
    """Drop Dirac deltas (from differentiating ``abs`` twice): the derivative almost everywhere."""
    return derivative.replace(sympy.DiracDelta, lambda *args: sympy.S.Zero)


class Expression:
    """A whitelisted expression of a few real variables with exact first and second derivatives.

    Parameters
    ----------
    text
        The expression text, e.g. ``"0.05*sin(2*x)*cos(3*y)"``.
    variables
        Names of the variables in argument order, e.g. ``("x", "y")``.
    params
        User parameters, name -> value.
    source, key_path
        File and key of the expression, for error messages.
    params_path
        Key path of the parameter mapping, for error messages.

    Notes
    -----
    The derivatives are exact (:func:`sympy.diff`); the derivative of ``abs`` is taken almost
    everywhere (``sign``; its Dirac delta is dropped). Evaluation accepts floats or broadcastable
    arrays; the results have the broadcast shape of the arguments.
    """

    def __init__(
        self,
        text: str | float,
        variables: Sequence[str],
        params: Mapping[str, float] | None = None,
        *,
        source: str = "<expression>",
        key_path: str = "",
        params_path: str = "params",
    ) -> None:
        self.text = text if isinstance(text, str) else repr(text)
        self.variables = tuple(variables)
        self.key_path = key_path
        #: ``file: key`` of the expression, for messages about where it is evaluated
        self.origin = f"{source}: {key_path}" if key_path else source
        self.symbolic, symbols = parse_expression(
            text, self.variables, params, source=source, key_path=key_path, params_path=params_path
        )
        n = len(symbols)
        builder = _Builder(
            dict(zip(self.variables, symbols, strict=True)),
            params or {},
            source,
            key_path,
            self.text,
        )
        gradient = [
            self._derivative(self.symbolic, s, EXPRESSION_MAX_GRADIENT_NODES, builder)
            for s in symbols
        ]
        hessian = [
            [self._derivative(g, s, EXPRESSION_MAX_DERIVATIVE_NODES, builder) for s in symbols]
            for g in gradient
        ]
        self.symbolic_gradient: tuple[sympy.Expr, ...] = tuple(gradient)
        self.symbolic_hessian: tuple[tuple[sympy.Expr, ...], ...] = tuple(map(tuple, hessian))
        flat = [self.symbolic, *gradient, *(hessian[i][j] for i in range(n) for j in range(n))]
        self._n = n
        self._compiled = sympy.lambdify(symbols, flat, modules="numpy")
        self._compiled_value = sympy.lambdify(symbols, self.symbolic, modules="numpy")

    def __repr__(self) -> str:
        return f"Expression({self.text!r}, variables={self.variables!r})"

    @staticmethod
    def _derivative(
        expression: sympy.Expr, symbol: sympy.Symbol, limit: int, builder: _Builder
    ) -> sympy.Expr:
        """``d expression / d symbol`` almost everywhere, refused when its tree exceeds
        ``limit`` nodes or it is not real."""
        derivative = _almost_everywhere(sympy.diff(expression, symbol))
        if _node_count_exceeds(derivative, limit):
            raise builder.fail(
                f"the derivative with respect to {symbol} has more than {limit} terms (too costly "
                "to differentiate and compile); expected a simpler expression"
            )
        _check_real(derivative, builder, f"the derivative with respect to {symbol}")
        return derivative

    def _evaluate(
        self, function: Callable[..., object], args: Sequence[float | np.ndarray]
    ) -> tuple[object, tuple[int, ...]]:
        if len(args) != self._n:
            raise TypeError(f"{self!r} takes {self._n} arguments, got {len(args)}")
        arrays = [np.asarray(a, dtype=float) for a in args]
        shape = np.broadcast_shapes(*(a.shape for a in arrays)) if arrays else ()
        with np.errstate(all="ignore"):
            return function(*arrays), shape

    def derivatives(self, *args: float | np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Value, gradient and Hessian in one evaluation.

        Returns
        -------
        (value, gradient, hessian)
            Shapes ``S``, ``(n, *S)`` and ``(n, n, *S)`` for ``n`` variables and arguments of
            broadcast shape ``S`` (``()`` for floats).
        """
        raw, shape = self._evaluate(self._compiled, args)
        n = self._n
        if shape == ():  # fast path for one point (closest-point iterations)
            flat = np.array([float(r) for r in raw])
            return flat[0], flat[1 : 1 + n], flat[1 + n :].reshape(n, n)
        results = [np.broadcast_to(np.asarray(r, dtype=float), shape) for r in raw]
        value = results[0]
        gradient = np.stack(results[1 : 1 + n]) if n else np.empty((0, *value.shape))
        hessian = np.stack(results[1 + n :]).reshape(n, n, *value.shape)
        return value, gradient, hessian

    def value(self, *args: float | np.ndarray) -> float | np.ndarray:
        """Value of the expression; a float for float arguments, else an array of shape ``S``."""
        raw, shape = self._evaluate(self._compiled_value, args)
        if shape == ():
            return float(raw)
        return np.array(np.broadcast_to(np.asarray(raw, dtype=float), shape))

    def gradient(self, *args: float | np.ndarray) -> np.ndarray:
        """``(n, *S)`` first derivatives with respect to the variables, in order."""
        return np.array(self.derivatives(*args)[1])

    def hessian(self, *args: float | np.ndarray) -> np.ndarray:
        """``(n, n, *S)`` second derivatives with respect to the variables."""
        return np.array(self.derivatives(*args)[2])
