"""Robot descriptions: the modular walking robot of seed 001 and URDF robots with a sidecar.

The models here are the validated form of ``robots/*.yaml``; they are frozen, reject unknown keys
and check every number once, at load, so the rest of legforce can trust them.

Modular robots (seed 001, sections 2-3): N modules, each a rigid platform carrying two legs; each
leg a chain of three revolute joints given by standard Denavit-Hartenberg parameters
``A_j = Rz(theta_j) Tz(d_j) Tx(a_j) Rx(alpha_j)`` with ``theta_j = q_j + theta_offset_j``
(seed-math 2.2); consecutive modules joined by three revolute inter-module joints (theta7..theta9
between modules 1 and 2, theta10..theta12 between 2 and 3), also given by DH parameters.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Annotated, Literal

import numpy as np

from legforce.core import validation
from legforce.core.description import (
    Angle,
    FileName,
    Mass,
    Mu,
    Name,
    PositiveRobotLength,
    RobotLength,
    Strict,
    UrdfName,
    real,
)
from legforce.core.limits import (
    EFFORT_MAX_NM,
    INERTIA_MAX_KG_M2,
    MODULAR_MAX_MODULES,
    MODULUS_MAX_PA,
    SECTION_MAX,
    STIFFNESS_MAX,
    STIFFNESS_MIN,
)
from legforce.core.validation import Field

__all__ = [
    "DHJointSpec",
    "InertiaSpec",
    "InterModuleJointSpec",
    "InterModuleSpec",
    "LegSpec",
    "ModularRobotSpec",
    "ModuleSpec",
    "PoseSpec",
    "RobotSpec",
    "SectionEstimateSpec",
    "SectionSpec",
    "SegmentSpec",
    "UrdfFootSpec",
    "UrdfLegSpec",
    "UrdfRobotSpec",
    "section_body",
    "segment_ends",
]

# Every number of a robot description: finite, within the physical ranges of legforce.core.limits
# (README, "Descriptions"); ints are accepted for floats, booleans and strings are not.
InertiaComponent = real(ge=-INERTIA_MAX_KG_M2, le=INERTIA_MAX_KG_M2)
Modulus = real(gt=0, le=MODULUS_MAX_PA)
SectionValue = real(gt=0, le=SECTION_MAX)
Stiffness = real(gt=0, le=STIFFNESS_MAX)  # and >= STIFFNESS_MIN, checked by the models
Effort = real(gt=0, le=EFFORT_MAX_NM)
Vec3 = tuple[RobotLength, RobotLength, RobotLength]
PositiveVec3 = tuple[PositiveRobotLength, PositiveRobotLength, PositiveRobotLength]
SEGMENT_NAMES = ("upper", "middle", "lower")


def inertia_tensor(values: tuple[float, ...]) -> np.ndarray:
    """(3, 3) symmetric inertia from ``[Ixx, Iyy, Izz(, Ixy, Ixz, Iyz)]``."""
    ixx, iyy, izz = values[:3]
    ixy, ixz, iyz = values[3:] if len(values) == 6 else (0.0, 0.0, 0.0)
    return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]], dtype=float)


def _check_inertia(value: tuple[float, ...]) -> tuple[float, ...]:
    """A physical inertia: positive definite and obeying the triangle inequality."""
    eig = np.linalg.eigvalsh(inertia_tensor(value))
    if eig.min() <= 0.0:
        raise ValueError(f"inertia must be positive definite, eigenvalues {eig.round(12).tolist()}")
    if eig[0] + eig[1] < eig[2] * (1 - 1e-9):
        raise ValueError(
            "inertia violates the triangle inequality (I1 + I2 >= I3): not a physical body"
        )
    return value


InertiaValues = Annotated[
    tuple[InertiaComponent, InertiaComponent, InertiaComponent]
    | tuple[
        InertiaComponent,
        InertiaComponent,
        InertiaComponent,
        InertiaComponent,
        InertiaComponent,
        InertiaComponent,
    ],
    validation.AfterValidator(_check_inertia),
]


class PoseSpec(Strict):
    """A rigid placement: translation ``xyz`` [m], then fixed-axis roll-pitch-yaw ``rpy``."""

    xyz: Vec3 = Field((0.0, 0.0, 0.0), description="translation [m]")
    rpy: tuple[Angle, Angle, Angle] = Field(
        (0.0, 0.0, 0.0), description="roll, pitch, yaw about fixed x, y, z [angle_unit]"
    )


class InertiaSpec(Strict):
    """Mass properties of a rigid body, in the body's own frame."""

    mass: Mass = Field(description="mass [kg]")
    com: Vec3 = Field((0.0, 0.0, 0.0), description="centre of mass in the body frame [m]")
    inertia: InertiaValues = Field(
        description="inertia about the centre of mass, body axes: [Ixx, Iyy, Izz] or "
        "[Ixx, Iyy, Izz, Ixy, Ixz, Iyz] [kg m^2]"
    )

    def tensor(self) -> np.ndarray:
        """(3, 3) inertia about the centre of mass [kg m^2]."""
        return inertia_tensor(self.inertia)


