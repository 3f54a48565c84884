"""MJCF (MuJoCo XML) of one side of the stair WMR of seed 000 on a stair profile.

The model is planar: the design's plane ``(x, y)`` is MuJoCo's ``(x, z)``, gravity along ``-z``,
and every hinge axis lies along MuJoCo's ``y``. Link hinges and the root pitch use the axis
``(0, -1, 0)``, so that a positive joint angle is counter-clockwise in the design's plane (the
design's sign of ``theta1``, ``theta2``, ``theta_b``); the wheel hinges use ``(0, 1, 0)``, so that
a positive wheel speed rolls the robot forward (+x).

Kinematic tree (every body frame coincides with the world frame in the rest pose, shifted by the
start position, so that every point is written in the design's rest coordinates of
:mod:`legforce.wmr.design`: ``C (0, R)``, ``A (L11, R)``, ``P (L11 - L6, R - L5)`` ...)::

    world - chassis (slide x, slide z, hinge at G: theta_b; M_b / 2 at G)
              '- link1 (hinge at P, limited: theta1 - theta_b in [lower, theta_max])
                   |- wheel1 at A, wheel2 at B (hinges, velocity actuators)
                   '- link2 (hinge at Q)
                        |- wheel3 at C (hinge, velocity actuator)
                        '- link3 (hinge at R); its end S joined to the chassis by <connect>

The four-bar P-Q-R-S is closed by an equality ``connect`` at S (MuJoCo has no closed kinematic
chains in its tree). The stair: a floor plane (tread 0), per step a box (tread ``k + 1`` on top,
and, for sharp edges, riser ``k`` in front), and with a nosing radius ``r > 0`` a narrow box for the
flat part of riser ``k`` plus a cylinder along ``y`` of radius ``r`` at the nosing centre, so that
the union is exactly the :class:`~legforce.terrain.stair_profile.StairProfile`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from legforce.core.errors import InputError
from legforce.terrain.stair_profile import StairProfile
from legforce.wmr.design import WmrDesign
from legforce.wmr.kinematics import check_stair, rest_guess

__all__ = [
    "DEFAULT_RIM_SPEED_M_S",
    "LINK_MASS_KG",
    "SOFT_TYRE",
    "ContactSettings",
    "ModelLayout",
    "StairGeom",
    "build_mjcf",
    "mjcf_layout",
]

#: rim speed of the driven wheels [m/s]: 2 cm/s (the robot advances at 2 cm/s on the floor).
#: At 2 cm/s the state-1 phase of the optimised design stays slow (inertial loads <= 1 % of the
#: weight) from theta1 = 10 to 30 deg; at 3 cm/s only parts of it do, at 5 cm/s none
DEFAULT_RIM_SPEED_M_S = 0.02
#: mass of each of links 1, 2 and 3 [kg]: the quasi-static model takes the links as massless
#: (all mass in the wheels and at G); 5 g each is 0.3 % of one side's mass (3 links: 0.1 N of
#: 53 N weight for the baseline), small enough not to bias the 5 % comparison, large enough to
#: keep MuJoCo's mass matrix well conditioned with 0.8 kg wheels and a 3 kg body
LINK_MASS_KG = 0.005
#: lower stop of the pin P, theta1 - theta_b >= this [deg]: the paper gives only the upper limit;
#: the quasi-static climbs of the shipped designs reach -5 deg (state 3-2), so -45 deg is a stop
#: the climb never meets, there only to keep link 1 from swinging through the body
PIN_LOWER_DEG = -45.0
#: gap between wheel 1's rim and the first riser at the start [m]
START_GAP_M = 0.005
#: simulation timestep [s]: 0.25 ms; at 0.5 ms the state-1 phase settles later and wheel 1
#: creeps up the riser (1-3 mm/s) instead of rolling
TIMESTEP_S = 0.00025
#: contact softness: solref (time constant [s], damping ratio) and solimp of every contact. A
#: soft tyre: 0.1 s (MuJoCo's default is 0.02 s); the wheels sink about 1 mm into the faces
#: they press on. ``wmr simulate --robust`` covers 0.02-0.1 s.
CONTACT_SOLREF = (0.1, 1.0)
#: ratio of frictional to normal constraint impedance (elliptic cones; MuJoCo's default)
IMPRATIO = 1.0
#: solimp (d at first touch, d from ``width`` of penetration on, width [m]): the impedance
#: rises from 0.5 as a wheel meets a face to 0.99 at 1 mm of sinking, as a rubber tyre's
#: contact stiffens as it deflects (Hertz: from zero). legforce's choice, measured 2026-12-25
#: on the shipped design's corner flights and steps of the robust set: with the contact hard
#: from the first touch (d 0.95 there, this constant before) every new contact was an impact
#: and the linkage chattered, 13-31 normal-force reversals a second at solref 0.02 s (two
#: corner flights stalled there) and 3-8 at 0.05 s; with 0.5, at most 0.7 at every time
#: constant and impratio of the range, and every corner climbs at all six settings
#: (docs/wmr.md). The load-bearing contact (past 1 mm, d 0.99) is the same as before.
CONTACT_SOLIMP = (0.5, 0.99, 0.001)
#: the equality (four-bar closure; 0.001 s = 4 timesteps; MuJoCo needs at least 2) and
#: the joint limits, stiffer than the contacts
EQUALITY_SOLREF = (0.001, 1.0)
LIMIT_SOLREF = (0.004, 1.0)
#: velocity-actuator gain [N m s/rad]: 1 N m of drive torque costs 0.005 rad/s of speed
ACTUATOR_KV = 200.0
#: wheel width (along y) [m], and the stair's half width [m] (narrow, so that a side view sees
#: the robot through the translucent stair)
WHEEL_WIDTH_M = 0.03
STAIR_HALF_WIDTH_M = 0.06
#: length of the top landing's box beyond the last riser [m]
LANDING_M = 3.0


@dataclass(frozen=True)
class StairGeom:
    """A stair geom and the faces it carries: ``kind`` ``plane`` (tread 0), ``box`` (the step
    ``index``: tread ``index + 1`` on top, riser ``index`` in front when ``front_riser``),
    ``riser`` (the flat part of riser ``index``, nosing radius > 0) or ``nosing`` (the arc of
    riser ``index``)."""

    name: str
    kind: str
    index: int
    front_riser: bool = False


@dataclass(frozen=True)
class ContactSettings:
    """The wheel-stair contacts' softness: MuJoCo's ``solref`` (time constant, damping ratio)
    and the cones' ``impratio``; ``solimp`` stays :data:`CONTACT_SOLIMP`.

    Attributes
    ----------
    time_constant_s
        solref's time constant [s] (MuJoCo's default 0.02 s; at least two timesteps).
    damping_ratio
        solref's damping ratio [-] (1: critical).
    impratio
        Frictional to normal impedance of the elliptic cones [-] (>= 1).
    """

    time_constant_s: float = CONTACT_SOLREF[0]
    damping_ratio: float = CONTACT_SOLREF[1]
    impratio: float = IMPRATIO

    def check(self, timestep_s: float) -> None:
        """Raise :class:`InputError` for settings MuJoCo cannot honour at ``timestep_s``."""
        if not (np.isfinite(self.time_constant_s) and self.time_constant_s >= 2 * timestep_s):
            raise InputError(
                f"contact time constant {self.time_constant_s!r} s: expected at least two "
                f"timesteps ({2 * timestep_s:g} s)"
            )
        if not (np.isfinite(self.damping_ratio) and self.damping_ratio > 0):
            raise InputError(f"contact damping ratio: expected > 0, got {self.damping_ratio!r}")
        if not (np.isfinite(self.impratio) and self.impratio >= 1):
            raise InputError(f"impratio: expected a finite number >= 1, got {self.impratio!r}")

    def to_dict(self) -> dict[str, float]:
        return {
            "time_constant_s": self.time_constant_s,
            "damping_ratio": self.damping_ratio,
            "impratio": self.impratio,
        }


#: the model's default contact: the soft tyre of :data:`CONTACT_SOLREF`
SOFT_TYRE = ContactSettings()


@dataclass(frozen=True)
class ModelLayout:
    """What the simulation needs to read the model: names, the start offset, the choices.

    Attributes
    ----------
    start_x_m
        x of the chassis frame at the start (the rest coordinates shifted by it) [m].
    wheel_speed_rad_s
        Target speed of the three wheel actuators [rad/s].
    stair_geoms
        The stair's geoms and their faces.
    """

    start_x_m: float
    wheel_speed_rad_s: float
    stair_geoms: tuple[StairGeom, ...]
    pin_lower_rad: float
    timestep_s: float
    mu: float
    link_mass_kg: float
    choices: dict[str, object] = field(default_factory=dict)


def _rest_points(design: WmrDesign) -> dict[str, np.ndarray]:
    """The rest-pose points ``(x, y)`` of seed-math 1.2 [m] (C at ``(0, R)``)."""
    L, R = design.L, design.R
    return {
        "A": np.array([L[11], R]),
        "B": np.array([L[11] - L[12], R]),
        "C": np.array([0.0, R]),
        "P": np.array([L[11] - L[6], R - L[5]]),
        "Q": np.array([L[4], L[3]]),
        "R": np.array([L[8], L[7]]),
        "S": np.array([L[10], R - L[9]]),
        "G": np.array([L[2], L[1]]),
    }


def _v(point: np.ndarray, y: float = 0.0) -> str:
    """An MJCF 3-vector from a design-plane point ``(x, y)``: ``"x y z"``."""
    return f"{point[0]:.9g} {y:.9g} {point[1]:.9g}"


def _triple(values) -> str:
    return " ".join(f"{v:.9g}" for v in values)


def _rod_inertial(a: np.ndarray, b: np.ndarray, mass: float) -> str:
    """A slender rod's inertial element between two points (mass at the midpoint)."""
    mid = 0.5 * (a + b)
    length = float(np.hypot(*(b - a)))
    inertia = max(mass * length**2 / 12.0, 1e-9)
    return (
        f'<inertial pos="{_v(mid)}" mass="{mass:.9g}" '
        f'diaginertia="{inertia:.9g} {inertia:.9g} {inertia:.9g}"/>'
    )


