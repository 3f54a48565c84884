"""The sizing's options, its working data and the safety and deflection of a trial tube
(:mod:`legforce.design.sizing`'s module notes give the rules)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from legforce.beams.frame_buckling import FrameBuckling
from legforce.beams.modes import MIN_WALL_M, RowSections, row_safeties
from legforce.beams.structure import Segment, StanceStructure, foot_compliance
from legforce.core.errors import InputError
from legforce.sections.catalogue import TubeSize
from legforce.sections.materials import Material
from legforce.sections.shapes import Section
from legforce.stance.load import ExternalLoad
from legforce.stance.placement import Placement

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
    placement (of the input robot); for a case of a design envelope
    (:mod:`legforce.design.design_envelope`)
    also its footholds' offsets [m] (contact frames), the payload it carries and the factor on
    every load (the forces are ``F f(d / F)``: the loads times ``F``, the offsets ``d``)."""

    label: str
    placement: Placement
    foothold_offsets_m: dict[str, tuple[float, float, float]] | None = None
    payload: ExternalLoad | None = None
    load_factor: float = 1.0

    def solve_options(self) -> dict[str, object]:
        """The keyword options of :func:`legforce.forces.distribute` for this case."""
        out: dict[str, object] = {}
        if self.foothold_offsets_m:
            F = self.load_factor
            out["foothold_errors"] = {
                foot: tuple(v / F for v in d) for foot, d in self.foothold_offsets_m.items()
            }
        if self.payload is not None:
            out["load"] = self.payload
        return out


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
        The force method and the keyword options of :func:`legforce.forces.distribute`
        (``terrain_compliance`` goes to the structure).
    band, tolerance, max_iterations
        The fixed point's safety band, diameter tolerance (relative) and iteration limit.
    min_wall_m
        The least wall of a sized tube [m] (:data:`legforce.beams.modes.MIN_WALL_M`).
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
    min_wall_m: float = MIN_WALL_M

    def __post_init__(self) -> None:
        if not (np.isfinite(self.min_wall_m) and self.min_wall_m > 0):
            raise InputError(f"least wall must be a positive length [m], got {self.min_wall_m!r}")
        if self.wall_m is not None and self.wall_m < self.min_wall_m:
            raise InputError(
                f"wall {self.wall_m:g} m is below the least wall {self.min_wall_m:g} m (--min-wall)"
            )
        if self.catalogue is not None and not any(
            s.wall_m >= self.min_wall_m * (1 - 1e-12) for s in self.catalogue
        ):
            raise InputError(
                f"no catalogue size has a wall of at least the least wall {self.min_wall_m:g} m "
                "(--min-wall)"
            )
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
    #: (m,) the frame buckling factor of each row's stance (:mod:`legforce.beams.frame_buckling`)
    frame_factor: np.ndarray = field(default_factory=lambda: np.zeros(0))

    def factors(self) -> np.ndarray:
        """(m,) each row's frame buckling factor (``inf`` where none was computed)."""
        if len(self.frame_factor) == len(self.resultants):
            return self.frame_factor
        return np.full(len(self.resultants), np.inf)


@dataclass(frozen=True)
class _Foot:
    """A support foot's deflection relative to its hip, linear in the segments' flexibilities:
    ``fixed + sum_g [1/GI_x, 1/EI_y, 1/EI_z, 1/EA] @ basis[g]`` [m]."""

    stance: str
    foot: str
    fixed: np.ndarray
    basis: dict[str, np.ndarray]


@dataclass(frozen=True)
class StanceFrame:
    """A solved stance's structure and its (n, 3) foot forces, world [N]."""

    label: str
    structure: StanceStructure
    forces_world: np.ndarray
    #: a point of the load's line of action [m] (:func:`~legforce.beams.frame_buckling.load_point`)
    load_point: np.ndarray


@dataclass
class _Evaluation:
    rows: dict[str, _Rows]
    feet: list[_Foot]
    failed: dict[str, str]
    mass_kg: float
    solved: int
    #: per solved stance: its structure and foot forces, for the frame's buckling
    frames: list[StanceFrame] = field(default_factory=list)
    #: per solved stance label: the frame's buckling under its own forces
    buckling: dict[str, FrameBuckling] = field(default_factory=dict)


