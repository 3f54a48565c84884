"""Loading of YAML descriptions and validation with key-path error messages.

Descriptions (robots, terrains) are YAML files validated once, at load, by pydantic models
(:class:`Strict`). A failure becomes a :class:`~legforce.errors.DescriptionError` naming the
file, the key path (``legs[2].segments[1].EI_y``), what is wrong and what is expected.
"""

from __future__ import annotations

import re
import typing
from pathlib import Path
from typing import Any, TypeVar

import pydantic
import yaml

from legforce.errors import DescriptionError

__all__ = ["Strict", "format_key_path", "load_yaml", "load_yaml_text", "validate"]

M = TypeVar("M", bound=pydantic.BaseModel)


class Strict(pydantic.BaseModel):
    """Base of every description model: frozen, unknown keys rejected."""

    model_config = pydantic.ConfigDict(extra="forbid", frozen=True, populate_by_name=True)


class _Loader(yaml.SafeLoader):
    """Safe YAML loader with YAML 1.2 floats (``1e-3``) and duplicate-key detection."""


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
        if key in seen:
            line = key_node.start_mark.line + 1
            raise yaml.constructor.ConstructorError(
                None, None, f"duplicate key {key!r} (line {line})", key_node.start_mark
            )
        seen.add(key)
    return yaml.SafeLoader.construct_mapping(loader, node, deep=deep)


_Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)


def load_yaml(path: Path | str, *, label: str | None = None) -> Any:
    """Read a YAML file safely.

    Parameters
    ----------
    path
        File to read.
    label
        Name used in error messages (defaults to ``path``).

    Raises
    ------
    DescriptionError
        The file is missing, unreadable or not valid YAML.
    """
    source = label or str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise DescriptionError(source, "", "file not found") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise DescriptionError(source, "", f"cannot read file ({exc})") from None
    return load_yaml_text(text, source)


def load_yaml_text(text: str, source: str) -> Any:
    """Parse YAML text safely; ``source`` names it in error messages."""
    try:
        return yaml.load(text, Loader=_Loader)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise DescriptionError(source, "", f"{where}invalid YAML ({problem})") from None


def format_key_path(loc: tuple[Any, ...]) -> str:
    """Render a pydantic location tuple as a key path, e.g. ``legs[2].segments[1].EI_y``."""
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + str(part)
    return out


def _fields_at(model: type[pydantic.BaseModel], loc: tuple[Any, ...]) -> list[str] | None:
    """Keys accepted by the mapping that holds ``loc[-1]`` (for 'unknown key' messages)."""
    current: Any = model
    for part in loc[:-1]:
        current = _descend(current, part)
        if current is None:
            return None
    current = _unwrap(current)
    if isinstance(current, type) and issubclass(current, pydantic.BaseModel):
        return [f.alias or name for name, f in current.model_fields.items()]
    return None


def _unwrap(tp: Any) -> Any:
    """Strip Optional/Annotated wrappers and return the first model class inside, if any."""
    origin = typing.get_origin(tp)
    if origin is typing.Annotated:
        return _unwrap(typing.get_args(tp)[0])
    if origin in (typing.Union, getattr(__import__("types"), "UnionType", None)):
        for arg in typing.get_args(tp):
            inner = _unwrap(arg)
            if isinstance(inner, type) and issubclass(inner, pydantic.BaseModel):
                return inner
        return tp
    return tp


def _descend(tp: Any, part: Any) -> Any:
    tp = _unwrap(tp)
    if isinstance(tp, type) and issubclass(tp, pydantic.BaseModel):
        for name, field in tp.model_fields.items():
            if part in (name, field.alias):
                return field.annotation
        return None
    args = typing.get_args(tp)
    origin = typing.get_origin(tp)
    if origin in (list, tuple) and args:
        return args[0]
    if origin is dict and len(args) == 2:
        return args[1]
    return None


def _field_description(model: type[pydantic.BaseModel], loc: tuple[Any, ...]) -> str | None:
    """The ``description`` of the field at ``loc`` (for messages about union-typed values)."""
    owner: Any = model
    for part in loc[:-1]:
        owner = _descend(owner, part)
        if owner is None:
            return None
    owner = _unwrap(owner)
    if isinstance(owner, type) and issubclass(owner, pydantic.BaseModel):
        for name, field in owner.model_fields.items():
            if loc[-1] in (name, field.alias):
                return field.description
    return None


def _is_union_tag(part: Any) -> bool:
    return isinstance(part, str) and any(c in part for c in "[], |")


def _describe(error: dict[str, Any], model: type[pydantic.BaseModel]) -> tuple[str, str]:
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
    except pydantic.ValidationError as exc:
        described = [_describe(error, model) for error in exc.errors()]
        path, problem = described[0]
        others = len({p for p, _ in described} - {path})
        if others:
            problem += f" (and problems at {others} more key{'s' if others > 1 else ''})"
        raise DescriptionError(source, path, problem) from None
