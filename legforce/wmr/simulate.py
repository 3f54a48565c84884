"""A planar MuJoCo dynamic check of the stair WMR (seed 000): drive it up the stair, read the
wheel contact forces, and compare them with the quasi-static model where the motion is slow.

The paper verified its quasi-static model with ADAMS; MuJoCo is the open counterpart here. The
model is that of :mod:`legforce.wmr.mjcf` (one side, planar, the four-bar closed by an equality
constraint, the pin P limited, the three wheels driven at a constant slow speed). The simulation
runs headless (``mujoco.mj_step``) and samples, every ``sample_dt_s``, the pose, the pin angle
and every wheel's contacts (normal and friction force by ``mj_contactForce``, the face touched:
tread / riser / nosing ``k``, the slip speed), and the inertial load ratio (below).

Outcome: ``climbs`` when wheel 3's axle reaches tread ``steps`` (the top landing by default);
``stalls`` when the progress measure (the sum over the three axles of ``x + z``, its running
maximum) gains less than :data:`STALL_PROGRESS_M` in :data:`STALL_WINDOW_S`; ``flips`` when
``|theta_b|`` exceeds :data:`FLIP_PITCH_DEG`; ``folds`` when the four-bar's closure residual
exceeds :data:`FOLD_RESIDUAL_M` (the linkage came apart); ``timeout`` when the time runs out while
still moving.

The comparison with the quasi-static model is :mod:`legforce.wmr.sim_compare`.
"""

from __future__ import annotations

import logging
import os
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from legforce.core.errors import InputError
from legforce.terrain.stair_profile import StairProfile
from legforce.wmr.design import WmrDesign
from legforce.wmr.mjcf import (
    SOFT_TYRE,
    TIMESTEP_S,
    ContactSettings,
    StairGeom,
    build_mjcf,
    mjcf_layout,
)

__all__ = [
    "ContactReading",
    "Sample",
    "SimulationResult",
    "import_mujoco",
    "simulate",
]

log = logging.getLogger(__name__)

#: stall: the progress measure gains less than this [m] ...
STALL_PROGRESS_M = 0.005
#: ... over this long [s]
STALL_WINDOW_S = 6.0
#: flip: |body pitch| above this [deg]
FLIP_PITCH_DEG = 60.0
#: fold: the four-bar closure residual above this [m]
FOLD_RESIDUAL_M = 0.01
#: sampling interval [s]
SAMPLE_DT_S = 0.01
#: time to settle on the floor with the wheels held before the drive starts [s]
SETTLE_S = 0.5
#: the wheel speed then ramps up linearly over this long [s] (a step would jolt the robot)
RAMP_S = 1.0

WHEELS = (1, 2, 3)


def import_mujoco():
    """``mujoco``, or :class:`InputError` saying how to install it.

    Sets ``MUJOCO_GL=egl`` (headless rendering) unless the environment chooses already; MuJoCo
    reads it once, at import.
    """
    os.environ.setdefault("MUJOCO_GL", "egl")
    try:
        import mujoco
    except ImportError:
        raise InputError(
            'the MuJoCo simulation needs the mujoco package: pip install "legforce[sim]"'
        ) from None
    return mujoco


@dataclass(frozen=True)
class ContactReading:
    """One wheel's contact with one stair face (all contact points of that pair summed).

    ``face`` ``tread``, ``riser`` or ``nosing`` with its ``index`` (as in the profile);
    ``normal_N`` >= 0 along the face's outward normal; ``friction_N`` along the face's tangent
    (tread: +x, riser: +z, nosing: the normal turned clockwise), on the wheel; ``slip_m_s`` the
    rim's speed along that tangent relative to the stair; ``normal_xz`` the outward normal."""

    face: str
    index: int
    normal_N: float
    friction_N: float
    slip_m_s: float
    normal_xz: tuple[float, float]

    @property
    def label(self) -> str:
        return f"{self.face} {self.index}"