def _rod_geom(name: str, a: np.ndarray, b: np.ndarray) -> str:
    """A visual capsule between two points (no contact, no mass)."""
    return (
        f'<geom name="{name}" type="capsule" size="0.006" fromto="{_v(a)} {_v(b)}" '
        'contype="0" conaffinity="0" mass="0" rgba="0.3 0.4 0.8 1"/>'
    )


def _wheel(name: str, centre: np.ndarray, radius: float, mass: float, mu: float) -> str:
    """A wheel body: a cylinder with axis y, its hinge (axis +y: positive rolls forward)."""
    half = WHEEL_WIDTH_M / 2
    inertia_spin = 0.5 * mass * radius**2
    inertia_cross = mass * (3 * radius**2 + WHEEL_WIDTH_M**2) / 12.0
    a, b = _v(centre, -half), _v(centre, half)
    return (
        f'<body name="{name}">'
        f'<joint name="{name}_spin" type="hinge" pos="{_v(centre)}" axis="0 1 0"/>'
        f'<inertial pos="{_v(centre)}" mass="{mass:.9g}" '
        f'diaginertia="{inertia_cross:.9g} {inertia_spin:.9g} {inertia_cross:.9g}"/>'
        f'<geom name="{name}_tyre" type="cylinder" size="{radius:.9g}" fromto="{a} {b}" '
        f'friction="{mu:.9g} 0 0" contype="1" conaffinity="0" condim="3" '
        'rgba="0.15 0.15 0.15 1"/>'
        f'<site name="{name}_axle" pos="{_v(centre)}" size="0.004"/>'
        "</body>"
    )