class SectionSpec(Strict):
    """Beam section of a leg segment (Euler-Bernoulli), for the flexibility method.

    Give the ``section`` by shape (``{shape: tube, outer_diameter, wall}``, ``rect_tube {b, h,
    wall}``, ``round {d}``, ``rect {b, h}``, or ``direct {A, I_y, I_z, J, c_y, c_z}``; see
    :mod:`legforce.sections.shapes`) with a ``material`` (a shipped name or ``{E, G, density,
    allowable}``): stiffnesses, axial stiffness and stresses follow. Or, without stresses, the
    material and geometry ``E, G, I_y, I_z, J`` (optionally ``A``) or the stiffnesses ``EI_y,
    EI_z, GI_x`` directly (optionally ``EA``). Local axes (architecture.md): x from proximal to
    distal joint, y the joint axis made perpendicular to x, z = x cross y.
    """

    section: dict[str, float | str] | None = Field(
        None, description="the section by shape [m] (needs material)"
    )
    #: the section and material built from ``section`` and ``material`` (validation)
    _shape: tuple | None = validation.PrivateAttr(None)
    _stiffness: dict | None = validation.PrivateAttr(None)  # stiffness(), computed once
    material: str | dict[str, float | str] | None = Field(
        None,
        description="a shipped material's name, or {E [Pa], G [Pa], density [kg/m^3], allowable "
        "[Pa], source} (needs section)",
    )

    E: Modulus | None = Field(None, description="Young's modulus [Pa]")
    G: Modulus | None = Field(None, description="shear modulus [Pa]")
    I_y: SectionValue | None = Field(None, description="second moment about local y [m^4]")
    I_z: SectionValue | None = Field(None, description="second moment about local z [m^4]")
    J: SectionValue | None = Field(None, description="torsion constant [m^4]")
    A: SectionValue | None = Field(None, description="cross-section area [m^2]")
    EI_y: Stiffness | None = Field(None, description="bending stiffness about y [N m^2]")
    EI_z: Stiffness | None = Field(None, description="bending stiffness about z [N m^2]")
    GI_x: Stiffness | None = Field(None, description="torsional stiffness [N m^2]")
    EA: Stiffness | None = Field(None, description="axial stiffness [N] (optional)")

    @validation.model_validator(mode="after")
    def _one_complete_set(self) -> SectionSpec:
        if self.section is not None or self.material is not None:
            return self._shaped()
        material = {k: getattr(self, k) for k in ("E", "G", "I_y", "I_z", "J")}
        direct = {k: getattr(self, k) for k in ("EI_y", "EI_z", "GI_x")}
        has_material = any(v is not None for v in material.values())
        has_direct = any(v is not None for v in direct.values())
        if has_material and has_direct:
            raise ValueError("give either E, G, I_y, I_z, J or EI_y, EI_z, GI_x, not both")
        chosen = material if has_material else direct
        missing = [k for k, v in chosen.items() if v is None]
        if not (has_material or has_direct) or missing:
            need = ", ".join(missing) if missing else "EI_y, EI_z, GI_x (or E, G, I_y, I_z, J)"
            raise ValueError(f"incomplete beam section: missing {need}")
        if self.A is not None and not has_material:
            raise ValueError("A needs E; with direct stiffnesses give EA instead")
        if self.EA is not None and self.A is not None:
            raise ValueError("give either A (with E) or EA, not both")
        self._check_range("E, G, I_y, I_z, J, A")
        return self

    def _check_range(self, source: str) -> None:
        for key, value in self.stiffness().items():
            if value is not None and not STIFFNESS_MIN <= value <= STIFFNESS_MAX:
                raise ValueError(
                    f"effective {key} = {value:.6g} (from {source}) is outside "
                    f"[{STIFFNESS_MIN:g}, {STIFFNESS_MAX:g}] (SI units)"
                )

    def _shaped(self) -> SectionSpec:
        """A section by shape with its material: nothing else may be given."""
        others = [
            k
            for k in ("E", "G", "I_y", "I_z", "J", "A", "EI_y", "EI_z", "GI_x", "EA")
            if getattr(self, k) is not None
        ]
        if others:
            raise ValueError(f"give either section and material or {', '.join(others)}, not both")
        if self.section is None or self.material is None:
            raise ValueError("section and material go together (a section needs E and G)")
        from legforce.core.errors import InputError
        from legforce.sections.materials import inline_material, material
        from legforce.sections.shapes import section_from_shape

        try:
            shaped = section_from_shape(self.section)
            named = isinstance(self.material, str)
            mat = material(self.material) if named else inline_material(self.material)
        except InputError as exc:
            raise ValueError(str(exc)) from None
        self._shape = (shaped, mat)  # built once, here
        self._check_range("the section and material")
        return self

    def beam_section(self):
        """The :class:`~legforce.sections.shapes.Section` (``None`` without a shape)."""
        return None if self._shape is None else self._shape[0]

    def beam_material(self):
        """The :class:`~legforce.sections.materials.Material` (``None`` without one)."""
        return None if self._shape is None else self._shape[1]

    def stiffness(self) -> dict[str, float | None]:
        """Effective ``EI_y, EI_z, GI_x`` [N m^2] and ``EA`` [N] (``None`` if not given);
        computed once (every stance's structure asks for it)."""
        if self._stiffness is None:
            self._stiffness = self._effective_stiffness()
        return dict(self._stiffness)

    def _effective_stiffness(self) -> dict[str, float | None]:
        if self._shape is not None:
            sec, mat = self._shape
            return {
                "EI_y": mat.E_Pa * sec.I_y_m4,
                "EI_z": mat.E_Pa * sec.I_z_m4,
                "GI_x": mat.G_Pa * sec.J_m4,
                "EA": mat.E_Pa * sec.A_m2,
            }
        if self.E is not None:
            assert self.G and self.I_y and self.I_z and self.J
            return {
                "EI_y": self.E * self.I_y,
                "EI_z": self.E * self.I_z,
                "GI_x": self.G * self.J,
                "EA": self.E * self.A if self.A is not None else None,
            }
        return {"EI_y": self.EI_y, "EI_z": self.EI_z, "GI_x": self.GI_x, "EA": self.EA}