@dataclass(frozen=True)
class Sample:
    """The state at one sample time.

    Angles [rad] in the design's convention (CCW in the x-z plane): ``theta_b`` body pitch,
    ``theta1``, ``theta2`` links 1 and 2, ``pin`` = ``theta1 - theta_b``. ``points``: design
    points ``A, B, C, P, Q, R, S, G`` as ``(x, z)`` [m]. ``contacts``: wheel -> its readings.
    ``inertia_ratio``: see the module notes. ``closure_m``: the four-bar's equality residual [m].
    """

    t_s: float
    theta_b: float
    theta1: float
    theta2: float
    pin: float
    points: dict[str, tuple[float, float]]
    contacts: dict[int, tuple[ContactReading, ...]]
    inertia_ratio: float
    closure_m: float

    def normal(self, wheel: int) -> float:
        """The wheel's total normal force [N] (0 off the stair)."""
        return float(sum(c.normal_N for c in self.contacts.get(wheel, ())))

    def faces(self, wheel: int) -> tuple[str, ...]:
        return tuple(c.label for c in self.contacts.get(wheel, ()))


@dataclass
class SimulationResult:
    """A run: samples, the outcome, the model's choices.

    ``outcome``: ``{"result": climbs|stalls|flips|folds|timeout, "t_s", "x_m", "wheel", "face",
    "detail"}``.
    """

    design: str
    samples: list[Sample]
    outcome: dict[str, object]
    mu: float
    wheel_speed_rad_s: float
    rim_speed_m_s: float
    timestep_s: float
    duration_s: float
    steps: int
    wall_time_s: float
    choices: dict[str, object] = field(default_factory=dict)
    mjcf: str = ""
    qpos: np.ndarray | None = None

    @property
    def climbs(self) -> bool:
        return self.outcome.get("result") == "climbs"

    def times(self) -> np.ndarray:
        return np.array([s.t_s for s in self.samples])

    def point(self, name: str) -> np.ndarray:
        """(n, 2) positions of a design point over the samples [m]."""
        return np.array([s.points[name] for s in self.samples])


def _geom_faces(model, mujoco, stair_geoms: tuple[StairGeom, ...]) -> dict[int, StairGeom]:
    return {mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, g.name): g for g in stair_geoms}


def _face_of(geom: StairGeom, normal_xz: np.ndarray) -> tuple[str, int]:
    """The profile face a contact lies on, from its stair geom and outward normal."""
    if geom.kind == "plane":
        return "tread", 0
    if geom.kind == "nosing":
        return "nosing", geom.index
    vertical, horizontal = normal_xz[1], -normal_xz[0]
    if geom.kind == "box" and vertical >= np.cos(np.radians(45)):
        return "tread", geom.index + 1
    if horizontal >= np.cos(np.radians(45)) and (geom.kind == "riser" or geom.front_riser):
        return "riser", geom.index
    return "nosing", geom.index  # a sharp edge, or the hidden corner of a riser's box


@dataclass
class _PairSum:
    """The contact points of one wheel on one face, summed."""

    normal_N: float = 0.0
    force_N: np.ndarray = field(default_factory=lambda: np.zeros(3))
    rim_m_s: list[np.ndarray] = field(default_factory=list)
    normals: list[np.ndarray] = field(default_factory=list)

    def reading(self, face: str, index: int) -> ContactReading:
        normal_xz = np.mean(self.normals, axis=0)
        normal_xz /= np.linalg.norm(normal_xz)
        tangent = np.array([normal_xz[1], 0.0, -normal_xz[0]])  # the normal turned clockwise
        return ContactReading(
            face,
            index,
            self.normal_N,
            float(self.force_N @ tangent),
            float(np.mean(self.rim_m_s, axis=0) @ tangent),
            (float(normal_xz[0]), float(normal_xz[1])),
        )