#: unit flexibilities ``1/GI_x, 1/EI_y, 1/EI_z`` and ``1/EA``, one term at a time
_UNIT_TERMS = np.vstack([np.eye(3), np.zeros((1, 3))]), np.array([0.0, 0.0, 0.0, 1.0])


def _flexibility_basis(segment: Segment, foot_point: np.ndarray) -> np.ndarray:
    """(4, 3, 3): the segment's foot compliance per unit ``1/GI_x, 1/EI_y, 1/EI_z, 1/EA``
    (:func:`legforce.beams.structure.foot_compliance`, the one compliance kernel, term by
    term: the four terms as four copies of the segment)."""
    flexibility, axial = _UNIT_TERMS
    column = np.column_stack  # (3,) -> (3, 1): one segment, the four terms along the last axis
    start = np.repeat(column([segment.start]), 4, axis=1)[:, None]  # (3, 1, 4)
    end = np.repeat(column([segment.end]), 4, axis=1)[:, None]
    y_axis = np.repeat(column([segment.y_axis]), 4, axis=1)[:, None]
    foot = np.repeat(column([foot_point]), 4, axis=1)[:, None]
    return foot_compliance(start, end, y_axis, foot, flexibility[None], axial[None])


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


def _safeties(
    section: Section, material: Material, rows: _Rows, frame_factor: np.ndarray | None = None
) -> np.ndarray:
    """(m,) each row's least safety factor in yield and local wall buckling
    (:mod:`legforce.beams.modes`), with the moments amplified by each row's frame buckling
    factor ``frame_factor`` (default: the rows' own; ``inf``: first order)."""
    if not len(rows.resultants):
        return np.array([np.inf])
    factors = rows.factors() if frame_factor is None else frame_factor
    found = row_safeties(RowSections.of(section, material, len(rows.resultants)),
                         rows.resultants, factors)  # fmt: skip
    return np.fmin(found["yield_2nd_order"], found["local_wall"])  # NaN: no wall checked


def _min_safety(
    section: Section, material: Material, rows: _Rows, frame_factor: np.ndarray | None = None
) -> float:
    return float(np.min(_safeties(section, material, rows, frame_factor)))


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


def _bounds(options: SizingOptions, group: _Group | None = None) -> tuple[float, float]:
    """The outer diameter's bounds [m]: the range, above twice a fixed wall, and (for a
    group of fixed D/t) above the D whose wall is the least wall."""
    lo, hi = options.diameter_range_m
    if options.wall_m is not None:
        lo = max(lo, 2 * options.wall_m * (1 + 1e-9))
    if group is not None and group.wall_ratio is not None:
        lo = max(lo, group.wall_ratio * options.min_wall_m)
    return lo, hi


def _sizes(options: SizingOptions) -> tuple[TubeSize, ...]:
    """The catalogue's sizes whose wall is at least the least wall."""
    assert options.catalogue is not None
    return tuple(s for s in options.catalogue if s.wall_m >= options.min_wall_m * (1 - 1e-12))


def _rule_text(group: _Group, options: SizingOptions) -> str:
    if options.catalogue is not None:
        return "catalogue"
    if group.wall_ratio is None:
        return f"wall {options.wall_m * 1e3:g} mm"  # type: ignore[operator]
    return f"D/t {group.wall_ratio:.4g}"


def _worst(
    section: Section, options: SizingOptions, rows: _Rows, frame_factor: float | None = None
) -> tuple[float, tuple[str, str]]:
    factors = None if frame_factor is None else np.full(len(rows.resultants), frame_factor)
    safety = _safeties(section, options.material, rows, factors)
    k = int(np.argmin(safety))
    where = (rows.stance[k], rows.foot[k]) if rows.stance else ("no stance", "-")
    return float(safety[k]), where


def _flex_of(design: dict[str, TubeSize], material: Material) -> dict[str, np.ndarray]:
    return {k: _tube_flexibilities(s.section(), material) for k, s in design.items()}


def _all_up(design: dict[str, TubeSize], sizes) -> dict[str, TubeSize] | None:
    """Every group at its next stiffer (lightest such) size; None where none has one."""
    out, moved = dict(design), False
    for key, size in design.items():
        stiffer = [s for s in sizes if s.section().I_y_m4 > size.section().I_y_m4]
        if stiffer:
            out[key] = min(stiffer, key=lambda s: (s.area_m2, -s.outer_diameter_m))
            moved = True
    return out if moved else None
