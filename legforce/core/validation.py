"""Typed, frozen description models validated from parsed YAML, with key-path errors.

The descriptions' models (robots, terrains, stair WMR designs, leg mechanisms) are classes of
:class:`BaseModel` with annotated fields; :meth:`BaseModel.model_validate` checks a parsed YAML
mapping against them and raises one :class:`ValidationError` listing every problem with its
location (``("legs", 2, "segments", 1, "EI_y")``), its kind and the value found, which
:func:`legforce.core.description.validate` turns into one line for the user.

What a field may be: ``float``, ``int``, ``bool``, ``str``, ``None``, ``Any``, ``Literal[...]``,
unions (``X | Y``; a discriminated union with ``Field(discriminator=...)``), ``tuple[X, Y]``,
``tuple[X, ...]``, ``list[X]``, ``set[X]``, ``dict[K, V]``, another model, and ``Annotated[X,
...]`` with :func:`Field` constraints (``gt``, ``ge``, ``lt``, ``le``, ``min_length``,
``max_length``, ``strict``, ``allow_inf_nan``) and :class:`AfterValidator`,
:class:`BeforeValidator` or :class:`WrapValidator`. ``strict`` numbers take ints and floats, not
booleans or strings; other numbers also take what a number's text spells. Models reject unknown
keys, are frozen (attributes starting with ``_`` declared with :func:`PrivateAttr` excepted),
and run their :func:`field_validator` and :func:`model_validator` methods.
:func:`legforce.schema.json_schema` gives the JSON Schema (draft 2020-12) of a union of models,
for editors.

The interface follows pydantic's (``model_validate``, ``model_fields``, ``model_dump``,
``Field``, the validator decorators), which legforce used before: importing pydantic and
building its validators cost about a third of a CLI start (0.12 s of CPU for ``legforce
solve``, measured on this project's machine, 2026-12-25), for the few features these files need.
"""

from __future__ import annotations

import inspect
import types
import typing
from collections.abc import Callable
from typing import Any

from legforce.core.value_checks import (
    FAIL,
    NONE_TYPE,
    SCALARS,
    AfterValidator,
    BeforeValidator,
    Check,
    ValidationError,
    WrapValidator,
    bounded,
    check_any,
    error,
    literal,
    mapping,
    nullable,
    raised,
    sequence,
    union,
    with_validators,
)

__all__ = [
    "UNION_TYPES",
    "AfterValidator",
    "BaseModel",
    "BeforeValidator",
    "Field",
    "FieldInfo",
    "PrivateAttr",
    "ValidationError",
    "WrapValidator",
    "discriminator_tags",
    "field_validator",
    "model_validator",
    "plain_data",
    "unwrapped",
]

_MISSING: Any = type("_Missing", (), {"__repr__": lambda self: "<missing>"})()
#: the origins of ``X | Y`` and ``Union[X, Y]``
UNION_TYPES = (typing.Union, types.UnionType)


# -- fields and markers ----------------------------------------------------------------------
class FieldInfo:
    """A field's default, description and constraints (:func:`Field`); once the model is
    compiled, ``annotation`` is the field's type without its outer ``Annotated``."""

    __slots__ = (
        "allow_inf_nan",
        "annotation",
        "default",
        "default_factory",
        "description",
        "discriminator",
        "ge",
        "gt",
        "json_schema_extra",
        "le",
        "lt",
        "max_length",
        "min_length",
        "strict",
        "union_mode",
    )

    def __init__(self, default: Any = _MISSING, **options: Any) -> None:
        self.default = default
        self.annotation: Any = None
        for name in self.__slots__:
            if name not in ("default", "annotation"):
                setattr(self, name, options.pop(name, None))
        if options:
            raise TypeError(f"unknown Field options: {', '.join(options)}")

    def is_required(self) -> bool:
        return self.default is _MISSING and self.default_factory is None

    def default_value(self) -> Any:
        if self.default_factory is not None:
            return self.default_factory()
        return _copy_default(self.default)

    def merged(self, other: FieldInfo) -> FieldInfo:
        """This field's options with ``other``'s set ones on top."""
        out = FieldInfo()
        for name in self.__slots__:
            mine, theirs = getattr(self, name), getattr(other, name)
            unset = theirs is _MISSING if name == "default" else theirs is None
            setattr(out, name, mine if unset else theirs)
        return out


def Field(default: Any = _MISSING, **options: Any) -> Any:
    """A field's default (``default`` or ``default_factory``), ``description`` and constraints
    (module notes)."""
    return FieldInfo(default, **options)


