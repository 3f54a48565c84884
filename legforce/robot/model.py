"""The robot as legforce uses it: a Pinocchio model plus its feet, legs and leg sections.

:func:`build_modular_model` builds the Pinocchio model of a seed-001 modular robot
programmatically (free-flyer base on module 1); :func:`build_urdf_model` reads any URDF robot.
Both give a :class:`RobotModel`.
"""

from __future__ import annotations

import logging
import warnings
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np
import pinocchio as pin

from legforce.core import validation
from legforce.core.errors import DescriptionError, LegforceWarning, UnknownNameError
from legforce.core.library import data_package_dir
from legforce.core.reads import read_input_bytes
from legforce.core.text import did_you_mean
from legforce.robot.dh import pose_matrix
from legforce.robot.foot import Foot, SegmentBeam
from legforce.robot.joints import joint_motion, read_joint, write_joint
from legforce.robot.resources import package_search_dirs, resolve_resource
from legforce.robot.spec import (
    DHJointSpec,
    InertiaSpec,
    ModularRobotSpec,
    RobotSpec,
    SectionSpec,
    UrdfRobotSpec,
)
from legforce.robot.urdf_check import (
    URDF_READ,
    captured_stderr,
    check_urdf_file,
    check_urdf_model,
)
from legforce.sections.estimate import EstimatedTube, estimate_tube, link_axial_inertia

__all__ = ["Foot", "RobotModel", "SegmentBeam", "build_modular_model", "build_urdf_model"]

log = logging.getLogger(__name__)

#: torque limit given to Pinocchio for joints whose description has none [N m]
_UNLIMITED_EFFORT = 1e9


class _Scratch:
    """The context manager of :meth:`RobotModel.scratch_data` (a class: a generator-based
    one costs microseconds a use)."""

    __slots__ = ("data", "model", "pool")

    def __init__(self, model: pin.Model, pool: list[pin.Data]) -> None:
        self.model, self.pool = model, pool

    def __enter__(self) -> pin.Data:
        try:
            self.data = self.pool.pop()  # list.pop and list.append are atomic: no lock
        except IndexError:
            self.data = self.model.createData()
        return self.data

    def __exit__(self, *exc: object) -> None:
        self.pool.append(self.data)


