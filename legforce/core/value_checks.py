"""The checks of one value of a description (numbers, strings, literals, sequences,
mappings, unions) and the problems they find, for :mod:`legforce.core.validation`.

A check is ``check(value, loc, errors, strict) -> value``: the validated value, or
:data:`FAIL` with its problems appended to ``errors`` as dicts (``loc`` the key path as a tuple,
``type``, ``msg`` and ``input``, the value found), worded as pydantic worded them (which
legforce used before, and whose wording the descriptions' messages build on).
"""

from __future__ import annotations

import math
import typing
from collections.abc import Callable
from typing import Any

__all__ = [
    "FAIL",
    "NONE_TYPE",
    "SCALARS",
    "AfterValidator",
    "BeforeValidator",
    "Check",
    "ValidationError",
    "WrapValidator",
    "bounded",
    "check_any",
    "error",
    "literal",
    "mapping",
    "nullable",
    "raised",
    "sequence",
    "union",
    "with_validators",
]

FAIL: Any = type("_Fail", (), {"__repr__": lambda self: "<invalid>"})()
NONE_TYPE = type(None)
_TRUE = {"true", "yes", "on", "1", "t", "y"}
_FALSE = {"false", "no", "off", "0", "f", "n"}


class AfterValidator:
    """``Annotated[X, AfterValidator(f)]``: ``f(value)`` after ``X``'s checks, returning the value
    (a ``ValueError`` is the problem)."""

    def __init__(self, func: Callable[[Any], Any]) -> None:
        self.func = func


class BeforeValidator(AfterValidator):
    """``Annotated[X, BeforeValidator(f)]``: ``f(raw)`` before ``X``'s checks."""


class WrapValidator(AfterValidator):
    """``Annotated[X, WrapValidator(f)]``: ``f(raw, handler)``, ``handler`` ``X``'s checks."""


# -- errors ------------------------------------------------------------------------------------
class ValidationError(ValueError):
    """Every problem of one validation: :meth:`errors` lists them as dicts with ``loc`` (the key
    path as a tuple of keys and indices), ``type``, ``msg`` and ``input`` (the value found)."""

    def __init__(self, title: str, errors: list[dict[str, Any]]) -> None:
        self.title = title
        self._errors = errors
        lines = [f"{len(errors)} validation error{'s' if len(errors) != 1 else ''} for {title}"]
        for problem in errors:
            lines.append(".".join(str(p) for p in problem["loc"]) or "(top level)")
            lines.append(f"  {problem['msg']}")
        super().__init__("\n".join(lines))

    def errors(self) -> list[dict[str, Any]]:
        return list(self._errors)


def error(errors: list, loc: tuple, kind: str, msg: str, value: Any) -> Any:
    errors.append({"loc": loc, "type": kind, "msg": msg, "input": value})
    return FAIL


def raised(errors: list, loc: tuple, exc: Exception, value: Any) -> Any:
    """A validator's exception: a nested ValidationError's problems under ``loc``, else its
    text as the problem at ``loc``."""
    if isinstance(exc, ValidationError):
        for problem in exc.errors():
            errors.append({**problem, "loc": loc + tuple(problem["loc"])})
        return FAIL
    kind = "assertion_error" if isinstance(exc, AssertionError) else "value_error"
    prefix = "Assertion failed, " if kind == "assertion_error" else "Value error, "
    return error(errors, loc, kind, prefix + str(exc), value)


def _number_text(value: float) -> str:
    """A constraint's bound as pydantic printed it (``100.0`` as ``100``)."""
    if isinstance(value, float) and value.is_integer() and abs(value) < 1e16:
        return str(int(value))
    return str(value)


# -- checks of one type ------------------------------------------------------------------------
Check = Callable[[Any, tuple, list, bool], Any]
# (value, location, errors, strict) -> the validated value or FAIL (the problem appended)


def _check_float(value: Any, loc: tuple, errors: list, strict: bool) -> Any:
    if isinstance(value, bool):
        if strict:
            return error(errors, loc, "float_type", "Input should be a valid number", value)
        return float(value)
    if isinstance(value, int | float):
        return float(value)
    if not strict and isinstance(value, str):
        try:
            return float(value.strip())
        except ValueError:
            pass
        kind, msg = "float_parsing", "Input should be a valid number, unable to parse string"
        return error(errors, loc, kind, msg + " as a number", value)
    return error(errors, loc, "float_type", "Input should be a valid number", value)