def _stair_geoms(profile: StairProfile, mu: float) -> tuple[list[str], list[StairGeom]]:
    """MJCF geoms of the stair (world body) and their faces."""
    h, r = profile.riser_height_m, profile.nosing_radius_m
    w = STAIR_HALF_WIDTH_M
    common = f'friction="{mu:.9g} 0 0" contype="0" conaffinity="1" condim="3"'
    xml = [
        f'<geom name="floor" type="plane" size="0 0 0.05" {common} rgba="0.8 0.8 0.75 1"/>',
    ]
    floor_end = profile.riser_s(0)  # a visual slab under the floor: the plane is edge-on in a
    slab = np.array([floor_end - LANDING_M / 2, -0.01])  # side view (no contact, no mass)
    xml.append(
        f'<geom name="floor_slab" type="box" pos="{_v(slab)}" '
        f'size="{_triple((LANDING_M / 2, w, 0.01))}" contype="0" conaffinity="0" '
        'rgba="0.55 0.55 0.5 1"/>'
    )
    faces = [StairGeom("floor", "plane", 0)]
    for k in range(profile.steps):
        s_k = profile.riser_s(k)
        s_end = profile.riser_s(k + 1) if k + 1 < profile.steps else s_k + LANDING_M
        top = (k + 1) * h
        x0 = s_k + r  # the main box starts behind the nosing arc's flat riser part
        name = f"step{k}"
        centre = np.array([(x0 + s_end) / 2, top / 2])
        size = (max((s_end - x0) / 2, 1e-6), w, top / 2)
        xml.append(
            f'<geom name="{name}" type="box" pos="{_v(centre)}" size="{_triple(size)}" '
            f'{common} rgba="0.7 0.6 0.45 0.45"/>'
        )
        faces.append(StairGeom(name, "box", k, front_riser=r == 0.0))
        if r > 0.0:
            riser_top = top - r
            centre = np.array([s_k + r / 2, riser_top / 2])
            xml.append(
                f'<geom name="riser{k}" type="box" pos="{_v(centre)}" '
                f'size="{_triple((r / 2, w, riser_top / 2))}" {common} rgba="0.7 0.6 0.45 0.45"/>'
            )
            faces.append(StairGeom(f"riser{k}", "riser", k))
            nose = profile.nosing_center(k)
            xml.append(
                f'<geom name="nosing{k}" type="cylinder" size="{r:.9g}" '
                f'fromto="{_v(nose, -w)} {_v(nose, w)}" {common} rgba="0.6 0.5 0.35 0.6"/>'
            )
            faces.append(StairGeom(f"nosing{k}", "nosing", k))
    return xml, faces


