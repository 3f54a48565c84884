"""The cam block of a leg mechanism's description (issue 12): its masses, lengths, spring law
and range, validated (:mod:`legforce.leg.cam` solves and writes the cam)."""

from __future__ import annotations

from typing import Annotated, Any, Literal

from legforce.core import validation
from legforce.core.constants import STANDARD_GRAVITY
from legforce.core.description import (
    Angle,
    PositiveRobotLength,
    RobotLength,
    Strict,
    real,
    validate,
)
from legforce.core.errors import AnalysisError, DescriptionError
from legforce.core.limits import GRAVITY_MAX_MPS2, GRAVITY_MIN_MPS2, MASS_MAX_KG, ROBOT_LENGTH_MAX_M

__all__ = [
    "SHIPPED_CAM_YAML",
    "CamError",
    "CamMasses",
    "CamSpec",
    "ConstantForce",
    "LinearSpring",
    "parse_cam",
]


#: The cam block shipped for seed 001's leg. The seed gives no cam dimensions (seed-math 2.1):
#: every number here is CHOSEN (plausible for a 0.4 m leg), not the paper's.
SHIPPED_CAM_YAML = """\
cam:
  # Chosen values, not the paper's (seed 001 gives no cam dimensions).
  masses: {m3: 1.2, m4: 0.1, m7: 0.08, m8: 0.25, m9: 0.05}   # kg: link 3, pin F part,
                                                            # spring, follower, roller
  BG3: 0.12            # m, B to link 3's centre of mass, along link 3
  DF: 0.03             # m, roller centre D to the spring pin F, along link 3
  DG8: 0.02            # m, D to the follower's centre of mass, along link 3
  H: [0.0, 0.10]       # m, spring anchor on link 2 (link-2 frame: origin B, x horizontal, y up)
  roller_radius: 0.008 # m
  phi3_range_deg: [-30, 40]
  BD_initial: 0.06     # m, BD at the start of the range
  force_law: {kind: linear, stiffness: 180.0, preload: 33.0}  # N/m; N at the start
  stroke: [0.03, 0.09] # m, BD limits of the follower's slide
  pressure_angle_max_deg: 30
  samples: 141
"""


class CamError(AnalysisError):
    """The cam cannot be made as described (undercut, the follower leaves its stroke, the
    balance is singular, the spring goes slack, the pressure angle is too large): CLI exit 1.

    Attributes
    ----------
    phi3_deg
        The angle at which it happens [deg].
    """

    def __init__(self, message: str, phi3_deg: float) -> None:
        self.phi3_deg = float(phi3_deg)
        super().__init__(message)


def _length(description: str, positive: bool = False) -> Any:
    """A length of the cam [m] with its meaning (for the JSON Schema)."""
    if positive:
        return real(gt=0, le=ROBOT_LENGTH_MAX_M, description=description)
    return real(ge=-ROBOT_LENGTH_MAX_M, le=ROBOT_LENGTH_MAX_M, description=description)


#: A mass that may be left out [kg].
OptionalMass = real(ge=0, le=MASS_MAX_KG, description="mass [kg], 0 to leave it out")


class CamMasses(Strict):
    """Masses of the elements the seed's (23) names [kg]."""

    m3: real(gt=0, le=MASS_MAX_KG, description="link 3 [kg]")
    m4: OptionalMass = 0.0
    m7: OptionalMass = 0.0
    m8: real(gt=0, le=MASS_MAX_KG, description="follower 8 [kg]")
    m9: OptionalMass = 0.0


class LinearSpring(Strict):
    """``F_s7 = preload + stiffness (L - L0)``, ``L0`` the length FH at the start of the range."""

    kind: Literal["linear"]
    stiffness: real(ge=0, le=1e9, description="stiffness [N/m]")
    preload: real(ge=-1e9, le=1e9, description="tension at the start of the range [N]")


class ConstantForce(Strict):
    """A constant pull ``F_s7 = force`` (an actuator or a constant-force spring)."""

    kind: Literal["constant"]
    force: real(gt=0, le=1e9, description="pull of FH [N]")


ForceLaw = Annotated[LinearSpring | ConstantForce, validation.Field(discriminator="kind")]


class CamSpec(Strict):
    """The ``cam:`` block of a leg description (lengths in m, angles in deg, masses in kg)."""

    masses: CamMasses
    BG3: _length("B to link 3's centre of mass, along link 3 [m]")
    DF: _length("roller centre D to the spring pin F, along link 3 [m]")
    DG8: _length("roller centre D to the follower's centre of mass, along link 3 [m]")
    H: Annotated[
        tuple[RobotLength, RobotLength],
        validation.Field(description="spring anchor [X_H, Y_H] on link 2 [m] (origin B, y up)"),
    ]
    roller_radius: _length("roller radius rho [m]", positive=True)
    phi3_range_deg: Annotated[
        tuple[Angle, Angle],
        validation.Field(
            description="working range [start, end] of phi3 from the horizontal [deg]"
        ),
    ]
    BD_initial: _length("BD at the start of the range [m]", positive=True)
    force_law: ForceLaw
    stroke: Annotated[
        tuple[PositiveRobotLength, PositiveRobotLength] | None,
        validation.Field(description="[min, max] of BD on the follower's slide [m]"),
    ] = None
    pressure_angle_max_deg: real(gt=0, lt=90, description="largest pressure angle [deg]") = 45.0
    samples: Annotated[int, validation.Field(strict=True, ge=11, le=100_001)] = 181
    groove: Annotated[
        bool,
        validation.Field(
            strict=True,
            description="both flanks guide the roller (a grooved cam, form closure): both "
            "are checked for undercut",
        ),
    ] = False
    gravity: real(ge=GRAVITY_MIN_MPS2, le=GRAVITY_MAX_MPS2) = STANDARD_GRAVITY

    @validation.field_validator("phi3_range_deg")
    @classmethod
    def _range(cls, value: tuple[float, float]) -> tuple[float, float]:
        span = abs(value[1] - value[0])
        if not 0 < span < 180:
            raise ValueError(
                f"[start, end] {list(value)} spans {span:g} deg; expected 0 < |end - start| < 180"
            )
        return value

    @validation.field_validator("stroke")
    @classmethod
    def _stroke(cls, value: tuple[float, float] | None) -> tuple[float, float] | None:
        if value is not None and not value[0] < value[1]:
            raise ValueError(f"[min, max] {list(value)}: expected min < max")
        return value

    @validation.model_validator(mode="after")
    def _initial_in_stroke(self) -> CamSpec:
        if self.stroke is not None and not self.stroke[0] <= self.BD_initial <= self.stroke[1]:
            raise ValueError(
                f"BD_initial {self.BD_initial:g} m lies outside the stroke {list(self.stroke)} m"
            )
        if self.BD_initial + self.DF <= 0:
            raise ValueError("BD_initial + DF must be > 0 (the spring pin F beyond B)")
        return self


class _CamBlock(Strict):
    cam: CamSpec


def parse_cam(mapping: Any, source: str) -> CamSpec:
    """Validate the ``cam:`` block of a leg description.

    Parameters
    ----------
    mapping
        The block's parsed YAML (a mapping).
    source
        The file it came from, for messages.

    Raises
    ------
    DescriptionError
        One line naming ``source``, the key path (``cam.roller_radius``) and the problem.
    """
    if not isinstance(mapping, dict):
        raise DescriptionError(
            source, "cam", f"expected a mapping of keys, got {type(mapping).__name__}"
        )
    return validate(_CamBlock, {"cam": mapping}, source).cam