#: Names of the joints a modular robot's model has besides its own: looked up by name, a joint
#: of the same name would silently resolve to them.
RESERVED_JOINT_NAMES = {"universe": "world (Pinocchio's joint 0)", "root": "free-flyer base joint"}


class DHJointSpec(Strict):
    """A revolute joint by standard Denavit-Hartenberg parameters (seed-math 2.2)."""

    name: Name = Field(description="joint name (unique in the robot)")
    a: RobotLength = Field(description="link length along x_j [m]")
    alpha: Angle = Field(description="link twist about x_j [angle_unit]")
    d: RobotLength = Field(0.0, description="link offset along z_(j-1) [m]")
    theta_offset: Angle = Field(0.0, description="theta_j = q_j + theta_offset [angle_unit]")
    limits: tuple[Angle, Angle] = Field(description="[min, max] of q_j [angle_unit]")
    effort: Effort | None = Field(None, description="torque limit [N m] (optional)")

    @validation.field_validator("name")
    @classmethod
    def _not_reserved(cls, name: str) -> str:
        if name in RESERVED_JOINT_NAMES:
            raise ValueError(
                f"{name!r} is the name of the model's {RESERVED_JOINT_NAMES[name]} (a joint of "
                "that name would be taken for it); choose another name"
            )
        return name

    @validation.field_validator("limits")
    @classmethod
    def _ordered(cls, value: tuple[float, float]) -> tuple[float, float]:
        if not value[0] < value[1]:
            raise ValueError(f"limits must be [min, max] with min < max, got {list(value)}")
        return value