def mjcf_layout(
    design: WmrDesign,
    profile: StairProfile,
    wheel_speed_rad_s: float | None = None,
    mu: float | None = None,
    timestep_s: float = TIMESTEP_S,
    start_gap_m: float = START_GAP_M,
    link_mass_kg: float = LINK_MASS_KG,
    contact: ContactSettings = SOFT_TYRE,
) -> ModelLayout:
    """The model's numbers (start offset, speed, friction, stair faces) without the XML.

    Raises
    ------
    InputError
        A speed, friction, timestep, gap or link mass out of range, or a stair whose risers the
        wheels cannot touch.
    """
    check_stair(design, profile)
    speed = DEFAULT_RIM_SPEED_M_S / design.R if wheel_speed_rad_s is None else wheel_speed_rad_s
    friction = design.mu if mu is None else mu
    _check_positive("wheel speed [rad/s]", speed)
    _check_positive("mu", friction)
    _check_positive("timestep [s]", timestep_s)
    _check_positive("link mass [kg]", link_mass_kg)
    contact.check(timestep_s)
    if not (np.isfinite(start_gap_m) and start_gap_m >= 0):
        raise InputError(f"start gap: expected a finite length >= 0 m, got {start_gap_m!r}")
    start_x = float(rest_guess(design, profile)[0]) - start_gap_m
    _, faces = _stair_geoms(profile, friction)
    choices = {
        "contact_solref": [contact.time_constant_s, contact.damping_ratio],
        "contact_solimp": list(CONTACT_SOLIMP),
        "equality_solref": list(EQUALITY_SOLREF),
        "limit_solref": list(LIMIT_SOLREF),
        "actuator_kv_Nms_per_rad": ACTUATOR_KV,
        "cone": "elliptic",
        "impratio": contact.impratio,
        "integrator": "implicitfast",
        "pin_lower_deg": PIN_LOWER_DEG,
        "start_gap_m": start_gap_m,
        "rim_speed_m_s": speed * design.R,
    }
    return ModelLayout(
        start_x,
        float(speed),
        tuple(faces),
        float(np.radians(PIN_LOWER_DEG)),
        float(timestep_s),
        float(friction),
        float(link_mass_kg),
        choices,
    )