class _Private:
    __slots__ = ("default",)

    def __init__(self, default: Any) -> None:
        self.default = default


def PrivateAttr(default: Any = None) -> Any:
    """A settable attribute of a frozen model (a cache), not a key of the description."""
    return _Private(default)


def field_validator(*fields: str, mode: str = "after") -> Callable[[Any], Any]:
    """Decorate a classmethod ``f(cls, value) -> value`` run on ``fields`` after (or, with
    ``mode="before"``, before) their type's checks."""

    def mark(func: Any) -> Any:
        target = func.__func__ if isinstance(func, classmethod) else func
        target.__validates__ = ("field", mode, fields)
        return func

    return mark


def model_validator(*, mode: str) -> Callable[[Any], Any]:
    """Decorate ``f(self) -> self`` run after the fields (``mode="after"``), or a function
    ``f(data) -> data`` of the raw mapping (``mode="before"``)."""

    def mark(func: Any) -> Any:
        target = func.__func__ if isinstance(func, classmethod | staticmethod) else func
        target.__validates__ = ("model", mode, ())
        return func

    return mark


def discriminator_tags(models: list[Any], key: str) -> dict[Any, Any]:
    """Tag -> model of a union of ``models`` told apart by their literal ``key`` field."""
    return {tag: m for m in models for tag in typing.get_args(m.model_fields[key].annotation)}


def _discriminated(members: list[Any], key: str) -> Check:
    """A union of models told apart by the literal value of their ``key`` field."""
    by_tag = discriminator_tags(members, key)
    tag_check = literal(tuple(by_tag))

    def check(value: Any, loc: tuple, errors: list, strict: bool) -> Any:
        if isinstance(value, tuple(members)):
            return value
        if not isinstance(value, dict):
            return error(errors, loc, "model_type", "Input should be a valid dictionary", value)
        if key not in value:
            return error(errors, (*loc, key), "missing", "Field required", value)
        tag = tag_check(value[key], (*loc, key), errors, True)
        if tag is FAIL:
            return FAIL
        return by_tag[tag]._validate(value, loc, errors)

    return check


#: the options of a field that bound its value
_CONSTRAINTS = ("gt", "ge", "lt", "le", "min_length", "max_length", "allow_inf_nan")


# -- compiling a type --------------------------------------------------------------------------
def unwrapped(tp: Any, info: FieldInfo | None = None) -> tuple[Any, FieldInfo | None, list]:
    """The bare type inside ``tp``'s ``Annotated`` layers, their field options merged (an
    outer layer's over an inner one's, ``info``, the field's own, over all) and their
    :class:`AfterValidator` markers."""
    layers: FieldInfo | None = None
    markers: list = []
    while typing.get_origin(tp) is typing.Annotated:
        tp, *metas = typing.get_args(tp)
        for meta in metas:
            if isinstance(meta, FieldInfo):
                layers = meta if layers is None else meta.merged(layers)
            elif isinstance(meta, AfterValidator):
                markers.append(meta)
    if layers is not None:
        info = layers if info is None else layers.merged(info)
    return tp, info, markers


def _compile(tp: Any, info: FieldInfo | None = None) -> Check:
    """The check of the type ``tp`` (with the field's constraints ``info``)."""
    return _compile_unwrapped(*unwrapped(tp, info))


def _compile_unwrapped(tp: Any, info: FieldInfo | None, markers: list) -> Check:
    """The check of the bare type ``tp`` with its merged options ``info`` and validators."""
    check = _compile_bare(tp, info)
    if info is not None and any(getattr(info, k) is not None for k in _CONSTRAINTS):
        check = bounded(check, info)
    if info is not None and info.strict:
        inner = check

        def strictly(value: Any, loc: tuple, errors: list, _: bool) -> Any:
            return inner(value, loc, errors, True)

        check = strictly
    return with_validators(check, markers)