def _check_int(value: Any, loc: tuple, errors: list, strict: bool) -> Any:
    if isinstance(value, int) and not (strict and isinstance(value, bool)):
        return int(value)
    if not strict and isinstance(value, float):
        if value.is_integer():
            return int(value)
        msg = "Input should be a valid integer, got a number with a fractional part"
        return error(errors, loc, "int_from_float", msg, value)
    if not strict and isinstance(value, str):
        try:
            return int(value.strip())
        except ValueError:
            msg = "Input should be a valid integer, unable to parse string as an integer"
            return error(errors, loc, "int_parsing", msg, value)
    return error(errors, loc, "int_type", "Input should be a valid integer", value)


def _check_bool(value: Any, loc: tuple, errors: list, strict: bool) -> Any:
    if isinstance(value, bool):
        return value
    if not strict:
        if isinstance(value, int) and value in (0, 1):
            return bool(value)
        if isinstance(value, str) and value.strip().lower() in _TRUE | _FALSE:
            return value.strip().lower() in _TRUE
        msg = "Input should be a valid boolean, unable to interpret input"
        return error(errors, loc, "bool_parsing", msg, value)
    return error(errors, loc, "bool_type", "Input should be a valid boolean", value)


def _check_str(value: Any, loc: tuple, errors: list, strict: bool) -> Any:
    if isinstance(value, str):
        return value
    return error(errors, loc, "string_type", "Input should be a valid string", value)


def _check_none(value: Any, loc: tuple, errors: list, strict: bool) -> Any:
    if value is None:
        return None
    return error(errors, loc, "none_required", "Input should be None", value)


def check_any(value: Any, loc: tuple, errors: list, strict: bool) -> Any:
    return value


SCALARS: dict[Any, Check] = {
    float: _check_float,
    int: _check_int,
    bool: _check_bool,
    str: _check_str,
    NONE_TYPE: _check_none,
    None: _check_none,
    Any: check_any,
    object: check_any,
}


def bounded(check: Check, info: Any) -> Check:
    """``check`` and the field's numeric bounds, length bounds and finiteness."""
    bounds = [
        (info.gt, "greater_than", "greater than", lambda v, b: v > b),
        (info.ge, "greater_than_equal", "greater than or equal to", lambda v, b: v >= b),
        (info.lt, "less_than", "less than", lambda v, b: v < b),
        (info.le, "less_than_equal", "less than or equal to", lambda v, b: v <= b),
    ]
    bounds = [b for b in bounds if b[0] is not None]
    finite = info.allow_inf_nan is False
    lengths = info.min_length is not None or info.max_length is not None

    def bounded(value: Any, loc: tuple, errors: list, strict: bool) -> Any:
        out = check(value, loc, errors, strict)
        if out is FAIL or out is None:
            return out
        if isinstance(out, float) and not math.isfinite(out) and (finite or math.isnan(out)):
            return error(errors, loc, "finite_number", "Input should be a finite number", out)
        for bound, kind, text, ok in bounds:
            if isinstance(out, int | float) and not ok(out, bound):
                msg = f"Input should be {text} {_number_text(bound)}"
                return error(errors, loc, kind, msg, value)
        if lengths:
            return _length(out, info, loc, errors, value)
        return out

    return bounded


def _length(out: Any, info: Any, loc: tuple, errors: list, value: Any) -> Any:
    n = len(out)
    what = "String" if isinstance(out, str) else type(out).__name__.capitalize()
    unit = "character" if isinstance(out, str) else "item"
    tail = "" if isinstance(out, str) else " after validation"
    low, high = info.min_length, info.max_length
    if low is not None and n < low:
        got = "" if isinstance(out, str) else f", not {n}"
        msg = f"{what} should have at least {low} {unit}{'s' if low != 1 else ''}{tail}{got}"
        kind = "string_too_short" if isinstance(out, str) else "too_short"
        return error(errors, loc, kind, msg, value)
    if high is not None and n > high:
        got = "" if isinstance(out, str) else f", not {n}"
        msg = f"{what} should have at most {high} {unit}{'s' if high != 1 else ''}{tail}{got}"
        kind = "string_too_long" if isinstance(out, str) else "too_long"
        return error(errors, loc, kind, msg, value)
    return out


def literal(choices: tuple) -> Check:
    shown = [repr(c) for c in choices]
    expected = shown[0] if len(shown) == 1 else ", ".join(shown[:-1]) + " or " + shown[-1]

    def check(value: Any, loc: tuple, errors: list, strict: bool) -> Any:
        for choice in choices:
            if value == choice and type(value) is type(choice):
                return choice
        return error(errors, loc, "literal_error", f"Input should be {expected}", value)

    return check


