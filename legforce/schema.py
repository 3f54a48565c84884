"""JSON Schemas of the description formats, for editors that check files as users type."""

from __future__ import annotations

from typing import Annotated, Any, Union

import pydantic

from legforce.leg.spec import LegMechanismSpec
from legforce.robot.spec import ModularRobotSpec, UrdfRobotSpec
from legforce.terrain.load import KINDS, kind_module
from legforce.wmr.design import WmrSpec

__all__ = ["robot_schema", "terrain_schema"]


def _union_schema(models: list[type[pydantic.BaseModel]], title: str) -> dict[str, Any]:
    union = Union[tuple(models)]  # noqa: UP007 - built from a runtime list
    adapter = pydantic.TypeAdapter(Annotated[union, pydantic.Field(discriminator="kind")])
    schema = adapter.json_schema()
    schema["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    schema["title"] = title
    return schema


def robot_schema() -> dict[str, Any]:
    """JSON Schema of ``robots/*.yaml`` (``kind: modular``, ``urdf``, ``stair_wmr`` or
    ``leg_mechanism``)."""
    return _union_schema(
        [ModularRobotSpec, UrdfRobotSpec, WmrSpec, LegMechanismSpec], "legforce robot description"
    )


def terrain_schema() -> dict[str, Any]:
    """JSON Schema of ``terrain/*.yaml`` (one branch per terrain kind)."""
    return _union_schema([kind_module(k).Spec for k in KINDS], "legforce terrain description")
