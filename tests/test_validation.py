"""legforce's description models (legforce.core.validation): what a field takes and refuses, the
locations and kinds of the errors, frozen models, defaults, validators and the JSON Schema, on
small models written for the test (the shipped descriptions are checked in test_description.py,
test_cli.py and the per-format tests)."""

from __future__ import annotations

import math
from typing import Annotated, Literal

import jsonschema
import pytest
from hypothesis import given
from hypothesis import strategies as st

from legforce.core import validation
from legforce.core.validation import BaseModel, Field, ValidationError
from legforce.schema import json_schema


class Wheel(BaseModel):
    kind: Literal["wheel"]
    radius: Annotated[float, Field(gt=0, le=2.0, description="[m]")]
    spokes: Annotated[int, Field(strict=True, ge=3)] = 5


class Foot(BaseModel):
    kind: Literal["foot"]
    size: tuple[float, float] = (0.01, 0.02)


class Robot(BaseModel):
    name: str
    parts: list[Annotated[Wheel | Foot, Field(discriminator="kind")]] = Field(default_factory=list)
    mu: float | None = None
    _cache: dict | None = validation.PrivateAttr(None)

    @validation.model_validator(mode="after")
    def _names(self) -> Robot:
        if not self.name.strip():
            raise ValueError("name must not be blank")
        return self


def _errors(data: dict) -> list[dict]:
    with pytest.raises(ValidationError) as caught:
        Robot.model_validate(data)
    return caught.value.errors()


def test_a_valid_mapping_builds_a_frozen_model_with_defaults():
    robot = Robot.model_validate({"name": "r", "parts": [{"kind": "wheel", "radius": "0.1"}]})
    assert robot.parts == [Wheel(kind="wheel", radius=0.1)]
    assert robot.parts[0].spokes == 5 and robot.mu is None
    with pytest.raises(TypeError, match="frozen"):
        robot.name = "other"  # type: ignore[misc]
    robot._cache = {"set": True}  # a private attribute is the model's cache
    assert Robot.model_validate({"name": "r"}).parts == []  # a fresh default list
    assert robot.model_dump()["parts"][0] == {"kind": "wheel", "radius": 0.1, "spokes": 5}


@pytest.mark.parametrize(
    "data, loc, kind",
    [
        ({}, ("name",), "missing"),
        ({"name": "r", "colour": 1}, ("colour",), "extra_forbidden"),
        ({"name": "r", "parts": [{"kind": "wheel", "radius": 0}]}, ("parts", 0, "radius"),
         "greater_than"),
        ({"name": "r", "parts": [{"kind": "wheel", "radius": 3}]}, ("parts", 0, "radius"),
         "less_than_equal"),
        ({"name": "r", "parts": [{"kind": "wheel", "radius": 1, "spokes": 4.0}]},
         ("parts", 0, "spokes"), "int_type"),
        ({"name": "r", "parts": [{"kind": "wheel", "radius": 1, "spokes": True}]},
         ("parts", 0, "spokes"), "int_type"),
        ({"name": "r", "parts": [{"kind": "wheel", "radius": "wide"}]}, ("parts", 0, "radius"),
         "float_parsing"),
        ({"name": "r", "parts": [{"kind": "sled"}]}, ("parts", 0, "kind"), "literal_error"),
        ({"name": "r", "parts": [{"radius": 1}]}, ("parts", 0, "kind"), "missing"),
        ({"name": "r", "parts": [{"kind": "foot", "size": [1, 2, 3]}]}, ("parts", 0, "size"),
         "too_long"),
        ({"name": " "}, (), "value_error"),
    ],
)  # fmt: skip
def test_each_problem_has_its_location_and_kind(data, loc, kind):
    errors = _errors(data)
    assert [(tuple(e["loc"]), e["type"]) for e in errors] == [(loc, kind)]
    assert all(e["msg"] for e in errors)


def test_every_problem_of_a_mapping_is_listed_not_only_the_first():
    errors = _errors({"parts": [{"kind": "wheel", "radius": -1}], "extra": 0})
    assert {tuple(e["loc"]) for e in errors} == {("name",), ("parts", 0, "radius"), ("extra",)}


@given(st.floats(allow_nan=True, allow_infinity=True))
def test_a_bounded_number_is_taken_exactly_when_it_is_inside_its_bounds(radius):
    inside = math.isfinite(radius) and 0 < radius <= 2.0
    try:
        wheel = Wheel.model_validate({"kind": "wheel", "radius": radius})
    except ValidationError:
        assert not inside
    else:
        assert inside and wheel.radius == radius


def test_the_json_schema_accepts_what_the_models_accept_and_refuses_what_they_refuse():
    schema = json_schema([Wheel, Foot], "kind", "parts")
    jsonschema.Draft202012Validator.check_schema(schema)
    validator = jsonschema.Draft202012Validator(schema)
    good = [{"kind": "wheel", "radius": 0.5}, {"kind": "foot", "size": [0.1, 0.2]}]
    bad = [{"kind": "wheel", "radius": 0}, {"kind": "foot", "size": [1]}, {"kind": "wheel"},
           {"kind": "foot", "extra": 1}]  # fmt: skip
    for item in good:
        assert validator.is_valid(item), item
        (Wheel if item["kind"] == "wheel" else Foot).model_validate(item)
    for item in bad:
        assert not validator.is_valid(item), item
        with pytest.raises(ValidationError):
            (Wheel if item["kind"] == "wheel" else Foot).model_validate(item)
