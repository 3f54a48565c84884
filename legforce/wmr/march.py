"""The stair climb as a quasi-static march whose contact changes are found from the forces.

The robot (seed 000's passive four-bar, :mod:`legforce.wmr.design`) has four degrees of freedom
in the plane: ``q = (x_C, y_C, theta1, theta2, theta3, theta_b)`` less the two loop-closure
equations. A *contact set* holds three constraints: wheel-face contacts (:mod:`legforce.wmr.faces`:
treads, risers, nosing arcs) and, possibly, the pin stop ``theta1 - theta_b = theta_max``. The
robot then has one degree of freedom, and the march follows that motion forward by
pseudo-arclength continuation (steps of :data:`STEP_M` along the configuration path, angles
scaled by the wheelbase L11; forward is the direction in which the climbing wheel goes up its
face, or, with nothing to climb, the axles go forward). Every pose is reported with the
**progress variable** ``x_G - x_G(start)``, the horizontal travel of the body's centre of
gravity [m], a function of the pose alone (so event positions do not depend on the step). At
every step
the quasi-static forces of the set are solved (:mod:`legforce.wmr.contact_statics`) and the
march watches, with continuous event functions:

* every wheel against every face: a new contact when a gap would turn negative (no penetration);
* a contact leaving its face's extent: it moves onto the neighbouring feature (riser -> nosing
  arc -> tread), with the inclined normal of the arc in between;
* lift-off: a normal force would turn negative;
* the stop: it engages when ``theta1 - theta_b`` reaches ``theta_max`` and releases when its
  moment would take the pulling sign (a one-sided stop only pushes, ``M <= 0``);
* slip: the climbing wheel's margin ``mu N - F`` would turn negative (the seed's eq. (22)):
  the climbing wheel spins and the robot stalls (a failure); or ``mu N + F`` would (event
  ``slip-brake``, reported as a ``slip``): it would have to brake harder than its cone allows
  (a set of three supports cuts the others' thrust first; a hanging set cannot);
* wheels 2 and 3 (on different links) coming closer than ``2 R``: the linkage folds onto
  itself (a failure, ``collision``);
* the motion folding back (``s`` cannot increase along the set's motion: the robot is stuck, the
  sticking of the seed's Fig. 3).

Events are located by regula falsi (Illinois) on the event function to :data:`EVENT_TOL_M` of
the arclength, keeping the side before the event, so that no reported pose penetrates a face.
Every event function is evaluated at the located pose (one negative there is located again,
earlier), and a step whose functions' parabola through the previous pose, its start and its end
dips below zero inside it is cut at the dip when an event fires there
(:meth:`~legforce.wmr.march_events._EventSteps._dip`): no accepted pose has a negative event
function, and a dip is seen when it shows at a step's end, a located pose or that parabola (a
narrower one, or one in the first step of a set, can still pass between two poses). At an
event the next set is chosen from the physics: among the subsets of the geometrically active
constraints that leave one degree of freedom, the admissible ones carry the loads with every
normal force >= 0 and the stop moment <= 0, and their forward motion separates every dropped
constraint (its gap grows, or the pin leaves its stop). None admissible: the robot **jams**. With
only two constraints left (after a lift-off or a stop release, where the lost one carried zero)
the linkage *hangs* on them: the march goes on with their equilibrium condition in place of the
third constraint, when that motion moves the lost constraint away. Otherwise the linkage would
swing or fall, a dynamic event the march does not follow: the climb ends as a ``drop``
failure. The seed's states 1-11 are labels of the sets found (:func:`state_label`).

**Redistribution** [I]: where the seed's friction law would make a support or the stop of a new
set pull, or would lift a wheel off with the linkage unable to hang (a drop), the set may go on
with the wheel torques redistributed inside the friction cones (every wheel has its own motor):
:func:`~legforce.wmr.contact_statics.solve_cone_forces`, whose margin ``t*`` is then the one
force event (``cone``: the limiting constraint lifts off, releases or slips). The law is chosen
again at each change of the contact set. The climbing wheel's slip, the seed's own failure, is
never redistributed away. ``march(..., redistribute=False)`` keeps the seed's law everywhere.
"""

from __future__ import annotations

import logging

import numpy as np

