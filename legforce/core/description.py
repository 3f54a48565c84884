"""Loading of YAML descriptions and validation with key-path error messages.

Descriptions (robots, terrains) are YAML files validated once, at load, by the models of
:mod:`legforce.core.validation` (:class:`Strict`). A failure becomes a
:class:`~legforce.core.errors.DescriptionError` naming the file, the key path
(``legs[2].segments[1].EI_y``), what is wrong and what is expected.

Before validation the text is bounded (:mod:`legforce.core.limits`): at most
``DESCRIPTION_MAX_BYTES``,
nested at most ``YAML_MAX_DEPTH`` levels, at most ``YAML_MAX_NODES`` values once aliases are
expanded, no recursive alias, no mapping or list used as a key. :func:`real` is the float type of
every number (finite, bounded, no booleans or strings), :data:`Name` that of every name.
"""

from __future__ import annotations

import re
import typing
from pathlib import Path
from typing import Annotated, Any, TypeVar

import yaml

from legforce.core import validation
from legforce.core.errors import CONTROL_CHARACTERS, DescriptionError
from legforce.core.limits import (
    ANGLE_MAX,
    DESCRIPTION_MAX_BYTES,
    MASS_MAX_KG,
    MU_MAX,
    NAME_MAX_CHARS,
    ROBOT_LENGTH_MAX_M,
    YAML_MAX_DEPTH,
    YAML_MAX_NODES,
)
from legforce.core.reads import read_input_text

__all__ = [
    "Angle",
    "FileName",
    "Mass",
    "Mu",
    "Name",
    "PositiveRobotLength",
    "RobotLength",
    "Strict",
    "UrdfName",
    "check_kind",
    "format_key_path",
    "load_yaml",
    "load_yaml_text",
    "real",
    "validate",
]

M = TypeVar("M", bound=validation.BaseModel)


class Strict(validation.BaseModel):
    """Base of every description model: frozen, unknown keys rejected."""


def real(
    *,
    gt: float | None = None,
    ge: float | None = None,
    lt: float | None = None,
    le: float | None = None,
    description: str | None = None,
) -> Any:
    """A finite float within bounds; ints are accepted, booleans and strings are not.

    Parameters
    ----------
    gt, ge, lt, le
        Exclusive and inclusive bounds (:func:`legforce.core.validation.Field` constraints).
    description
        Meaning and unit, for the JSON Schema and messages.
    """
    return Annotated[
        float,
        validation.Field(
            strict=True, allow_inf_nan=False, gt=gt, ge=ge, lt=lt, le=le, description=description
        ),
    ]


# The quantities every description shares (robots, stair WMR, terrains): finite, within the
# ranges of legforce.core.limits (README, "Descriptions").
#: A mass [kg].
Mass = real(gt=0, le=MASS_MAX_KG)
#: An angle [deg or rad, as the file says].
Angle = real(ge=-ANGLE_MAX, le=ANGLE_MAX)
#: A Coulomb friction coefficient [-].
Mu = real(gt=0, le=MU_MAX)
#: A length or coordinate of a robot [m].
RobotLength = real(ge=-ROBOT_LENGTH_MAX_M, le=ROBOT_LENGTH_MAX_M)
#: A positive length of a robot [m].
PositiveRobotLength = real(gt=0, le=ROBOT_LENGTH_MAX_M)


def _printable(value: str) -> str:
    match = CONTROL_CHARACTERS.search(value)
    if match:
        raise ValueError(
            f"must not contain control characters (found {match.group()!r} at position "
            f"{match.start()}): a name is printed on one line"
        )
    return value


#: A name (robot, module, leg, joint, foot, frame, terrain): 1..NAME_MAX_CHARS printable chars.
Name = Annotated[
    str,
    validation.Field(strict=True, min_length=1, max_length=NAME_MAX_CHARS),
    validation.AfterValidator(_printable),
]


def _integer_as_name(value: object) -> object:
    """A YAML integer where a URDF name is expected (URDFs that name their joints ``0`` to
    ``11``, as the Vision 60's does; YAML reads ``0: 10`` as the integer 0): its decimal digits,
    the name as the URDF spells it (a name with leading zeros must be quoted: YAML reads ``01``
    as 1)."""
    if isinstance(value, int) and not isinstance(value, bool):
        return str(value)
    return value


#: A URDF joint or frame name: a :data:`Name`, or a YAML integer taken as its digits.
UrdfName = Annotated[Name, validation.BeforeValidator(_integer_as_name)]
#: A file name relative to the description's folder (no control characters).
FileName = Annotated[
    str, validation.Field(strict=True, min_length=1), validation.AfterValidator(_printable)
]


class _Loader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):  # type: ignore[misc]
    """Safe YAML loader with YAML 1.2 floats (``1e-3``) and duplicate-key detection: libyaml's
    parser where PyYAML has it (eight times the pure-Python one on the shipped robots), the
    nesting depth bounded after the parse (:func:`_check_size`; libyaml refuses more than a
    thousand levels itself)."""