class InterModuleJointSpec(DHJointSpec):
    """An inter-module revolute joint: DH parameters and an optional rotational spring.

    Without ``stiffness`` the joint is locked (the modules it joins move as one rigid body, the
    seed's hypothesis); with it the joint is a linear rotational spring of that stiffness about
    its axis, ``moment = stiffness * rotation``, in SI units whatever ``angle_unit`` is.
    """

    stiffness: Stiffness | None = Field(
        None,
        description="rotational spring stiffness about the joint axis [N m/rad], always SI "
        "(absent: locked joint, rigid platform)",
    )

    @validation.field_validator("stiffness")
    @classmethod
    def _not_too_soft(cls, value: float | None) -> float | None:
        if value is not None and value < STIFFNESS_MIN:
            raise ValueError(f"must be at least {STIFFNESS_MIN:g} N m/rad, got {value!r}")
        return value


def _mass_or_from_section(value: object, handler: Callable[[object], object]) -> object:
    """A mass [kg] (validated as every mass), or the word ``from_section``."""
    if value == "from_section":
        return value
    if isinstance(value, str):
        raise ValueError(f"must be a mass [kg] or from_section, got {value!r}")
    return handler(value)


class SegmentSpec(SectionSpec):
    """A leg segment: rigid body of link j (mass properties in DH frame j) and its beam section.

    ``mass: from_section`` (with a section and material, no ``com`` or ``inertia``) makes the
    segment a uniform prismatic bar (:func:`section_body`): mass ``density A L``, centre of
    mass at mid-length, inertia of the bar; ``L`` the segment's length as the structure uses it
    (from its proximal joint origin to the next, or to the foot), set by the robot's validation.
    """

    name: Literal["upper", "middle", "lower"] = Field(description="upper, middle or lower")
    mass: Annotated[Mass, validation.WrapValidator(_mass_or_from_section)] = Field(
        description="mass [kg], or from_section (density x area x length; needs section and "
        "material, and then no com or inertia)"
    )
    com: Vec3 | None = Field(
        None, description="centre of mass in DH frame j [m] (default: the frame origin)"
    )
    inertia: InertiaValues | None = Field(
        None,
        description="inertia about the centre of mass, DH frame j axes [kg m^2] (required "
        "unless mass is from_section)",
    )
    #: the body of a ``from_section`` segment (set by :class:`ModularRobotSpec`'s validation)
    _body: InertiaSpec | None = validation.PrivateAttr(None)

    @validation.model_validator(mode="after")
    def _mass_given_or_from_section(self) -> SegmentSpec:
        if self.mass != "from_section":
            if self.inertia is None:
                raise ValueError("inertia is required (or mass: from_section with a section)")
            return self
        if self.beam_section() is None:
            raise ValueError(
                "mass: from_section needs the segment's section and material (section: {shape: "
                "...}, material: ...) to give density x area x length"
            )
        given = [k for k in ("com", "inertia") if getattr(self, k) is not None]
        if given:
            raise ValueError(
                f"mass: from_section gives the {' and '.join(given)} too (centre of mass at "
                f"mid-length, the bar's inertia): remove {', '.join(given)}"
            )
        return self

    @property
    def from_section(self) -> bool:
        """The mass properties follow from the section (``mass: from_section``)."""
        return self.mass == "from_section"

    def body(self) -> InertiaSpec:
        """The segment's mass properties in DH frame j."""
        if self.from_section:
            if self._body is None:
                raise AssertionError("a from_section segment's body is set by the robot's check")
            return self._body
        assert self.inertia is not None and not isinstance(self.mass, str)
        return InertiaSpec(mass=self.mass, com=self.com or (0.0, 0.0, 0.0), inertia=self.inertia)