def _check_positive(what: str, value: float) -> None:
    if not (np.isfinite(value) and value > 0):
        raise InputError(f"{what}: expected a finite number > 0, got {value!r}")


def build_mjcf(
    design: WmrDesign,
    profile: StairProfile,
    wheel_speed_rad_s: float | None = None,
    mu: float | None = None,
    timestep_s: float = TIMESTEP_S,
    start_gap_m: float = START_GAP_M,
    link_mass_kg: float = LINK_MASS_KG,
    contact: ContactSettings = SOFT_TYRE,
    actuator: str = "velocity",
    feedback_kv: float = 0.0,
    torque_limit_Nm: float | None = None,
) -> str:
    """The MJCF of one side of ``design`` on ``profile``, planar, at its start pose.

    Parameters
    ----------
    design, profile
        The robot and the stair (``s`` of the profile is the model's ``x``).
    wheel_speed_rad_s
        Target speed of the three wheels' velocity actuators [rad/s]; default: a rim speed of
        :data:`DEFAULT_RIM_SPEED_M_S` (2 cm/s, 0.4 rad/s for R = 50 mm).
    mu
        Friction coefficient of every wheel-stair contact (default: the design's).
    timestep_s
        MuJoCo's timestep [s].
    start_gap_m
        Gap between wheel 1's rim and the first riser at the start [m]; the start is the rest
        pose (:func:`~legforce.wmr.kinematics.rest_guess`) moved back by it, all wheels on the
        floor.
    link_mass_kg
        Mass of each link (the quasi-static model's links are massless) [kg].
    contact
        The contacts' softness (default :data:`SOFT_TYRE`).
    actuator
        The wheels' actuators: ``"velocity"`` (speed control, gain :data:`ACTUATOR_KV`; the
        controls are the target speeds [rad/s]) or ``"motor"``: a torque motor per wheel
        (controls 0-2: torques [N m], positive rolling forward) and, with ``feedback_kv`` > 0,
        a velocity actuator of that gain [N m s/rad] beside it (controls 3-5: target speeds;
        inside MuJoCo's integrator, so a weak speed loop stays stable between control updates).
    torque_limit_Nm
        The velocity actuators' torque limit [N m] (a speed-controlled motor that saturates;
        ``None``: unlimited).

    Returns
    -------
    str
        MJCF text; ``qpos0`` (all joints 0) is the start pose.
    """
    layout = mjcf_layout(
        design, profile, wheel_speed_rad_s, mu, timestep_s, start_gap_m, link_mass_kg, contact
    )
    pts = _rest_points(design)
    friction, m_link = layout.mu, layout.link_mass_kg
    stair_xml, _ = _stair_geoms(profile, friction)
    pin_hi = float(np.degrees(design.theta_max))
    solimp = _triple(CONTACT_SOLIMP)
    chassis = (
        f'<body name="chassis" pos="{layout.start_x_m:.9g} 0 0">'
        '<joint name="root_x" type="slide" axis="1 0 0"/>'
        '<joint name="root_z" type="slide" axis="0 0 1"/>'
        f'<joint name="root_pitch" type="hinge" axis="0 -1 0" pos="{_v(pts["G"])}"/>'
        f'<inertial pos="{_v(pts["G"])}" mass="{design.M_b / 2:.9g}" '
        f'diaginertia="{_triple([design.M_b / 2 * 1e-3] * 3)}"/>'
        + _rod_geom("body_SP", pts["S"], pts["P"])
        + _rod_geom("body_SG", pts["S"], pts["G"])
        + _rod_geom("body_PG", pts["P"], pts["G"])
        + f'<site name="G" pos="{_v(pts["G"])}" size="0.008"/>'
        + f'<site name="S_body" pos="{_v(pts["S"])}" size="0.004"/>'
        + '<body name="link1">'
        f'<joint name="pin_P" type="hinge" axis="0 -1 0" pos="{_v(pts["P"])}" limited="true" '
        f'range="{PIN_LOWER_DEG:.9g} {pin_hi:.9g}" solreflimit="{_triple(LIMIT_SOLREF)}"/>'
        + _rod_inertial(pts["B"], pts["A"], m_link)
        + _rod_geom("link1_AB", pts["A"], pts["B"])
        + _rod_geom("link1_BP", pts["B"], pts["P"])
        + _rod_geom("link1_PA", pts["P"], pts["A"])
        + _rod_geom("link1_PQ", pts["P"], pts["Q"])
        + f'<site name="P" pos="{_v(pts["P"])}" size="0.004"/>'
        + _wheel("wheel1", pts["A"], design.R, design.M_W1, friction)
        + _wheel("wheel2", pts["B"], design.R, design.M_W1, friction)
        + '<body name="link2">'
        f'<joint name="pin_Q" type="hinge" axis="0 -1 0" pos="{_v(pts["Q"])}"/>'
        + _rod_inertial(pts["C"], pts["R"], m_link)
        + _rod_geom("link2_QC", pts["Q"], pts["C"])
        + _rod_geom("link2_CR", pts["C"], pts["R"])
        + _rod_geom("link2_RQ", pts["R"], pts["Q"])
        + f'<site name="Q" pos="{_v(pts["Q"])}" size="0.004"/>'
        + _wheel("wheel3", pts["C"], design.R, design.M_W2, friction)
        + '<body name="link3">'
        f'<joint name="pin_R" type="hinge" axis="0 -1 0" pos="{_v(pts["R"])}"/>'
        + _rod_inertial(pts["R"], pts["S"], m_link)
        + _rod_geom("link3_RS", pts["R"], pts["S"])
        + f'<site name="R" pos="{_v(pts["R"])}" size="0.004"/>'
        + f'<site name="S" pos="{_v(pts["S"])}" size="0.004"/>'
        + "</body></body></body></body>"
    )
    if actuator not in ("velocity", "motor"):
        raise ValueError(f"actuator must be 'velocity' or 'motor', not {actuator!r}")
    if actuator == "velocity":
        limit = (
            ""
            if torque_limit_Nm is None
            else f' forcelimited="true" forcerange="{-torque_limit_Nm:.9g} {torque_limit_Nm:.9g}"'
        )
        actuators = "".join(
            f'<velocity name="drive{k}" joint="wheel{k}_spin" kv="{ACTUATOR_KV:.9g}"{limit}/>'
            for k in (1, 2, 3)
        )
    else:
        actuators = "".join(
            f'<motor name="drive{k}" joint="wheel{k}_spin" gear="1"/>' for k in (1, 2, 3)
        )
        if feedback_kv > 0:
            actuators += "".join(
                f'<velocity name="speed{k}" joint="wheel{k}_spin" kv="{feedback_kv:.9g}"/>'
                for k in (1, 2, 3)
            )
    return (
        f'<mujoco model="{design.name}_side">'
        '<compiler angle="degree" autolimits="true"/>'
        f'<option timestep="{layout.timestep_s:.9g}" gravity="0 0 {-design.g:.9g}" '
        f'integrator="implicitfast" cone="elliptic" impratio="{contact.impratio:.9g}"/>'
        f'<default><geom solref="{contact.time_constant_s:.9g} {contact.damping_ratio:.9g}" '
        f'solimp="{solimp}"/></default>'
        '<visual><global offwidth="960" offheight="540"/></visual>'
        "<worldbody>"
        '<light pos="0 -3 3" dir="0 1 -1" directional="true"/>'
        + "".join(stair_xml)
        + chassis
        + "</worldbody>"
        '<equality><connect name="closure_S" body1="link3" body2="chassis" '
        f'anchor="{_v(pts["S"])}" solref="{_triple(EQUALITY_SOLREF)}"/></equality>'
        f"<actuator>{actuators}</actuator>"
        "</mujoco>"
    )