_FLOAT_RE = re.compile(
    r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
    |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
    |\.[0-9_]+(?:[eE][-+]?[0-9]+)?
    |[-+]?\.(?:inf|Inf|INF)
    |\.(?:nan|NaN|NAN))$""",
    re.X,
)
_Loader.add_implicit_resolver("tag:yaml.org,2002:float", _FLOAT_RE, list("-+0123456789."))


def _construct_mapping(loader: _Loader, node: yaml.MappingNode, deep: bool = False) -> dict:
    """Mapping constructor rejecting a key written twice (merge keys ``<<`` may be overridden)."""
    seen: set[Any] = set()
    for key_node, _ in node.value:
        if key_node.tag == "tag:yaml.org,2002:merge":
            continue
        key = loader.construct_object(key_node, deep=True)
        if not isinstance(key, typing.Hashable):
            raise yaml.constructor.ConstructorError(
                None,
                None,
                f"a {type(key).__name__} used as a key (line {key_node.start_mark.line + 1}); "
                "expected a name or a number",
                key_node.start_mark,
            )
        if key in seen:
            line = key_node.start_mark.line + 1
            raise yaml.constructor.ConstructorError(
                None, None, f"duplicate key {key!r} (line {line})", key_node.start_mark
            )
        seen.add(key)
    return yaml.SafeLoader.construct_mapping(loader, node, deep=deep)


_Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)


def load_yaml(path: Path | str, *, label: str | None = None, what: str = "a description") -> Any:
    """Read a YAML file safely (noted as read by the run, :mod:`legforce.core.reads`).

    Parameters
    ----------
    path
        File to read.
    label
        Name used in error messages (defaults to ``path``).
    what
        What the file is, for the output guard's messages (``the robot description``).

    Raises
    ------
    DescriptionError
        The file is missing, unreadable or not valid YAML.
    """
    source = label or str(path)
    try:
        size = Path(path).stat().st_size
        if size > DESCRIPTION_MAX_BYTES:
            raise DescriptionError(
                source, "", f"file of {size} bytes; at most {DESCRIPTION_MAX_BYTES} bytes expected"
            )
        text = read_input_text(path, what)
    except FileNotFoundError:
        raise DescriptionError(source, "", "file not found") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise DescriptionError(source, "", f"cannot read file ({exc})") from None
    return load_yaml_text(text, source)


def load_yaml_text(text: str, source: str) -> Any:
    """Parse YAML text safely; ``source`` names it in error messages.

    Raises
    ------
    DescriptionError
        Invalid YAML, a text longer than ``DESCRIPTION_MAX_BYTES``, nesting deeper than
        ``YAML_MAX_DEPTH``, more than ``YAML_MAX_NODES`` values (aliases counted per use) or a
        recursive alias.
    """
    if len(text) > DESCRIPTION_MAX_BYTES:
        raise DescriptionError(
            source,
            "",
            f"text of {len(text)} characters; at most {DESCRIPTION_MAX_BYTES} expected",
        )
    try:
        data = yaml.load(text, Loader=_Loader)
    except RecursionError:  # the pure-Python composer recurses once per level
        raise DescriptionError(source, "", _TOO_DEEP) from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        if "nesting depth" in problem:  # libyaml's own bound
            raise DescriptionError(source, "", f"{where}{_TOO_DEEP}") from None
        raise DescriptionError(source, "", f"{where}invalid YAML ({problem})") from None
    _check_size(data, source)
    return data


_TOO_DEEP = f"nested deeper than {YAML_MAX_DEPTH} levels of mappings and lists"


def _check_size(data: Any, source: str) -> None:
    """Refuse recursive aliases, nesting deeper than ``YAML_MAX_DEPTH`` levels (a scalar is one
    level, a mapping or list one more than its deepest key or value) and more than
    ``YAML_MAX_NODES`` values once aliases are expanded.

    Sizes and heights are memoised per object, so shared (aliased) subtrees are counted per use
    but walked once; the walk is iterative.
    """
    sizes: dict[int, int] = {}
    heights: dict[int, int] = {}
    active: set[int] = set()
    stack: list[tuple[Any, bool]] = [(data, False)]
    while stack:
        item, children_done = stack.pop()
        if not isinstance(item, dict | list):
            continue
        key = id(item)
        children = [*item.keys(), *item.values()] if isinstance(item, dict) else item
        if children_done:
            active.discard(key)
            total = 1 + sum(sizes.get(id(c), 1) for c in children)
            if total > YAML_MAX_NODES:
                raise DescriptionError(
                    source, "", f"more than {YAML_MAX_NODES} values (YAML aliases counted per use)"
                )
            height = 1 + max((heights.get(id(c), 1) for c in children), default=0)
            if height > YAML_MAX_DEPTH:
                raise DescriptionError(source, "", _TOO_DEEP)
            sizes[key], heights[key] = total, height
            continue
        if key in sizes:
            continue
        if key in active:
            raise DescriptionError(source, "", "invalid YAML (an alias refers to itself)")
        active.add(key)
        stack.append((item, True))
        stack.extend((c, False) for c in children if isinstance(c, dict | list))


def check_kind(data: dict[str, Any], kinds: typing.Iterable[str], source: str, what: str) -> str:
    """The ``kind`` of a parsed description, refused unless it is one of ``kinds``.

    Raises
    ------
    DescriptionError
        (key ``kind``) missing, not a string, or unknown.
    """
    names = list(kinds)
    kind = data.get("kind")
    expected = f"expected one of: {', '.join(names)}"
    if kind is None:
        raise DescriptionError(source, "kind", f"missing required key ({expected})")
    if not isinstance(kind, str):
        shown = kind if isinstance(kind, int | float) else type(kind).__name__
        raise DescriptionError(source, "kind", f"must be a name, got {shown!r} ({expected})")
    if kind not in names:
        raise DescriptionError(source, "kind", f"unknown {what} kind {kind!r} ({expected})")
    return kind


def format_key_path(loc: tuple[Any, ...]) -> str:
    """Render an error's location tuple as a key path, e.g. ``legs[2].segments[1].EI_y``."""
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + str(part)
    return out