def section_body(segment: SegmentSpec, start_m: np.ndarray, end_m: np.ndarray) -> InertiaSpec:
    """Mass properties of a ``from_section`` segment running from ``start_m`` to ``end_m``
    (DH frame j coordinates [m]): a uniform prismatic bar of the section's area ``A`` and
    material density ``rho``.

    Mass ``m = rho A L``, centre of mass at mid-length; inertia about it
    ``(m L^2 / 12 + rho L I_t) (1 - u u^T) + rho L (I_y + I_z) u u^T`` with ``u`` the unit
    axis, ``I_y, I_z`` the section's second moments of area and ``I_t = (I_y + I_z) / 2``: exact
    for a round section (tube, bar); for a rectangular one the transverse rotary term uses the
    mean ``I_t`` (its orientation about the axis is not kept; a term of order ``(b / L)^2`` of
    the ``m L^2 / 12`` that dominates).

    Raises
    ------
    ValueError
        The segment has zero length.
    """
    section, material = segment.beam_section(), segment.beam_material()
    assert section is not None and material is not None
    axis = np.asarray(end_m, dtype=float) - np.asarray(start_m, dtype=float)
    length = float(np.linalg.norm(axis))
    if length < 1e-9:
        raise ValueError("from_section needs a segment of nonzero length")
    u = axis / length
    rho = material.density_kg_m3
    mass = rho * section.A_m2 * length
    transverse = mass * length**2 / 12 + rho * length * (section.I_y_m4 + section.I_z_m4) / 2
    axial = rho * length * (section.I_y_m4 + section.I_z_m4)
    tensor = transverse * (np.eye(3) - np.outer(u, u)) + axial * np.outer(u, u)
    com = 0.5 * (np.asarray(start_m, dtype=float) + np.asarray(end_m, dtype=float))
    six = (tensor[0, 0], tensor[1, 1], tensor[2, 2], tensor[0, 1], tensor[0, 2], tensor[1, 2])
    return InertiaSpec(
        mass=float(mass),
        com=tuple(float(c) for c in com),  # type: ignore[arg-type]
        inertia=tuple(float(v) for v in six),  # type: ignore[arg-type]
    )


class LegSpec(Strict):
    """A 3-revolute leg on a module platform (seed 001: upper, middle, lower elements)."""

    name: Name = Field(description="leg (and foot) name, e.g. LF")
    module: Name = Field(description="name of the module carrying the leg")
    mount: PoseSpec = Field(
        default_factory=PoseSpec, description="platform frame -> DH frame 0 of the leg (A_0)"
    )
    joints: list[DHJointSpec] = Field(description="hip, knee, ankle joints")
    foot: Vec3 = Field((0.0, 0.0, 0.0), description="foot point in DH frame 3 [m]")
    segments: list[SegmentSpec] = Field(description="upper, middle, lower segments")
    stance: tuple[Angle, Angle, Angle] = Field(
        description="nominal joint angles q1, q2, q3 of the standing pose [angle_unit]"
    )
    mu: Mu | None = Field(None, description="foot friction coefficient [-]")

    @validation.field_validator("joints")
    @classmethod
    def _three_joints(cls, value: list[DHJointSpec]) -> list[DHJointSpec]:
        if len(value) != 3:
            raise ValueError(f"a modular leg has exactly 3 joints, got {len(value)}")
        return value

    @validation.field_validator("segments")
    @classmethod
    def _three_segments(cls, value: list[SegmentSpec]) -> list[SegmentSpec]:
        names = tuple(s.name for s in value)
        if names != SEGMENT_NAMES:
            raise ValueError(
                f"segments must be upper, middle, lower in that order, got {list(names)}"
            )
        return value


class ModuleSpec(Strict):
    """A module: one rigid platform (the seed's hypothesis: much stiffer than the legs)."""

    name: Name = Field(description="module name, e.g. M1")
    platform: InertiaSpec = Field(description="platform mass properties (platform frame)")
    size: PositiveVec3 | None = Field(
        None, description="platform box [length, width, height] [m], for plots"
    )


class InterModuleSpec(Strict):
    """Three revolute joints between two consecutive modules (theta7..9, theta10..12)."""

    parent: Name = Field(description="front module")
    child: Name = Field(description="rear module")
    mount: PoseSpec = Field(description="parent platform frame -> DH frame of the first joint")
    joints: list[InterModuleJointSpec] = Field(
        description="three DH joints, each optionally compliant"
    )
    child_mount: PoseSpec = Field(description="DH frame of the last joint -> child platform frame")
    stance: tuple[Angle, Angle, Angle] = Field(
        (0.0, 0.0, 0.0), description="nominal angles of the three joints [angle_unit]"
    )

    @validation.field_validator("joints")
    @classmethod
    def _three_joints(cls, value: list[InterModuleJointSpec]) -> list[InterModuleJointSpec]:
        if len(value) != 3:
            raise ValueError(f"modules are joined by exactly 3 joints, got {len(value)}")
        return value


