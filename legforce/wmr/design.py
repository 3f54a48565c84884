"""The passive-linkage stair-climbing wheeled robot of seed 000: design variables and geometry.

Four-bar linkage per side (seed-math 1.2): the **body** is the frame; **link 1** is pinned to the
body at ``P`` (the limited pin joint) and carries wheel 1 (axle ``A``) and wheel 2 (axle ``B``);
**link 2** is pinned to link 1 at ``Q``, carries wheel 3 (axle ``C``) and is pinned to link 3 at
``R``; **link 3** is a two-force member pinned to the body at ``S``; ``G`` is the body's centre of
gravity. Angles: ``theta1``, ``theta2``, ``theta_b`` CCW from the x axis for link 1, link 2 and
the body; ``theta3`` CCW from the y axis for link 3. The robot moves in +x, y is up.

The position vectors are those of seed-math 1.2 ([G/I], the unique set consistent with the
seed's coefficients C31 .. C12,13 and eqs. (3), (6), (10), (13), (20), (29)):

``A - P = Rot(theta1) (L6, L5)``, ``B - P = Rot(theta1) (L6 - L12, L5)``,
``Q - P = Rot(theta1) (L4 + L6 - L11, L3 + L5 - R)``, ``Q - C = Rot(theta2) (L4, L3 - R)``,
``R - C = Rot(theta2) (L8, L7 - R)``, ``R - S = L (-sin theta3, cos theta3)``,
``P - S = Rot(theta_b) (L11 - L6 - L10, L9 - L5)``, ``G - S = Rot(theta_b) (L2 - L10, L1 + L9 - R)``
with ``L = [(L7 + L9 - R)^2 + (L8 - L10)^2]^(1/2)`` (eq. 10).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np

from legforce.core import validation
from legforce.core.constants import STANDARD_GRAVITY
from legforce.core.description import (
    Angle,
    Mass,
    Mu,
    Name,
    PositiveRobotLength,
    RobotLength,
    Strict,
    load_yaml,
    validate,
)
from legforce.core.errors import DescriptionError
from legforce.core.library import resolve

__all__ = ["WmrDesign", "WmrPose", "WmrSpec", "load_wmr", "rot", "wmr_pose"]


class WmrSpec(Strict):
    """``robots/stair_wmr.yaml``: the design variables under the paper's names (seed 000)."""

    kind: Literal["stair_wmr"]
    name: Name = "stair_wmr"
    description: str = ""
    provenance: str = ""
    L1: RobotLength = validation.Field(description="height of G in the rest pose [m]")
    L2: RobotLength = validation.Field(description="x of G ahead of the wheel-3 axle C [m]")
    L3: RobotLength = validation.Field(description="height of Q [m]")
    L4: RobotLength = validation.Field(description="x of Q [m]")
    L5: RobotLength = validation.Field(description="P below the axle line [m]")
    L6: RobotLength = validation.Field(description="P behind the wheel-1 axle A [m]")
    L7: RobotLength = validation.Field(description="height of R [m]")
    L8: RobotLength = validation.Field(description="x of R [m]")
    L9: RobotLength = validation.Field(description="S below the axle line [m]")
    L10: RobotLength = validation.Field(description="x of S [m]")
    L11: PositiveRobotLength = validation.Field(description="wheelbase A - C [m]")
    L12: PositiveRobotLength = validation.Field(description="wheelbase A - B [m]")
    R: PositiveRobotLength = validation.Field(description="wheel radius [m]")
    theta_max: Angle = validation.Field(description="limit of theta1 - theta_b at the pin P [deg]")
    M_b: Mass = validation.Field(
        description="body mass [kg] (the linkage of one side carries half)"
    )
    M_W1: Mass = validation.Field(description="mass of wheel 1 and of wheel 2, each [kg]")
    M_W2: Mass = validation.Field(description="mass of wheel 3 [kg]")
    mu: Mu = validation.Field(description="dynamic Coulomb friction coefficient [-]")
    drive: Literal["torque", "speed"] = validation.Field(
        "torque",
        description="how the wheel motors are commanded, which the climb verdicts assume: "
        "torque (a force-distribution controller sets each wheel's torque: the seed's friction "
        "law, the torques redistributed inside the friction cones where it fails) or speed "
        "(each wheel follows one commanded rim speed: the drive law, one wheel rolling at a "
        "time)",
    )

    @validation.model_validator(mode="after")
    def _geometry(self) -> WmrSpec:
        if not self.L12 < self.L11:
            raise ValueError(
                f"L12 = {self.L12} must be smaller than the wheelbase L11 = {self.L11}"
            )
        if self.L12 < 2 * self.R:
            raise ValueError(
                f"L12 = {self.L12} m is less than the wheel diameter 2 R = {2 * self.R} m: "
                "wheels 1 and 2 would overlap"
            )
        if self.theta_max <= 0:
            raise ValueError(f"theta_max must be positive, got {self.theta_max} deg")
        return self