class _Reader:
    """Reads a sample from the MuJoCo data."""

    def __init__(self, mujoco, model, data, layout) -> None:
        self.mj, self.model, self.data = mujoco, model, data
        name2id = mujoco.mj_name2id
        obj = mujoco.mjtObj
        self.stair = _geom_faces(model, mujoco, layout.stair_geoms)
        self.wheel_geom = {name2id(model, obj.mjOBJ_GEOM, f"wheel{k}_tyre"): k for k in WHEELS}
        self.wheel_body = {k: name2id(model, obj.mjOBJ_BODY, f"wheel{k}") for k in WHEELS}
        self.site = {
            n: name2id(model, obj.mjOBJ_SITE, s)
            for n, s in (
                ("A", "wheel1_axle"),
                ("B", "wheel2_axle"),
                ("C", "wheel3_axle"),
                ("P", "P"),
                ("Q", "Q"),
                ("R", "R"),
                ("S", "S"),
                ("G", "G"),
            )
        }
        self.s_body = name2id(model, obj.mjOBJ_SITE, "S_body")
        self.qadr = {
            j: model.jnt_qposadr[name2id(model, obj.mjOBJ_JOINT, j)]
            for j in ("root_pitch", "pin_P", "pin_Q")
        }
        self.mass = model.body_mass.copy()
        self.total_mass = float(self.mass[1:].sum())
        self.g = float(-model.opt.gravity[2])

    def contacts(self) -> dict[int, tuple[ContactReading, ...]]:
        """Every wheel's contacts, the contact points of one wheel and one face summed."""
        mj, model, data = self.mj, self.model, self.data
        force6 = np.zeros(6)
        pairs: dict[tuple[int, str, int], _PairSum] = {}
        for i in range(data.ncon):
            contact = data.contact[i]
            g1, g2 = int(contact.geom1), int(contact.geom2)
            if g2 in self.wheel_geom and g1 in self.stair:
                wheel, stair_geom, sign = self.wheel_geom[g2], self.stair[g1], 1.0
            elif g1 in self.wheel_geom and g2 in self.stair:
                wheel, stair_geom, sign = self.wheel_geom[g1], self.stair[g2], -1.0
            else:
                continue
            mj.mj_contactForce(model, data, i, force6)
            frame = contact.frame.reshape(3, 3)  # rows: normal (geom1 -> geom2), tangents
            normal = sign * frame[0]  # outward from the stair
            normal_xz = np.array([normal[0], normal[2]])
            face, index = _face_of(stair_geom, normal_xz)
            pair = pairs.setdefault((wheel, face, index), _PairSum())
            pair.normal_N += float(force6[0])
            pair.force_N += sign * frame.T @ force6[:3]  # geom1 pushes geom2 along +normal
            pair.rim_m_s.append(self._rim_velocity(wheel, np.asarray(contact.pos)))
            pair.normals.append(normal_xz)
        out: dict[int, list[ContactReading]] = {}
        for (wheel, face, index), pair in pairs.items():
            out.setdefault(wheel, []).append(pair.reading(face, index))
        return {k: tuple(v) for k, v in sorted(out.items())}

    def _rim_velocity(self, wheel: int, point: np.ndarray) -> np.ndarray:
        velocity = np.zeros(6)
        body = self.wheel_body[wheel]
        self.mj.mj_objectVelocity(
            self.model, self.data, self.mj.mjtObj.mjOBJ_BODY, body, velocity, 0
        )
        return velocity[3:] + np.cross(velocity[:3], point - self.data.xipos[body])

    def inertia_ratio(self) -> float:
        mj, model, data = self.mj, self.model, self.data
        mj.mj_rnePostConstraint(model, data)
        accel = np.zeros(6)
        total = 0.0
        for body in range(1, model.nbody):
            mj.mj_objectAcceleration(model, data, mj.mjtObj.mjOBJ_BODY, body, accel, 0)
            linear = accel[3:] - (-model.opt.gravity)  # cacc carries -gravity
            total += self.mass[body] * float(np.linalg.norm(linear))
        return total / (self.g * self.total_mass)

    def sample(self) -> Sample:
        data = self.data
        theta_b = float(data.qpos[self.qadr["root_pitch"]])
        pin = float(data.qpos[self.qadr["pin_P"]])
        theta1 = theta_b + pin
        theta2 = theta1 + float(data.qpos[self.qadr["pin_Q"]])
        points = {
            n: (float(data.site_xpos[i][0]), float(data.site_xpos[i][2]))
            for n, i in self.site.items()
        }
        closure = float(
            np.linalg.norm(data.site_xpos[self.site["S"]] - data.site_xpos[self.s_body])
        )
        return Sample(
            float(data.time),
            theta_b,
            theta1,
            theta2,
            pin,
            points,
            self.contacts(),
            self.inertia_ratio(),
            closure,
        )


def _ramp(t_s: float) -> float:
    """Fraction of the full wheel speed at time ``t_s``: 0 while settling, then a linear ramp."""
    return float(np.clip((t_s - SETTLE_S) / RAMP_S, 0.0, 1.0))