from legforce.core.errors import InputError
from legforce.core.threads import single_blas_thread
from legforce.terrain.stair_profile import StairProfile
from legforce.wmr.design import WmrDesign
from legforce.wmr.faces import Face, StairFaces
from legforce.wmr.kinematics import check_stair
from legforce.wmr.linkage import Linkage
from legforce.wmr.march_events import _EventSteps
from legforce.wmr.march_pose import _PoseSteps
from legforce.wmr.march_transitions import _TransitionSteps
from legforce.wmr.march_types import (
    _G,
    ACTIVE_GAP_M,
    APPROACH_M,
    FORCE_ZERO_REL,
    MAX_EVENTS_PER_STEP,
    ROLL_ZERO,
    STEP_M,
    Climb,
    ClimbEvent,
    ClimbSample,
    Contact,
    ContactSet,
    MarchFailureError,
    _periodic_from,
    _same_branch,
    state_label,
)
from legforce.wmr.servo_law import servo_gain_N as mujoco_servo_gain_N
from legforce.wmr.tyre_law import TYRE_STIFFNESS_N_PER_M

__all__ = [
    "DRIVE_LAWS",
    "Climb",
    "ClimbEvent",
    "ClimbSample",
    "Contact",
    "march",
    "state_label",
]

log = logging.getLogger(__name__)


