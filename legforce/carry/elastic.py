"""What a stance carries by the flexibility method: the largest load before the first limit.

For a position-controlled robot the foot forces are the elastic structure's (seed 001's
flexibility method), and they are linear in the load on the platform: with the stance kept, a
load ``t d`` (``t`` [N] along the unit direction ``d``, at a point) gives

    f_i(t) = f_i(0) + t g_i,      tau(t) = tau(0) + t h,

``g_i``, ``h`` the forces and joint torques of a unit load (one solve at a scaled load, less the
unloaded one: the method is a linear system, so the difference is exact to rounding). Each limit
is then a closed form in ``t``:

* ``lift-off`` of foot i: ``N_i(t) = N_i(0) + t N'_i = 0``;
* ``friction`` of foot i (the exact circular cone): ``|T_i(t)|^2 = mu_i^2 N_i(t)^2``, a
  quadratic, its least positive root where the foot presses;
* ``torque`` of joint j: ``|tau_j(t)| = effort_j`` (the description's limit), linear.

The answer is the least of those roots; every other limit's margin is evaluated there. The
``friction`` query is the least friction coefficient the stance needs with its own weight,
``max_i T_i / N_i``. The queries, limits and models not listed here (``slope``; ``strength`` and
``tip``; the ``best`` model of a force-controlled robot) are not built yet and are refused.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from legforce.core.errors import InputError
from legforce.core.limits import LOAD_MAX_N
from legforce.forces.distribute import solve
from legforce.forces.solution import ForceSolution
from legforce.stance.load import ExternalLoad
from legforce.stance.placement import Placement

__all__ = ["LIMITS", "QUERIES", "Capacity", "LimitMargin", "capacity"]

#: the queries built so far
QUERIES = ("payload", "push", "friction")
#: the limits built so far
LIMITS = ("friction", "lift-off", "torque")


@dataclass(frozen=True)
class LimitMargin:
    """One limit at the answer: ``kind`` (friction, lift-off, torque), ``what`` (the foot or
    joint), ``at_N`` the load [N] at which it is reached (``inf``: never, along this direction),
    ``use`` its use at the answer (friction use ``T / mu N``, ``|tau| / effort``; for lift-off
    the share of the normal force gone, ``1 - N / N(0)`` (0 where it grew), 1 at lift-off)."""

    kind: str
    what: str
    at_N: float | None
    use: float | None

    def to_dict(self) -> dict[str, object]:
        """JSON: ``at_N`` ``null`` where the limit is never reached (or not a load)."""
        finite = self.at_N is not None and math.isfinite(self.at_N)
        use = self.use if self.use is not None and math.isfinite(self.use) else None
        return {"kind": self.kind, "what": self.what, "at_N": self.at_N if finite else None,
                "use": use}  # fmt: skip


@dataclass(frozen=True)
class Capacity:
    """The answer to a capacity query (module notes).

    Attributes
    ----------
    query, model
        What was asked (``payload``, ``push``, ``friction``) and the force model (``elastic``).
    value, unit
        The answer: the load [N] along ``direction`` at ``point`` before the first limit, or for
        ``friction`` the least friction coefficient [-].
    limit
        The limit reached first (``None``: none is reached along this direction, ``value`` is
        ``inf``).
    margins
        Every limit considered, the first one included, at the answer.
    direction, point
        The load's unit direction and point, world [-], [m] (payload and push).
    solution
        The forces at the answer (the stance's own for ``friction``; ``None`` when ``value`` is
        ``inf``), with their equilibrium residual.
    """

    query: str
    model: str
    value: float
    unit: str
    limit: LimitMargin | None
    margins: tuple[LimitMargin, ...]
    direction: np.ndarray | None = None
    point: np.ndarray | None = None
    solution: ForceSolution | None = field(default=None, repr=False)

    @property
    def exceeded_unloaded(self) -> bool:
        """A load limit is exceeded by the stance's own weight (``value`` 0)."""
        return self.query != "friction" and self.limit is not None and self.value == 0.0

    def to_dict(self) -> dict[str, object]:
        """JSON (every number finite: ``value`` ``null`` where no limit is reached)."""
        out: dict[str, object] = {
            "query": self.query,
            "model": self.model,
            "value": self.value if math.isfinite(self.value) else None,
            "unit": self.unit,
            "limit": None if self.limit is None else self.limit.to_dict(),
            "exceeded_unloaded": self.exceeded_unloaded,
            "margins": [m.to_dict() for m in self.margins],
        }
        if self.direction is not None:
            out["direction"] = [float(v) for v in self.direction]
            out["point_m"] = [float(v) for v in self.point]  # type: ignore[union-attr]
        if self.solution is not None:
            residual = self.solution.residual
            out["residual"] = {"force_N": residual.force_N, "moment_Nm": residual.moment_Nm,
                               "relative": residual.relative}  # fmt: skip
            out["feet"] = [
                {"name": f.name, "N": f.N, "T": f.T, "mu": f.mu, "friction_use": f.friction_use}
                for f in self.solution.feet
            ]
            out["joint_torques_Nm"] = dict(self.solution.joint_torques)
        return out