@dataclass(frozen=True)
class WmrDesign:
    """A design: the spec's numbers, SI units (``theta_max`` in radians), ``g`` [m/s^2]."""

    name: str
    L: dict[int, float]
    R: float
    theta_max: float
    M_b: float
    M_W1: float
    M_W2: float
    mu: float
    g: float = STANDARD_GRAVITY
    #: how the wheels are commanded (:class:`WmrSpec`'s ``drive``): ``"torque"`` or ``"speed"``
    drive: str = "torque"

    @classmethod
    def from_spec(cls, spec: WmrSpec) -> WmrDesign:
        lengths = {k: float(getattr(spec, f"L{k}")) for k in range(1, 13)}
        return cls(
            spec.name,
            lengths,
            spec.R,
            float(np.radians(spec.theta_max)),
            spec.M_b,
            spec.M_W1,
            spec.M_W2,
            spec.mu,
            drive=spec.drive,
        )

    def replace(self, **changes: float) -> WmrDesign:
        """A copy with some variables changed (``L3=0.1``, ``R=0.05``, ``mu=0.6`` ...)."""
        lengths = dict(self.L)
        rest = {}
        for key, value in changes.items():
            if key.startswith("L") and key[1:].isdigit():
                lengths[int(key[1:])] = float(value)
            else:
                rest[key] = value
        fields = {**self.__dict__, "L": lengths, **rest}
        return WmrDesign(**fields)

    @property
    def link3_length(self) -> float:
        """``L`` of eq. (10) [m]."""
        L, R = self.L, self.R
        return float(np.hypot(L[7] + L[9] - R, L[8] - L[10]))

    @property
    def half_weight(self) -> float:
        """Weight carried by one side's linkage, ``(2 M_W1 + M_W2 + M_b / 2) g`` [N]."""
        return (2 * self.M_W1 + self.M_W2 + self.M_b / 2) * self.g


def rot(theta: float) -> np.ndarray:
    """2-D rotation matrix."""
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[c, -s], [s, c]])


@dataclass(frozen=True)
class WmrPose:
    """Points of the linkage [m] for given angles [rad] and wheel-3 axle position."""

    theta1: float
    theta2: float
    theta3: float
    theta_b: float
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    P: np.ndarray
    Q: np.ndarray
    R: np.ndarray
    S: np.ndarray
    G: np.ndarray
    R_from_link3: np.ndarray  # R as reached from S along link 3 (equals R when the loop closes)

    @property
    def closure_residual(self) -> np.ndarray:
        """(2,) ``R(link 2) - R(link 3)`` [m]: zero when the four-bar closes."""
        return self.R - self.R_from_link3


def wmr_pose(
    design: WmrDesign, theta1: float, theta2: float, theta3: float, theta_b: float, C: np.ndarray
) -> WmrPose:
    """All points from the angles and the wheel-3 axle ``C`` (seed-math 1.2)."""
    L, R = design.L, design.R
    C = np.asarray(C, dtype=float)
    rot1, rot2, rot_b = rot(theta1), rot(theta2), rot(theta_b)
    Q = C + rot2 @ [L[4], L[3] - R]
    P = Q - rot1 @ [L[4] + L[6] - L[11], L[3] + L[5] - R]
    A = P + rot1 @ [L[6], L[5]]
    B = P + rot1 @ [L[6] - L[12], L[5]]
    R_point = C + rot2 @ [L[8], L[7] - R]
    S = P - rot_b @ [L[11] - L[6] - L[10], L[9] - L[5]]
    G = S + rot_b @ [L[2] - L[10], L[1] + L[9] - R]
    R3 = S + design.link3_length * np.array([-np.sin(theta3), np.cos(theta3)])
    return WmrPose(theta1, theta2, theta3, theta_b, A, B, C, P, Q, R_point, S, G, R3)


def load_wmr(name_or_path: str | Path) -> WmrDesign:
    """Load a stair-WMR design by shipped name or path."""
    path = resolve(str(name_or_path), "robots")
    data = load_yaml(path, what="the stair-WMR design")
    if not isinstance(data, dict) or data.get("kind") != "stair_wmr":
        raise DescriptionError(
            str(path), "kind", "expected kind: stair_wmr (a stair-climbing WMR design)"
        )
    return WmrDesign.from_spec(validate(WmrSpec, data, str(path)))
