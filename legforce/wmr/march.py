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
  the climbing wheel spins and the robot stalls (a failure);
* wheels 2 and 3 (on different links) coming closer than ``2 R``: the linkage folds onto
  itself (a failure, ``collision``);
* the motion folding back (``s`` cannot increase along the set's motion: the robot is stuck, the
  sticking of the seed's Fig. 3).

Events are located by regula falsi (Illinois) on the event function to :data:`EVENT_TOL_M` of
the arclength, keeping the side before the event, so that no reported pose penetrates a face. At an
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

import functools
import itertools
import logging
from dataclasses import dataclass, field, replace

import numpy as np

from legforce.errors import InputError
from legforce.terrain.stair_profile import StairProfile
from legforce.threads import single_blas_thread
from legforce.wmr.contact_statics import (
    OPPOSING_NORMAL_X,
    ContactForces,
    climbing_contact,
    equilibrium_defect,
    hanging_defect,
    hanging_residual,
    solve_cone_forces,
    solve_contact_forces,
    solve_linear,
)
from legforce.wmr.design import WmrDesign
from legforce.wmr.drive_law import next_rollers, rim_speeds, slip_signs, solve_drive_forces
from legforce.wmr.faces import Face, StairFaces
from legforce.wmr.kinematics import check_stair
from legforce.wmr.linkage import POINTS, Linkage

__all__ = [
    "Climb",
    "ClimbEvent",
    "ClimbSample",
    "Contact",
    "march",
    "state_label",
]

log = logging.getLogger(__name__)

#: regula-falsi bracket on the march's arclength at events [m]
EVENT_TOL_M = 1e-11
#: events located within this of each other are at one pose [m of arclength]
EVENT_TIE_M = 1e-9
#: an event function that changes by more than this across a bracket of EVENT_TOL_M jumps
#: (its set's law changes there) rather than crosses zero [its own unit: N, N m, m or rad;
#: a smooth crossing changes by its slope times 1e-11, below 1e-8]
JUMP_MIN = 1e-6
#: march step of the progress variable [m]
STEP_M = 0.025
#: Newton tolerance on the constraint residuals [m, rad]
NEWTON_TOL = 1e-13
#: a Newton update smaller than this ends the iteration [m, rad]: Newton converges
#: quadratically (measured on the march's steps: residual after an update ~0.1 update^2),
#: so the residual after it is of order 1e-17, far inside NEWTON_TOL
NEWTON_STEP = 1e-8
#: Newton gives up after this many iterations without halving its best residual
NEWTON_STALL = 4
#: the wheel-1 start distance before the first riser [m]
APPROACH_M = 0.01
#: a gap below this counts as a contact (geometric activity) [m]
ACTIVE_GAP_M = 1e-9
#: a wheel meets a face when its gap falls below minus this [m]: a rounding-level overlap
#: (a wheel that has just lifted sits at a gap of +-1e-17 m) is not a new contact
CONTACT_TOL_M = 1e-12
#: a normal force or stop moment within this fraction of the half weight counts as zero
FORCE_ZERO_REL = 1e-9
#: a set whose climbing wheel's axle moves slower than this along its face per unit of the
#: march's arclength cannot drive the robot forward (a wheel held in a concave corner) [-]
DRIVE_MIN = 1e-6
#: the drive law: a wheel's slip reverses when its rim speed passes the roller's by this much
#: (per unit of the path) [-]
REVERSAL_TOL = 1e-9
#: at most this many events per step of the stair (a guard against cycling)
MAX_EVENTS_PER_STEP = 80

_AXLE = {1: 0, 2: 1, 3: 2}  # rows of A, B, C in POINTS
#: event kinds that end the climb
_FAILURE_EVENTS = ("slip", "collision", "reverse")
#: events whose functions are the pose's geometry alone (located without force solves)
_GEOMETRIC_EVENTS = ("contact", "handover", "collision", "stop-engage")
_G, _R, _R3 = POINTS.index("G"), POINTS.index("R"), POINTS.index("R3")


class MarchFailureError(Exception):
    """Raised inside the march when the robot cannot go on (carries the failure event)."""

    def __init__(self, event: ClimbEvent) -> None:
        super().__init__(event.detail)
        self.event = event


@dataclass(frozen=True, order=True)
class Contact:
    """Wheel ``wheel`` (1, 2, 3) against ``face``."""

    wheel: int
    face: Face

    def __str__(self) -> str:
        return f"W{self.wheel}-{self.face}"


@dataclass(frozen=True)
class ContactSet:
    """Active constraints: the contacts (sorted), whether the pin stop is engaged, and the
    friction law of its forces: ``"seed"`` (:func:`solve_contact_forces`) or ``"cone"`` (the
    wheel torques redistributed inside the friction cones, :func:`solve_cone_forces`)."""

    contacts: tuple[Contact, ...]
    stop: bool
    law: str = "seed"
    #: with the drive law (:mod:`legforce.wmr.drive_law`): the wheel that rolls, and per
    #: contact the sign of its friction (+1 pushes, -1 brakes, 0 the roller)
    roller: int | None = None
    signs: tuple[float, ...] | None = None

    @property
    def size(self) -> int:
        return len(self.contacts) + int(self.stop)

    def __str__(self) -> str:
        parts = [str(c) for c in self.contacts] + (["stop"] if self.stop else [])
        parts += ["redistributed"] if self.law == "cone" else []
        parts += [f"W{self.roller} rolls"] if self.roller is not None else []
        return "{" + ", ".join(parts) + "}"

    def with_law(self, law: str) -> ContactSet:
        return replace(self, law=law)


@dataclass(frozen=True)
class ClimbSample:
    """One pose of the march: the set, the configuration and every force.

    ``progress_m`` is the travel of the body's centre of gravity G in x from the start pose
    [m] (a function of the pose alone); ``arclength_m`` the march's own progress along the
    configuration path (pseudo-arclength, angles scaled by L11); ``q`` the configuration
    (``x_C, y_C`` [m], four angles [rad]); ``forces`` the set's
    :class:`~legforce.wmr.contact_statics.ContactForces` (contact order of
    ``contact_set.contacts``); ``label`` the seed's state (:func:`state_label`).
    """

    progress_m: float
    contact_set: ContactSet
    q: np.ndarray
    points: np.ndarray
    forces: ContactForces
    label: str
    min_clearance_m: float
    gaps_m: np.ndarray = field(repr=False, default=None)  # (3, n_faces) every wheel's gaps
    arclength_m: float = 0.0

    @property
    def pin_angle(self) -> float:
        """``theta1 - theta_b`` [rad]."""
        return float(self.q[2] - self.q[5])

    def normal(self, wheel: int) -> float:
        """Normal force on ``wheel`` [N] (0 off the stair)."""
        for contact, normal in zip(self.contact_set.contacts, self.forces.normal_N, strict=True):
            if contact.wheel == wheel:
                return float(normal)
        return 0.0

    @property
    def climber(self) -> Contact | None:
        i = self.forces.climber
        return None if i is None else self.contact_set.contacts[i]


@dataclass(frozen=True)
class ClimbEvent:
    """A change of the contact set, or the failure that ends the climb.

    ``kind``: ``contact`` (a wheel meets a face), ``handover`` (a contact moves onto the next
    feature), ``lift-off``, ``stop-engage``, ``stop-release``, ``redistribute`` (the wheel
    torques redistributed inside the friction cones), or a failure: ``slip``, ``jam``,
    ``stuck``, ``drop`` (the linkage would swing or fall), ``collision``.
    """

    kind: str
    progress_m: float
    wheel: int | None
    face: Face | None
    before: str
    after: str
    detail: str
    failure: bool = False


@dataclass
class Climb:
    """The full time line of a climb: samples, events, and the outcome."""

    design: WmrDesign
    profile: StairProfile
    mu: float
    samples: list[ClimbSample] = field(default_factory=list)
    events: list[ClimbEvent] = field(default_factory=list)
    climbs: bool = False
    periodic_from_step: int | None = None

    @property
    def failure(self) -> ClimbEvent | None:
        return next((e for e in self.events if e.failure), None)

    def worst_margin(self, labels: tuple[str, ...] | None = None) -> float:
        """Smallest climbing-wheel margin [N] over the samples (with one of ``labels``)."""
        values = [
            s.forces.margin_N
            for s in self.samples
            if np.isfinite(s.forces.margin_N)
            and s.forces.law != "cone"  # a redistributed margin is a choice, not a law's
            and (labels is None or s.label.split(" ")[0] in labels)
        ]
        return float(min(values)) if values else float("inf")


# -- labels ----------------------------------------------------------------------------------
def state_label(contact_set: ContactSet) -> str:
    """The seed's state (Fig. 5) that a contact set corresponds to, relative to the step
    wheel 3 climbs (``"1"``, ``"3-1"`` ...), or ``"-"`` for a set the paper does not show.

    Mapping (per wheel: ``T0`` the tread wheel 3 stands on or climbs from, ``T1`` the next tread,
    ``R0``/``N0`` the riser and nosing between them, ``R1`` the next riser, ``air``):

    ========  ===============================  ======  ==================================
    state     W1 / W2 / W3                     stop    source
    ========  ===============================  ======  ==================================
    1         R0 / T0 / T0                     free    printed (Fig. 6, eq. 14)
    2         N0 or T1 / T0 / T0               free    inferred (G4: nothing resists)
    3-1       T1 / R0 / T0                     on      printed (Fig. 9a, eq. 24)
    3-2       T1 / R0 / T0                     free    printed (Fig. 9b)
    4         R1 / any / any                   any     inferred ("like state 1")
    5         T1 / N0 / T0                     any     inferred (G3)
    6         T1 / T1 / T0                     free    inferred (G3)
    7         T1 / air / R0                    on      printed fragment (Fig. 13)
    8         T1 / T1 / N0                     any     inferred ("analogous to state 2")
    9         T1 / air / N0                    on      inferred ("analogous to state 2")
    10        T1 / T1 / R0                     any     inferred (the printed text is cut)
    11        T1 / T1 / T1                     any     inferred (G4)
    ========  ===============================  ======  ==================================

    The printed text of the seed is cut for states 4 to 11 except the fragment of state 7; the
    inferred rows are legforce's reading of the groups G2-G4.
    """
    where = {c.wheel: c.face for c in contact_set.contacts}
    w3 = where.get(3)
    if w3 is None:
        return "-"
    base = w3.index
    on_one_tread = all(f.kind == "tread" and f.index == base for f in where.values())
    if len(where) == 3 and on_one_tread:
        return "11" if base > 0 else "0"  # all on one tread: after a step, or the approach
    code = {}
    for wheel in (1, 2, 3):
        face = where.get(wheel)
        if face is None:
            code[wheel] = "air"
            continue
        level = face.index - base
        code[wheel] = {"tread": "T", "riser": "R", "nosing": "N"}[face.kind] + str(level)
    w1, w2, w3c = code[1], code[2], code[3]
    stop = contact_set.stop
    if w1 == "R1":
        return "4"
    table = {
        ("R0", "T0", "T0"): "1",
        ("N0", "T0", "T0"): "2",
        ("T1", "T0", "T0"): "2",
        ("T1", "R0", "T0"): "3-1" if stop else "3-2",
        ("T1", "N0", "T0"): "5",
        ("T1", "T1", "T0"): "6",
        ("T1", "air", "R0"): "7",
        ("T1", "T1", "N0"): "8",
        ("T1", "air", "N0"): "9",
        ("T1", "T1", "R0"): "10",
    }
    return table.get((w1, w2, w3c), "-")


# -- the march ---------------------------------------------------------------------------------
class _Marcher:
    """State of one march (see the module notes)."""

    def __init__(
        self,
        design: WmrDesign,
        profile: StairProfile,
        mu: float,
        redistribute: bool = True,
        law: str = "seed",
    ) -> None:
        self.design, self.profile, self.mu = design, profile, mu
        #: the friction law: ``"seed"`` or ``"drive"`` (:mod:`legforce.wmr.drive_law`)
        self.law = law
        #: whether the cone law may take over where the seed's law fails (module notes; not
        #: with the drive law, which decides the distribution itself)
        self.redistribute = redistribute and law == "seed"
        self.linkage = Linkage(design)
        self.faces = StairFaces(profile, design.R)
        self.force_zero = FORCE_ZERO_REL * design.half_weight
        #: a stop moment within this counts as zero [N m]: the force scale times the wheelbase
        self.moment_zero = self.force_zero * design.L[11]
        self.climb = Climb(design, profile, mu)
        #: scale of the configuration variables in the arclength [m per unit]: angles by the
        #: wheelbase L11, so that the progress is a length
        self.metric = np.array([1.0, 1.0, *(4 * [design.L[11]])])
        #: the thrust fraction of the last accepted pose: the force branch to follow
        self.thrust_hint = 1.0
        self.x_g0 = 0.0  # x of G in the start pose [m]
        self.travel = 0.0  # progress of the last accepted pose [m]
        self._mask_cache: dict[ContactSet, tuple[np.ndarray, np.ndarray]] = {}
        self._last_tangent: tuple[tuple, np.ndarray | None] | None = None
        #: appended to the next event's detail: it was located on a jump (:meth:`_locate`)
        self._jump_note = ""
        #: the last left null vector of each two-support set (:meth:`_hanging_row`)
        self._hang_reference: dict[tuple, np.ndarray] = {}

    # -- constraints ------------------------------------------------------------------------
    def _rows(self, q: np.ndarray, cset: ContactSet, spare: int = 0):
        """Residuals ``(m + spare,)`` and Jacobian rows ``(m + spare, 6)`` of the closure, the
        set's constraints (and, for a two-support set, its equilibrium condition), with
        ``spare`` trailing zero rows for the caller's own equation; and the points and their
        Jacobian at ``q``."""
        lk, faces = self.linkage, self.faces
        pts, jac = lk.points(q), lk.jacobian(q)
        m = 2 + cset.size + int(cset.size == 2)  # the size counts the contacts and the stop
        res = np.zeros(m + spare)
        rows = np.zeros((m + spare, 6))
        res[:2] = pts[_R] - pts[_R3]
        rows[:2] = jac[_R] - jac[_R3]
        k = len(cset.contacts)
        if k:
            axles = [_AXLE[c.wheel] for c in cset.contacts]
            xy = pts.tolist()
            pairs = zip(cset.contacts, axles, strict=True)
            values = np.array([faces.gap_normal(c.face, *xy[a]) for c, a in pairs])  # gap, n
            res[2 : 2 + k] = values[:, 0]
            rows[2 : 2 + k] = (values[:, None, 1:] @ jac[axles])[:, 0]  # n . d axle / dq
        i = 2 + k
        if cset.stop:
            res[i] = q[2] - q[5] - self.design.theta_max
            rows[i, 2], rows[i, 5] = 1.0, -1.0
            i += 1
        if cset.size == 2:  # the linkage hangs: its configuration is that of equilibrium
            res[i], rows[i] = self._hanging_row(q, cset, pts)
        return res, rows, pts, jac

    def _hanging_row(self, q: np.ndarray, cset: ContactSet, pts: np.ndarray):
        """The equilibrium defect of a two-support set (:func:`hanging_defect`) and its
        gradient in ``q``: forward differences of ``w . (b - A x) / |b|`` with the null vector
        ``w`` and the forces ``x`` of ``q`` held (first order the same as the defect's own,
        without a decomposition per shifted pose)."""
        key = (cset.contacts, cset.stop)
        # the left null vector's sign follows the last one of this set: the defect is then
        # continuous along the march and between Newton's iterations (by the largest
        # component alone its sign could flip where two components are near equal)
        wheels, normals = self._normals(cset, pts)
        d, mu = self.design, self.mu
        value, w, forces = hanging_defect(
            d, pts, wheels, normals, cset.stop, mu, self._hang_reference.get(key)
        )
        self._hang_reference[key] = w
        gradient = np.empty(6)
        for i, h in enumerate(1e-7 / self.metric):
            shifted = q.copy()
            shifted[i] += h
            pts_h = self.linkage.points(shifted)
            wheels, normals = self._normals(cset, pts_h)
            held = hanging_residual(d, pts_h, wheels, normals, cset.stop, mu, forces)
            if held is None:  # the shift changes the unknowns (a climber appears or goes):
                # the defect itself, decomposed again
                shifted_value = self._defect(shifted, cset, pts_h, w)[0]
            else:
                shifted_value = float(w @ held[0]) / held[1]
            gradient[i] = (shifted_value - value) / h
        return value, gradient

    def _defect(self, q, cset, pts, reference):
        pts = self.linkage.points(q) if pts is None else pts
        wheels, normals = self._normals(cset, pts)
        return equilibrium_defect(self.design, pts, wheels, normals, cset.stop, self.mu, reference)

    def _normals(self, cset: ContactSet, pts: np.ndarray) -> tuple[tuple[int, ...], np.ndarray]:
        """The set's wheels and its contacts' outward normals ``(k, 2)`` at the points ``pts``."""
        normals = np.array(
            [self.faces.normal(c.face, pts[_AXLE[c.wheel]]) for c in cset.contacts]
        ).reshape(-1, 2)
        return tuple(c.wheel for c in cset.contacts), normals

    def _solve(self, q0: np.ndarray, cset: ContactSet, extra) -> np.ndarray | None:
        """Newton on the closure, the set's constraints and ``extra(q, pts, jac) -> (r, row)``
        (the progress equation, an event equation or the pin-angle equation)."""
        q = np.array(q0, dtype=float)
        best, stalled = np.inf, 0
        for _ in range(30):
            res, rows, pts, jac = self._rows(q, cset, spare=1)
            if len(res) != 6:
                raise ValueError(f"contact set {cset} does not leave one degree of freedom")
            res[-1], rows[-1] = extra(q, pts, jac)
            size = np.abs(res).max()
            if size < NEWTON_TOL:
                return q
            # no halving of the best residual in NEWTON_STALL iterations: Newton diverges or
            # cycles here (the caller shortens its step)
            stalled = 0 if size < 0.5 * best else stalled + 1
            best = min(best, size)
            if stalled >= NEWTON_STALL:
                return None
            try:
                step = solve_linear(rows, -res)
            except np.linalg.LinAlgError:
                return None
            q = q + step
            size = np.abs(step).max()
            if not np.isfinite(size) or np.abs(step[2:]).max() > 1.0:
                return None
            if size < NEWTON_STEP:
                return q
        res, _, pts, jac = self._rows(q, cset, spare=1)
        res[-1] = extra(q, pts, jac)[0]
        return q if np.abs(res).max() < 1e3 * NEWTON_TOL else None

    @staticmethod
    def _progress(s: float):
        def extra(q, pts, jac):
            return pts[_G, 0] - s, jac[_G, 0]

        return extra

    def _arc(self, anchor: np.ndarray, tangent: np.ndarray, delta: float):
        """The pseudo-arclength equation: the scaled step from ``anchor`` along ``tangent``."""
        row = self.metric**2 * tangent

        def extra(q, pts, jac):
            return float(row @ (q - anchor)) - delta, row

        return extra

    def _tangent(self, q: np.ndarray, cset: ContactSet, previous: np.ndarray | None = None):
        """Unit tangent ``dq/du`` of the set's motion in the scaled metric (:attr:`metric`),
        oriented along ``previous`` or, without one, by the driving rule (:meth:`_drive`);
        ``None`` at a dead point (the constraints lose rank). The last call's is cached (the
        reversal check of a step's end pose and the next step ask for the same tangent)."""
        key = (q.tobytes(), cset, None if previous is None else previous.tobytes())
        if self._last_tangent is not None and self._last_tangent[0] == key:
            return self._last_tangent[1]
        tangent = self._new_tangent(q, cset, previous)
        self._last_tangent = (key, tangent)
        return tangent

    def _new_tangent(self, q: np.ndarray, cset: ContactSet, previous: np.ndarray | None):
        _, rows, pts, jac = self._rows(q, cset, spare=1)
        if len(rows) != 6:
            return None
        if previous is not None:  # one solve: the constraints and the previous direction
            rows[-1] = self.metric**2 * previous
            rhs = np.zeros(6)
            rhs[-1] = 1.0
            try:
                tangent = solve_linear(rows, rhs)
            except np.linalg.LinAlgError:
                return None
            norm = float(np.sqrt(np.sum((self.metric * tangent) ** 2)))
            if not np.isfinite(norm) or norm == 0 or norm > 1e6:
                return None
            return tangent / norm
        _, sigma, vt = np.linalg.svd(rows[:-1] / self.metric)
        if sigma[-1] < 1e-9 * sigma[0]:
            return None
        tangent = vt[-1] / self.metric
        return -tangent if self._drive(pts, jac, cset, tangent) < 0 else tangent

    def _drive(self, pts, jac, cset: ContactSet, tangent: np.ndarray) -> float:
        """Rate at which the robot advances along ``tangent``: the climbing wheel's axle speed
        along its face's tangent (up a riser, over a nosing), else the mean axle speed in x."""
        normals = [self.faces.normal(c.face, pts[_AXLE[c.wheel]]) for c in cset.contacts]
        climber = climbing_contact(np.array(normals).reshape(-1, 2))
        if climber is None:
            return float(np.mean([jac[_AXLE[w], 0] @ tangent for w in (1, 2, 3)]))
        n = normals[climber]
        wheel = cset.contacts[climber].wheel
        return float(np.array([n[1], -n[0]]) @ jac[_AXLE[wheel]] @ tangent)

    # -- forces and the sample --------------------------------------------------------------
    def _forces(self, q: np.ndarray, cset: ContactSet, pts: np.ndarray) -> ContactForces:
        wheels, normals = self._normals(cset, pts)
        if cset.law == "cone":
            return solve_cone_forces(self.design, pts, wheels, normals, cset.stop, self.mu)
        if self.law == "drive" and cset.size == 3 and climbing_contact(normals) is not None:
            return self._drive_forces(q, cset, pts, wheels, normals)
        return solve_contact_forces(
            self.design, pts, wheels, normals, cset.stop, self.mu, self.thrust_hint
        )

    def _speeds(self, q, cset, wheels, normals) -> np.ndarray:
        """The contacts' rim speeds ``b_j`` along the set's forward motion
        (:func:`~legforce.wmr.drive_law.rim_speeds`)."""
        tangent = self._tangent(q, cset.with_law("seed"))
        if tangent is None:
            raise np.linalg.LinAlgError("the set cannot move (a dead point)")
        return rim_speeds(self.design, self.linkage.jacobian(q), wheels, normals, tangent)

    def _drive_forces(self, q, cset, pts, wheels, normals) -> ContactForces:
        """The drive law with the set's roller and slip signs, or (none yet) the first wheel
        that can roll, from the fastest (:func:`~legforce.wmr.drive_law.next_rollers`)."""
        speeds = self._speeds(q, cset, wheels, normals)
        args = (self.design, pts, wheels, normals, cset.stop, self.mu)
        if cset.roller in wheels and cset.signs is not None:
            roller = wheels.index(cset.roller)
            return solve_drive_forces(*args, np.array(cset.signs), roller, speeds)
        first = None
        for j in next_rollers(speeds, None, 0.0):
            forces = solve_drive_forces(*args, slip_signs(speeds, j), j, speeds)
            if forces.margin_N >= -self.force_zero:
                return forces
            first = first or forces
        return first

    def _with_roller(self, q: np.ndarray, cset: ContactSet) -> ContactSet:
        """``cset`` with its roller and slip signs fixed (the drive law; the first wheel that
        can roll)."""
        if self.law != "drive" or cset.law == "cone" or cset.size != 3:
            return cset
        wheels = tuple(c.wheel for c in cset.contacts)
        if cset.roller in wheels and cset.signs is not None:
            return cset
        forces = self._forces(q, replace(cset, roller=None, signs=None), self.linkage.points(q))
        if forces.law != "drive":
            return replace(cset, roller=None, signs=None)
        signs = slip_signs(forces.speeds, forces.climber)
        return replace(cset, roller=wheels[forces.climber], signs=tuple(map(float, signs)))

    def _reroll(self, s, q, cset: ContactSet, sample: ClimbSample):
        """The roller slides: the roll passes to the next wheel that can roll (module notes of
        :mod:`legforce.wmr.drive_law`), or, none, the robot stalls (a ``slip`` failure)."""
        pts, forces = sample.points, sample.forces
        wheels, normals = self._normals(cset, pts)
        r = forces.climber
        speeds = self._speeds(q, cset, wheels, normals)
        args = (self.design, pts, wheels, normals, cset.stop, self.mu)
        slid = float(np.sign(forces.friction_N[r]))
        previous = self.climb.events[-1] if self.climb.events else None
        back = (
            previous is not None
            and previous.kind == "roll-change"
            and (abs(previous.progress_m - self.travel) <= 1e-9)
        )
        for j in [] if back else next_rollers(speeds, r, slid):
            # the others' slip relative to the new roller; the old one slides the way it slid,
            # and a wheel as fast as the new roller keeps its direction
            signs = slip_signs(speeds, j)
            for i in range(len(wheels)):
                if i == r:
                    signs[i] = slid
                elif i != j and abs(speeds[i] - speeds[j]) <= REVERSAL_TOL:
                    signs[i] = cset.signs[i]
            if solve_drive_forces(*args, signs, j, speeds).margin_N >= -10 * self.force_zero:
                new = replace(cset, roller=wheels[j], signs=tuple(signs))
                self._event(
                    "roll-change",
                    s,
                    wheels[j],
                    cset.contacts[j].face,
                    cset,
                    new,
                    f"wheel {wheels[r]} slides (its friction reaches mu N): wheel {wheels[j]} "
                    "rolls",
                )
                return new, q
        contact = cset.contacts[r]
        raise self._slip(
            s,
            cset,
            contact,
            f"wheel {contact.wheel} on {contact.face} slides and no other wheel can roll "
            f"(each would need more friction than mu N): the robot stalls (state "
            f"{sample.label})",
        )

    def _cone_holds(self, q: np.ndarray, cset: ContactSet, pts: np.ndarray) -> float:
        """The cone law's margin ``t*`` [N] of ``cset`` at ``q`` (``-inf`` when it fails, or
        when the march keeps to the seed's law)."""
        if cset.size != 3 or not self.redistribute:
            return -np.inf
        try:
            return self._forces(q, cset.with_law("cone"), pts).cone_margin_N
        except np.linalg.LinAlgError:
            return -np.inf

    def _sample(self, s: float, q: np.ndarray, cset: ContactSet) -> ClimbSample:
        pts = self.linkage.points(q)
        forces = self._forces(q, cset, pts)
        gaps = self.faces.gaps_of(pts[:3])  # wheels 1, 2, 3: axles A, B, C
        return ClimbSample(
            float(pts[_G, 0] - self.x_g0),
            cset,
            q.copy(),
            pts,
            forces,
            _label_of(cset),
            self._clearance_of(gaps, cset),
            gaps,
            float(s),
        )

    def _clearance_of(self, gaps: np.ndarray, cset: ContactSet) -> float:
        """Smallest gap of any wheel to any face it is not in contact with [m]."""
        return float(np.min(np.where(self._masks(cset)[0], np.inf, gaps)))

    # -- event functions --------------------------------------------------------------------
    def _events(self, sample: ClimbSample, tangent=None) -> list[tuple[str, float, object]]:
        """Event functions at a sample: (kind, value, what); an event fires when value < 0."""
        out: list[tuple[str, float, object]] = []
        if tangent is not None:
            local = self._tangent(sample.q, sample.contact_set, tangent)
            if local is not None:
                jac = self.linkage.jacobian(sample.q)
                out.append(
                    ("reverse", self._drive(sample.points, jac, sample.contact_set, local), None)
                )
        cset, pts, f = sample.contact_set, sample.points, sample.forces
        cone = f.law == "cone"
        for i, contact in enumerate(cset.contacts):
            axle = pts[_AXLE[contact.wheel]]
            out.append(("handover", self.faces.extent(contact.face, axle), contact))
            if not cone:
                out.append(("lift-off", f.normal_N[i] + self.force_zero, contact))
        if cone:  # one event for every force condition: the best distribution's margin
            # (fired at t* < 0, not -force_zero: the programme's polish moves the forces by
            # ~1e-11 N, so a pose at the threshold keeps every normal force above -force_zero)
            out.append(("cone", f.cone_margin_N, None))
        out.extend(self._contact_events(sample.gaps_m, cset))
        out.append(("collision", self._collision_value(pts), None))
        if cset.stop and not cone:
            out.append(("stop-release", -f.stop_moment_Nm + self.moment_zero, None))
        elif not cset.stop:
            out.append(("stop-engage", self._engage_value(sample.q), None))
        if f.climber is not None and not cone:
            out.append(("slip", f.margin_N + self.force_zero, cset.contacts[f.climber]))
        if f.law == "drive" and f.speeds is not None:  # a wheel's slip reverses
            r = f.climber
            for j, contact in enumerate(cset.contacts):
                if j != r:
                    sign = cset.signs[j]
                    value = sign * (f.speeds[r] - f.speeds[j]) + REVERSAL_TOL
                    out.append(("reversal", float(value), contact))
        return out

    def _masks(self, cset: ContactSet) -> tuple[np.ndarray, np.ndarray]:
        """(3, n_faces) boolean masks of ``cset``: the faces each wheel touches, and those
        plus their smooth joins (reached by a handover, not by a new contact). Cached."""
        cached = self._mask_cache.get(cset)
        if cached is None:
            touched = np.zeros((3, len(self.faces.faces)), dtype=bool)
            joined = touched.copy()
            for contact in cset.contacts:
                touched[contact.wheel - 1, self.faces.slot(contact.face)] = True
                joined[contact.wheel - 1, self.faces.slot(contact.face)] = True
                for face in self.faces.adjacent(contact.face):
                    joined[contact.wheel - 1, self.faces.slot(face)] = True
            cached = self._mask_cache[cset] = (touched, joined)
        return cached

    def _contact_events(self, all_gaps: np.ndarray, cset: ContactSet):
        """The gap (plus :data:`CONTACT_TOL_M`) of every wheel to every face it does not touch
        (the nearest per wheel, and every one already below zero)."""
        out = []
        gaps = np.where(self._masks(cset)[1], np.inf, all_gaps) + CONTACT_TOL_M
        for w in range(3):
            row = gaps[w]
            j_min = int(np.argmin(row))
            if not np.isfinite(row[j_min]):
                continue
            picks = np.flatnonzero(row < 0.0) if row[j_min] < 0 else (j_min,)
            for j in picks:
                out.append(("contact", float(row[j]), Contact(w + 1, self.faces.faces[j])))
        return out

    def _event_value(self, sample: ClimbSample, kind: str, what: object, tangent=None) -> float:
        if kind == "contact":
            return _contact_value(sample.gaps_m[what.wheel - 1, self.faces.slot(what.face)])
        for k, value, w in self._events(sample, tangent if kind == "reverse" else None):
            if k == kind and w == what:
                return float(value)
        return -1.0

    def _first_event(self, sample: ClimbSample, tangent=None) -> tuple[str, object] | None:
        fired = [(kind, what) for kind, value, what in self._events(sample, tangent) if value < 0]
        return fired[0] if fired else None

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
        for _ in range(4):  # the new set may break a force condition at once (a handover
            # from a nosing arc to a tread changes the friction law): resolve it here, so
            # that no reported pose has a pulling support or stop
            chained = ("lift-off", "stop-release", "slip") + (
                ("reversal",) if sample2.forces.law == "drive" else ()
            )
            broken = [(k, w) for k, v, w in self._events(sample2) if v < 0 and k in chained]
            if not broken:
                break
            try:
                cset2, q2 = self._transition(u + delta, q2, cset2, *broken[0], sample2)
            except MarchFailureError:
                if broken[0][0] == "slip":  # the set's forces at its failure are reported
                    self._accept(sample2)
                raise
            cset2 = self._with_roller(q2, cset2)
            sample2 = self._sample(u + delta, q2, cset2)
        self._accept(sample2)
        return u + delta, q2, cset2, sample2, None, True

    def _locate(self, u0, q0, tangent, ds, end: ClimbSample, cset):
        """The first event inside the step to the sample ``end``: regula falsi (Illinois) on
        each fired event's function over the step's arclength, to :data:`EVENT_TOL_M`; returns
        the last pose before it as ``(delta, q, sample, event)``."""
        start = self.climb.samples[-1]  # the step's start pose, accepted
        if start.contact_set != cset or not np.array_equal(start.q, q0):
            start = self._sample(u0, q0, cset)
        q1 = end.q
        fired = [(k, w) for k, v, w in self._events(end, tangent) if v < 0]
        # failures first: a slip crossing zero at the same pose as a handover is a slip
        fired.sort(key=lambda e: e[0] not in _FAILURE_EVENTS)
        located = []  # (arclength, q, event, jumps): each fired event's last pose before it
        for kind, what in fired:
            lo = (0.0, q0, self._event_value(start, kind, what, tangent))
            hi = (ds, q1, self._event_value(end, kind, what, tangent))
            if lo[2] < 0:  # already fired at the start (a set entered on its boundary)
                return 0.0, q0, start, (kind, what)
            value_at = self._value_function(kind, what, tangent, cset)
            f_lo, f_hi, last = lo[2], hi[2], 0
            while hi[0] - lo[0] > EVENT_TOL_M:
                mid = lo[0] + (hi[0] - lo[0]) * f_lo / (f_lo - f_hi)
                if not np.isfinite(mid):
                    mid = 0.5 * (lo[0] + hi[0])
                mid = min(max(mid, lo[0] + 0.4 * EVENT_TOL_M), hi[0] - 0.4 * EVENT_TOL_M)
                weight = (mid - lo[0]) / (hi[0] - lo[0])
                guess = lo[1] + weight * (hi[1] - lo[1])
                q_mid = self._solve(guess, cset, self._arc(q0, tangent, mid))
                if q_mid is None:
                    break
                value = value_at(u0 + mid, q_mid)
                if value < 0:
                    hi, f_hi = (mid, q_mid, value), value
                    if last == -1:
                        f_lo *= 0.5  # Illinois: the kept end's value halved
                    last = -1
                else:
                    lo, f_lo = (mid, q_mid, value), value
                    if last == 1:
                        f_hi *= 0.5
                    last = 1
            jumps = hi[0] - lo[0] <= 2 * EVENT_TOL_M and lo[2] - hi[2] > JUMP_MIN
            located.append((lo[0], lo[1], (kind, what), (lo[2], hi[2]) if jumps else None))
        delta, q_event, event, jumps = min(located, key=lambda e: e[0])
        if jumps and event[0] != "handover":
            # the function jumps rather than crosses zero: the set's own law changes there.
            # At a handover's pose that is the handover's doing (on a nosing's end the normal
            # turns vertical and the climber is lost): take the handover, at the last pose
            # before the jump (the two are within EVENT_TIE_M; the smooth join's faces agree
            # there to second order); the new set's forces are then checked (the chained
            # resolution in :meth:`_advance`)
            at = [e for e in located if e[2][0] == "handover" and e[0] - delta <= EVENT_TIE_M]
            if at:
                event = at[0][2]
            else:  # said in the event's detail: its function did not pass through zero
                self._jump_note = (
                    f" (located on a jump of its function, from {jumps[0]:.3g} to "
                    f"{jumps[1]:.3g}, not through zero: the set's forces or motion are "
                    "discontinuous here)"
                )
        sample = start if delta == 0.0 else self._sample(u0 + delta, q_event, cset)
        return delta, q_event, sample, event

    def _value_function(self, kind: str, what: object, tangent, cset: ContactSet):
        """``value(s, q)`` of one event's function along the step: from the pose's geometry
        alone where the event is geometric (no force solve), else from its sample."""
        if kind not in _GEOMETRIC_EVENTS:
            return lambda s, q: self._event_value(self._sample(s, q, cset), kind, what, tangent)
        return lambda s, q: self._geometric_value(kind, what, q, self.linkage.points(q))

    def _geometric_value(self, kind: str, what, q: np.ndarray, pts: np.ndarray) -> float:
        """The function of a geometric event (:data:`_GEOMETRIC_EVENTS`) at the pose ``q``."""
        if kind == "contact":
            gap = self.faces.gaps(pts[_AXLE[what.wheel]])[self.faces.slot(what.face)]
            return _contact_value(gap)
        if kind == "handover":
            return self.faces.extent(what.face, pts[_AXLE[what.wheel]])
        if kind == "collision":
            return self._collision_value(pts)
        return self._engage_value(q)

    def _collision_value(self, pts: np.ndarray) -> float:
        """Distance of wheels 2 (on link 1) and 3 (on link 2) less 2 R [m]: they must not
        overlap."""
        bc = pts[1] - pts[2]
        return float(np.hypot(bc[0], bc[1])) - 2 * self.design.R

    def _engage_value(self, q: np.ndarray) -> float:
        """``theta_max`` less the pin angle [rad]: the stop engages at zero."""
        return self.design.theta_max - float(q[2] - q[5])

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

    # -- transitions ------------------------------------------------------------------------
    def _transition(self, s, q, cset, kind, what, sample):
        if kind == "cone":
            return self._cone_limit(s, q, cset, sample)
        if kind == "slip" and sample.normal(what.wheel) <= 1e3 * self.force_zero:
            kind = "lift-off"  # its forces vanish together: the wheel leaves the face
        if kind == "slip" and sample.forces.law == "drive":
            return self._reroll(s, q, cset, sample)
        if kind == "reversal":
            j = cset.contacts.index(what)
            signs = list(cset.signs)
            signs[j] = -signs[j]
            new = replace(cset, signs=tuple(signs))
            way = "is dragged and brakes" if signs[j] < 0 else "is outrun by its drive and pushes"
            self._event(
                "reversal",
                s,
                what.wheel,
                what.face,
                cset,
                new,
                f"wheel {what.wheel}'s rim speed crosses the roller's: it now {way}",
            )
            return new, q
        if kind in ("lift-off", "stop-release"):
            redistributed = self._redistribute_instead(s, q, cset, kind, what, sample)
            if redistributed is not None:
                return redistributed, q
        if kind == "slip":
            redistributed = self._redistribute_shared_climb(s, q, cset, what, sample)
            if redistributed is not None:
                return redistributed, q
            raise self._slip(
                s,
                cset,
                what,
                f"wheel {what.wheel} on {what.face} needs more friction than mu N along the "
                f"face: its margin mu N - F falls below 0 N (state {sample.label})",
            )
        if kind == "collision":
            raise MarchFailureError(
                self._failure(
                    "collision",
                    s,
                    2,
                    None,
                    cset,
                    "wheels 2 and 3 would overlap (their axles come closer than 2 R): the "
                    "linkage folds onto itself",
                )
            )
        if kind == "reverse":
            raise MarchFailureError(
                self._failure(
                    "stuck",
                    s,
                    None,
                    None,
                    cset,
                    f"the motion of state {sample.label} turns back (the climbing wheel would "
                    "have to go down): the robot sticks",
                )
            )
        if kind == "handover":
            contact = what
            axle = sample.points[_AXLE[contact.wheel]]
            nxt = self.faces.neighbour(contact.face, axle)
            if nxt is None:
                raise MarchFailureError(
                    self._failure(
                        "stuck", s, contact.wheel, contact.face, cset, "contact leaves the stair"
                    )
                )
            moved = Contact(contact.wheel, nxt)
            contacts = tuple(sorted(moved if c == contact else c for c in cset.contacts))
            signs = None
            if cset.signs is not None:
                sign_of = dict(zip(cset.contacts, cset.signs, strict=True))
                sign_of[moved] = sign_of.pop(contact)
                signs = tuple(sign_of[c] for c in contacts)
            new = replace(cset, contacts=contacts, law="seed", signs=signs)
            if cset.law == "cone" and self._seed_refusal(q, sample.points, new)[0]:
                new = new.with_law("cone")  # the seed's law still fails: stay redistributed
            self._event("handover", s, contact.wheel, nxt, cset, new, f"{contact} -> {moved}")
            return new, q
        if kind == "contact":
            active = _add(cset, what)
            return self._resolve(s, q, cset, active, f"wheel {what.wheel} meets {what.face}", what)
        if kind == "stop-engage":
            active = ContactSet(cset.contacts, True)
            return self._resolve(s, q, cset, active, "the pin reaches its stop", None)
        if kind == "lift-off":
            return self._lose(s, q, cset, what, "")
        if kind == "stop-release":
            return self._lose(s, q, cset, None, "")
        raise AssertionError(kind)

    def _lose(self, s, q, cset: ContactSet, contact: Contact | None, why: str):
        """A lift-off of ``contact`` (or, ``None``, the stop's release; ``why`` qualifies the
        reason): the event, then the linkage hangs on the rest or drops (:meth:`_release`)."""
        rest = _without(cset, contact)
        if contact is None:
            self._event(
                "stop-release",
                s,
                None,
                None,
                cset,
                rest,
                f"the stop's moment would pull{why}: the pin leaves its stop",
            )
            return self._release(s, q, rest, None)
        self._event(
            "lift-off",
            s,
            contact.wheel,
            contact.face,
            cset,
            rest,
            f"wheel {contact.wheel}'s normal force on {contact.face} falls to 0 N{why}",
        )
        return self._release(s, q, rest, contact)

    def _redistribute_instead(self, s, q, cset, kind, what, sample) -> ContactSet | None:
        """A seed-law lift-off or stop release after which the linkage could not hang (it
        would drop): the set redistributed, when the cone law holds it, else ``None``."""
        lost = what if kind == "lift-off" else None
        if self._hangs(q, _without(cset, lost), lost):
            return None
        why = (
            f"wheel {lost.wheel} would lift off {lost.face}"
            if lost
            else ("the pin would leave its stop")
        )
        return self._redistribute(
            s, q, cset, sample, lost,
            why + " with the seed's law and the linkage could not hang on the rest",
        )  # fmt: skip

    def _redistribute_shared_climb(self, s, q, cset, what, sample) -> ContactSet | None:
        """A seed-law slip in a set with two climbing contacts (two normals opposing the
        motion: wheel 1 at the next riser with wheel 3 at the first): the seed's law has one
        climbing wheel with its friction free and the others at ``mu N`` (its states never
        have two), and which of the two is the climber is legforce's choice (the more opposing
        normal), so its slip is not the seed's failure here. The set goes on redistributed
        when the cone law holds it, else ``None`` (the slip stands)."""
        if not self._shares_climb(cset, sample.points):
            return None
        return self._redistribute(
            s, q, cset, sample, what,
            f"wheel {what.wheel} would slip on {what.face} with the seed's law, whose single "
            "climbing wheel this set of two climbing wheels does not have",
        )  # fmt: skip

    def _redistribute(self, s, q, cset, sample, contact: Contact | None, why: str):
        """``cset`` redistributed (the event, ``why`` it is) when the cone law holds it, else
        ``None``."""
        if self._cone_holds(q, cset, sample.points) <= self.force_zero:
            return None
        new = cset.with_law("cone")
        wheel, face = (contact.wheel, contact.face) if contact else (None, None)
        detail = why + ": the wheel torques are redistributed inside the friction cones"
        self._event("redistribute", s, wheel, face, cset, new, detail)
        return new

    def _shares_climb(self, cset: ContactSet, pts: np.ndarray) -> bool:
        """Two or more of the set's contacts oppose the motion (normals with ``n_x < 0``)."""
        _, normals = self._normals(cset, pts)
        return int(np.sum(normals[:, 0] < OPPOSING_NORMAL_X)) >= 2

    def _cone_limit(self, s, q, cset: ContactSet, sample: ClimbSample):
        """The redistributed set's margin falls through zero: what limits it
        (:attr:`ContactForces.binding`) lifts off (a support), releases (the stop) or slips."""
        kind, j = sample.forces.binding
        every = " for every distribution of the wheel torques"
        if kind == "normal":
            return self._lose(s, q, cset, cset.contacts[j], every)
        if kind == "stop":
            return self._lose(s, q, cset, None, every)
        contact = cset.contacts[j]
        raise self._slip(
            s,
            cset,
            contact,
            f"no distribution of the wheel torques inside the friction cones balances the "
            f"loads: wheel {contact.wheel} on {contact.face} slips first (state "
            f"{sample.label})",
        )

    def _slip(self, s, cset: ContactSet, contact: Contact, detail: str) -> MarchFailureError:
        """The ``slip`` failure of ``contact`` (to raise)."""
        return MarchFailureError(
            self._failure("slip", s, contact.wheel, contact.face, cset, detail)
        )

    def _event(self, kind, s, wheel, face, before, after, detail) -> None:
        detail, self._jump_note = detail + self._jump_note, ""
        self.climb.events.append(
            ClimbEvent(kind, self.travel, wheel, face, str(before), str(after), detail)
        )

    def _active(self, q: np.ndarray, pts: np.ndarray, base: ContactSet) -> ContactSet:
        """``base`` plus every other constraint that is geometrically active at ``q``."""
        contacts = set(base.contacts)
        for wheel in (1, 2, 3):
            gaps = self.faces.gaps(pts[_AXLE[wheel]])
            for contact in base.contacts:
                if contact.wheel == wheel:  # the smooth joins of a held contact are the same one
                    for face in self.faces.adjacent(contact.face):
                        gaps[self.faces.slot(face)] = np.inf
            for j in np.flatnonzero(gaps < ACTIVE_GAP_M):
                contacts.add(Contact(wheel, self.faces.faces[j]))
        stop = base.stop or (q[2] - q[5] - self.design.theta_max) > -1e-9
        return ContactSet(tuple(sorted(contacts)), stop)

    def _resolve(self, s, q, before, active, why, new_contact):
        """Choose the set that continues from the active constraints (module notes)."""
        pts = self.linkage.points(q)
        active = self._active(q, pts, active)
        self.thrust_hint = 1.0  # a new set starts on the seed's full-thrust branch
        candidates, reasons = [], []
        for keep in _subsets(active, 3):
            verdict, keep, reason = self._admissible(q, pts, active, keep)
            if verdict is not None:
                candidates.append((verdict, keep))
            else:
                reasons.append(reason)
        if not candidates:
            if active.size <= 2:
                return self._drop(s, q, active)
            raise MarchFailureError(
                self._failure(
                    "jam",
                    s,
                    new_contact.wheel if new_contact else None,
                    new_contact.face if new_contact else None,
                    active,
                    f"{why}: no contact set can carry the loads and move forward "
                    f"(active: {active}; " + "; ".join(reasons) + "); the robot jams",
                )
            )
        candidates.sort(key=lambda c: -c[0])
        chosen = candidates[0][1]
        note = (
            f" ({len(candidates)} admissible sets; the one with the largest smallest "
            "normal force taken)"
            if len(candidates) > 1
            else ""
        )
        chosen = self._with_roller(q, chosen)
        kind = "contact" if new_contact else "stop-engage"
        self._event(
            kind,
            s,
            new_contact.wheel if new_contact else None,
            new_contact.face if new_contact else None,
            before,
            chosen,
            why + note,
        )
        return chosen, q

    def _admissible(self, q, pts, active: ContactSet, keep: ContactSet):
        """``(score, set, why not)``: the score is the smallest normal force [N] of ``keep``
        with the seed's law; where that law fails (a support or the stop would pull, or the
        climber slips) the set may continue redistributed (the cone law, scored below every
        seed-law set by its margin ``t*``); ``None`` when it cannot continue."""
        tangent = self._tangent(q, keep)
        if tangent is None:
            return None, keep, f"{keep} cannot move forward"
        jac = self.linkage.jacobian(q)
        for contact in set(active.contacts) - set(keep.contacts):
            axle = pts[_AXLE[contact.wheel]]
            rate = self.faces.normal(contact.face, axle) @ jac[_AXLE[contact.wheel]] @ tangent
            if rate < -1e-9:
                return (
                    None,
                    keep,
                    f"{keep}: moving forward would push wheel {contact.wheel} into {contact.face}",
                )
        if active.stop and not keep.stop and tangent[2] - tangent[5] > 1e-9:
            return None, keep, f"{keep}: moving forward would turn the pin past its stop"
        if self._drive(pts, jac, keep, tangent) < DRIVE_MIN:
            return None, keep, f"{keep}: its climbing wheel cannot move along its face"
        why, forces = self._seed_refusal(q, pts, keep)
        if not why:
            return (float(np.min(forces.normal_N)) if len(forces.normal_N) else 0.0), keep, ""
        slips = why.endswith(" slips")  # the seed's own failure: not redistributed away,
        # but with two climbing wheels the seed's law does not apply
        # (:meth:`_redistribute_shared_climb`)
        if not slips or self._shares_climb(keep, pts):
            cone = self._cone_holds(q, keep, pts)
            if cone > self.force_zero:
                return -1e6 + cone, keep.with_law("cone"), ""
        if slips:  # taken only when nothing else can go on (it then fails at once)
            return -1e9 + float(forces.margin_N), keep, why
        return None, keep, why + " (and no distribution of the wheel torques holds it)"

    def _seed_refusal(self, q, pts, keep: ContactSet) -> tuple[str, ContactForces | None]:
        """``(why, forces)``: why the seed's law cannot carry ``keep`` here ('' when it can: a
        singular equilibrium, forces of a million half weights near a pole, a support or the
        stop pulling, or the climber slipping) and its forces (``None`` when singular)."""
        try:
            forces = self._forces(q, keep, pts)
        except np.linalg.LinAlgError:
            return f"{keep} cannot carry the loads", None
        return self._refusal_of(keep, forces), forces

    def _refusal_of(self, keep: ContactSet, forces: ContactForces) -> str:
        if not np.all(np.abs(forces.normal_N) < 1e6 * self.design.half_weight):
            return f"{keep} cannot carry the loads (its equilibrium is singular here)"
        if np.any(forces.normal_N < -self.force_zero):
            worst = int(np.argmin(forces.normal_N))
            return f"{keep}: {keep.contacts[worst]} would pull ({forces.normal_N[worst]:.3g} N)"
        if keep.stop and forces.stop_moment_Nm > self.moment_zero:
            return f"{keep}: the stop would pull ({forces.stop_moment_Nm:.3g} N m)"
        if forces.climber is not None and forces.margin_N < -self.force_zero:
            return f"{keep}: wheel {keep.contacts[forces.climber].wheel} slips"
        return ""

    def _release(self, s, q, rest: ContactSet, lost: Contact | None):
        """After a lift-off (``lost``) or a stop release (``lost`` None): the lost constraint
        carried zero, so the remaining ones balance the loads. With two left the linkage hangs
        on them (the march goes on with their equilibrium condition) when that motion moves
        the lost constraint away (the wheel rises off its face, the pin turns off its stop);
        otherwise the climb ends (:meth:`_drop`)."""
        if self._hangs(q, rest, lost):
            # the lost constraint was released at a threshold (a force or moment of order
            # 1e-8), not at zero: settle the pose onto the two supports' exact equilibrium,
            # at the same x of G (it moves by ~1e-10, away from the lost constraint)
            settled = self._solve(q, rest, self._progress(float(self.linkage.points(q)[_G, 0])))
            return rest, q if settled is None else settled
        return self._drop(s, q, rest)

    def _hangs(self, q, rest: ContactSet, lost: Contact | None) -> bool:
        """The linkage can hang on the two constraints ``rest`` (see :meth:`_release`)."""
        if rest.size != 2:
            return False
        defect, _ = self._defect(q, rest, None, None)
        if abs(defect) > 1e-9:  # lost with a force on it (a set that broke at once): no
            return False  # equilibrium on the two left
        tangent = self._tangent(q, rest)
        if tangent is None:
            return False
        pts = self.linkage.points(q)
        jac = self.linkage.jacobian(q)
        if lost is not None:
            axle = pts[_AXLE[lost.wheel]]
            rate = self.faces.normal(lost.face, axle) @ jac[_AXLE[lost.wheel]] @ tangent
        else:
            rate = -(tangent[2] - tangent[5])
        return bool(rate > 0)

    def _drop(self, s, q, rest: ContactSet):
        """The remaining constraints cannot hold the robot in equilibrium while it moves on (a
        support or the stop was lost with the linkage free to swing): the linkage would swing
        or fall, a dynamic event the quasi-static march does not follow. The climb ends here
        as a failure (``drop``); ``legforce wmr simulate`` follows such motions."""
        raise MarchFailureError(
            self._failure(
                "drop",
                s,
                None,
                None,
                rest,
                f"only {rest} hold the robot and they cannot balance it as it moves on: the "
                "linkage would swing or fall (a dynamic event the quasi-static climb does "
                "not follow; see legforce wmr simulate)",
            )
        )


def _contact_value(gap: float) -> float:
    """A new contact's event function: the gap plus :data:`CONTACT_TOL_M` [m]; ``-1`` where the
    wheel's contact point has left the face's extent (its neighbour is the face it meets)."""
    return float(gap) + CONTACT_TOL_M if np.isfinite(gap) else -1.0


#: :func:`state_label`, cached (a pure function of the set, asked for at every pose)
_label_of = functools.lru_cache(maxsize=1024)(state_label)


def _without(cset: ContactSet, contact: Contact | None) -> ContactSet:
    """``cset`` less ``contact`` (a lift-off), or, ``None``, with the stop released."""
    if contact is None:
        return ContactSet(cset.contacts, False)
    return ContactSet(tuple(c for c in cset.contacts if c != contact), cset.stop)


def _add(cset: ContactSet, contact: Contact) -> ContactSet:
    return ContactSet(tuple(sorted({*cset.contacts, contact})), cset.stop)


def _subsets(active: ContactSet, size: int):
    """The sets of exactly ``size`` of the active constraints (none when fewer are active; a
    wheel on two faces, in a concave corner, is allowed)."""
    items: list[object] = list(active.contacts) + (["stop"] if active.stop else [])
    for keep in itertools.combinations(items, size):
        contacts = tuple(sorted(c for c in keep if c != "stop"))
        yield ContactSet(contacts, "stop" in keep)


def _same_branch(q0: np.ndarray, q1: np.ndarray) -> bool:
    return bool(np.max(np.abs(q1[2:] - q0[2:])) < 0.5)


def _periodic_from(climb: Climb, profile: StairProfile) -> int | None:
    """The first step ``k`` (0-based) whose contact changes repeat on step ``k + 1``: the same
    kinds, wheels and faces one step up, at the same progress after the step's first change
    (to 1e-6 m), and the same normal forces after each change (to 1e-6 of the half weight)."""
    if profile.steps < 2 or not climb.climbs:
        return None
    groups: dict[int, list[ClimbEvent]] = {}
    for event in climb.events:
        step = _event_step(event)
        if step is not None:
            groups.setdefault(step, []).append(event)
    for a in range(profile.steps - 1):
        ea, eb = groups.get(a, []), groups.get(a + 1, [])
        if not ea or len(ea) != len(eb):
            continue
        same = all(
            x.kind == y.kind
            and x.wheel == y.wheel
            and x.face.kind == y.face.kind
            and y.face.index == x.face.index + 1
            and abs((x.progress_m - ea[0].progress_m) - (y.progress_m - eb[0].progress_m)) < 1e-6
            for x, y in zip(ea, eb, strict=True)
        )
        if same:
            return a
    return None


def _event_step(event: ClimbEvent) -> int | None:
    """The step an event belongs to: riser and nosing ``k`` and tread ``k + 1`` to step ``k``."""
    face = event.face
    if face is None or event.failure:
        return None
    step = face.index - 1 if face.kind == "tread" else face.index
    return step if step >= 0 else None


@single_blas_thread()
def march(
    design: WmrDesign,
    profile: StairProfile,
    mu: float | None = None,
    redistribute: bool = True,
    law: str = "seed",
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
        (:mod:`legforce.wmr.drive_law`; no redistribution).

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
    if law not in ("seed", "drive"):
        raise ValueError(f"law must be 'seed' or 'drive', not {law!r}")
    return _Marcher(design, profile, mu, redistribute, law).run()
