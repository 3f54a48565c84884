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

"Slow" (for the comparison): the inertial load ratio ``sum_i m_i |a_i| / (g sum_i m_i)`` over all
bodies (``a_i`` the acceleration of body i's centre of mass, from ``mj_rnePostConstraint``) is at
most ``slow_ratio`` (default :data:`SLOW_RATIO`, 1 %) at every sample within
:data:`SLOW_WINDOW_S` (0.1 s) either side: the d'Alembert forces the quasi-static model leaves
out are then at most 1 % of the weight, and not only at an instant between two jolts. A
reference (:func:`state1_reference`, :func:`flat_reference`, or any callable) then decides
whether the sample's contact set and friction laws have a quasi-static counterpart.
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
from legforce.wmr.mjcf import TIMESTEP_S, StairGeom, build_mjcf, mjcf_layout

__all__ = [
    "ContactReading",
    "Sample",
    "SimulationResult",
    "compare",
    "flat_reference",
    "import_mujoco",
    "simulate",
    "state1_reference",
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
#: slow motion: inertial load ratio at most this
SLOW_RATIO = 0.01
#: ... over the samples within this time either side [s]
SLOW_WINDOW_S = 0.1
#: a wheel contact slides when its slip speed exceeds this [m/s]
SLIP_SPEED_M_S = 0.002
#: a sliding wheel is at its Coulomb limit when its friction is at least this fraction of mu N
COULOMB_FRACTION = 0.98
#: a wheel rolls free (the march's law with nothing to climb) below this fraction of mu N
ROLLING_FRACTION = 0.1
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

    Raises
    ------
    InputError
        Bad numbers, a stair the wheels cannot climb onto, or mujoco missing.
    """
    mujoco = import_mujoco()
    steps = profile.steps if steps is None else steps
    if not (isinstance(steps, int) and 1 <= steps <= profile.steps):
        raise InputError(f"steps: expected an integer in 1..{profile.steps}, got {steps!r}")
    layout = mjcf_layout(design, profile, wheel_speed_rad_s, mu, timestep_s)
    rim_speed = layout.wheel_speed_rad_s * design.R
    if duration_s is None:
        duration_s = default_duration_s(design, profile, steps, rim_speed)
    if not (np.isfinite(duration_s) and duration_s > 0):
        raise InputError(f"duration: expected a finite time > 0 s, got {duration_s!r}")
    if not (np.isfinite(sample_dt_s) and sample_dt_s >= timestep_s):
        raise InputError(f"sample interval {sample_dt_s!r} s: expected >= the timestep")
    xml = build_mjcf(design, profile, layout.wheel_speed_rad_s, mu, timestep_s)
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


# -- comparison with the quasi-static model --------------------------------------------------

Reference = Callable[[Sample], "dict[int, float] | None"]


def state1_reference(design: WmrDesign, profile: StairProfile, mu: float | None = None):
    """Quasi-static normal forces of state 1 (``state_forces`` at the sample's ``theta1``).

    The sample must show state 1's contact set and friction laws: wheel 1 on riser 0 alone,
    wheels 2 and 3 on tread 0 alone, sliding forward-driven (rim running backwards faster than
    :data:`SLIP_SPEED_M_S`) with their friction at the Coulomb limit (at least
    :data:`COULOMB_FRACTION` of ``mu N``), and ``theta1`` in state 1's domain; otherwise
    ``None``. ``mu`` must be the simulation's friction coefficient (default: the design's).
    """
    from legforce.wmr.kinematics import STATES, solve_configuration
    from legforce.wmr.kinetics import state_forces

    design = design if mu is None else design.replace(mu=mu)
    friction = design.mu
    state = STATES["1"]
    guess: list[np.ndarray | None] = [None]

    def reference(sample: Sample) -> dict[int, float] | None:
        expected = {1: ("riser 0",), 2: ("tread 0",), 3: ("tread 0",)}
        if any(sample.faces(w) != expected[w] for w in WHEELS) or sample.theta1 < 0:
            return None
        for wheel in (2, 3):  # state 1 takes them sliding, driven: F = mu N, forward
            contact = sample.contacts[wheel][0]
            if contact.slip_m_s > -SLIP_SPEED_M_S:
                return None  # the rim does not run backwards over the floor
            if contact.friction_N < COULOMB_FRACTION * friction * contact.normal_N:
                return None  # a momentary stick: friction below its limit
        try:
            pose = solve_configuration(design, profile, state, sample.theta1, guess[0])
        except InputError:
            return None
        from legforce.wmr.kinematics import pose_variables

        guess[0] = pose_variables(pose)
        forces = state_forces(design, pose, state)
        return {w: forces.contact[w][1] for w in WHEELS}

    return reference


def march_reference(design: WmrDesign, profile: StairProfile, mu: float, law: str = "seed"):
    """Quasi-static normal forces of the climb's march (:func:`legforce.wmr.march.march`) at
    the simulated pose: among the march's poses with the same contact set (each wheel on the
    same faces), the nearest in configuration (``x_C, y_C`` and the angles ``theta1, theta2,
    theta_b`` scaled by the wheelbase L11), interpolated towards its neighbour along the march;
    ``None`` when the nearest is more than 5 mm away; once the simulation has reached the pose
    where the march fails (what follows has no quasi-static counterpart); and where the march's
    friction laws do not hold in the simulation: a wheel the march drives at its Coulomb limit
    (``thrust`` 1) not pushing at it, the climbing wheel spinning at its limit, or, with nothing
    to climb in the march, a wheel pulling more than :data:`ROLLING_FRACTION` of ``mu N``; and
    where the march redistributes the wheel torques (its distribution there is one of many)."""
    from legforce.wmr.march import march

    climb = march(design, profile, mu, law=law)
    scale = np.array([1.0, 1.0, *(3 * [design.L[11]])])
    by_set: dict[tuple, list[object]] = {}
    for q_sample in climb.samples:
        key = tuple(
            tuple(str(c.face) for c in q_sample.contact_set.contacts if c.wheel == w)
            for w in WHEELS
        )
        by_set.setdefault(key, []).append(q_sample)

    def pose(q: np.ndarray) -> np.ndarray:
        return scale * np.array([q[0], q[1], q[2], q[3], q[5]])

    # where the march fails (x of G): the simulation's history after it has no counterpart
    end_x = None if climb.climbs else float(climb.samples[-1].points[7, 0])
    passed = [False]

    def reference(sample: Sample) -> dict[int, float] | None:
        if end_x is not None and sample.points["G"][0] >= end_x - 1e-3:
            passed[0] = True
        if passed[0]:
            return None
        rows = by_set.get(tuple(sample.faces(w) for w in WHEELS))
        if not rows:
            return None
        c = sample.points["C"]
        here = scale * np.array([c[0], c[1], sample.theta1, sample.theta2, sample.theta_b])
        poses = np.array([pose(r.q) for r in rows])
        distance = np.linalg.norm(poses - here, axis=1)
        i = int(np.argmin(distance))
        if distance[i] > 0.005:
            return None
        ref = rows[i]
        for contact in ref.contact_set.contacts:
            if not _law_holds(ref, contact, sample.contacts[contact.wheel][0], mu):
                return None
        best = {w: ref.normal(w) for w in WHEELS}
        for j in (i - 1, i + 1):  # interpolate on the segment towards a neighbour
            if not 0 <= j < len(rows):
                continue
            seg = poses[j] - poses[i]
            length2 = float(seg @ seg)
            t = float((here - poses[i]) @ seg / length2) if length2 > 0 else 0.0
            if 0.0 < t <= 1.0:
                return {w: (1 - t) * best[w] + t * rows[j].normal(w) for w in WHEELS}
        return best

    return reference


def _law_holds(ref, contact, reading: ContactReading, mu: float) -> bool:
    """Whether the simulated contact obeys the march's friction law for it (see
    :func:`march_reference`)."""
    limit = mu * reading.normal_N
    if ref.forces.law == "cone":  # redistributed: the march's distribution is a choice
        return False
    if ref.forces.law == "drive":  # the roller grips, the others slide the march's way
        i = ref.contact_set.contacts.index(contact)
        if i == ref.forces.climber:
            return abs(reading.friction_N) < COULOMB_FRACTION * limit
        return float(np.sign(ref.forces.friction_N[i])) * reading.friction_N >= (
            COULOMB_FRACTION * limit
        )
    if ref.climber is None:  # nothing resists in the march: the wheels roll free
        return abs(reading.friction_N) <= ROLLING_FRACTION * limit
    if contact == ref.climber:  # the climbing wheel must grip, not spin
        return abs(reading.friction_N) < COULOMB_FRACTION * limit
    if ref.forces.thrust >= 1.0:  # the march's Coulomb wheels must push at their limit
        return reading.friction_N >= COULOMB_FRACTION * limit
    return True


def flat_reference(design: WmrDesign, profile: StairProfile):
    """Static normal forces of the robot standing in its rest pose on the floor (frictionless
    equilibrium of the linkage; it exists: with the three wheels on the floor the linkage keeps
    one freedom, horizontal translation, on which gravity does no work). ``None`` unless all
    three wheels touch tread 0 alone."""
    from legforce.wmr.design import wmr_pose
    from legforce.wmr.kinematics import ContactSpec, StateSpec, rest_guess
    from legforce.wmr.kinetics import state_forces

    state = StateSpec(
        "flat",
        (
            ContactSpec(1, "tread", 0, "unknown"),
            ContactSpec(2, "tread", 0, "coulomb"),
            ContactSpec(3, "tread", 0, "coulomb"),
        ),
    )
    frictionless = design.replace(mu=0.0)
    x_c, y_c, theta1, theta2, theta3, theta_b = rest_guess(design, profile)
    pose = wmr_pose(frictionless, theta1, theta2, theta3, theta_b, np.array([x_c, y_c]))
    forces = state_forces(frictionless, pose, state)
    normals = {w: forces.contact[w][1] for w in WHEELS}

    def reference(sample: Sample) -> dict[int, float] | None:
        if any(sample.faces(w) != ("tread 0",) for w in WHEELS):
            return None
        return normals

    return reference


def _slow(result: SimulationResult, slow_ratio: float, window_s: float) -> np.ndarray:
    """Per sample: the inertial load ratio stays at most ``slow_ratio`` over the samples within
    ``window_s`` either side (a quiet neighbourhood, not an instant between two jolts)."""
    ratios = np.array([s.inertia_ratio for s in result.samples])
    times = result.times()
    quiet = ratios <= slow_ratio
    out = np.zeros(len(ratios), dtype=bool)
    for k, t in enumerate(times):
        lo, hi = np.searchsorted(times, [t - window_s, t + window_s + 1e-12])
        out[k] = bool(quiet[lo:hi].all())
    return out


def compare(
    result: SimulationResult,
    reference: Reference,
    slow_ratio: float = SLOW_RATIO,
    name: str = "quasi-static",
    slow_window_s: float = SLOW_WINDOW_S,
) -> dict[str, object]:
    """MuJoCo's normal forces against a reference's where the motion is slow.

    A sample is compared when its inertial load ratio is at most ``slow_ratio`` and
    ``reference(sample)`` gives forces (the contact set has a quasi-static counterpart).

    Returns
    -------
    dict
        ``compared`` (samples), ``phases`` (contiguous runs of compared samples: ``t_from_s``,
        ``t_to_s``, ``samples``, ``theta1_deg`` range), per wheel ``max_rel_error``,
        ``median_rel_error``, ``N_sim_N`` and ``N_ref_N`` at the worst sample, and
        ``worst_rel_error`` over all wheels (``None`` when nothing was compared).
    """
    rows = []
    slow = _slow(result, slow_ratio, slow_window_s)
    for k, sample in enumerate(result.samples):
        if not slow[k]:
            continue
        expected = reference(sample)
        if expected is None:
            continue
        rows.append((k, sample, expected))
    phases: list[dict[str, object]] = []
    for k, sample, _ in rows:
        if phases and phases[-1]["_last"] == k - 1:
            phase = phases[-1]
            phase["t_to_s"], phase["_last"] = sample.t_s, k
            phase["samples"] += 1  # type: ignore[operator]
            phase["theta1_deg"][1] = float(np.degrees(sample.theta1))  # type: ignore[index]
        else:
            phases.append(
                {
                    "t_from_s": sample.t_s,
                    "t_to_s": sample.t_s,
                    "samples": 1,
                    "theta1_deg": [float(np.degrees(sample.theta1))] * 2,
                    "_last": k,
                }
            )
    for phase in phases:
        del phase["_last"]
    wheels: dict[str, object] = {}
    worst = None
    for wheel in WHEELS:
        errors = []
        for _, sample, expected in rows:
            if wheel in expected and expected[wheel] > 0:
                simulated = sample.normal(wheel)
                errors.append(
                    (
                        abs(simulated - expected[wheel]) / expected[wheel],
                        simulated,
                        expected[wheel],
                        sample.t_s,
                    )
                )
        if not errors:
            continue
        values = np.array([e[0] for e in errors])
        k_max = int(np.argmax(values))
        wheels[str(wheel)] = {
            "max_rel_error": float(values[k_max]),
            "median_rel_error": float(np.median(values)),
            "N_sim_N": errors[k_max][1],
            "N_ref_N": errors[k_max][2],
            "t_s": errors[k_max][3],
        }
        worst = float(values[k_max]) if worst is None else max(worst, float(values[k_max]))
    return {
        "reference": name,
        "slow_ratio": slow_ratio,
        "compared": len(rows),
        "phases": phases,
        "wheels": wheels,
        "worst_rel_error": worst,
    }
