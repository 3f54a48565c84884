"""JSON Schemas of the description formats, for editors that check files as users type."""

from __future__ import annotations

import typing
from typing import Any

from legforce.core.validation import (
    UNION_TYPES,
    BaseModel,
    FieldInfo,
    discriminator_tags,
    plain_data,
    unwrapped,
)
from legforce.core.value_checks import NONE_TYPE
from legforce.leg.spec import LegMechanismSpec
from legforce.robot.spec import ModularRobotSpec, UrdfRobotSpec
from legforce.terrain.load import KINDS, kind_module
from legforce.wmr.design import WmrSpec

__all__ = ["json_schema", "robot_schema", "terrain_schema"]


def robot_schema() -> dict[str, Any]:
    """JSON Schema of ``robots/*.yaml`` (``kind: modular``, ``urdf``, ``stair_wmr`` or
    ``leg_mechanism``)."""
    return json_schema(
        [ModularRobotSpec, UrdfRobotSpec, WmrSpec, LegMechanismSpec],
        "kind",
        "legforce robot description",
    )


def terrain_schema() -> dict[str, Any]:
    """JSON Schema of ``terrain/*.yaml`` (one branch per terrain kind)."""
    return json_schema([kind_module(k).Spec for k in KINDS], "kind", "legforce terrain description")


# -- JSON Schema ---------------------------------------------------------------------------------
def json_schema(models: list[type[BaseModel]], discriminator: str, title: str) -> dict[str, Any]:
    """The JSON Schema (draft 2020-12) of a union of ``models`` told apart by the field
    ``discriminator``: ``oneOf`` the models, each under ``$defs``."""
    defs: dict[str, Any] = {}
    for model in models:
        _model_schema(model, defs)
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": title,
        "$defs": defs,
        "oneOf": [_ref(m) for m in models],
        "discriminator": _discriminator(models, discriminator),
    }


def _discriminator(models: list[type[BaseModel]], key: str) -> dict[str, Any]:
    """The OpenAPI ``discriminator`` of a union of ``models`` told apart by ``key``."""
    tags = discriminator_tags(models, key)
    return {"propertyName": key, "mapping": {t: _ref(m)["$ref"] for t, m in tags.items()}}


#: models whose class name another model shares (every terrain kind's is ``Spec``): their
#: definitions are named by module and class
_SHARED_NAMES = {"Spec"}


def _def_name(model: type[BaseModel]) -> str:
    if model.__name__ in _SHARED_NAMES:
        return f"{model.__module__.replace('.', '__')}__{model.__name__}"
    return model.__name__


def _ref(model: type[BaseModel]) -> dict[str, str]:
    return {"$ref": f"#/$defs/{_def_name(model)}"}


def _model_schema(model: type[BaseModel], defs: dict[str, Any]) -> dict[str, Any]:
    ref, name = _ref(model), _def_name(model)
    if name in defs:
        return ref
    defs[name] = {}  # placeholder against recursion
    properties, required = {}, []
    hints = typing.get_type_hints(model, include_extras=True)
    for field, info in model.model_fields.items():
        schema = _type_schema(hints[field], defs, info)
        if info.description:
            schema["description"] = info.description
        if info.is_required():
            required.append(field)
        elif info.default_factory is None:
            schema["default"] = _dump_json(info.default)
        if callable(info.json_schema_extra):
            info.json_schema_extra(schema)
        properties[field] = schema
    out: dict[str, Any] = {"title": model.__name__, "type": "object", "properties": properties,
                           "additionalProperties": False}  # fmt: skip
    if model.__doc__:
        out["description"] = " ".join(model.__doc__.split())
    if required:
        out["required"] = required
    defs[name] = out
    return ref


def _dump_json(value: Any) -> Any:
    value = plain_data(value)
    if isinstance(value, list | tuple):
        return [_dump_json(v) for v in value]
    if isinstance(value, dict):
        return {k: _dump_json(v) for k, v in value.items()}
    return value


def _type_schema(tp: Any, defs: dict, info: FieldInfo | None = None) -> dict[str, Any]:
    tp, info, _ = unwrapped(tp, info)
    schema = _bare_schema(tp, defs, info)
    if info is not None:
        for key, bound in (("exclusiveMinimum", info.gt), ("minimum", info.ge),
                           ("exclusiveMaximum", info.lt), ("maximum", info.le)):  # fmt: skip
            if bound is not None:
                schema[key] = bound
        keys = ("minLength", "maxLength") if schema.get("type") == "string" else (
            "minItems", "maxItems")  # fmt: skip
        for key, bound in zip(keys, (info.min_length, info.max_length), strict=True):
            if bound is not None:
                schema[key] = bound
    return schema


def _bare_schema(tp: Any, defs: dict, info: FieldInfo | None) -> dict[str, Any]:
    simple = {float: "number", int: "integer", bool: "boolean", str: "string", NONE_TYPE: "null"}
    if tp in simple:
        return {"type": simple[tp]}
    if tp in (Any, object):
        return {}
    origin, args = typing.get_origin(tp), typing.get_args(tp)
    if origin is typing.Literal:
        return {"const": args[0]} if len(args) == 1 else {"enum": list(args)}
    if origin in UNION_TYPES:
        members = [_type_schema(a, defs) for a in args]
        if info is not None and info.discriminator:
            return {
                "oneOf": members,
                "discriminator": _discriminator(list(args), info.discriminator),
            }
        return {"anyOf": members}
    if origin is tuple:
        if len(args) == 2 and args[1] is Ellipsis:
            return {"type": "array", "items": _type_schema(args[0], defs)}
        items = [_type_schema(a, defs) for a in args]
        return {"type": "array", "prefixItems": items, "minItems": len(items),
                "maxItems": len(items)}  # fmt: skip
    if origin in (list, typing.Sequence):
        return {"type": "array", "items": _type_schema(args[0], defs) if args else {}}
    if origin in (set, frozenset):
        return {"type": "array", "uniqueItems": True,
                "items": _type_schema(args[0], defs) if args else {}}  # fmt: skip
    if origin in (dict, typing.Mapping):
        return {"type": "object", "additionalProperties": _type_schema(args[1], defs)}
    if isinstance(tp, type) and issubclass(tp, BaseModel):
        return _model_schema(tp, defs)
    return {}
