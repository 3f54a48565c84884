"""Load a robot description (YAML) by shipped name or path into a :class:`RobotModel`."""

from __future__ import annotations

from pathlib import Path

from legforce.description import check_kind, load_yaml, validate
from legforce.errors import DescriptionError
from legforce.library import resolve
from legforce.robot.model import RobotModel, build_modular_model, build_urdf_model
from legforce.robot.spec import ModularRobotSpec, UrdfRobotSpec

__all__ = ["ROBOT_KINDS", "load_robot", "robot_from_dict"]

ROBOT_KINDS = {"modular": ModularRobotSpec, "urdf": UrdfRobotSpec}


def robot_from_dict(
    data: object, source: str = "<robot>", source_dir: Path | None = None
) -> RobotModel:
    """Validate a parsed robot description and build its model."""
    if not isinstance(data, dict):
        raise DescriptionError(source, "", "expected a mapping of keys at the top level")
    if data.get("kind") == "stair_wmr":
        raise DescriptionError(
            source,
            "kind",
            "a stair-climbing wheeled robot (kind stair_wmr) is not a walking robot: analyse it "
            "with `legforce wmr forces|climb|max-step|optimize`",
        )
    if data.get("kind") == "leg_mechanism":
        raise DescriptionError(
            source,
            "kind",
            "a planar leg mechanism (kind leg_mechanism) is not a whole walking robot: analyse it "
            "with `legforce leg step|sole-design`",
        )
    kind = check_kind(data, ROBOT_KINDS, source, "robot")
    spec = validate(ROBOT_KINDS[kind], data, source)
    if isinstance(spec, ModularRobotSpec):
        return build_modular_model(spec, source)
    return build_urdf_model(spec, source, source_dir or Path.cwd())


def load_robot(name_or_path: str | Path) -> RobotModel:
    """Load a shipped robot by name (``hexapod``) or a robot file by path."""
    path = resolve(str(name_or_path), "robots")
    return robot_from_dict(load_yaml(path), source=str(path), source_dir=path.parent)