def capacity(
    placement: Placement,
    query: str = "payload",
    model: str = "elastic",
    limits: tuple[str, ...] = LIMITS,
    direction: np.ndarray | None = None,
    point: np.ndarray | None = None,
) -> Capacity:
    """The largest load the stance carries before its first limit (module notes).

    Parameters
    ----------
    placement
        The stance (kept as it is: the feet do not move).
    query
        ``payload`` (a load along ``direction``, default straight down, at ``point``, default
        the centre of mass), ``push`` (a horizontal ``direction`` at the centre of mass) or
        ``friction`` (the least friction coefficient the stance needs).
    model
        ``elastic``: the flexibility method's distribution (a position-controlled robot).
    limits
        The limits considered, of :data:`LIMITS`.
    direction, point
        (3,) world: the load's direction (normalised here) and point [m].

    Raises
    ------
    InputError
        An unknown or unbuilt query, model or limit; a zero or non-finite direction; a push
        that is not horizontal.
    """
    _check_names(query, model, limits)
    unloaded = solve(placement, "flexibility")
    if query == "friction":
        return _friction_query(unloaded)
    com = np.asarray(unloaded.load.com, dtype=float)
    gravity = np.asarray(placement.surface.gravity, dtype=float)
    down = gravity / np.linalg.norm(gravity)
    unit = _direction(direction, query, down)
    at = com if point is None or query == "push" else np.asarray(point, dtype=float)
    scale = min(unloaded.load.weight_N, LOAD_MAX_N)
    loaded = solve(placement, "flexibility", load=ExternalLoad(scale * unit, at))
    candidates = _limits(placement, unloaded, loaded, scale, limits)
    first = min(candidates, key=lambda c: c[2])
    value = first[2]
    if value == 0.0:  # exceeded by the stance's own weight: name the most exceeded
        first = max((c for c in candidates if c[2] == 0.0), key=lambda c: c[3](0.0))
    if not math.isfinite(value):
        margins = tuple(LimitMargin(k, w, t, None) for k, w, t, _ in candidates)
        return Capacity(query, model, math.inf, "N", None, margins, unit, at)
    answer = unloaded
    if value > 0:
        answer = solve(placement, "flexibility", load=ExternalLoad(value * unit, at))
    margins = tuple(
        LimitMargin(kind, what, at_N, float(use(value))) for kind, what, at_N, use in candidates
    )
    limit = next(m for m in margins if (m.kind, m.what) == first[:2])
    return Capacity(query, model, value, "N", limit, margins, unit, at, answer)


def _check_names(query: str, model: str, limits: tuple[str, ...]) -> None:
    if query not in QUERIES:
        raise InputError(
            f"capacity query {query!r}: expected one of {', '.join(QUERIES)} (slope: not built yet)"
        )
    if model != "elastic":
        raise InputError(
            f"capacity model {model!r}: expected elastic (the best model of a force-controlled "
            "robot is not built yet)"
        )
    unknown = [k for k in limits if k not in LIMITS]
    if unknown or not limits:
        raise InputError(
            f"capacity limits {list(limits)}: expected some of {', '.join(LIMITS)} (strength and "
            "tip: not built yet)"
        )


def _direction(given, query: str, down: np.ndarray) -> np.ndarray:
    """The load's unit direction (a payload's default ``down``, along gravity); a push's must
    be given, and horizontal (perpendicular to gravity)."""
    if given is None:
        if query == "push":
            raise InputError("a push needs its direction (DX,DY,DZ, horizontal)")
        return down
    vector = np.asarray(given, dtype=float)
    norm = float(np.linalg.norm(vector)) if vector.shape == (3,) else math.nan
    if not (math.isfinite(norm) and norm > 0):
        raise InputError(
            f"load direction {np.asarray(given).tolist()}: 3 finite numbers, not all 0"
        )
    vector = vector / norm
    if query == "push" and abs(float(vector @ down)) > 1e-9:
        raise InputError(
            f"push direction {vector.round(6).tolist()} is not horizontal (its part along "
            f"gravity is {float(vector @ down):.3g}); expected one perpendicular to gravity"
        )
    return vector