def _compile_bare(tp: Any, info: FieldInfo | None) -> Check:
    if tp in SCALARS:
        return SCALARS[tp]
    origin, args = typing.get_origin(tp), typing.get_args(tp)
    if origin is typing.Literal:
        return literal(args)
    if origin in UNION_TYPES:
        members = [a for a in args if a is not NONE_TYPE]
        if len(members) < len(args):  # optional: None, or the rest's checks untagged
            if len(members) == 1:
                return nullable(_compile(members[0]))
            rest = typing.Union[tuple(members)]  # noqa: UP007 - built at run time
            return nullable(_compile_bare(rest, info))
        if info is not None and info.discriminator:
            return _discriminated(list(args), info.discriminator)
        left = info is not None and info.union_mode == "left_to_right"
        # a member's own constraints stay its own: only the union's field carries ``info``
        return union([(a, _compile(a)) for a in args], left)
    if origin is tuple:
        if len(args) == 2 and args[1] is Ellipsis:
            return sequence(_compile(args[0]), None, "tuple")
        return sequence(None, [_compile(a) for a in args], "tuple")
    if origin in (list, typing.Sequence):
        return sequence(_compile(args[0]) if args else check_any, None, "list")
    if origin in (set, frozenset):
        return sequence(_compile(args[0]) if args else check_any, None, "set")
    if origin in (dict, typing.Mapping):
        key, val = args or (Any, Any)
        return mapping(_compile(key), _compile(val))
    if tp is tuple:
        return sequence(check_any, None, "tuple")
    if tp is list:
        return sequence(check_any, None, "list")
    if tp is dict:
        return mapping(check_any, check_any)
    if isinstance(tp, type) and issubclass(tp, BaseModel):
        return tp._as_field_value
    raise TypeError(f"unsupported field type {tp!r}")


# -- models ------------------------------------------------------------------------------------
class _ModelMeta(type):
    @property
    def model_fields(cls) -> dict[str, FieldInfo]:
        """Field name -> :class:`FieldInfo` (declaration order, base classes first)."""
        return cls._compiled()["fields"]


class BaseModel(metaclass=_ModelMeta):
    """A frozen, validated description model (module notes)."""

    __plan__: dict[str, Any] | None = None

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        cls.__plan__ = None

    def __init__(self, **data: Any) -> None:
        errors: list = []
        built = type(self)._validate(data, (), errors)
        if built is FAIL:
            raise ValidationError(type(self).__name__, errors)
        object.__setattr__(self, "__dict__", built.__dict__)

    # -- the compiled plan of the class -----------------------------------------------------
    @classmethod
    def _compiled(cls) -> dict[str, Any]:
        plan = cls.__dict__.get("__plan__")
        if plan is None:
            plan = _plan(cls)
            cls.__plan__ = plan
        return plan

    @classmethod
    def _as_field_value(cls, value: Any, loc: tuple, errors: list, strict: bool) -> Any:
        if isinstance(value, cls):
            return value
        return cls._validate(value, loc, errors)

    @classmethod
    def _validate(cls, data: Any, loc: tuple, errors: list) -> Any:
        plan = cls._compiled()
        for before in plan["before"]:
            try:
                data = before(data)
            except (ValueError, AssertionError) as exc:
                return raised(errors, loc, exc, data)
        if isinstance(data, cls):
            return data
        if not isinstance(data, dict):
            msg = f"Input should be a valid dictionary or instance of {cls.__name__}"
            return error(errors, loc, "model_type", msg, data)
        count = len(errors)
        values: dict[str, Any] = {}
        for name, (info, check, validators) in plan["checks"].items():
            if name in data:
                values[name] = _field_value(cls, data[name], (*loc, name), errors, check,
                                            validators)  # fmt: skip
            elif info.is_required():
                error(errors, (*loc, name), "missing", "Field required", data)
            else:
                values[name] = info.default_value()
        for key in data:
            if key not in plan["checks"]:
                msg = "Extra inputs are not permitted"
                error(errors, (*loc, key), "extra_forbidden", msg, data[key])
        if len(errors) > count:
            return FAIL
        model = object.__new__(cls)
        values.update({name: _copy_default(d) for name, d in plan["private"].items()})
        object.__setattr__(model, "__dict__", values)
        for after in plan["after"]:
            try:
                model = after(model)
            except (ValueError, AssertionError) as exc:
                return raised(errors, loc, exc, data)
        return model

    # -- the interface --------------------------------------------------------------------------
    @classmethod
    def model_validate(cls, data: Any) -> Any:
        """The model of the parsed mapping ``data``; :class:`ValidationError` lists its
        problems."""
        errors: list = []
        model = cls._validate(data, (), errors)
        if model is FAIL:
            raise ValidationError(cls.__name__, errors)
        return model

    def model_dump(self, include: set[str] | None = None) -> dict[str, Any]:
        """The fields as plain data (nested models as dicts), ``include`` only if given."""
        names = type(self).model_fields
        return {n: plain_data(self.__dict__[n]) for n in names if include is None or n in include}

    def __setattr__(self, name: str, value: Any) -> None:
        if name in type(self)._compiled()["private"]:
            self.__dict__[name] = value
            return
        raise TypeError(f"{type(self).__name__} is frozen: {name} cannot be set")

    def __delattr__(self, name: str) -> None:
        raise TypeError(f"{type(self).__name__} is frozen: {name} cannot be deleted")

    def _field_values(self) -> tuple:
        return tuple(self.__dict__[n] for n in type(self).model_fields)

    def __eq__(self, other: object) -> bool:
        if type(other) is not type(self):
            return NotImplemented
        return self._field_values() == other._field_values()  # type: ignore[attr-defined]

    def __hash__(self) -> int:
        return hash((type(self), self._field_values()))

    def __repr__(self) -> str:
        fields = ", ".join(f"{n}={self.__dict__[n]!r}" for n in type(self).model_fields)
        return f"{type(self).__name__}({fields})"

    def __copy__(self) -> Any:
        return self

    def __deepcopy__(self, memo: dict) -> Any:
        return self


