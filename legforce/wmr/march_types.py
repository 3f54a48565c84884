"""The climb's records and the march's constants: contacts, samples, events, the climb, the
state labels (:mod:`legforce.wmr.march` marches; its module notes give the rules)."""

from __future__ import annotations

import functools
import itertools
from dataclasses import dataclass, field, replace

import numpy as np

from legforce.terrain.stair_profile import StairProfile
from legforce.wmr.contact_statics import (
    ContactForces,
)
from legforce.wmr.design import WmrDesign
from legforce.wmr.faces import Face
from legforce.wmr.linkage import POINTS

#: regula-falsi bracket on the march's arclength at events [m]
EVENT_TOL_M = 1e-11

#: events located within this of each other are at one pose [m of arclength]
EVENT_TIE_M = 1e-9

#: an event function that changes by more than this across a bracket of EVENT_TOL_M jumps
#: (its set's law changes there) rather than crosses zero [its own unit: N, N m, m or rad;
#: a smooth crossing changes by its slope times 1e-11, below 1e-8]
JUMP_MIN = 1e-6

#: an event location is repeated at most this many times when an earlier crossing shows at
#: the located pose (:meth:`~legforce.wmr.march._Marcher._locate`)
MAX_RELOCATE = 8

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

#: the drive law: a new roller is taken when its margin ``mu N - |F|`` is above minus this
#: many force zeros (FORCE_ZERO_REL of the half weight): at a roll change its friction is at
#: its limit, so its margin is zero up to rounding and the located pose's own -FORCE_ZERO_REL
ROLL_ZERO = 10

#: a contact counts as outside its friction cone (:meth:`Climb.cone_violations`) when
#: ``|F| - mu N`` or ``-N`` exceeds this fraction of the half weight: twice the largest of the
#: march's thresholds (an event is located where its function passes -FORCE_ZERO_REL, a new
#: roller is taken within ROLL_ZERO times that)
CONE_TOL_REL = 2e-8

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
_FAILURE_EVENTS = ("slip", "slip-brake", "collision", "reverse", "stall")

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
    #: the friction law the march followed (``"seed"``, ``"drive"``)
    law: str = "seed"

    @property
    def failure(self) -> ClimbEvent | None:
        return next((e for e in self.events if e.failure), None)

    def worst_margin(self, labels: tuple[str, ...] | None = None) -> float:
        """Smallest climbing-wheel margin [N] over the samples (with one of ``labels``)."""
        values = [
            s.forces.margin_N
            for s in self.samples
            if np.isfinite(s.forces.margin_N)
            and s.forces.law not in ("cone", "tyre", "servo")  # a redistributed margin is a choice,
            # not a law's; the tyre law's is its stall margin, not a climbing wheel's
            and (labels is None or s.label.split(" ")[0] in labels)
        ]
        return float(min(values)) if values else float("inf")

    def cone_violations(self, tol_rel: float = CONE_TOL_REL) -> list[tuple[int, int, str, float]]:
        """The accepted poses with a contact outside its friction cone: ``(sample index,
        contact index, "friction" | "normal", excess [N])`` for every contact with ``|F| >
        mu N + tol`` or ``N < -tol`` (``tol = tol_rel`` times the half weight). A failed climb's
        last pose is included (a set entered already slipping is reported at its pose)."""
        tol = tol_rel * self.design.half_weight
        out = []
        for i, sample in enumerate(self.samples):
            f = sample.forces
            for j, (n, t) in enumerate(zip(f.normal_N, f.friction_N, strict=True)):
                if n < -tol:
                    out.append((i, j, "normal", float(-n)))
                if abs(t) > self.mu * n + tol:
                    out.append((i, j, "friction", float(abs(t) - self.mu * n)))
        return out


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