def default_duration_s(design: WmrDesign, profile: StairProfile, steps: int, speed_m_s: float):
    """A time limit [s]: 1.5 x (the path of wheel 3 to tread ``steps``, forward plus three times
    the rise, at the rim speed) plus 10 s."""
    forward = profile.riser_s(steps - 1) - (profile.riser_s(0) - design.L[11]) + 2 * design.R
    return 1.5 * (forward + 3 * steps * profile.riser_height_m) / speed_m_s + 10.0


def simulate(
    design: WmrDesign,
    profile: StairProfile,
    steps: int | None = None,
    mu: float | None = None,
    duration_s: float | None = None,
    wheel_speed_rad_s: float | None = None,
    timestep_s: float = TIMESTEP_S,
    sample_dt_s: float = SAMPLE_DT_S,
    drive: bool = True,
    contact: ContactSettings = SOFT_TYRE,
    control: Callable[[Sample, object], np.ndarray] | None = None,
    feedback_kv: float = 0.0,
    torque_limit_Nm: float | None = None,
) -> SimulationResult:
    """Drive the design up ``steps`` steps of the stair in MuJoCo and report what happens.

    Parameters
    ----------
    design, profile
        The robot and the stair.
    steps
        The climb succeeds when wheel 3 reaches tread ``steps`` (default: the top landing).
    mu
        Friction coefficient (default: the design's).
    duration_s
        Time limit [s] (default: :func:`default_duration_s`).
    wheel_speed_rad_s
        Wheel speed [rad/s] (default: a 2 cm/s rim speed).
    timestep_s, sample_dt_s
        MuJoCo's step and the sampling interval [s].
    drive
        ``False``: the wheels are held at zero speed (a standing robot; the run lasts
        ``duration_s`` and its outcome is ``timeout`` unless something falls).
    contact
        The wheel-stair contacts' softness (default: the soft tyre,
        :data:`~legforce.wmr.mjcf.SOFT_TYRE`).
    control
        ``control(sample, data)`` -> the controls at every sample: the three wheels' torques
        [N m] (the wheels then have torque motors, :mod:`legforce.wmr.torque_drive`) and, with
        ``feedback_kv`` > 0, their target speeds [rad/s] for velocity actuators of that gain
        beside the motors; default: velocity actuators at one rim speed.
    torque_limit_Nm
        The velocity actuators' torque limit [N m] (``None``: unlimited).

    Raises
    ------
    InputError
        Bad numbers, a stair the wheels cannot climb onto, or mujoco missing.
    """
    mujoco = import_mujoco()
    steps = profile.steps if steps is None else steps
    if not (isinstance(steps, int) and 1 <= steps <= profile.steps):
        raise InputError(f"steps: expected an integer in 1..{profile.steps}, got {steps!r}")
    layout = mjcf_layout(design, profile, wheel_speed_rad_s, mu, timestep_s, contact=contact)
    rim_speed = layout.wheel_speed_rad_s * design.R
    if duration_s is None:
        duration_s = default_duration_s(design, profile, steps, rim_speed)
    if not (np.isfinite(duration_s) and duration_s > 0):
        raise InputError(f"duration: expected a finite time > 0 s, got {duration_s!r}")
    if not (np.isfinite(sample_dt_s) and sample_dt_s >= timestep_s):
        raise InputError(f"sample interval {sample_dt_s!r} s: expected >= the timestep")
    actuator = "velocity" if control is None else "motor"
    xml = build_mjcf(
        design, profile, layout.wheel_speed_rad_s, mu, timestep_s, contact=contact,
        actuator=actuator, feedback_kv=feedback_kv, torque_limit_Nm=torque_limit_Nm,
    )  # fmt: skip
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    reader = _Reader(mujoco, model, data, layout)
    per_sample = max(1, round(sample_dt_s / timestep_s))
    started = time.perf_counter()
    mujoco.mj_forward(model, data)
    samples = [reader.sample()]
    qpos = [data.qpos.copy()]
    goal = _Goal(design, profile, steps)
    outcome: dict[str, object] | None = None
    while data.time < duration_s - 0.5 * timestep_s:
        if control is not None:
            data.ctrl[:] = control(samples[-1], data)
        else:
            data.ctrl[:] = layout.wheel_speed_rad_s * _ramp(data.time) if drive else 0.0
        mujoco.mj_step(model, data, nstep=per_sample)
        if not np.isfinite(data.qpos).all():
            outcome = _outcome("folds", samples[-1], "the simulation diverged (non-finite state)")
            break
        sample = reader.sample()
        samples.append(sample)
        qpos.append(data.qpos.copy())
        outcome = goal.check(samples, drive)
        if outcome is not None:
            break
    if outcome is None:
        outcome = _outcome("timeout", samples[-1], f"time limit {duration_s:g} s reached")
    wall = time.perf_counter() - started
    log.info("simulated %.1f s in %.2f s: %s", samples[-1].t_s, wall, outcome["result"])
    warnings = {
        mujoco.mjtWarning(k).name: int(w.number) for k, w in enumerate(data.warning) if w.number > 0
    }
    if warnings:
        log.warning("MuJoCo warned during the run: %s", warnings)
    return SimulationResult(
        design.name,
        samples,
        outcome,
        layout.mu,
        layout.wheel_speed_rad_s,
        rim_speed,
        timestep_s,
        float(duration_s),
        steps,
        wall,
        {
            **layout.choices,
            "link_mass_kg": layout.link_mass_kg,
            "sample_dt_s": sample_dt_s,
            "settle_s": SETTLE_S,
            "mujoco_warnings": warnings,
            "actuators": actuator,
            "torque_limit_Nm": torque_limit_Nm,
        },
        xml,
        np.array(qpos),
    )