def _limits(placement, unloaded: ForceSolution, loaded: ForceSolution, scale: float, kinds):
    """(kind, what, t at which reached [N], use(t)) of every limit considered."""
    out = []
    contacts = unloaded.contacts
    local0 = contacts.to_contact(unloaded.forces_world)
    slope = (contacts.to_contact(loaded.forces_world) - local0) / scale  # per newton
    for i, name in enumerate(contacts.names):
        mu = float(contacts.mu[i])
        f0, g = local0[i], slope[i]
        if "lift-off" in kinds:
            out.append(("lift-off", name, float(_linear_root(f0[2], g[2])), _lift_use(f0[2], g[2])))
        if "friction" in kinds:
            out.append(("friction", name, float(_cone_root(f0, g, mu)), _cone_use(f0, g, mu)))
    if "torque" in kinds:
        robot = placement.robot
        for joint, effort in robot.effort_limits.items():
            tau0 = unloaded.joint_torques[joint]
            tau1 = (loaded.joint_torques[joint] - tau0) / scale
            reach = min(_linear_root(effort - tau0, -tau1), _linear_root(effort + tau0, tau1))
            out.append(("torque", joint, reach, _torque_use(tau0, tau1, effort)))
    return out


def _linear_root(value0: float, rate: float) -> float:
    """The least ``t >= 0`` with ``value0 + t rate = 0`` (``value0 >= 0`` the margin at no
    load; 0 when it is already negative; ``inf`` when it never falls to 0)."""
    if value0 <= 0.0:
        return 0.0
    return -value0 / rate if rate < 0.0 else math.inf


def _cone_root(f0: np.ndarray, g: np.ndarray, mu: float) -> float:
    """The least ``t >= 0`` at which ``mu N(t) - |T(t)|`` reaches 0, the contact-frame force
    ``f0 + t g``: the least nonnegative root of ``mu^2 N^2 - |T|^2`` (a quadratic) where
    ``N >= 0``, or the lift-off root where ``N`` reaches 0 first."""
    a = mu * mu * g[2] ** 2 - g[0] ** 2 - g[1] ** 2
    b = 2.0 * (mu * mu * f0[2] * g[2] - f0[0] * g[0] - f0[1] * g[1])
    c = mu * mu * f0[2] ** 2 - f0[0] ** 2 - f0[1] ** 2
    if f0[2] <= 0.0 or c <= 0.0:
        return 0.0
    roots = []
    if a == 0.0:
        if b < 0.0:
            roots.append(-c / b)
    else:
        disc = b * b - 4.0 * a * c
        if disc >= 0.0:
            q = -0.5 * (b + math.copysign(math.sqrt(disc), b))  # stable: no cancellation
            roots += [q / a] + ([c / q] if q != 0.0 else [])
    positive = [t for t in roots if t > 0.0 and f0[2] + t * g[2] >= 0.0]
    return min(positive, default=_linear_root(f0[2], g[2]))


def _cone_use(f0, g, mu):
    def use(t: float) -> float:
        f = f0 + t * g
        return math.hypot(f[0], f[1]) / (mu * f[2]) if f[2] > 0.0 else math.inf

    return use


def _lift_use(n0, rate):
    def use(t: float) -> float:
        return max(0.0, 1.0 - (n0 + t * rate) / n0) if n0 > 0.0 else math.inf

    return use


def _torque_use(tau0, rate, effort):
    def use(t: float) -> float:
        return abs(tau0 + t * rate) / effort

    return use


def _friction_query(unloaded: ForceSolution) -> Capacity:
    """The least friction coefficient the stance needs with its own weight: ``max T / N``."""
    feet = unloaded.feet
    worst = max(feet, key=lambda f: f.mu_required)
    margins = tuple(LimitMargin("friction", f.name, None, f.mu_required) for f in feet)
    limit = next(m for m in margins if m.what == worst.name)
    return Capacity("friction", "elastic", worst.mu_required, "-", limit, margins,
                    solution=unloaded)  # fmt: skip