class ModularRobotSpec(Strict):
    """The modular walking robot of seed 001 (``kind: modular``)."""

    kind: Literal["modular"]
    name: Name = Field(description="robot name")
    description: str = ""
    provenance: str = Field("", description="where the numbers come from")
    angle_unit: Literal["rad", "deg"] = Field("rad", description="unit of every angle in the file")
    foot_mu: Mu = Field(0.8, description="foot friction coefficient [-]")
    modules: list[ModuleSpec] = Field(
        min_length=1, description=f"modules, front to rear (at most {MODULAR_MAX_MODULES})"
    )
    inter_module: list[InterModuleSpec] = Field(
        default_factory=list, description="joints between consecutive modules"
    )
    legs: list[LegSpec] = Field(description="two legs per module")
    gait_order: list[Name] | None = Field(
        None,
        description="every foot once, in the wave gait's lift-off order (default: from the "
        "feet's positions, legforce.gait.plan.gait_order)",
    )

    @validation.field_validator("modules", mode="before")
    @classmethod
    def _not_too_many(cls, value: object) -> object:
        if isinstance(value, list) and len(value) > MODULAR_MAX_MODULES:
            raise ValueError(
                f"{len(value)} modules; at most {MODULAR_MAX_MODULES} are supported (time and "
                "memory of an analysis grow with the cube of the number of joints)"
            )
        return value

    @validation.model_validator(mode="after")
    def _consistent(self) -> ModularRobotSpec:
        names = [m.name for m in self.modules]
        _unique(names, "module")
        if len(self.inter_module) != len(names) - 1:
            raise ValueError(
                f"{len(names)} modules need {len(names) - 1} inter_module entries, "
                f"got {len(self.inter_module)}"
            )
        for k, link in enumerate(self.inter_module):
            expected = (names[k], names[k + 1])
            if (link.parent, link.child) != expected:
                raise ValueError(
                    f"inter_module[{k}] must join {expected[0]} -> {expected[1]}, "
                    f"got {link.parent} -> {link.child}"
                )
        for k, leg in enumerate(self.legs):
            if leg.module not in names:
                raise ValueError(
                    f"legs[{k}].module {leg.module!r} is not a module ({', '.join(names)})"
                )
        for name in names:
            count = sum(leg.module == name for leg in self.legs)
            if count != 2:
                raise ValueError(f"module {name} must carry 2 legs, got {count}")
        _unique([leg.name for leg in self.legs], "leg")
        joints = [j.name for leg in self.legs for j in leg.joints]
        joints += [j.name for link in self.inter_module for j in link.joints]
        _unique(joints, "joint")
        for k, leg in enumerate(self.legs):
            self._section_bodies(k, leg)
        _check_gait_order(self.gait_order, [leg.name for leg in self.legs])
        return self

    def _section_bodies(self, k_leg: int, leg: LegSpec) -> None:
        """Set the body of each ``mass: from_section`` segment of ``leg`` from its length."""
        for j, (joint, segment) in enumerate(zip(leg.joints, leg.segments, strict=True)):
            if not segment.from_section:
                continue
            start, end = segment_ends(joint, self.angle(joint.alpha))
            if j == len(leg.joints) - 1:
                end = np.asarray(leg.foot, dtype=float)
            try:
                segment._body = section_body(segment, start, end)
            except (ValueError, validation.ValidationError) as exc:
                text = str(exc).splitlines()[0] if isinstance(exc, ValueError) else str(exc)
                raise ValueError(f"legs[{k_leg}].segments[{j}].mass: {text}") from None

    def angle(self, value: float) -> float:
        """Convert an angle of the file to radians."""
        return float(np.radians(value)) if self.angle_unit == "deg" else float(value)