class _Goal:
    """The outcome tests on the samples so far."""

    def __init__(self, design: WmrDesign, profile: StairProfile, steps: int) -> None:
        self.R = design.R
        self.x_goal = profile.riser_s(steps - 1) + profile.nosing_radius_m + design.R
        self.z_goal = steps * profile.riser_height_m + design.R - 0.005
        self.best = -np.inf
        self.best_t = 0.0

    def check(self, samples: list[Sample], drive: bool) -> dict[str, object] | None:
        sample = samples[-1]
        x_c, z_c = sample.points["C"]
        if x_c >= self.x_goal and z_c >= self.z_goal:
            return _outcome("climbs", sample, "wheel 3 reached the goal tread", wheel=3)
        if abs(np.degrees(sample.theta_b)) > FLIP_PITCH_DEG:
            return _outcome("flips", sample, f"body pitch {np.degrees(sample.theta_b):.1f} deg")
        if sample.closure_m > FOLD_RESIDUAL_M:
            return _outcome(
                "folds", sample, f"four-bar closure residual {sample.closure_m * 1000:.1f} mm"
            )
        progress = sum(sample.points[p][0] + sample.points[p][1] for p in ("A", "B", "C"))
        if progress > self.best + STALL_PROGRESS_M:
            self.best, self.best_t = progress, sample.t_s
        if drive and sample.t_s - max(self.best_t, SETTLE_S) > STALL_WINDOW_S:
            return _outcome(
                "stalls",
                sample,
                f"less than {STALL_PROGRESS_M * 1000:g} mm of progress in {STALL_WINDOW_S:g} s",
            )
        return None


def _blocking_wheel(sample: Sample) -> tuple[int, str]:
    """The front-most wheel touching a riser or a nosing (else wheel 1 and its faces)."""
    for wheel in WHEELS:
        for contact in sample.contacts.get(wheel, ()):
            if contact.face in ("riser", "nosing"):
                return wheel, contact.label
    faces = sample.faces(1)
    return 1, ", ".join(faces) if faces else "no contact"


def _outcome(result: str, sample: Sample, detail: str, wheel: int | None = None):
    if wheel is None:
        wheel, face = _blocking_wheel(sample)
    else:
        face = ", ".join(sample.faces(wheel)) or "no contact"
    axle = sample.points[{1: "A", 2: "B", 3: "C"}[wheel]]
    lifted = [w for w in WHEELS if not sample.contacts.get(w)]
    pin_deg = float(np.degrees(sample.pin))
    return {
        "result": result,
        "t_s": sample.t_s,
        "x_m": axle[0],
        "z_m": axle[1],
        "wheel": wheel,
        "face": face,
        "detail": detail,
        "pin_deg": pin_deg,
        "theta_b_deg": float(np.degrees(sample.theta_b)),
        "wheels_off_the_stair": lifted,
    }