def _field_value(cls, raw, loc, errors, check, validators) -> Any:
    for func in validators["before"]:
        try:
            raw = func(cls, raw)
        except (ValueError, AssertionError) as exc:
            return raised(errors, loc, exc, raw)
    value = check(raw, loc, errors, False)
    if value is FAIL:
        return value
    for func in validators["after"]:
        try:
            value = func(cls, value)
        except (ValueError, AssertionError) as exc:
            return raised(errors, loc, exc, value)
    return value


def _copy_default(value: Any) -> Any:
    return value.copy() if isinstance(value, list | dict | set) else value


def plain_data(value: Any) -> Any:
    """``value`` with every model in it as a dict of its fields (lists, tuples, dicts kept)."""
    if isinstance(value, BaseModel):
        return value.model_dump()
    if isinstance(value, list):
        return [plain_data(v) for v in value]
    if isinstance(value, tuple):
        return tuple(plain_data(v) for v in value)
    if isinstance(value, dict):
        return {k: plain_data(v) for k, v in value.items()}
    return value


def _plan(cls: type) -> dict[str, Any]:
    """Fields, their checks and validators, private attributes and model validators of
    ``cls`` (its bases' first), from its annotations."""
    hints = typing.get_type_hints(cls, include_extras=True)
    fields: dict[str, FieldInfo] = {}
    private: dict[str, Any] = {}
    marked: dict[str, tuple[tuple, Any, Any]] = {}  # a subclass's method replaces its base's
    for klass in reversed(cls.__mro__):
        if not (isinstance(klass, type) and issubclass(klass, BaseModel)):
            continue
        for name, attr in vars(klass).items():
            func = attr.__func__ if isinstance(attr, classmethod | staticmethod) else attr
            marks = getattr(func, "__validates__", None)
            if marks is not None:
                marked.pop(name, None)
                marked[name] = (marks, func, attr)
        for name in inspect.get_annotations(klass):
            if name.startswith("__") or typing.get_origin(hints.get(name)) is typing.ClassVar:
                continue
            default = klass.__dict__.get(name, _MISSING)
            if name.startswith("_"):
                private[name] = default.default if isinstance(default, _Private) else default
                continue
            info = default if isinstance(default, FieldInfo) else FieldInfo(default)
            fields[name] = info
    field_funcs: list[tuple[tuple[str, ...], str, Any]] = []
    before: list = []
    after: list = []
    for (what, mode, names), func, attr in marked.values():
        if what == "field":
            field_funcs.append((names, mode, func))
        elif mode == "before":
            before.append((lambda data, f=func: f(cls, data)) if isinstance(attr, classmethod)
                          else func)  # fmt: skip
        else:
            after.append(func)
    checks: dict[str, tuple[FieldInfo, Check, dict]] = {}
    for name, declared in fields.items():
        bare, merged, markers = unwrapped(hints[name], declared)
        info = FieldInfo().merged(merged)  # a copy: ``declared`` may be shared
        info.annotation = bare
        validators: dict[str, list] = {"before": [], "after": []}
        for names, mode, func in field_funcs:
            if name in names:
                validators[mode].append(func)
        checks[name] = (info, _compile_unwrapped(bare, info, markers), validators)
        fields[name] = info
    return {"fields": fields, "checks": checks, "private": private, "before": before,
            "after": after}  # fmt: skip