@dataclass(frozen=True)
class RobotModel:
    """A robot ready for placement and analysis.

    Attributes
    ----------
    name
        Robot name.
    spec
        The validated description.
    model
        Pinocchio model with a free-flyer root joint (the base / module 1 platform).
    feet
        The feet, in description order.
    q_stance
        (nq,) configuration of the nominal standing pose with the base at the origin.
    effort_limits
        Joint name -> torque limit [N m] where the description gives one.
    source
        File the robot came from.
    joint_stiffness
        Compliant inter-module joint name -> rotational spring stiffness [N m/rad]; the other
        inter-module joints are locked (empty: one rigid platform).
    """

    name: str
    spec: RobotSpec
    model: pin.Model
    feet: tuple[Foot, ...]
    q_stance: np.ndarray
    effort_limits: dict[str, float] = field(default_factory=dict)
    source: str = ""
    joint_stiffness: dict[str, float] = field(default_factory=dict)

    # -- names and indices --------------------------------------------------------------------
    @property
    def foot_names(self) -> tuple[str, ...]:
        return tuple(f.name for f in self.feet)

    @cached_property
    def joint_motions(self) -> dict[int, tuple[str, np.ndarray]]:
        """Joint id -> kind (``revolute`` or ``prismatic``) and unit motion axis in the joint's
        own frame of each 1-DOF joint (the rotation axis of a revolute joint, its sign kept; the
        sliding direction of a prismatic one: :func:`legforce.robot.joints.joint_motion`; a
        1-DOF joint's axis does not depend on the configuration), computed once."""
        out: dict[int, tuple[str, np.ndarray]] = {}
        for joint_id in range(1, self.model.njoints):
            if self.model.joints[joint_id].nv != 1:
                continue
            try:
                out[joint_id] = joint_motion(self.model, joint_id)
            except ValueError:  # a helical joint: no one axis (the legs refuse it by name)
                continue
        return out

    def foot(self, name: str) -> Foot:
        try:
            return self._feet_by_name[name]
        except (KeyError, TypeError):  # TypeError: an unhashable name is no foot's either
            pass
        raise UnknownNameError(
            f"robot {self.name} has no foot {name!r} (feet: {', '.join(self.foot_names)})"
            + did_you_mean(name, self.foot_names)
        )

    @cached_property
    def joint_names(self) -> tuple[str, ...]:
        """Actuated (non-root) joint names in configuration order."""
        return tuple(self.model.names[j] for j in range(2, self.model.njoints))

    @cached_property
    def joint_v_indices(self) -> np.ndarray:
        """(J,) each actuated joint's first velocity index (``idx_v``), in
        :attr:`joint_names`' order."""
        return np.array([self.model.joints[j].idx_v for j in range(2, self.model.njoints)])

    @cached_property
    def leg_joint_ids(self) -> dict[str, tuple[int, ...]]:
        """Foot name -> the Pinocchio ids of its leg's joints, hip first."""
        get = self.model.getJointId
        return {f.name: tuple(get(j) for j in f.leg_joints) for f in self.feet}

    @cached_property
    def joint_axes(self) -> tuple[tuple[str, ...], np.ndarray]:
        """Kinds (``revolute``, ``prismatic`` or ``other``) and (J, 3) unit motion axes, in
        the joints' own frames, of the actuated joints (:attr:`joint_names`' order): those of
        :attr:`joint_motions`, NaN for a joint without one axis (more than one degree of
        freedom, helical); read-only."""
        known = self.joint_motions
        motions = [
            known.get(j, ("other", np.full(3, np.nan))) for j in range(2, self.model.njoints)
        ]
        axes = np.array([m[1] for m in motions], dtype=float).reshape(-1, 3)
        axes.flags.writeable = False
        return tuple(m[0] for m in motions), axes

    @cached_property
    def foot_joint_ids(self) -> dict[str, int]:
        """Foot name -> the Pinocchio joint carrying its frame."""
        frames = self.model.frames
        return {f.name: int(frames[f.frame_id].parentJoint) for f in self.feet}

    @cached_property
    def foot_supports(self) -> dict[str, np.ndarray]:
        """Foot name -> (nv,) 1.0 on the velocity columns that move its frame (its joint and
        every joint above it), 0.0 elsewhere: a frame Jacobian's nonzero columns; read-only."""
        model, out = self.model, {}
        for name, joint_id in self.foot_joint_ids.items():
            columns = np.zeros(model.nv)
            for j in model.supports[joint_id]:
                joint = model.joints[j]
                columns[joint.idx_v : joint.idx_v + joint.nv] = 1.0
            columns.flags.writeable = False
            out[name] = columns
        return out

    @cached_property
    def subtrees(self) -> np.ndarray:
        """(njoints, njoints) ``inside[j, b]``: body ``b`` moves with joint ``j`` (``b`` is
        ``j`` or below it), from the parents (each after its parent, as Pinocchio numbers
        joints); read-only."""
        n = self.model.njoints
        below = np.eye(n, dtype=bool)  # below[b, j]: j is b or an ancestor of b
        parents = self.model.parents
        for b in range(1, n):
            below[b] |= below[parents[b]]
        inside = below.T.copy()
        inside.flags.writeable = False
        return inside

    @cached_property
    def body_inertias(self) -> tuple[np.ndarray, np.ndarray]:
        """``(masses (njoints,) [kg], levers (njoints, 3) [m])``: each joint's body mass and
        centre of mass in the joint's frame (Pinocchio's inertias); read-only."""
        inertias = self.model.inertias
        masses = np.array([inertia.mass for inertia in inertias])
        levers = np.array([inertia.lever for inertia in inertias])
        masses.flags.writeable = levers.flags.writeable = False
        return masses, levers

    @property
    def held_joints(self) -> tuple[str, ...]:
        """Joints on no leg chain (a modular robot's inter-module joints; a URDF robot's torso,
        arms, head, ...), in configuration order. Placement and gaits hold them at their stance
        angles (only leg joints move), so what they carry is part of the rigid body with the
        base; their masses count, and their torques are what their motors must hold."""
        legs = {j for foot in self.feet for j in foot.leg_joints}
        return tuple(n for n in self.joint_names if n not in legs)

    def joint_q_index(self, name: str) -> int:
        if not self.model.existJointName(name):
            raise UnknownNameError(
                f"robot {self.name} has no joint {name!r}" + did_you_mean(name, self.joint_names)
            )
        return int(self.model.joints[self.model.getJointId(name)].idx_q)

    # -- configurations -----------------------------------------------------------------------
    def configuration(
        self,
        base_position: np.ndarray,
        base_rotation: np.ndarray,
        joint_angles: dict[str, float] | None = None,
    ) -> np.ndarray:
        """(nq,) configuration from a base pose and joint angles (others from the stance) [rad]."""
        q = self.q_stance.copy()
        q[:3] = base_position
        q[3:7] = pin.Quaternion(np.asarray(base_rotation, dtype=float)).coeffs()
        for name, value in (joint_angles or {}).items():
            self.joint_q_index(name)  # an unknown name: one clear error
            write_joint(self.model, q, self.model.getJointId(name), value)
        return q

    def joint_angles(self, q: np.ndarray) -> dict[str, float]:
        """Joint name -> angle [rad] (or position [m] of a prismatic joint) of configuration
        ``q``; a continuous joint's ``(cos, sin)`` pair is read back with ``atan2``."""
        return {n: read_joint(self.model, q, self.model.getJointId(n)) for n in self.joint_names}

    @staticmethod
    def base_pose(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Base position [m] (3,) and rotation (3, 3) of configuration ``q``."""
        return q[:3].copy(), pin.Quaternion(q[3:7]).normalized().toRotationMatrix()

    # -- kinematics ---------------------------------------------------------------------------
    def foot_positions(self, q: np.ndarray, data: pin.Data | None = None) -> np.ndarray:
        """(n_feet, 3) foot points in world coordinates [m]."""
        data = data or self.model.createData()
        pin.framesForwardKinematics(self.model, data, q)
        return np.array([data.oMf[f.frame_id].translation for f in self.feet])

    def foot_velocities(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """(n_feet, 3) foot-point velocities in world coordinates [m/s] (``v`` in Pinocchio's
        tangent convention: base twist in the base frame, then joint rates)."""
        data = self.model.createData()
        pin.forwardKinematics(self.model, data, q, v)
        pin.updateFramePlacements(self.model, data)
        frame = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        return np.array(
            [pin.getFrameVelocity(self.model, data, f.frame_id, frame).linear for f in self.feet]
        )

    def foot_jacobian(self, q: np.ndarray, foot: str, data: pin.Data | None = None) -> np.ndarray:
        """(3, nv) Jacobian of the foot point in world-aligned axes (d foot / d v)."""
        data = data or self.model.createData()
        fid = self.foot(foot).frame_id
        pin.computeJointJacobians(self.model, data, q)
        pin.framesForwardKinematics(self.model, data, q)
        frame = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        return pin.getFrameJacobian(self.model, data, fid, frame)[:3]

    def center_of_mass(self, q: np.ndarray) -> np.ndarray:
        """(3,) centre of mass in world coordinates [m]."""
        with self.scratch_data() as data:
            return np.array(pin.centerOfMass(self.model, data, q))

    def scratch_data(self) -> _Scratch:
        """A ``pin.Data`` of the model for a ``with`` block (``with robot.scratch_data() as
        data:``), from a pool (``createData`` costs about 0.1 ms, more than the kinematics of
        a stance). Never shared by two blocks at once: a nested block or another thread takes
        another; its contents are whatever the last user left, so compute into it before
        reading, and copy what outlives the block (Pinocchio's arrays are views into it)."""
        return _Scratch(self.model, self._data_pool)

    @cached_property
    def _feet_by_name(self) -> dict[str, Foot]:
        return {f.name: f for f in reversed(self.feet)}  # the first of a repeated name wins

    @cached_property
    def _data_pool(self) -> list[pin.Data]:
        return []

    def __getstate__(self) -> dict[str, object]:
        """Pickled without the scratch pool (a ``pin.Data`` pickles to megabytes)."""
        return {k: v for k, v in self.__dict__.items() if k != "_data_pool"}

    @property
    def sole_offsets(self) -> np.ndarray:
        """(n_feet,) distance from each foot frame origin to its sole [m] (:class:`Foot`)."""
        return np.array([f.sole_m for f in self.feet], dtype=float)

    @cached_property
    def mass(self) -> float:
        """Total mass [kg]."""
        return float(sum(inertia.mass for inertia in self.model.inertias))


# -- modular robots (seed 001) -------------------------------------------------------------------
def _se3(matrix: np.ndarray) -> pin.SE3:
    return pin.SE3(matrix[:3, :3].copy(), matrix[:3, 3].copy())


def _dh_fixed(joint: DHJointSpec, spec: ModularRobotSpec) -> np.ndarray:
    """The part of A_j after the joint rotation: Tz(d) Tx(a) Rx(alpha)."""
    alpha = spec.angle(joint.alpha)
    out = np.eye(4)
    out[:3, :3] = [[1, 0, 0], [0, np.cos(alpha), -np.sin(alpha)], [0, np.sin(alpha), np.cos(alpha)]]
    out[:3, 3] = [joint.a, 0.0, joint.d]
    return out


def _rz(theta: float) -> np.ndarray:
    out = np.eye(4)
    out[:2, :2] = [[np.cos(theta), -np.sin(theta)], [np.sin(theta), np.cos(theta)]]
    return out


def _inertia(body: InertiaSpec) -> pin.Inertia:
    return pin.Inertia(body.mass, np.asarray(body.com, dtype=float), body.tensor())


def _pose(pose, spec: ModularRobotSpec) -> np.ndarray:
    return pose_matrix(np.asarray(pose.xyz, dtype=float), tuple(spec.angle(a) for a in pose.rpy))


def _add_dh_chain(
    model: pin.Model,
    parent: int,
    first_placement: np.ndarray,
    joints: list[DHJointSpec],
    spec: ModularRobotSpec,
) -> list[int]:
    """Add revolute DH joints; joint j's frame is DH frame j-1 rotated by theta_j about z."""
    ids, placement = [], first_placement
    for joint in joints:
        lo, hi = spec.angle(joint.limits[0]), spec.angle(joint.limits[1])
        jid = model.addJoint(
            parent,
            pin.JointModelRZ(),
            _se3(placement @ _rz(spec.angle(joint.theta_offset))),
            joint.name,
            np.array([joint.effort or _UNLIMITED_EFFORT]),
            np.array([1e3]),
            np.array([lo]),
            np.array([hi]),
        )
        ids.append(jid)
        parent, placement = jid, _dh_fixed(joint, spec)
    return ids


def build_modular_model(spec: ModularRobotSpec, source: str = "") -> RobotModel:
    """Build the Pinocchio model of a modular walking robot (seed 001, seed-math 2.2).

    The chain of a leg on module k is ``A * A0 * (A7 A8 A9) ... * A1 A2 A3 * r_foot``: the
    free-flyer placement of module 1, the inter-module DH joints, the leg mount ``A0`` and the
    three leg DH matrices; leg and inter-module joint angles are ``q + theta_offset``.
    """
    model = pin.Model()
    model.name = spec.name
    root = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "root")
    first = spec.modules[0]
    model.appendBodyToJoint(root, _inertia(first.platform), pin.SE3.Identity())
    model.addBodyFrame(first.name, root, pin.SE3.Identity(), 0)
    module_joint = {first.name: root}
    module_offset = {first.name: np.eye(4)}  # platform frame in its joint's frame
    modules = {m.name: m for m in spec.modules}
    for link in spec.inter_module:
        placement = module_offset[link.parent] @ _pose(link.mount, spec)
        ids = _add_dh_chain(model, module_joint[link.parent], placement, link.joints, spec)
        offset = _dh_fixed(link.joints[-1], spec) @ _pose(link.child_mount, spec)
        model.appendBodyToJoint(ids[-1], _inertia(modules[link.child].platform), _se3(offset))
        model.addBodyFrame(link.child, ids[-1], _se3(offset), 0)
        module_joint[link.child], module_offset[link.child] = ids[-1], offset
    feet = []
    for leg in spec.legs:
        placement = module_offset[leg.module] @ _pose(leg.mount, spec)
        ids = _add_dh_chain(model, module_joint[leg.module], placement, leg.joints, spec)
        for jid, joint, segment in zip(ids, leg.joints, leg.segments, strict=True):
            frame_j = _se3(_dh_fixed(joint, spec))
            model.appendBodyToJoint(jid, _inertia(segment.body()), frame_j)
            model.addBodyFrame(f"{leg.name}_{segment.name}", jid, frame_j, 0)
        foot_placement = _dh_fixed(leg.joints[-1], spec)
        foot_placement[:3, 3] += foot_placement[:3, :3] @ np.asarray(leg.foot, dtype=float)
        fid = model.addFrame(
            pin.Frame(f"{leg.name}_foot", ids[-1], _se3(foot_placement), pin.FrameType.OP_FRAME)
        )
        sections = tuple(
            SectionSpec(**s.model_dump(include=set(SectionSpec.model_fields))) for s in leg.segments
        )
        feet.append(
            Foot(
                name=leg.name,
                frame_id=fid,
                mu=leg.mu or spec.foot_mu,
                leg_joints=tuple(j.name for j in leg.joints),
                sections=sections,
            )
        )
    q_stance = pin.neutral(model)
    for link in spec.inter_module:
        for joint, value in zip(link.joints, link.stance, strict=True):
            q_stance[model.joints[model.getJointId(joint.name)].idx_q] = spec.angle(value)
    for leg in spec.legs:
        for joint, value in zip(leg.joints, leg.stance, strict=True):
            q_stance[model.joints[model.getJointId(joint.name)].idx_q] = spec.angle(value)
    efforts = {
        j.name: j.effort
        for group in [*(leg.joints for leg in spec.legs), *(m.joints for m in spec.inter_module)]
        for j in group
        if j.effort is not None
    }
    stiffness = {
        j.name: float(j.stiffness)
        for link in spec.inter_module
        for j in link.joints
        if j.stiffness is not None
    }
    return RobotModel(spec.name, spec, model, tuple(feet), q_stance, efforts, source, stiffness)


# -- URDF robots ---------------------------------------------------------------------------------
#: a segment shorter than this is of zero length (two joint origins, or a joint and its foot,
#: at the same point): it carries no beam and is merged with its neighbours [m]
ZERO_SEGMENT_M = 1e-9


def _root_joint_removed(text: bytes) -> tuple[bytes, str | None]:
    """The URDF text without its own world joint, and that joint's name (``None``: unchanged).

    A root link without mass joined to exactly one child by a ``floating`` or ``fixed`` joint
    (the ``world`` link of ROS descriptions) is removed with that joint: the child becomes the
    base that legforce's free-flyer carries. Anything else is left to Pinocchio.

    Raises
    ------
    ValueError
        A ``floating`` joint below a root link that carries mass (a second free-flyer).
    """
    from xml.etree import ElementTree  # URDF robots only: not imported for modular ones

    try:
        robot = ElementTree.fromstring(text)
    except ElementTree.ParseError:
        return text, None
    links = {link.get("name"): link for link in robot.findall("link")}
    joints = robot.findall("joint")
    children = {j.find("child").get("link") for j in joints if j.find("child") is not None}
    roots = [name for name in links if name not in children]
    if len(roots) != 1:
        return text, None
    root = roots[0]
    below = [
        j for j in joints if j.find("parent") is not None and j.find("parent").get("link") == root
    ]
    kinds = {j.get("type") for j in below}
    massless = links[root].find("inertial") is None
    if "floating" in kinds and not (massless and len(below) == 1):
        joint = next(j for j in below if j.get("type") == "floating")
        raise ValueError(
            f"floating joint {joint.get('name')} below root link {root}, which carries mass or "
            "other joints: legforce adds the free-flyer itself; remove the floating joint"
        )
    if not (massless and len(below) == 1 and kinds <= {"floating", "fixed"}):
        return text, None
    robot.remove(links[root])
    robot.remove(below[0])
    return ElementTree.tostring(robot), below[0].get("name")


def _read_urdf(urdf_path: Path, source: str, label: str) -> pin.Model:
    """Pinocchio's model of the URDF (free-flyer root, its own world joint removed)."""
    check_urdf_file(urdf_path, source)
    try:
        text, dropped = _root_joint_removed(read_input_bytes(urdf_path, URDF_READ))
    except ValueError as exc:
        raise DescriptionError(source, "urdf", f"{urdf_path.name}: {exc}") from None
    if dropped is not None:
        log.info(
            "%s: the URDF's root joint %s is replaced by legforce's free-flyer", label, dropped
        )
    failure: str | None = None
    with captured_stderr() as parser_output:
        try:
            model = pin.buildModelFromXML(text.decode("utf-8"), pin.JointModelFreeFlyer())
        except (RuntimeError, ValueError, UnicodeDecodeError) as exc:
            failure = " ".join(str(exc).split()) or type(exc).__name__
    for line in parser_output:
        log.debug("URDF parser: %s", line)
    if failure is not None:
        detail = parser_output[0] if parser_output else failure
        detail = detail.removeprefix("Error:").strip()
        raise DescriptionError(
            source,
            "urdf",
            f"{urdf_path.name} is not a valid URDF ({' '.join(detail.split())[:200]})",
        )
    check_urdf_model(model, source, urdf_path.name)
    return model


def _close_names(wanted: str, names: list[str], limit: int = 4) -> str:
    """A few of ``names`` close to ``wanted`` (difflib), and how many names there are."""
    import difflib

    close = difflib.get_close_matches(wanted, names, n=limit, cutoff=0.4)
    shown = ", ".join(close) if close else ", ".join(names[:limit])
    return f"{'close names' if close else 'some names'}: {shown}; {len(names)} frames in all"


def _segment_lengths(model: pin.Model, chain_ids: list[int], foot_id: int) -> list[float]:
    """Length [m] of each segment of a leg: joint origin to the next joint origin, the last
    to the foot point (fixed by the model, whatever the configuration)."""
    lengths = [float(np.linalg.norm(model.jointPlacements[j].translation)) for j in chain_ids[1:]]
    return [*lengths, float(np.linalg.norm(model.frames[foot_id].placement.translation))]


def _aligned_sections(
    sections: tuple[SectionSpec, ...],
    lengths: list[float],
    key: str,
    foot: str,
    chain: tuple[str, ...],
    source: str,
) -> tuple[SectionSpec, ...]:
    """One section per joint of the chain. The sidecar gives one per joint, or one per segment
    of nonzero length: a zero-length segment then takes its neighbour's (it carries no beam)."""
    real = [k for k, length in enumerate(lengths) if length >= ZERO_SEGMENT_M]
    if len(sections) == len(chain):
        return sections
    if len(sections) == len(real) and real:
        out: list[SectionSpec] = []
        given = iter(sections)
        by_real = {k: next(given) for k in real}
        for k in range(len(chain)):
            nearest = k if k in by_real else min(real, key=lambda r: abs(r - k))
            out.append(by_real[nearest])
        return tuple(out)
    zero = len(chain) - len(real)
    extra = f", or {len(real)} without the {zero} of zero length" if zero else ""
    raise DescriptionError(
        source,
        key,
        f"leg {foot} has {len(chain)} joints ({', '.join(chain)}): expected {len(chain)} "
        f"segments{extra}, got {len(sections)}",
    )


def _segment_axes(model: pin.Model, chain_ids: list[int], foot_id: int) -> list[np.ndarray]:
    """Each segment's vector [m] in its joint's frame: to the next joint origin, the last to the
    foot point (the segments of :func:`_segment_lengths`)."""
    ends = [model.jointPlacements[j].translation for j in chain_ids[1:]]
    return [np.array(v, dtype=float) for v in [*ends, model.frames[foot_id].placement.translation]]


def _estimated_sections(
    spec: UrdfRobotSpec,
    model: pin.Model,
    chain_ids: list[int],
    foot_id: int,
    foot: str,
    source: str,
) -> tuple[tuple[SectionSpec, ...], list[EstimatedTube]]:
    """One estimated tube per joint of the leg (:mod:`legforce.sections.estimate`): from the body
    on the joint (mass, inertia about its centre of mass) and the segment's axis; a zero-length
    segment takes the section of the nearest segment of nonzero length."""
    assert spec.section_estimate is not None
    material = spec.section_estimate.beam_material()
    axes = _segment_axes(model, chain_ids, foot_id)
    real = [k for k, axis in enumerate(axes) if np.linalg.norm(axis) >= ZERO_SEGMENT_M]
    if not real:
        raise DescriptionError(
            source, "legs.estimate", f"leg {foot} has no segment of nonzero length"
        )
    tubes: dict[int, EstimatedTube] = {}
    sections: dict[int, SectionSpec] = {}
    for k in real:
        body = model.inertias[chain_ids[k]]
        joint = model.names[chain_ids[k]]
        length = float(np.linalg.norm(axes[k]))
        try:
            tube = estimate_tube(
                float(body.mass), length, link_axial_inertia(body.inertia, axes[k]), material
            )
            sections[k] = SectionSpec(section=tube.shape(), material=spec.section_estimate.material)
        except (ValueError, validation.ValidationError) as exc:
            text = str(exc).splitlines()[-1 if isinstance(exc, validation.ValidationError) else 0]
            raise DescriptionError(
                source,
                "legs.estimate",
                f"leg {foot}, segment of joint {joint} (L {length:.4g} m, link mass "
                f"{float(body.mass):.4g} kg): {text.strip()}; give this leg's sections explicitly",
            ) from None
        tubes[k] = tube
        log.info(
            "%s: estimated %s section D %.4g mm, wall %.4g mm (%s) for L %.4g m, m %.4g kg",
            foot,
            joint,
            1e3 * tube.outer_diameter_m,
            1e3 * tube.wall_m,
            tube.rule,
            length,
            float(body.mass),
        )
    nearest = [
        k if k in sections else min(real, key=lambda r: abs(r - k)) for k in range(len(axes))
    ]
    return tuple(sections[k] for k in nearest), list(tubes.values())


def _warn_estimated(spec: UrdfRobotSpec, tubes: list[EstimatedTube]) -> None:
    """One warning for the whole robot: its sections are estimates."""
    assert spec.section_estimate is not None
    material = spec.section_estimate.material
    name = material if isinstance(material, str) else "inline-material"
    diameters = [1e3 * t.outer_diameter_m for t in tubes]
    warnings.warn(
        f"robot {spec.name}: leg sections estimated, {len(tubes)} segments as {name} round "
        "tubes with their URDF link's mass and axial inertia (outer diameter "
        f"{min(diameters):.3g} to {max(diameters):.3g} mm); URDF link masses include motors, "
        "so the sections and the flexibility forces are estimates",
        LegforceWarning,
        stacklevel=3,
    )


def urdf_location(spec: UrdfRobotSpec, source: str, source_dir: Path) -> tuple[Path, list[Path]]:
    """The sidecar's URDF file and the folders its ``package://`` URIs resolve in (the data
    package's first, for a library robot; then ``package_dirs`` and the ROS conventions)."""
    search = package_search_dirs(spec.package_dirs, source_dir)
    if spec.data_package is not None:  # a library robot: its URDF is in an installed package
        search.insert(0, data_package_dir(spec.data_package, spec.name))
    return resolve_resource(spec.urdf, source_dir, search, source, "urdf"), search


def urdf_model_text(urdf_path: Path) -> bytes:
    """The URDF text legforce builds its model from: the file without its own world joint
    (:func:`_root_joint_removed`; raises ``ValueError`` where that joint is not allowed)."""
    return _root_joint_removed(read_input_bytes(urdf_path, URDF_READ))[0]


def build_urdf_model(spec: UrdfRobotSpec, source: str, source_dir: Path) -> RobotModel:
    """Read a URDF robot (free-flyer root) and find the feet its sidecar names."""
    urdf_path, _ = urdf_location(spec, source, source_dir)
    model = _read_urdf(urdf_path, source, spec.name)
    model.name = spec.name
    sections = {leg.foot: tuple(leg.segments) for leg in spec.legs}
    frame_names = [f.name for f in model.frames if f.name not in ("universe", "root_joint")]
    feet, owner, estimated = [], {}, []
    for k, foot in enumerate(spec.feet):
        if not model.existFrame(foot.frame):
            raise DescriptionError(
                source,
                f"feet[{k}].frame",
                f"no frame {foot.frame!r} in {urdf_path.name} "
                f"({_close_names(foot.frame, frame_names)})",
            )
        fid = model.getFrameId(foot.frame)
        chain_ids = _chain_ids(model, model.frames[fid].parentJoint)
        chain = tuple(model.names[j] for j in chain_ids)
        if not chain:
            raise DescriptionError(
                source,
                f"feet[{k}].frame",
                f"frame {foot.frame!r} is on the base, not at the end of a leg (no moving joint "
                "between it and the root link)",
            )
        if chain[-1] in owner:
            raise DescriptionError(
                source,
                f"feet[{k}].frame",
                f"frame {foot.frame!r} is on the same leg as foot {owner[chain[-1]]} "
                f"(both below joint {chain[-1]})",
            )
        owner[chain[-1]] = foot.name
        leg_sections = sections.get(foot.name, ())
        if leg_sections:
            k_leg = next(i for i, leg in enumerate(spec.legs) if leg.foot == foot.name)
            lengths = _segment_lengths(model, chain_ids, fid)
            leg_sections = _aligned_sections(
                leg_sections, lengths, f"legs[{k_leg}].segments", foot.name, chain, source
            )
        elif spec.section_estimate is not None:
            leg_sections, tubes = _estimated_sections(
                spec, model, chain_ids, fid, foot.name, source
            )
            estimated += tubes
        if foot.wheel:
            _check_wheel(model, fid, f"feet[{k}].wheel", source)
        mu = foot.mu or spec.foot_mu
        feet.append(Foot(foot.name, fid, mu, chain, leg_sections, foot.sole_m, foot.wheel))
    if estimated:
        _warn_estimated(spec, estimated)
    on_legs = {j for foot in feet for j in foot.leg_joints}
    held = [model.names[j] for j in range(2, model.njoints) if model.names[j] not in on_legs]
    if held:
        log.info(
            "%s: %d joints on no leg (%s) held at their stance angles, part of the rigid body",
            spec.name,
            len(held),
            ", ".join(held[:6]) + (f", ... ({len(held) - 6} more)" if len(held) > 6 else ""),
        )
    q_stance = pin.neutral(model)
    for name, value in spec.stance.items():
        if not model.existJointName(name) or model.getJointId(name) < 2:
            joints = [model.names[j] for j in range(2, model.njoints)]
            import difflib

            close = difflib.get_close_matches(name, joints, n=4, cutoff=0.4)
            hint = f"close names: {', '.join(close)}" if close else f"{len(joints)} joints"
            raise DescriptionError(
                source, f"stance.{name}", f"no moving joint {name!r} in {urdf_path.name} ({hint})"
            )
        write_joint(model, q_stance, model.getJointId(name), spec.angle(value))
    efforts = {
        model.names[j]: float(model.effortLimit[model.joints[j].idx_v])
        for j in range(2, model.njoints)
        if model.joints[j].nv == 1
        and 0 < model.effortLimit[model.joints[j].idx_v] < _UNLIMITED_EFFORT
    }
    return RobotModel(spec.name, spec, model, tuple(feet), q_stance, efforts, source)


def _check_wheel(model: pin.Model, frame_id: int, key: str, source: str) -> None:
    """A wheel foot's frame must sit on the axle of its joint, a revolute (or continuous) joint.

    Raises
    ------
    DescriptionError
        The frame's joint is not revolute, or the frame origin is off its axis.
    """
    frame = model.frames[frame_id]
    joint = frame.parentJoint
    try:
        kind, axis = joint_motion(model, joint)
    except ValueError as exc:
        raise DescriptionError(source, key, f"{exc}; a wheel turns on a revolute joint") from None
    if kind != "revolute":
        raise DescriptionError(
            source, key, f"joint {model.names[joint]} is {kind}; a wheel turns on a revolute joint"
        )
    off_axis = float(np.linalg.norm(np.cross(axis, frame.placement.translation)))
    if off_axis > ZERO_SEGMENT_M:
        raise DescriptionError(
            source,
            key,
            f"frame {frame.name} is {off_axis:.4g} m off the axle of joint {model.names[joint]}; "
            "a wheel foot's frame is the wheel centre, on its joint's axis",
        )


def _chain_ids(model: pin.Model, joint_id: int) -> list[int]:
    """Joint ids from the first joint below the free-flyer root down to ``joint_id``."""
    chain = []
    while joint_id > 1:
        chain.append(joint_id)
        joint_id = model.parents[joint_id]
    return list(reversed(chain))