def _fields_at(model: type[validation.BaseModel], loc: tuple[Any, ...]) -> list[str] | None:
    """Keys accepted by the mapping that holds ``loc[-1]`` (for 'unknown key' messages)."""
    owner = _owner(model, loc)
    return None if owner is None else list(owner.model_fields)


def _owner(model: type[validation.BaseModel], loc: tuple[Any, ...]) -> Any:
    """The model class whose field ``loc[-1]`` is (``None``: the path leaves the models)."""
    current: Any = model
    for part in loc[:-1]:
        current = _descend(current, part)
        if current is None:
            return None
    current = _unwrap(current)
    return (
        current if isinstance(current, type) and issubclass(current, validation.BaseModel) else None
    )


def _unwrap(tp: Any) -> Any:
    """Strip Optional/Annotated wrappers and return the first model class inside, if any."""
    origin = typing.get_origin(tp)
    if origin is typing.Annotated:
        return _unwrap(typing.get_args(tp)[0])
    if origin in (typing.Union, getattr(__import__("types"), "UnionType", None)):
        for arg in typing.get_args(tp):
            inner = _unwrap(arg)
            if isinstance(inner, type) and issubclass(inner, validation.BaseModel):
                return inner
        return tp
    return tp


def _descend(tp: Any, part: Any) -> Any:
    tp = _unwrap(tp)
    if isinstance(tp, type) and issubclass(tp, validation.BaseModel):
        field = tp.model_fields.get(part)
        return None if field is None else field.annotation
    args = typing.get_args(tp)
    origin = typing.get_origin(tp)
    if origin in (list, tuple) and args:
        return args[0]
    if origin is dict and len(args) == 2:
        return args[1]
    return None


def _field_description(model: type[validation.BaseModel], loc: tuple[Any, ...]) -> str | None:
    """The ``description`` of the field at ``loc`` (for messages about union-typed values)."""
    owner = _owner(model, loc)
    field = None if owner is None else owner.model_fields.get(loc[-1])
    return None if field is None else field.description


def _is_union_tag(part: Any) -> bool:
    return isinstance(part, str) and any(c in part for c in "[], |")


def _describe(error: dict[str, Any], model: type[validation.BaseModel]) -> tuple[str, str]:
    raw_loc = tuple(error["loc"])
    kind = error["type"]
    got = error.get("input")
    if any(_is_union_tag(p) for p in raw_loc):
        loc = raw_loc[: next(i for i, p in enumerate(raw_loc) if _is_union_tag(p))]
        expected = _field_description(model, loc) or "a value of another form"
        return format_key_path(loc), f"invalid value {got!r}, expected {expected}"
    loc = raw_loc
    path = format_key_path(loc)
    if kind == "missing":
        if loc and isinstance(loc[-1], int):
            return format_key_path(loc[:-1]), f"too few items (item [{loc[-1]}] is missing)"
        return path, "missing required key"
    if kind == "extra_forbidden":
        allowed = _fields_at(model, loc)
        hint = f" (expected one of: {', '.join(allowed)})" if allowed else ""
        return path, f"unknown key{hint}"
    message = error["msg"]
    for prefix in ("Value error, ", "Assertion failed, "):
        if message.startswith(prefix):
            message = message[len(prefix) :]
    message = message.replace("Input should be", "must be").replace("Tuple should", "must")
    if kind not in ("value_error", "assertion_error") and not isinstance(got, dict | list):
        message += f", got {got!r}"
    return path, message


def validate(model: type[M], data: Any, source: str) -> M:
    """Validate ``data`` against ``model`` and raise one clear :class:`DescriptionError`.

    Parameters
    ----------
    model
        The description model class.
    data
        Parsed YAML.
    source
        File name for the message.
    """
    if not isinstance(data, dict):
        raise DescriptionError(
            source, "", f"expected a mapping of keys at the top level, got {type(data).__name__}"
        )
    try:
        return model.model_validate(data)
    except validation.ValidationError as exc:
        described = [_describe(error, model) for error in exc.errors()]
        path, problem = described[0]
        others = len({p for p, _ in described} - {path})
        if others:
            problem += f" (and problems at {others} more key{'s' if others > 1 else ''})"
        raise DescriptionError(source, path, problem) from None
