"""The sizing's options, its working data and the safety and deflection of a trial tube
(:mod:`legforce.beams.sizing`'s module notes give the rules)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from legforce.beams.catalogue import TubeSize
from legforce.beams.internal import von_mises
from legforce.beams.materials import Material
from legforce.beams.sections import Section
from legforce.errors import InputError
from legforce.placement import Placement
from legforce.structure import Segment, skew

#: default bounds of the outer diameter [m] (module notes: legforce's choice)
DIAMETER_RANGE_M = (0.002, 0.100)

#: default D/t of a segment whose section is not a tube (the shipped hexapod's femur 20 x 2 mm)
WALL_RATIO = 10.0

#: a converged group's least safety factor lies in [S, S (1 + band)]
SAFETY_BAND = 1e-3

#: relative change of every diameter below which the sizing has converged
DIAMETER_TOLERANCE = 1e-4

#: fixed-point iterations at most (the shipped hexapod converges in 2-4)
MAX_ITERATIONS = 30

#: keys of a segment that describe its section (replaced by the sized tube)
_SECTION_KEYS = ("section", "material", "E", "G", "I_y", "I_z", "J", "A", "EI_y", "EI_z", "GI_x",
                 "EA")  # fmt: skip


@dataclass(frozen=True)
class SizingStance:
    """A stance to size for: a label (``stance``, ``t = 0.25 s``, ``stances[2]``) and its
    placement (of the input robot)."""

    label: str
    placement: Placement


@dataclass(frozen=True)
class SizingOptions:
    """What the sizing asks for (module notes).

    Attributes
    ----------
    material
        Material of every sized tube.
    safety
        Least safety factor ``S`` (allowable over von Mises) over every stance [-].
    max_deflection_m
        Largest deflection of a support foot relative to its hip [m] (``None``: no limit).
    wall_ratio, wall_m
        The wall rule of the continuous sizing: a fixed ``D/t`` (> 2) or a fixed thickness [m]
        (neither: each segment's own ``D/t`` where it is a tube, else :data:`WALL_RATIO`).
    diameter_range_m
        Bounds of the outer diameter [m] (continuous sizing).
    catalogue
        The sizes to choose from, lightest first (``None``: continuous sizing).
    grouping
        ``name`` (one section per segment name) or ``leg`` (each leg's segment apart).
    mass_from_section
        The sized segments' masses follow from the section (``mass: from_section``).
    method, solve_options
        The force method and the keyword options of :func:`legforce.forces.solve`
        (``terrain_compliance`` goes to the structure).
    band, tolerance, max_iterations
        The fixed point's safety band, diameter tolerance (relative) and iteration limit.
    """

    material: Material
    safety: float
    max_deflection_m: float | None = None
    wall_ratio: float | None = None
    wall_m: float | None = None
    diameter_range_m: tuple[float, float] = DIAMETER_RANGE_M
    catalogue: tuple[TubeSize, ...] | None = None
    grouping: str = "name"
    mass_from_section: bool = False
    method: str = "flexibility"
    solve_options: dict[str, object] = field(default_factory=dict)
    band: float = SAFETY_BAND
    tolerance: float = DIAMETER_TOLERANCE
    max_iterations: int = MAX_ITERATIONS

    def __post_init__(self) -> None:
        if not (np.isfinite(self.safety) and self.safety > 0):
            raise InputError(f"safety factor must be a positive number, got {self.safety!r}")
        limit = self.max_deflection_m
        if limit is not None and not (np.isfinite(limit) and limit > 0):
            raise InputError(f"max deflection must be a positive length [m], got {limit!r}")
        if self.wall_ratio is not None and self.wall_m is not None:
            raise InputError("give the wall as a ratio D/t or as a thickness, not both")
        if self.wall_ratio is not None and not (
            np.isfinite(self.wall_ratio) and self.wall_ratio > 2
        ):
            raise InputError(f"wall ratio D/t must be above 2 (a tube), got {self.wall_ratio!r}")
        if self.wall_m is not None and not (np.isfinite(self.wall_m) and self.wall_m > 0):
            raise InputError(f"wall thickness must be a positive length [m], got {self.wall_m!r}")
        lo, hi = self.diameter_range_m
        if not (np.isfinite(lo) and np.isfinite(hi) and 0 < lo < hi):
            raise InputError(
                f"diameter range must be 0 < MIN < MAX [m], got {lo!r}, {hi!r}"
            )  # fmt: skip
        if self.wall_m is not None and self.wall_m >= hi / 2:
            raise InputError(
                f"wall {self.wall_m!r} m must be less than the largest outer radius {hi / 2!r} m"
            )
        if self.catalogue is not None and not self.catalogue:
            raise InputError("the catalogue holds no sizes")
        if self.grouping not in ("name", "leg"):
            raise InputError(f"grouping must be name or leg, got {self.grouping!r}")
        if not 0 < self.band <= 0.01 or not 0 < self.tolerance <= 0.01:
            raise InputError("the sizing's band and tolerance must be in (0, 0.01]")


@dataclass(frozen=True)
class _Member:
    """One segment of the description: legs[leg].segments[index]."""

    leg: int
    index: int
    foot: str
    name: str
    length_m: float


@dataclass
class _Group:
    key: str
    members: list[_Member]
    sized: bool
    wall_ratio: float | None = None  # the continuous sizing's D/t (None: the fixed wall)


@dataclass(frozen=True)
class _Rows:
    """A group's internal forces over every stance: (m, 6) resultants and where each row is."""

    resultants: np.ndarray
    stance: tuple[str, ...]
    foot: tuple[str, ...]
    s_m: np.ndarray


@dataclass(frozen=True)
class _Foot:
    """A support foot's deflection relative to its hip, linear in the segments' flexibilities:
    ``fixed + sum_g [1/GI_x, 1/EI_y, 1/EI_z, 1/EA] @ basis[g]`` [m]."""

    stance: str
    foot: str
    fixed: np.ndarray
    basis: dict[str, np.ndarray]


@dataclass
class _Evaluation:
    rows: dict[str, _Rows]
    feet: list[_Foot]
    failed: dict[str, str]
    mass_kg: float
    solved: int


def _flexibility_basis(segment: Segment, foot_point: np.ndarray) -> np.ndarray:
    """(4, 3, 3): the segment's foot compliance per unit ``1/GI_x, 1/EI_y, 1/EI_z, 1/EA``
    (:func:`legforce.structure.segment_compliance`'s Simpson rule, term by term)."""
    axes, length = segment.axes, segment.length
    stations = (segment.start, 0.5 * (segment.start + segment.end), segment.end)
    weights = (length / 6.0, 4.0 * length / 6.0, length / 6.0)
    out = np.zeros((4, 3, 3))
    for station, weight in zip(stations, weights, strict=True):
        local = axes @ skew(foot_point - station)
        for k in range(3):
            out[k] += weight * np.outer(local[k], local[k])
    out[3] = length * np.outer(axes[0], axes[0])
    return out


def _flexibilities(EI_y: float, EI_z: float, GI_x: float, EA: float | None) -> np.ndarray:
    return np.array([1 / GI_x, 1 / EI_y, 1 / EI_z, 0.0 if EA is None else 1 / EA])


def _tube_flexibilities(section: Section, material: Material) -> np.ndarray:
    E, G = material.E_Pa, material.G_Pa
    return _flexibilities(
        E * section.I_y_m4, E * section.I_z_m4, G * section.J_m4, E * section.A_m2
    )


_NO_ROWS = _Rows(np.zeros((0, 6)), (), (), np.zeros(0))


def _rows(evaluation: _Evaluation, key: str) -> _Rows:
    """The group's rows (none where no leg of the group ever supports)."""
    return evaluation.rows.get(key, _NO_ROWS)


def _safeties(section: Section, material: Material, rows: _Rows) -> np.ndarray:
    if not len(rows.resultants):
        return np.array([np.inf])
    sigma = von_mises(section, rows.resultants)
    with np.errstate(divide="ignore"):
        return np.where(sigma > 0, material.allowable_Pa / sigma, np.inf)


def _min_safety(section: Section, material: Material, rows: _Rows) -> float:
    return float(np.min(_safeties(section, material, rows)))


def _deflections(
    evaluation: _Evaluation, flex: dict[str, np.ndarray]
) -> tuple[float, _Foot | None]:
    """The largest support-foot deflection [m] with the groups' flexibilities ``flex``."""
    worst, where = 0.0, None
    for foot in evaluation.feet:
        u = foot.fixed + sum((flex[k] @ b for k, b in foot.basis.items()), np.zeros(3))
        value = float(np.linalg.norm(u))
        if value > worst:
            worst, where = value, foot
    return worst, where


def _tube_of(group: _Group, D: float, options: SizingOptions) -> TubeSize:
    wall = options.wall_m if group.wall_ratio is None else D / group.wall_ratio
    return TubeSize(D, float(wall))  # type: ignore[arg-type]


def _bounds(options: SizingOptions) -> tuple[float, float]:
    lo, hi = options.diameter_range_m
    if options.wall_m is not None:
        lo = max(lo, 2 * options.wall_m * (1 + 1e-9))
    return lo, hi


def _rule_text(group: _Group, options: SizingOptions) -> str:
    if options.catalogue is not None:
        return "catalogue"
    if group.wall_ratio is None:
        return f"wall {options.wall_m * 1e3:g} mm"  # type: ignore[operator]
    return f"D/t {group.wall_ratio:.4g}"


def _worst(section: Section, options: SizingOptions, rows: _Rows) -> tuple[float, tuple[str, str]]:
    safety = _safeties(section, options.material, rows)
    k = int(np.argmin(safety))
    where = (rows.stance[k], rows.foot[k]) if rows.stance else ("no stance", "-")
    return float(safety[k]), where


def _flex_of(design: dict[str, TubeSize], material: Material) -> dict[str, np.ndarray]:
    return {k: _tube_flexibilities(s.section(), material) for k, s in design.items()}