class UrdfFootSpec(Strict):
    """A foot of a URDF robot: a frame of the URDF (link or fixed-joint child)."""

    name: Name = Field(description="foot name, e.g. LF")
    frame: UrdfName = Field(description="URDF frame (link) at the foot point")
    mu: Mu | None = Field(None, description="foot friction coefficient [-]")
    radius: PositiveRobotLength | None = Field(
        None, description="ball foot centred at the frame origin: its radius [m]"
    )
    offset: PositiveRobotLength | None = Field(
        None,
        description="the sole lies this far from the frame origin along -n, n the "
        "terrain's outward normal [m]",
    )
    wheel: bool = Field(
        False,
        description="the foot is a wheel of `radius` centred at the frame origin, on the axle of "
        "the frame's joint (the wheel joint, taken as braked): placement keeps the axle "
        "perpendicular to the terrain normal, so the rim point below the centre is the contact",
    )

    @validation.model_validator(mode="after")
    def _one_sole(self) -> UrdfFootSpec:
        if self.radius is not None and self.offset is not None:
            raise ValueError("give either radius (a ball foot) or offset, not both")
        if self.wheel and self.radius is None:
            raise ValueError("a wheel foot needs its radius (the wheel's, in m)")
        return self

    @property
    def sole_m(self) -> float:
        """Distance from the frame origin to the sole along the contact normal [m]."""
        return float(self.radius or self.offset or 0.0)


class UrdfLegSpec(Strict):
    """Optional beam sections of a URDF leg: one per joint of the chain to the foot, root first."""

    foot: Name = Field(description="the foot this leg ends in")
    segments: list[SectionSpec] = Field(min_length=1, description="sections, hip first")


class SectionEstimateSpec(Strict):
    """``legs: {estimate: {material: NAME}}``: every leg segment a round tube of ``material``
    with its URDF link's mass and axial inertia (:mod:`legforce.sections.estimate`)."""

    material: str | dict[str, float | str] = Field(
        description="a shipped material's name, or {E [Pa], G [Pa], density [kg/m^3], allowable "
        "[Pa], source}"
    )

    @validation.field_validator("material")
    @classmethod
    def _known(cls, value: str | dict[str, float | str]) -> str | dict[str, float | str]:
        from legforce.core.errors import InputError
        from legforce.sections.materials import inline_material, material

        try:
            material(value) if isinstance(value, str) else inline_material(value)
        except InputError as exc:
            raise ValueError(str(exc)) from None
        return value

    def beam_material(self):
        """The :class:`~legforce.sections.materials.Material` of the estimated tubes."""
        from legforce.sections.materials import inline_material, material

        named = isinstance(self.material, str)
        return material(self.material) if named else inline_material(self.material)  # type: ignore[arg-type]


def _legs_estimate(data: object) -> object:
    """``legs: {estimate: {...}}`` -> ``legs: []`` and ``section_estimate: {...}``."""
    if not isinstance(data, dict) or not isinstance(data.get("legs"), dict):
        return data
    legs = data["legs"]
    if set(legs) != {"estimate"}:
        others = ", ".join(sorted(str(k) for k in legs if k != "estimate")) or "none"
        raise ValueError(
            "legs must be a list of legs with their segments, or {estimate: {material: NAME}} "
            f"alone (estimated sections replace explicit ones); other keys: {others}"
        )
    if "section_estimate" in data:
        raise ValueError("give legs: {estimate: ...} or section_estimate, not both")
    from legforce.core.description import _describe

    try:
        estimate = SectionEstimateSpec.model_validate(legs["estimate"])
    except validation.ValidationError as exc:
        path, problem = _describe(exc.errors()[0], SectionEstimateSpec)
        raise ValueError(f"legs.estimate{'.' + path if path else ''}: {problem}") from None
    out = {k: v for k, v in data.items() if k != "legs"}
    out["section_estimate"] = estimate
    return out


def _legs_or_estimate_schema(schema: dict) -> None:
    """JSON schema of ``legs``: the list of legs, or ``{estimate: {material}}`` (which the
    validation turns into ``section_estimate``)."""
    as_list = {k: schema.pop(k) for k in ("type", "items") if k in schema}
    estimate = {
        "type": "object",
        "properties": {
            "estimate": {
                "type": "object",
                "properties": {
                    "material": {
                        "anyOf": [{"type": "string"}, {"type": "object"}],
                        "description": "a shipped material's name, or {E, G, density, allowable}",
                    }
                },
                "required": ["material"],
                "additionalProperties": False,
            }
        },
        "required": ["estimate"],
        "additionalProperties": False,
    }
    schema["anyOf"] = [as_list, estimate]


