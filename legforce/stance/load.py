"""The load on a stance: the robot's weight at its centre of mass plus an optional wrench."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from functools import cached_property

import numpy as np

from legforce.core.errors import InputError
from legforce.core.limits import LOAD_MAX_N, TERRAIN_EXTENT_MAX_M
from legforce.robot.platform import (
    ModuleLoad,
    compliant_joints,
    external_module,
    joint_generalised_forces,
    module_loads,
)
from legforce.stance.placement import Placement

__all__ = ["ExternalLoad", "StanceLoad", "parse_load", "stance_load"]


@dataclass(frozen=True)
class ExternalLoad:
    """A force [N] (and optional moment [N m]) applied at a point of the platform [m], world.

    ``module`` names the module it acts on when inter-module joints are compliant (default: the
    module whose platform frame is nearest ``point``); it is irrelevant on a rigid platform.
    """

    force: np.ndarray
    point: np.ndarray
    moment: np.ndarray = field(default_factory=lambda: np.zeros(3))
    module: str | None = None

    def __post_init__(self) -> None:
        limits = {  # legforce.core.limits: far from overflow in the QPs and the moments
            "force": (LOAD_MAX_N, "N"),
            "point": (TERRAIN_EXTENT_MAX_M, "m"),
            "moment": (LOAD_MAX_N * TERRAIN_EXTENT_MAX_M, "N m"),
        }
        for name, (limit, unit) in limits.items():
            value = np.asarray(getattr(self, name), dtype=float)
            if value.shape != (3,) or not np.all(np.isfinite(value)):
                raise InputError(f"external load {name} must be 3 finite numbers, got {value!r}")
            if np.abs(value).max() > limit:
                raise InputError(
                    f"external load {name} {value.tolist()}: each component within "
                    f"[-{limit:g}, {limit:g}] {unit} expected"
                )
            object.__setattr__(self, name, value)

    def to_dict(self) -> dict[str, object]:
        return {
            "force": self.force.tolist(),
            "point": self.point.tolist(),
            "moment": self.moment.tolist(),
            "module": self.module,
        }


@dataclass(frozen=True)
class StanceLoad:
    """Total load on the platform, reduced to a wrench about ``reference`` (world).

    Attributes
    ----------
    weight_N
        Magnitude of the robot's weight [N].
    com
        (3,) centre of mass [m].
    gravity
        (3,) gravity vector [m/s^2].
    force, moment
        (3,) total applied force [N] and moment about ``reference`` [N m] (weight included).
    reference
        (3,) point the moment is taken about [m] (the centre of mass).
    parts
        The same load split by module when inter-module joints are compliant (each module's
        weight, the external load); empty on a rigid platform.
    joint_force_Nm
        (nc,) generalised forces of the load on the compliant joints' rotations [N m]
        (Pinocchio Jacobians; :func:`legforce.robot.platform.joint_generalised_forces`).
    external
        The external load as given (``None``: the weight alone); with compliant joints its
        ``module`` is the one it acts on (given or nearest).
    """

    weight_N: float
    com: np.ndarray
    gravity: np.ndarray
    force: np.ndarray
    moment: np.ndarray
    reference: np.ndarray
    parts: tuple[ModuleLoad, ...] = ()
    joint_force_Nm: np.ndarray = field(default_factory=lambda: np.zeros(0))
    external: ExternalLoad | None = None

    @cached_property
    def wrench(self) -> np.ndarray:
        """(6,) ``[force, moment]`` about ``reference``."""
        return np.concatenate([self.force, self.moment])


def stance_load(placement: Placement, external: ExternalLoad | None = None) -> StanceLoad:
    """Weight ``m g`` at the Pinocchio centre of mass plus ``external``, about the com.

    With compliant inter-module joints the load is also split by module (``parts``) and reduced
    to the joints' generalised forces (``joint_force_Nm``).
    """
    robot = placement.robot
    com = robot.center_of_mass(placement.q)
    gravity = np.asarray(placement.surface.gravity, dtype=float)
    force = robot.mass * gravity
    moment = np.zeros(3)
    if external is not None:
        force = force + external.force
        moment = moment + np.cross(external.point - com, external.force) + external.moment
    parts: tuple[ModuleLoad, ...] = ()
    joint_force = np.zeros(0)
    joints = compliant_joints(robot, placement.q)
    if joints:
        applied = None
        if external is not None:
            module = external_module(robot, placement.q, external.point, external.module)
            applied = (external.force, external.point, external.moment, module)
            external = replace(external, module=module)
        parts = module_loads(robot, placement.q, gravity, applied)
        joint_force = joint_generalised_forces(robot, placement.q, gravity, joints, applied)
    return StanceLoad(
        weight_N=robot.mass * math.sqrt(gravity @ gravity),  # np.linalg.norm's sum
        com=com,
        gravity=gravity,
        force=force,
        moment=moment,
        reference=com,
        parts=parts,
        joint_force_Nm=joint_force,
        external=external,
    )


def parse_load(text: str) -> ExternalLoad:
    """Parse ``FX,FY,FZ@X,Y,Z`` [N @ m] (the CLI's ``--load``)."""
    try:
        force_text, point_text = text.split("@")
        force = [float(v) for v in force_text.split(",")]
        point = [float(v) for v in point_text.split(",")]
    except ValueError:
        raise InputError(
            f"--load: expected FX,FY,FZ@X,Y,Z (newtons at metres), got {text!r}"
        ) from None
    if len(force) != 3 or len(point) != 3:
        raise InputError(f"--load: expected FX,FY,FZ@X,Y,Z (3 numbers each), got {text!r}")
    if not np.all(np.isfinite([*force, *point])):
        raise InputError(f"--load: expected finite numbers FX,FY,FZ@X,Y,Z, got {text!r}")
    return ExternalLoad(force=np.array(force), point=np.array(point))
