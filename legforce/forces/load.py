"""The load on a stance: the robot's weight at its centre of mass plus an optional wrench."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from legforce.errors import InputError
from legforce.placement import Placement

__all__ = ["ExternalLoad", "StanceLoad", "parse_load", "stance_load"]


@dataclass(frozen=True)
class ExternalLoad:
    """A force [N] (and optional moment [N m]) applied at a point of the platform [m], world."""

    force: np.ndarray
    point: np.ndarray
    moment: np.ndarray = field(default_factory=lambda: np.zeros(3))

    def __post_init__(self) -> None:
        for name in ("force", "point", "moment"):
            value = np.asarray(getattr(self, name), dtype=float)
            if value.shape != (3,) or not np.all(np.isfinite(value)):
                raise InputError(f"external load {name} must be 3 finite numbers, got {value!r}")
            object.__setattr__(self, name, value)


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
    """

    weight_N: float
    com: np.ndarray
    gravity: np.ndarray
    force: np.ndarray
    moment: np.ndarray
    reference: np.ndarray

    @cached_property
    def wrench(self) -> np.ndarray:
        """(6,) ``[force, moment]`` about ``reference``."""
        return np.concatenate([self.force, self.moment])


def stance_load(placement: Placement, external: ExternalLoad | None = None) -> StanceLoad:
    """Weight ``m g`` at the Pinocchio centre of mass plus ``external``, about the com."""
    robot = placement.robot
    com = robot.center_of_mass(placement.q)
    gravity = np.asarray(placement.surface.gravity, dtype=float)
    force = robot.mass * gravity
    moment = np.zeros(3)
    if external is not None:
        force = force + external.force
        moment = moment + np.cross(external.point - com, external.force) + external.moment
    return StanceLoad(
        weight_N=float(robot.mass * np.linalg.norm(gravity)),
        com=com,
        gravity=gravity,
        force=force,
        moment=moment,
        reference=com,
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
    return ExternalLoad(force=np.array(force), point=np.array(point))