def sequence(item: Check | None, fixed: list[Check] | None, kind: str) -> Check:
    """A list, tuple or set from a YAML list (or a tuple, set or frozenset)."""
    label = {"list": "list", "tuple": "tuple", "set": "set"}[kind]
    build = {"list": list, "tuple": tuple, "set": set}[kind]

    def check(value: Any, loc: tuple, errors: list, strict: bool) -> Any:
        if not isinstance(value, list | tuple | set | frozenset) or (
            kind != "set" and isinstance(value, set | frozenset)
        ):
            msg = f"Input should be a valid {label}"
            return error(errors, loc, f"{label}_type", msg, value)
        items = list(value)
        if fixed is not None:
            if len(items) > len(fixed):
                msg = f"Tuple should have at most {len(fixed)} items after validation, not "
                return error(errors, loc, "too_long", msg + str(len(items)), value)
            checks = fixed
        else:
            checks = [item] * len(items)  # type: ignore[list-item]
        out, failed = [], False
        for k, (check_k, entry) in enumerate(zip(checks, items, strict=False)):
            got = check_k(entry, (*loc, k), errors, strict)
            failed = failed or got is FAIL
            out.append(got)
        if fixed is not None:
            for k in range(len(items), len(fixed)):
                error(errors, (*loc, k), "missing", "Field required", value)
                failed = True
        return FAIL if failed else build(out)

    return check


def mapping(key: Check, val: Check) -> Check:
    def check(value: Any, loc: tuple, errors: list, strict: bool) -> Any:
        if not isinstance(value, dict):
            return error(errors, loc, "dict_type", "Input should be a valid dictionary", value)
        out, failed = {}, False
        for k, v in value.items():
            k2 = key(k, (*loc, k), errors, strict)
            v2 = val(v, (*loc, k), errors, strict)
            failed = failed or k2 is FAIL or v2 is FAIL
            if not failed:
                out[k2] = v2
        return FAIL if failed else out

    return check


def union(members: list[tuple[Any, Check]], left_to_right: bool) -> Check:
    """The first member that takes the value: strictly first, then leniently (pydantic's
    "smart" mode, near enough for these files); ``left_to_right``: in order, leniently."""

    def check(value: Any, loc: tuple, errors: list, strict: bool) -> Any:
        passes = [strict] if (strict or left_to_right) else [True, False]
        for strictly in passes:
            for _, member in members:
                trial: list = []
                got = member(value, loc, trial, strictly)
                if got is not FAIL:
                    return got
        for tp, member in members:  # none takes it: each member's problems, tagged
            trial = []
            member(value, loc, trial, strict)
            tag = _type_tag(tp)
            for problem in trial:
                inner = tuple(problem["loc"])[len(loc) :]
                errors.append({**problem, "loc": (*loc, tag, *inner)})
        return FAIL

    return check


def _type_tag(tp: Any) -> str:
    """A union member's name in an error's location (with a ``|`` or brackets so that the
    messages recognise it as a tag, not a key)."""
    if typing.get_origin(tp) is typing.Annotated:
        tp = typing.get_args(tp)[0]
    name = getattr(tp, "__name__", None) or str(tp).replace("typing.", "")
    return f"[{name}]"


def nullable(check: Check) -> Check:
    def nullable(value: Any, loc: tuple, errors: list, strict: bool) -> Any:
        return None if value is None else check(value, loc, errors, strict)

    return nullable


def with_validators(check: Check, markers: list) -> Check:
    """``check`` wrapped by the ``Annotated`` validators, innermost first."""
    for marker in markers:
        check = _wrap(check, marker)
    return check


def _wrap(check: Check, marker: AfterValidator) -> Check:
    func = marker.func
    if isinstance(marker, BeforeValidator):

        def before(value: Any, loc: tuple, errors: list, strict: bool) -> Any:
            try:
                value = func(value)
            except (ValueError, AssertionError) as exc:
                return raised(errors, loc, exc, value)
            return check(value, loc, errors, strict)

        return before
    if isinstance(marker, WrapValidator):

        def wrap(value: Any, loc: tuple, errors: list, strict: bool) -> Any:
            inner: list = []

            def handler(raw: Any) -> Any:
                got = check(raw, loc, inner, strict)
                if got is FAIL:
                    raise ValidationError("value", list(inner))
                return got

            try:
                return func(value, handler)
            except ValidationError:
                errors.extend(inner)
                return FAIL
            except (ValueError, AssertionError) as exc:
                return raised(errors, loc, exc, value)

        return wrap

    def after(value: Any, loc: tuple, errors: list, strict: bool) -> Any:
        got = check(value, loc, errors, strict)
        if got is FAIL:
            return got
        try:
            return func(got)
        except (ValueError, AssertionError) as exc:
            return raised(errors, loc, exc, got)

    return after