class UrdfRobotSpec(Strict):
    """Any URDF legged robot with a sidecar naming its feet (``kind: urdf``)."""

    kind: Literal["urdf"]
    name: Name = Field(description="robot name")
    description: str = ""
    provenance: str = ""
    urdf: FileName = Field(
        description="URDF file: a path relative to this file, or package://PACKAGE/PATH"
    )
    package_dirs: list[FileName] = Field(
        default_factory=list,
        description="directories searched for package:// URIs (relative to this file), before "
        "ROS_PACKAGE_PATH and AMENT_PREFIX_PATH",
    )
    data_package: Literal["example-robot-data"] | None = Field(
        None,
        description="installed Python distribution holding the URDF (the robot library, "
        "pip install legforce[robots]): its data folder is searched first for package:// URIs",
    )
    angle_unit: Literal["rad", "deg"] = "rad"
    foot_mu: Mu = Field(0.8, description="foot friction coefficient [-]")
    feet: list[UrdfFootSpec] = Field(min_length=1, description="the feet")
    stance: dict[UrdfName, Angle] = Field(
        default_factory=dict,
        description="joint name -> nominal angle [angle_unit]; others 0 (a joint named by "
        "digits, 0: 10, is the URDF's joint '0')",
    )
    legs: list[UrdfLegSpec] = Field(
        default_factory=list,
        description="beam sections, or {estimate: {material: NAME}} (sections estimated from "
        "the URDF links)",
        json_schema_extra=_legs_or_estimate_schema,
    )
    section_estimate: SectionEstimateSpec | None = Field(
        None, description="what legs: {estimate: ...} sets: estimate every leg's sections"
    )
    gait_order: list[Name] | None = Field(
        None,
        description="every foot once, in the wave gait's lift-off order (default: from the "
        "feet's positions, legforce.gait.plan.gait_order)",
    )

    _estimate_in_legs = validation.model_validator(mode="before")(_legs_estimate)

    @validation.model_validator(mode="after")
    def _consistent(self) -> UrdfRobotSpec:
        _unique([f.name for f in self.feet], "foot")
        names = {f.name for f in self.feet}
        for k, leg in enumerate(self.legs):
            if leg.foot not in names:
                raise ValueError(
                    f"legs[{k}].foot {leg.foot!r} is not a foot ({', '.join(sorted(names))})"
                )
        _check_gait_order(self.gait_order, [f.name for f in self.feet])
        return self

    def angle(self, value: float) -> float:
        return float(np.radians(value)) if self.angle_unit == "deg" else float(value)


RobotSpec = ModularRobotSpec | UrdfRobotSpec


def segment_ends(joint: DHJointSpec, alpha_rad: float) -> tuple[np.ndarray, np.ndarray]:
    """The ends [m] of the segment of DH joint j in DH frame j: from the origin of frame j-1,
    ``-Rx(alpha)^T (a, 0, d)``, to the origin of frame j (the structure's segment runs between
    consecutive joint origins; the last one ends at the foot instead)."""
    c, s = np.cos(alpha_rad), np.sin(alpha_rad)
    start = -np.array([joint.a, joint.d * s, joint.d * c], dtype=float)
    return start, np.zeros(3)


def _unique(names: list[str], what: str) -> None:
    seen: set[str] = set()
    for name in names:
        if name in seen:
            raise ValueError(f"{what} name {name!r} is used twice")
        seen.add(name)


def _check_gait_order(order: list[str] | None, feet: list[str]) -> None:
    """``gait_order`` (if given) names every foot exactly once."""
    if order is None:
        return
    for k, name in enumerate(order):
        if name not in feet:
            raise ValueError(f"gait_order[{k}] {name!r} is not a foot ({', '.join(feet)})")
        if name in order[:k]:
            raise ValueError(f"gait_order[{k}] {name!r} is listed twice (every foot once)")
    missing = [f for f in feet if f not in order]
    if missing:
        raise ValueError(
            f"gait_order misses the feet {', '.join(missing)} (expected every foot once)"
        )