# -- the march ---------------------------------------------------------------------------------
class _Marcher(_PoseSteps, _EventSteps, _TransitionSteps):
    """State of one march (see the module notes)."""

    def __init__(
        self,
        design: WmrDesign,
        profile: StairProfile,
        mu: float,
        redistribute: bool = True,
        law: str = "seed",
        stiffness_N_per_m: float = TYRE_STIFFNESS_N_PER_M,
        servo_gain_N: float | None = None,
    ) -> None:
        self.design, self.profile, self.mu = design, profile, mu
        #: the friction law: ``"seed"``, ``"drive"`` (:mod:`legforce.wmr.drive_law`) or
        #: ``"tyre"`` (:mod:`legforce.wmr.tyre_law`, with the tyres' stiffness [N/m])
        self.law = law
        self.stiffness_N_per_m = float(stiffness_N_per_m)
        #: the servo law's gain K [N] (:mod:`legforce.wmr.servo_law`; default the MuJoCo
        #: model's), resolved once: the law reads it at every pose
        self.servo_gain_N = mujoco_servo_gain_N(design) if servo_gain_N is None else servo_gain_N
        #: whether the cone law may take over where the seed's law fails (module notes; not
        #: with the drive law, which decides the distribution itself)
        self.redistribute = redistribute and law == "seed"
        self.linkage = Linkage(design)
        self.faces = StairFaces(profile, design.R)
        self.force_zero = FORCE_ZERO_REL * design.half_weight
        #: a stop moment within this counts as zero [N m]: the force scale times the wheelbase
        self.moment_zero = self.force_zero * design.L[11]
        self.climb = Climb(design, profile, mu, law=law)
        #: scale of the configuration variables in the arclength [m per unit]: angles by the
        #: wheelbase L11, so that the progress is a length
        self.metric = np.array([1.0, 1.0, *(4 * [design.L[11]])])
        #: the thrust fraction of the last accepted pose: the force branch to follow
        self.thrust_hint = 1.0
        self.x_g0 = 0.0  # x of G in the start pose [m]
        self.travel = 0.0  # progress of the last accepted pose [m]
        self._mask_cache: dict[ContactSet, tuple[np.ndarray, np.ndarray]] = {}
        self._event_maps: dict[int, tuple[ClimbSample, dict]] = {}  # _event_map's
        self._last_tangent: tuple[tuple, np.ndarray | None] | None = None
        #: appended to the next event's detail: it was located on a jump (:meth:`_locate`)
        self._jump_note = ""
        #: the last left null vector of each two-support set (:meth:`_hanging_row`)
        self._hang_reference: dict[tuple, np.ndarray] = {}

    # -- the march loop ---------------------------------------------------------------------
    def run(self) -> Climb:
        q, cset = self._start()
        self.x_g0 = float(self.linkage.points(q)[_G, 0])
        u = 0.0
        sample = self._sample(u, q, cset)
        self._accept(sample)
        u_end = self._u_end()
        events_left = MAX_EVENTS_PER_STEP * self.profile.steps
        tangent = None
        try:
            while True:
                if self._arrived(sample):
                    self.climb.climbs = True
                    break
                if u > u_end:
                    raise MarchFailureError(
                        self._failure("stuck", u, None, None, cset, "travel limit reached")
                    )
                u, q, cset, sample, tangent, evented = self._advance(u, q, cset, tangent)
                if evented:
                    events_left -= 1
                    if events_left <= 0:
                        raise MarchFailureError(
                            self._failure(
                                "stuck", u, None, None, cset, "too many contact changes (cycling)"
                            )
                        )
        except MarchFailureError as failure:
            self.climb.events.append(failure.event)
        except np.linalg.LinAlgError:
            self.climb.events.append(
                self._failure(
                    "stuck",
                    0.0,
                    None,
                    None,
                    cset,
                    "the contact set's equilibrium turns singular (its supports cannot carry "
                    "the loads in this pose)",
                )
            )
        self.climb.periodic_from_step = _periodic_from(self.climb, self.profile)
        return self.climb

    def _u_end(self) -> float:
        p, d = self.profile, self.design
        return 4.0 * (p.steps * (p.tread_length_m + p.riser_height_m) + 2 * d.L[11] + 0.5)

    def _arrived(self, sample: ClimbSample) -> bool:
        top = self.profile.steps
        contacts = sample.contact_set.contacts
        return len(contacts) == 3 and all(c.face == Face("tread", top) for c in contacts)

    def _start(self) -> tuple[np.ndarray, ContactSet]:
        """The rest pose on the floor, wheel 1 :data:`APPROACH_M` before the first riser."""
        d, L, R = self.design, self.design.L, self.design.R
        theta3 = float(np.arctan2(-(L[8] - L[10]), L[7] + L[9] - R))
        x_c = self.profile.riser_s(0) - R - L[11] - APPROACH_M
        q = np.array([x_c, R, 0.0, 0.0, theta3, 0.0])
        floor = Face("tread", 0)
        cset = ContactSet(tuple(Contact(w, floor) for w in (1, 2, 3)), False)
        if d.theta_max <= 0:
            raise InputError(f"design {d.name}: theta_max must be positive")
        if L[12] < 2 * R:
            raise InputError(
                f"design {d.name}: L12 = {L[12]:.4g} m is less than the wheel diameter "
                f"{2 * R:.4g} m: wheels 1 and 2 would overlap"
            )
        solved = self._solve(q, cset, self._progress(float(self.linkage.points(q)[_G, 0])))
        if solved is None:
            raise InputError(
                f"design {d.name}: the four-bar does not assemble in the rest pose on the floor"
            )
        pts = self.linkage.points(solved)
        gaps = self.faces.gaps_of(pts[:3])  # wheels 1, 2, 3: axles A, B, C
        if self._clearance_of(gaps, cset) < -ACTIVE_GAP_M:
            raise InputError(
                f"design {d.name}: a wheel is inside the stair in the start pose (the stair's "
                "first riser is too close to the robot's start)"
            )
        return solved, cset

    def _advance(self, u: float, q: np.ndarray, cset: ContactSet, previous):
        """One step of the progress ``u``, or up to the first event inside it and the set that
        follows. Returns ``(u, q, set, sample, tangent, evented)``."""
        tangent = self._tangent(q, cset, previous)
        if tangent is None:
            raise MarchFailureError(
                self._failure("stuck", u, None, None, cset, "the linkage locks (a dead point)")
            )
        ds = STEP_M
        while True:
            q_new = self._solve(q + ds * tangent, cset, self._arc(q, tangent, ds))
            if q_new is not None and _same_branch(q, q_new):
                break
            ds /= 2
            if ds < 1e-7:
                raise MarchFailureError(
                    self._failure(
                        "stuck", u, None, None, cset, "the linkage cannot follow the motion"
                    )
                )
        new = self._sample(u + ds, q_new, cset)
        dip = self._dip(u, q, tangent, ds, new, cset)
        if dip is not None:  # an event function may dip below zero inside the step: shorter
            ds, q_new, new = dip
        fired = self._first_event(new, tangent)
        if fired is None:
            self._accept(new)
            return u + ds, q_new, cset, new, tangent, False
        delta, q_event, ev_sample, (kind, what) = self._locate(u, q, tangent, ds, new, cset)
        self._accept(ev_sample)
        cset2, q2 = self._transition(u + delta, q_event, cset, kind, what, ev_sample)
        self.thrust_hint = 1.0  # a new set starts on the seed's full-thrust branch
        cset2 = self._with_roller(q2, cset2)
        sample2 = self._sample(u + delta, q2, cset2)
        for _ in range(MAX_CHAINED):  # the new set may break a force condition at once (a
            # handover from a nosing arc to a tread changes the friction law): resolve it here,
            # so that no reported pose has a pulling support or stop
            broken = self._broken(sample2)
            if not broken:
                break
            try:
                cset2, q2 = self._transition(u + delta, q2, cset2, *broken[0], sample2)
            except MarchFailureError:
                if broken[0][0] in ("slip", "slip-brake", "stall"):  # its forces there
                    self._accept(sample2)
                raise
            cset2 = self._with_roller(q2, cset2)
            sample2 = self._sample(u + delta, q2, cset2)
        else:
            broken = self._broken(sample2)
            if broken:  # never a pose that breaks a condition: the climb ends here instead
                kind, what = broken[0]
                raise MarchFailureError(
                    self._failure(
                        "jam", u + delta, getattr(what, "wheel", None),
                        getattr(what, "face", None), cset2,
                        f"the contact set is not resolved at this pose: after {MAX_CHAINED} "
                        f"changes it still breaks a condition ({kind})",
                    )
                )  # fmt: skip
        self._accept(sample2)
        return u + delta, q2, cset2, sample2, None, True

    def _broken(self, sample: ClimbSample) -> list:
        """The force conditions ``sample``'s set breaks at once, as (kind, what) events."""
        chained = ("lift-off", "stop-release", "slip", "slip-brake", "stall") + (
            ("reversal",) if sample.forces.law == "drive" else ()
        )
        # a new roller's margin starts at its friction's limit, zero up to rounding: it is
        # taken within ROLL_ZERO force zeros (as :meth:`_reroll` took it)
        roll = ROLL_ZERO * self.force_zero if sample.forces.law == "drive" else 0.0
        return [
            (k, w)
            for (k, w), v in self._event_map(sample).items()
            if k in chained and v < (-roll if k == "slip" else 0.0)
        ]

    def _accept(self, sample: ClimbSample) -> None:
        self.climb.samples.append(sample)
        self.travel = sample.progress_m
        forces = sample.forces
        self.thrust_hint = (
            forces.thrust if forces.climber is not None and forces.law == "seed" else 1.0
        )

    def _failure(self, kind, s, wheel, face, cset, detail) -> ClimbEvent:
        """A failure event at the last accepted pose (``s``, the arclength, is not reported)."""
        detail, self._jump_note = detail + self._jump_note, ""
        return ClimbEvent(kind, self.travel, wheel, face, str(cset), "-", detail, failure=True)


