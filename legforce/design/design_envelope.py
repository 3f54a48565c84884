"""Design envelopes (issue 22, part 5): the worst of every segment, foot and joint over stances
(a gait's instants) x foothold tolerances x a friction range x a payload x a dynamic factor.

Each case: a stance; every support foot's foothold anywhere within ``+-(DX, DY, DZ)`` of its
nominal point in its contact frame (``t1, t2, n``); the friction coefficients anywhere in
``[LO, HI]`` (or the descriptions' own); the payload carried or not; every load (the weight,
the payload, the legs' weights in the joint loads) times the dynamic factor ``F``.

**Exact for the linear elastic methods.** The flexibility (and displacement) method's foot
forces are linear in the foothold displacements ``d``: ``f(d) = F f_0 + S d`` with ``f_0`` the
nominal solve and ``S`` the sensitivity matrix (:func:`legforce.forces.flexibility.
foothold_sensitivity`: one solve per stance and load plus one matrix). Every quantity of the
envelope is a convex (or quasi-convex) function of ``d``: von Mises of linear resultants, the
absolute value or norm of linear ones, a compression, a friction use ``T / (mu N)`` where
``N > 0``; its maximum over the box of tolerances is at a vertex, and every vertex is
enumerated (at most :data:`MAX_VERTICES`), so the envelope is the true worst case, not a sample.
The friction use is largest at the least friction, ``LO`` (the forces do not depend on mu).
A foot whose least normal force over the vertices is negative would pull the ground: the
linear model does not hold there, and the envelope is refused (:class:`AnalysisError`) with
the largest factor on the tolerance that keeps every foot pressing (the normal force is
linear in ``d``: its least over the box is ``F N_0 - sum |dN / dd| tol``, in closed form).

Not for elastic-friction or stick-slip (their forces are not linear in ``d``): refused.
The frame's buckling is not part of the envelope (``size`` checks it at every nominal stance).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

import numpy as np

from legforce.beams.internal import STATIONS, segment_forces, von_mises
from legforce.beams.structure import TerrainCompliance, build_structure
from legforce.core.errors import AnalysisError, InputError
from legforce.core.io import finite_or_none
from legforce.forces import ExternalLoad, contact_set, stance_load
from legforce.forces.flexibility import foothold_sensitivity, solve_flexibility
from legforce.robot.joint_loads import (
    PARTS,
    foot_carriers,
    split_wrench,
    transmitted_wrenches,
)
from legforce.stance.placement import Placement

__all__ = [
    "DYNAMIC_FACTOR",
    "MAX_VERTICES",
    "Case",
    "Envelope",
    "EnvelopeOptions",
    "Peak",
    "envelope",
    "envelope_cases",
]

#: default dynamic load factor of walking: legforce's choice, not a measured or cited value.
#: Statically stable walking at the speeds of such robots adds the legs' swing and the body's
#: accelerations to the static loads; 1.5 is the factor EN 13001-2 (cranes) gives for
#: moderate hoisting dynamics, taken here as a plausible stand-in; give your own with
#: ``--dynamic-factor`` from a measurement or a dynamic simulation.
DYNAMIC_FACTOR = 1.5
#: most foothold vertices per stance (2^16: seconds per stance)
MAX_VERTICES = 2**16


@dataclass(frozen=True)
class EnvelopeOptions:
    """The case ranges (module notes).

    Attributes
    ----------
    foothold_tolerance_m
        ``(DX, DY, DZ)`` [m]: each support foot anywhere within ``+-`` these in its contact
        frame (``t1, t2, n``); zeros: the nominal footholds.
    mu_range
        ``(LO, HI)``: the friction coefficients' range (``None``: the descriptions').
    payload
        An external load carried or not (``None``: none).
    dynamic_factor
        Every load times this [-] (>= 1).
    terrain_compliance
        Terrain springs under every foot (``None``: rigid ground), as ``solve``'s.
    """

    foothold_tolerance_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    mu_range: tuple[float, float] | None = None
    payload: ExternalLoad | None = None
    dynamic_factor: float = DYNAMIC_FACTOR
    terrain_compliance: TerrainCompliance | None = None

    def __post_init__(self) -> None:
        tol = self.foothold_tolerance_m
        if len(tol) != 3 or not all(math.isfinite(t) and t >= 0 for t in tol):
            raise InputError(f"foothold tolerance must be three lengths >= 0 [m], got {tol!r}")
        if self.mu_range is not None:
            lo, hi = self.mu_range
            if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo <= hi):
                raise InputError(f"mu range must be 0 < LO <= HI, got {self.mu_range!r}")
        F = self.dynamic_factor
        if not (math.isfinite(F) and F >= 1):
            raise InputError(f"dynamic factor must be at least 1, got {F!r}")


@dataclass(frozen=True)
class Peak:
    """The worst value of one quantity and its governing case."""

    value: float
    stance: str
    offsets_m: dict[str, list[float]]
    mu: float | None
    payload: bool
    dynamic_factor: float

    def to_dict(self) -> dict[str, object]:
        return {
            "value": finite_or_none(self.value),
            "case": {
                "stance": self.stance,
                "foothold_offsets_m": self.offsets_m,
                "mu": self.mu,
                "payload": self.payload,
                "dynamic_factor": self.dynamic_factor,
            },
        }


@dataclass
class Envelope:
    """The envelope: per segment ``utilisation`` (von Mises over the allowable, first order;
    ``None`` without a section), ``compression_N`` and ``moment_Nm``; per foot
    ``friction_use`` (at the least friction) and ``min_normal_N``; per joint the largest
    ``|part|`` of each of :data:`~legforce.robot.joint_loads.PARTS`."""

    segments: dict[str, dict[str, Peak | None]] = field(default_factory=dict)
    feet: dict[str, dict[str, Peak | None]] = field(default_factory=dict)
    joints: dict[str, dict[str, Peak]] = field(default_factory=dict)
    cases: int = 0
    vertices: int = 0
    options: EnvelopeOptions = field(default_factory=EnvelopeOptions)

    #: the largest factor on the foothold tolerance that keeps every foot pressing
    pressing_scale: float = math.inf

    def to_dict(self) -> dict[str, object]:
        def peaks(table):
            return {
                key: {q: None if p is None else p.to_dict() for q, p in row.items()}
                for key, row in table.items()
            }

        opt = self.options
        return {
            "units": dict(UNITS),
            "ranges": {
                "foothold_tolerance_m": list(opt.foothold_tolerance_m),
                "mu_range": None if opt.mu_range is None else list(opt.mu_range),
                "payload": None
                if opt.payload is None
                else {"force_N": opt.payload.force.tolist(), "point_m": opt.payload.point.tolist()},
                "dynamic_factor": opt.dynamic_factor,
            },
            "cases": self.cases,
            "vertices": self.vertices,
            "exact": "every vertex of the foothold box enumerated (linear elastic method)",
            "segments": peaks(self.segments),
            "feet": peaks(self.feet),
            "joints": peaks(self.joints),
        }


#: the envelope's units
UNITS = {"utilisation": "-", "compression_N": "N", "moment_Nm": "N m", "friction_use": "-",
         "min_normal_N": "N", "axial_N": "N", "radial_N": "N", "tilting_Nm": "N m",
         "torque_Nm": "N m", "foothold_offsets_m": "m"}  # fmt: skip


def _vertices(n: int, tolerance: tuple[float, float, float]) -> np.ndarray:
    """(V, n, 3) every vertex of the box ``+-tolerance`` per foot (zero components fixed)."""
    active = [(i, k) for i in range(n) for k in range(3) if tolerance[k] > 0]
    if 2 ** len(active) > MAX_VERTICES:
        raise InputError(
            f"foothold tolerance: {len(active)} free components give 2^{len(active)} vertices, "
            f"more than the {MAX_VERTICES} enumerated (fewer feet or components)"
        )
    out = np.zeros((2 ** len(active), n, 3))
    for v, signs in enumerate(itertools.product((-1.0, 1.0), repeat=len(active))):
        for (i, k), sign in zip(active, signs, strict=True):
            out[v, i, k] = sign * tolerance[k]
    return out


@dataclass(frozen=True)
class Case:
    """One case of the envelope: a stance, every support foot's offset [m] (contact frame), the
    payload carried (or ``None``) and the factor on every load."""

    label: str
    placement: Placement
    offsets_m: dict[str, tuple[float, float, float]]
    payload: ExternalLoad | None
    dynamic_factor: float


def envelope_cases(stances: list[tuple[str, Placement]], options: EnvelopeOptions) -> list[Case]:
    """Every case of the envelope one by one (``size --envelope`` solves each): the stances x
    the vertices of the tolerance box x the payload carried or not, at the dynamic factor."""
    out = []
    carried = (None, options.payload) if options.payload is not None else (None,)
    for label, placement in stances:
        feet = placement.support
        vertices = _vertices(len(feet), options.foothold_tolerance_m)
        for k, vertex in enumerate(vertices):
            offsets = {f: tuple(float(v) for v in vertex[i]) for i, f in enumerate(feet)}
            for payload in carried:
                name = f"{label}, vertex {k + 1}/{len(vertices)}" if len(vertices) > 1 else label
                name += ", payload" if payload is not None else ""
                out.append(Case(name, placement, offsets, payload, options.dynamic_factor))
    return out


def _update(table: dict, key: str, quantity: str, values: np.ndarray, make,
            least: bool = False) -> None:  # fmt: skip
    """Keep the largest (``least``: the smallest) of ``values`` (V,) in ``table[key][quantity]``
    with its case; the first case of equals."""
    k = int(np.argmin(values) if least else np.argmax(values))
    old = table.setdefault(key, {}).get(quantity)
    better = old is None or (values[k] < old.value if least else values[k] > old.value)
    if better:
        table[key][quantity] = make(float(values[k]), k)


def envelope(
    stances: list[tuple[str, Placement]],
    options: EnvelopeOptions,
    method: str = "flexibility",
) -> Envelope:
    """The envelope over ``stances`` (label, placement) and the case ranges (module notes).

    Raises
    ------
    InputError
        A method whose forces are not linear in the footholds, or too many vertices.
    """
    if method != "flexibility":
        raise InputError(
            f"envelope: method {method}: only the flexibility method's forces are linear in "
            "the footholds (the envelope's exactness rests on it)"
        )
    out = Envelope(options=options)
    F = options.dynamic_factor
    for label, placement in stances:
        carried = (False, True) if options.payload is not None else (False,)
        for with_payload in carried:
            _stance(out, label, placement, options, with_payload, F)
    pulling = {k: v["min_normal_N"] for k, v in out.feet.items() if v["min_normal_N"].value < 0}
    if pulling:
        foot, peak = min(pulling.items(), key=lambda item: item[1].value)
        scaled = ", ".join(
            f"{t * out.pressing_scale * 1e3:.3g}" for t in options.foothold_tolerance_m
        )
        raise AnalysisError(
            f"foot {foot} would pull the ground (least normal force {peak.value:.4g} "
            f"N, {peak.stance}): the linear elastic model holds up to {out.pressing_scale:.3g} "
            f"times the foothold tolerance ({scaled} mm); lower --foothold-tolerance"
        )
    return out


def _stance(out: Envelope, label: str, placement: Placement, options: EnvelopeOptions,
            with_payload: bool, F: float) -> None:  # fmt: skip
    """Every vertex of one stance and load case into ``out``."""
    from legforce.forces.distribute import _external_wrench

    contacts = contact_set(placement)
    payload = options.payload if with_payload else None
    load = stance_load(placement, payload)
    structure = build_structure(placement, options.terrain_compliance)
    forces0, _ = solve_flexibility(contacts, load, structure)
    S = foothold_sensitivity(contacts, load, structure)
    n = len(contacts)
    d = _vertices(n, options.foothold_tolerance_m)  # (V, n, 3)
    forces = F * forces0[None] + (d.reshape(len(d), -1) @ S.T).reshape(len(d), n, 3)
    out.cases += len(d)
    out.vertices = max(out.vertices, len(d))
    mu = contacts.mu if options.mu_range is None else np.full(n, options.mu_range[0])

    def make(value: float, k: int) -> Peak:
        offsets = {name: d[k, i].tolist() for i, name in enumerate(contacts.names)}
        least_mu = None if options.mu_range is None else options.mu_range[0]
        return Peak(value, label, offsets, least_mu, with_payload, F)

    index = {name: i for i, name in enumerate(contacts.names)}
    for leg in structure.legs:
        f = forces[:, index[leg.foot]]  # (V, 3)
        for segment in leg.segments:
            basis = np.stack([segment_forces(leg.foot, segment, leg.foot_point, e).resultants
                              for e in np.eye(3)], -1)  # (stations, 6, 3)  # fmt: skip
            rows = np.einsum("sqc,vc->vsq", basis, f)  # (V, stations, 6)
            key = f"{leg.foot}.{segment.name}"
            compression = np.maximum(np.max(-rows[:, :, 0], 1), 0.0)  # 0: tension only
            _update(out.segments, key, "compression_N", compression, make)
            moments = np.hypot(rows[:, :, 4], rows[:, :, 5])
            _update(out.segments, key, "moment_Nm", moments.max(1), make)
            if segment.section is None or segment.material is None:
                out.segments[key].setdefault("utilisation", None)
                continue
            vm = von_mises(segment.section, rows.reshape(-1, 6)).reshape(len(d), STATIONS)
            _update(out.segments, key, "utilisation",
                    vm.max(1) / segment.material.allowable_Pa, make)  # fmt: skip
    contact_forces = np.einsum("nji,vnj->vni", contacts.rotations, forces)  # (V, n, 3)
    scale = _pressing_scale(contacts, forces0, S, F, options.foothold_tolerance_m)
    out.pressing_scale = min(out.pressing_scale, scale)
    for i, name in enumerate(contacts.names):
        N = contact_forces[:, i, 2]
        T = np.hypot(contact_forces[:, i, 0], contact_forces[:, i, 1])
        _update(out.feet, name, "min_normal_N", N, make, least=True)
        with np.errstate(divide="ignore", invalid="ignore"):
            use = np.where(N > 0, T / (mu[i] * N), np.inf)
        _update(out.feet, name, "friction_use", use, make)
    _joints(out, placement, contacts, forces0, forces, F, _external_wrench(placement, payload),
            make)  # fmt: skip


def _pressing_scale(contacts, forces0, S, F: float, tolerance) -> float:
    """The largest factor on ``tolerance`` that keeps every foot's normal force >= 0: each
    normal force is ``F N_0 + dN / dd . d``, least over the box ``F N_0 - |dN / dd| . tol``."""
    normals = contacts.rotations[:, :, 2]  # (n, 3) world
    normal = F * np.einsum("ni,ni->n", normals, forces0)
    rows = np.einsum("ni,nic->nc", normals, S.reshape(len(contacts), 3, -1))  # (n, 3n)
    spread = np.abs(rows) @ np.tile(np.asarray(tolerance, dtype=float), len(contacts))
    with np.errstate(divide="ignore", invalid="ignore"):
        scale = np.where(spread > 0, normal / spread, np.inf)
    return float(max(0.0, scale.min()))


def _joints(out: Envelope, placement: Placement, contacts, forces0, forces, F: float, wrench,
            make) -> None:  # fmt: skip
    """Every joint's parts over the vertices: ``F`` times the nominal wrenches (the weights,
    the payload, the nominal foot forces) plus the foot forces' change, linear: each joint
    carrying foot ``i`` takes ``-df_i`` and ``-(p_i - o_j) x df_i``."""
    robot, q = placement.robot, placement.q
    points = contacts.points
    force0, moment0, origins, axes = transmitted_wrenches(
        robot, q, contacts.names, forces0, points, placement.surface.gravity, wrench
    )
    change = forces - F * forces0[None]  # (V, n, 3)
    carried = foot_carriers(robot, contacts.names).astype(float)  # (J, n)
    arms = points[None] - origins[:, None]  # (J, n, 3)
    force = F * force0[None] - np.einsum("ji,vik->vjk", carried, change)
    moment = F * moment0[None] - np.einsum(
        "ji,vjik->vjk", carried, np.cross(arms[None], change[:, None])
    )
    parts = np.stack(split_wrench(force, moment, np.broadcast_to(axes, force.shape)), -1)
    for j, name in enumerate(robot.joint_names):
        if not np.all(np.isfinite(axes[j])):
            continue  # no one axis (kind other)
        for p, part in enumerate(PARTS):
            _update(out.joints, name, part, np.abs(parts[:, j, p]), make)
