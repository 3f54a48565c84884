"""Load a robot description (YAML) by shipped name or path into a :class:`RobotModel`."""

from __future__ import annotations

from pathlib import Path

from legforce.core.description import check_kind, load_yaml, validate
from legforce.core.errors import DescriptionError, InputError
from legforce.core.library import resolve
from legforce.robot.model import RobotModel, build_modular_model, build_urdf_model
from legforce.robot.spec import ModularRobotSpec, UrdfRobotSpec
from legforce.sections.materials import material

__all__ = ["ROBOT_KINDS", "load_robot", "robot_from_dict"]

ROBOT_KINDS = {"modular": ModularRobotSpec, "urdf": UrdfRobotSpec}


def robot_from_dict(
    data: object,
    source: str = "<robot>",
    source_dir: Path | None = None,
    estimate_sections: str | None = None,
) -> RobotModel:
    """Validate a parsed robot description and build its model.

    ``estimate_sections``: a shipped material's name; the URDF robot's leg sections are then
    estimated as if its sidecar said ``legs: {estimate: {material: NAME}}`` (replacing the
    sidecar's own sections, if any).
    """
    if not isinstance(data, dict):
        raise DescriptionError(source, "", "expected a mapping of keys at the top level")
    if estimate_sections is not None:
        data = _with_estimate(data, source, estimate_sections)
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


def _with_estimate(data: dict, source: str, material_name: str) -> dict:
    """``data`` with ``legs: {estimate: {material: material_name}}`` (``--estimate-sections``):
    the option replaces the sidecar's own ``legs`` sections, if it gives any."""
    try:
        material(material_name)
    except InputError as exc:
        raise InputError(f"--estimate-sections: {exc}") from None
    if data.get("kind") != "urdf":
        raise InputError(
            f"--estimate-sections: {source} is not a URDF robot (kind {data.get('kind')!r}); "
            "only a URDF robot's sections can be estimated from its links"
        )
    kept = {k: v for k, v in data.items() if k != "section_estimate"}
    return {**kept, "legs": {"estimate": {"material": material_name}}}


def load_robot(name_or_path: str | Path, estimate_sections: str | None = None) -> RobotModel:
    """Load a shipped robot by name (``hexapod``) or a robot file by path; ``estimate_sections``
    (a material name) estimates a URDF robot's leg sections (:func:`robot_from_dict`)."""
    path = resolve(str(name_or_path), "robots")
    return robot_from_dict(
        load_yaml(path, what="the robot description"), str(path), path.parent, estimate_sections
    )