#: set changes resolved at one pose before the climb ends as a jam (a set that still breaks a
#: force condition after them is not accepted)
MAX_CHAINED = 4

#: the friction law of each drive of :class:`~legforce.wmr.design.WmrSpec` (``drive``): a
#: torque-commanded robot distributes its wheel torques (the seed's law, redistributed where it
#: fails); a speed-commanded one has its wheels at one rim speed (the drive law)
DRIVE_LAWS = {"torque": "seed", "speed": "drive"}


@single_blas_thread()
def march(
    design: WmrDesign,
    profile: StairProfile,
    mu: float | None = None,
    redistribute: bool = True,
    law: str | None = None,
    stiffness_N_per_m: float = TYRE_STIFFNESS_N_PER_M,
    servo_gain_N: float | None = None,
) -> Climb:
    """The quasi-static climb of ``design`` over ``profile`` (module notes).

    Parameters
    ----------
    design
        The robot.
    profile
        The stair (any number of steps; the climb ends with the three wheels on the landing).
    mu
        Friction coefficient of the wheels on the stair (default: the design's).
    redistribute
        Let the wheel torques be redistributed inside the friction cones where the seed's law
        would make a support or the stop pull, or leave the linkage unable to hang (module
        notes); ``False`` keeps the seed's law everywhere (such places then end the climb).
    law
        ``"seed"`` (the seed's friction law, module notes) or ``"drive"``: the wheels driven
        at one speed, each one's friction opposing its own slip, one wheel rolling
        (:mod:`legforce.wmr.drive_law`; no redistribution); or ``"tyre"``: the same drive
        through compliant tyres, several wheels may roll (:mod:`legforce.wmr.tyre_law`; sets
        of three constraints; a linkage hanging on two supports keeps the seed's forces);
        default: the design's drive's (:data:`DRIVE_LAWS`).
    stiffness_N_per_m
        The tyres' tangential stiffness ``k_t`` of the tyre law [N/m].
    servo_gain_N
        The servo law's gain ``K = k_v v / R^2`` [N] (``"servo"``: speed-controlled motors of
        finite gain, several wheels may roll, :mod:`legforce.wmr.servo_law`); default: the
        MuJoCo model's.

    Returns
    -------
    Climb
        Every sample and event; ``climbs`` and the failure, if any.

    Raises
    ------
    InputError
        The robot cannot be placed before the stair (its linkage does not assemble, or the
        stair's riser is not higher than the wheel radius).
    """
    check_stair(design, profile)
    mu = design.mu if mu is None else float(mu)
    law = DRIVE_LAWS[design.drive] if law is None else law
    if law not in ("seed", "drive", "tyre", "servo"):
        raise ValueError(f"law must be 'seed', 'drive', 'tyre' or 'servo', not {law!r}")
    if not stiffness_N_per_m > 0:
        raise ValueError(f"the tyre stiffness must be positive, not {stiffness_N_per_m!r}")
    if servo_gain_N is not None and not servo_gain_N > 0:
        raise ValueError(f"the servo gain must be positive, not {servo_gain_N!r}")
    return _Marcher(design, profile, mu, redistribute, law, stiffness_N_per_m, servo_gain_N).run()
