"""Leg sizing (issue 11, deliverable 6): the lightest round tube per segment such that over every
stance the safety factor is at least ``S`` (and, if asked, every support foot's deflection
relative to its hip at most ``D``).

The rules (legforce's choices; the README's "Leg sizing" says the same):

* **Grouping.** One section per segment name (``upper``, ``middle``, ``lower``) over every leg,
  the usual practice for identical legs (``grouping="leg"`` sizes each leg's segments apart).
* **Design variable.** The outer diameter ``D`` of a round tube of the given material, continuous
  within ``diameter_range_m`` (default 2 to 100 mm: 2 mm is about the smallest drawn tube, 100 mm
  far above any leg of a robot this size), with the wall a fixed ratio ``D/t`` (the segment's
  own ratio where its section is a tube, else :data:`WALL_RATIO` = 10, the shipped hexapod's
  femur 20 x 2 mm) or a fixed thickness ``wall_m``; or, with a catalogue, the lightest of its
  sizes (least area; the larger diameter among equal areas).
* **Segments without a section by shape** (given by stiffnesses only, like the hexapod's coxa)
  are kept as given and reported as having no section.
* **Masses.** Kept as given by default (a leg's mass is mostly motors and brackets); with
  ``mass_from_section`` the sized segments become ``mass: from_section`` (density x area x
  length, centre of mass at mid-length), so they feed back into the weight.
* **Stress.** At fixed forces the von Mises stress of a tube of fixed ``D/t`` (or fixed wall)
  falls monotonically as ``D`` grows, so per group Brent's method finds the ``D`` whose least
  safety factor over the group's rows (stances x legs x five stations) is ``S (1 + band / 2)``;
  the lower bound where even it is safer. A group that stays below ``S`` at the upper bound (or
  at the catalogue's strongest size) makes the sizing infeasible (:class:`InfeasibleError`,
  naming the segment and the best safety factor reached).
* **Deflection.** The norm of each support foot's displacement relative to its hip from the
  legs' compliance (the ``leg_m`` of :mod:`legforce.beams.deflections`; terrain springs not
  counted). When it exceeds ``D``, every sized group's diameter is scaled by one common factor
  (each capped at the upper bound), the least that meets ``D (1 - band / 2)``: a heuristic, not a
  minimum-mass optimum; with a catalogue, one size up at a time for the group whose step removes
  the most deflection per kilogram added.
* **Fixed point.** The flexibility method's forces depend on the stiffnesses and the weight on
  the masses: size, rebuild the robot, re-solve every stance, size again, until the diameters
  change by less than ``tolerance`` (relative; a catalogue: the same sizes) and the robot of the
  last solve meets ``S`` (and ``D``) under its own forces. That robot is the result, so its
  safety factors are those of an independent re-solve; the critical group lands within ``band``
  of ``S`` (unless every group sits at the lower bound or is governed by deflection).

The stances are placed once, with the input robot: sections and masses do not change the
kinematics (a gait's body-shift plan stays that of the input robot's centre of mass).
"""

from __future__ import annotations

import copy
import dataclasses
import logging
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from legforce.beams.frame_buckling import FrameBuckling, frame_buckling, load_point
from legforce.beams.internal import segment_forces
from legforce.beams.modes import NOT_CHECKED, mode_safeties
from legforce.beams.structure import build_structure
from legforce.core.errors import AnalysisError, InfeasibleError, InputError, LegforceError
from legforce.core.io import finite_or_none
from legforce.core.roots import bracketed_root
from legforce.design.sizing_core import (
    _SECTION_KEYS,
    DIAMETER_RANGE_M,
    WALL_RATIO,
    SizingOptions,
    SizingStance,
    StanceFrame,
    _bounds,
    _deflections,
    _Evaluation,
    _flex_of,
    _flexibilities,
    _flexibility_basis,
    _Foot,
    _Group,
    _Member,
    _min_safety,
    _Rows,
    _rows,
    _rule_text,
    _safeties,
    _sizes,
    _tube_of,
    _worst,
)
from legforce.design.sizing_deflection import _deflection_size
from legforce.design.sizing_frame import frame_size, frame_verified
from legforce.robot.model import RobotModel
from legforce.sections.catalogue import TubeSize
from legforce.sections.shapes import Section

__all__ = [
    "DIAMETER_RANGE_M",
    "WALL_RATIO",
    "SegmentSizing",
    "SizingOptions",
    "SizingResult",
    "SizingStance",
    "size_robot",
    "sized_document",
]

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class SegmentSizing:
    """The sizing of one group (a segment name, or one leg's segment).

    Attributes
    ----------
    key, segment, feet
        The group (``middle`` or ``LF.middle``), its segment name and the legs it covers.
    sized
        Whether it was sized (``False``: no section by shape, kept as given).
    section_before, section_after
        ``{shape, dimensions_m}`` (``None`` without a section by shape).
    material_before, material_after
        Material names (``None`` without a section).
    mass_before_kg, mass_after_kg
        Mass of the group's segments in the robot, summed over its legs [kg].
    tube_mass_before_kg, tube_mass_after_kg
        Density x area x length of the group's sections, summed [kg] (``None`` without one).
    safety_before, safety_after
        Least safety factor over every stance, of the input robot and of the sized robot [-].
    critical
        Where the sized robot's least safety factor is: stance, foot and station ``s_m`` [m].
    governed_by
        ``stress``, ``lower bound``, ``deflection``, ``unloaded`` (no leg of the group in
        support in any stance: the lightest size) or ``no section``.
    rule
        How its tube was chosen: ``D/t 10``, ``wall 1 mm`` or ``catalogue`` (``None``: kept).
    compression_N
        The sized group's largest axial compression over every stance [N] (``None`` where not
        sized).
    modes
        The sized robot's least safety factor of the group in each mode of
        :mod:`legforce.beams.modes` over every stance (``None``: unchecked for the section;
        ``None`` as a whole: not sized or never in support), ``frame_buckling`` the least
        factor of the frames it stands in.
    governing_mode
        The mode of the least of them (``safety_after`` is its factor).
    wall_m, min_wall_m
        The sized tube's wall and the least wall [m].
    """

    key: str
    segment: str
    feet: tuple[str, ...]
    sized: bool
    section_before: dict[str, object] | None
    section_after: dict[str, object] | None
    material_before: str | None
    material_after: str | None
    mass_before_kg: float
    mass_after_kg: float
    tube_mass_before_kg: float | None
    tube_mass_after_kg: float | None
    safety_before: float | None
    safety_after: float | None
    critical: dict[str, object] | None
    governed_by: str
    rule: str | None
    compression_N: float | None = None
    modes: dict[str, float | None] | None = None
    governing_mode: str | None = None
    wall_m: float | None = None
    min_wall_m: float | None = None

    def to_dict(self) -> dict[str, object]:
        return dataclasses.asdict(self) | {"feet": list(self.feet)}


@dataclass(frozen=True)
class SizingResult:
    """The sized robot and the report of :func:`size_robot`.

    Attributes
    ----------
    document
        The sized robot description (a mapping, as YAML would give it).
    robot
        The sized robot (the one of the last solve).
    segments
        Every group's sizing.
    iterations
        Solves of a sized robot until the fixed point (the input robot's solve not counted).
    history
        Per iteration: the diameters [m] (or catalogue sizes) and the least safety factors.
    mass_before_kg, mass_after_kg
        Total robot mass of the input and of the sized robot (Pinocchio) [kg].
    stances, failed
        The stances solved, and those that failed (label -> reason).
    deflection
        The sized robot's largest support-foot deflection: ``{max_m, stance, foot, limit_m}``.
    """

    document: dict[str, object]
    robot: RobotModel
    segments: tuple[SegmentSizing, ...]
    iterations: int
    history: list[dict[str, object]]
    mass_before_kg: float
    mass_after_kg: float
    stances: tuple[str, ...]
    failed: dict[str, str]
    deflection: dict[str, object] | None
    rules: dict[str, object]
    frame_buckling: list[dict[str, object]] = field(default_factory=list)

    def to_dict(self) -> dict[str, object]:
        return {
            "robot": self.robot.name,
            "units": {
                "mass_kg": "kg",
                "dimensions_m": "m",
                "s_m": "m",
                "safety": "-",
                "deflection": "m",
            },
            "rules": self.rules,
            "iterations": self.iterations,
            "converged": True,
            "mass_before_kg": self.mass_before_kg,
            "mass_after_kg": self.mass_after_kg,
            "segments": [s.to_dict() for s in self.segments],
            "deflection": self.deflection,
            "frame_buckling": self.frame_buckling,
            "not_checked": NOT_CHECKED,
            "stances": {"solved": list(self.stances), "failed": self.failed},
            "history": self.history,
        }


def _groups(robot: RobotModel, options: SizingOptions) -> list[_Group]:
    """The groups of the modular robot's segments (module notes: grouping, no section)."""
    from legforce.robot.spec import ModularRobotSpec, segment_ends

    spec = robot.spec
    if not isinstance(spec, ModularRobotSpec):
        raise InputError(
            f"robot {robot.name}: sizing needs a modular description (kind: modular); a URDF "
            "robot's masses live in its URDF"
        )
    groups: dict[str, _Group] = {}
    for k, leg in enumerate(spec.legs):
        for j, (joint, segment) in enumerate(zip(leg.joints, leg.segments, strict=True)):
            start, end = segment_ends(joint, spec.angle(joint.alpha))
            if j == len(leg.joints) - 1:
                end = np.asarray(leg.foot, dtype=float)
            member = _Member(k, j, leg.name, segment.name, float(np.linalg.norm(end - start)))
            key = segment.name if options.grouping == "name" else f"{leg.name}.{segment.name}"
            group = groups.setdefault(key, _Group(key, [], True))
            group.members.append(member)
            group.sized = group.sized and segment.beam_section() is not None
    for group in groups.values():
        if group.sized and options.wall_m is None:
            group.wall_ratio = options.wall_ratio or _own_ratio(spec, group)
    return list(groups.values())


def _own_ratio(spec, group: _Group) -> float:
    """The group's own D/t where its sections are tubes (the first member's), else
    :data:`WALL_RATIO`."""
    first = group.members[0]
    section = spec.legs[first.leg].segments[first.index].beam_section()
    if section is not None and section.shape == "tube":
        return float(section.dimensions["outer_diameter"] / section.dimensions["wall"])
    return WALL_RATIO


def sized_document(
    document: dict[str, object],
    groups: list[_Group],
    design: dict[str, TubeSize],
    options: SizingOptions,
) -> dict[str, object]:
    """A copy of ``document`` with every sized segment a tube of ``design`` and the material
    (its mass ``from_section`` with ``options.mass_from_section``, or already so)."""
    out = copy.deepcopy(document)
    legs = out["legs"]
    assert isinstance(legs, list)
    for leg in legs:  # no list or mapping shared between legs (YAML aliases)
        leg["segments"] = [copy.deepcopy(s) for s in leg["segments"]]
    for group in groups:
        if not group.sized:
            continue
        size = design[group.key]
        for m in group.members:
            old = legs[m.leg]["segments"][m.index]
            new = {k: v for k, v in old.items() if k not in _SECTION_KEYS}
            if options.mass_from_section or old.get("mass") == "from_section":
                new = {k: v for k, v in new.items() if k not in ("com", "inertia")}
                new["mass"] = "from_section"
            new["section"] = {
                "shape": "tube",
                "outer_diameter": float(size.outer_diameter_m),
                "wall": float(size.wall_m),
            }
            new["material"] = options.material.name
            legs[m.leg]["segments"][m.index] = new
    return out


def _evaluate(
    robot: RobotModel,
    stances: list[SizingStance],
    options: SizingOptions,
    key_of: dict[tuple[str, str], str],
    sized: set[str],
) -> _Evaluation:
    """Solve every stance with ``robot``; each group's internal forces and each support foot's
    deflection basis."""
    from legforce.forces import solve

    opts = dict(options.solve_options)
    terrain = opts.pop("terrain_compliance", None)
    rows: dict[str, list] = {}
    feet: list[_Foot] = []
    failed: dict[str, str] = {}
    frames: list[StanceFrame] = []
    buckling: dict[str, FrameBuckling] = {}
    solved = 0
    for stance in stances:
        placement = dataclasses.replace(stance.placement, robot=robot)
        try:
            structure = build_structure(placement, terrain)  # type: ignore[arg-type]
            solution = solve(placement, options.method, structure=structure,
                             **opts, **stance.solve_options())  # type: ignore[arg-type]  # fmt: skip
        except LegforceError as exc:
            failed[stance.label] = str(exc)
            continue
        solved += 1
        forces = {k: stance.load_factor * f for k, f in solution.forces_world_by_foot.items()}
        frame = StanceFrame(
            stance.label,
            structure,
            np.array([forces[leg.foot] for leg in structure.legs]),
            load_point(solution.load),
        )
        try:
            buckling[stance.label] = frame_buckling(structure, frame.forces_world, frame.load_point)
        except LegforceError as exc:  # a mechanism: the force method would have failed too
            failed[stance.label] = str(exc)
            solved -= 1
            continue
        frames.append(frame)
        for leg in structure.legs:
            force = np.asarray(forces[leg.foot], dtype=float)
            fixed, basis = np.zeros(3), {}
            for seg in leg.segments:
                key = key_of[(leg.foot, seg.name)]
                sf = segment_forces(leg.foot, seg, leg.foot_point, force)
                rows.setdefault(key, []).append((stance.label, leg.foot, sf.s_m, sf.resultants))
                vectors = _flexibility_basis(seg, leg.foot_point) @ force  # (4, 3)
                if key in sized:
                    basis[key] = basis.get(key, 0.0) + vectors
                else:
                    fixed = fixed + _flexibilities(seg.EI_y, seg.EI_z, seg.GI_x, seg.EA) @ vectors
            feet.append(_Foot(stance.label, leg.foot, fixed, basis))
    if not solved:
        reasons = "; ".join(f"{k}: {v}" for k, v in list(failed.items())[:3])
        raise AnalysisError(f"sizing: no stance could be solved ({reasons})")
    stacked = {}
    for key, items in rows.items():
        stacked[key] = _Rows(
            np.vstack([r for *_, r in items]),
            tuple(label for label, _, s, _ in items for _ in s),
            tuple(foot for _, foot, s, _ in items for _ in s),
            np.concatenate([s for _, _, s, _ in items]),
            np.array([buckling[label].factor for label, _, s, _ in items for _ in s]),
        )
    return _Evaluation(stacked, feet, failed, robot.mass, solved, frames, buckling)


def _infeasible(group: _Group, best: float, where: tuple[str, str], options: SizingOptions,
                size: TubeSize) -> InfeasibleError:  # fmt: skip
    if options.catalogue is not None:
        scope = f"no catalogue size ({len(_sizes(options))} sizes of wall >= the least wall)"
    else:
        lo, hi = _bounds(options, group)
        scope = f"no tube of D {lo * 1e3:g}-{hi * 1e3:g} mm ({_rule_text(group, options)})"
    return InfeasibleError(
        f"infeasible sizing: segment {group.key}: {scope} reaches safety factor "
        f"{options.safety:g} in yield (second order) and local wall buckling"
        f"; the best is {best:.4g} (D {size.outer_diameter_m * 1e3:.4g} mm x "
        f"{size.wall_m * 1e3:.4g} mm, {where[0]}, foot {where[1]}; a stronger material, a "
        "larger --diameter-range or a lower --safety)"
    )


#: the stress step's frame factor: first order (the frame step amplifies the moments)
FIRST = np.inf


def _stress_size(group: _Group, rows: _Rows, options: SizingOptions) -> tuple[TubeSize, str]:
    """The lightest tube of ``group`` that meets the safety factor at these forces, and what
    governs it (``stress`` or ``lower bound``)."""
    S, material = options.safety, options.material
    if options.catalogue is not None and not len(rows.resultants):
        return _sizes(options)[0], "unloaded"
    if options.catalogue is not None:
        for size in _sizes(options):
            if _min_safety(size.section(), material, rows, FIRST) >= S:
                return size, "stress"
        strongest = max(
            _sizes(options), key=lambda s: _min_safety(s.section(), material, rows, FIRST)
        )
        best, where = _worst(strongest.section(), options, rows, FIRST)
        raise _infeasible(group, best, where, options, strongest)
    lo, hi = _bounds(options, group)
    floor = "least wall" if lo > _bounds(options)[0] else "lower bound"
    if not len(rows.resultants):  # no leg of the group supports in any stance
        return _tube_of(group, lo, options), "unloaded"
    target = S * (1 + options.band / 2)

    def margin(D: float) -> float:  # first order: the frame step amplifies (sizing_frame)
        return _min_safety(_tube_of(group, D, options).section(), material, rows, FIRST) - target

    if margin(lo) >= 0:
        return _tube_of(group, lo, options), floor
    top = _tube_of(group, hi, options)
    best, where = _worst(top.section(), options, rows, FIRST)
    if best < S:
        raise _infeasible(group, best, where, options, top)
    if best < target:
        return top, "stress"
    D = bracketed_root(margin, lo, hi, xtol=1e-12 * hi, rtol=1e-12)
    return _tube_of(group, float(D), options), "stress"


def _resize(
    groups: list[_Group],
    evaluation: _Evaluation,
    options: SizingOptions,
    key_of: dict[tuple[str, str], str],
) -> tuple[dict[str, TubeSize], dict[str, str]]:
    """The next design from this evaluation's forces: each section on its own (yield with the
    evaluation's second-order moments, local walls), then the feet's deflection, then the
    frame's and the members' buckling (:mod:`legforce.design.sizing_frame`)."""
    design, governed = {}, {}
    for group in groups:
        if group.sized:
            design[group.key], governed[group.key] = _stress_size(
                group, _rows(evaluation, group.key), options
            )
    design = _deflection_size(groups, design, governed, evaluation, options)
    design = frame_size(groups, design, governed, evaluation, options, key_of)
    return design, governed


def _changed(old: dict[str, TubeSize] | None, new: dict[str, TubeSize], tolerance: float) -> float:
    """Largest relative change of a diameter or wall between two designs (inf: no old one)."""
    if old is None:
        return float("inf")
    change = 0.0
    for key, size in new.items():
        before = old[key]
        change = max(
            change,
            abs(size.outer_diameter_m / before.outer_diameter_m - 1),
            abs(size.wall_m / before.wall_m - 1),
        )
    return change


def _verified(groups: list[_Group], evaluation: _Evaluation, design: dict[str, TubeSize],
              options: SizingOptions) -> bool:  # fmt: skip
    """The design meets the safety factor in every mode (yield with second-order moments, local
    walls, the least wall, the frame's and the members' buckling) and the deflection limit,
    under its own robot's forces and buckling factors."""
    if not frame_verified(groups, design, evaluation, options):
        return False
    if any(s.wall_m < options.min_wall_m * (1 - 1e-12) for s in design.values()):
        return False
    for group in groups:
        if group.sized:
            section = design[group.key].section()
            if (
                _min_safety(section, options.material, _rows(evaluation, group.key))
                < options.safety
            ):
                return False
    if options.max_deflection_m is not None:
        worst, _ = _deflections(evaluation, _flex_of(design, options.material))
        return worst <= options.max_deflection_m * (1 + 1e-9)
    return True


def size_robot(
    document: dict[str, object],
    stances: list[SizingStance],
    options: SizingOptions,
    source: str = "<robot>",
    source_dir: Path | None = None,
) -> SizingResult:
    """Size the legs of the robot ``document`` (a modular description as parsed from YAML) for
    every stance of ``stances`` (placed with that robot): module notes.

    Raises
    ------
    InfeasibleError
        A segment reaches the safety factor (or the feet the deflection limit) with no section
        within the bounds or the catalogue: names it and the best value reached.
    AnalysisError
        No stance could be solved, or the fixed point was not reached in ``max_iterations``.
    InputError
        The robot is not a modular description, or a rebuilt description is invalid.
    """
    from legforce.robot.load import robot_from_dict

    if not stances:
        raise InputError("sizing needs at least one stance")
    robot = robot_from_dict(document, source, source_dir)
    groups = _groups(robot, options)
    if not any(g.sized for g in groups):
        raise InputError(
            f"robot {robot.name}: no segment has a section by shape (section + material) to size"
        )
    key_of = {(m.foot, m.name): g.key for g in groups for m in g.members}
    sized_keys = {g.key for g in groups if g.sized}
    before = _evaluate(robot, stances, options, key_of, set())
    stances = [s for s in stances if s.label not in before.failed]
    evaluation, design, governed = before, None, {}
    history: list[dict[str, object]] = []
    for iteration in range(1, options.max_iterations + 1):
        new, new_governed = _resize(groups, evaluation, options, key_of)
        converged = (
            design is not None
            and _changed(design, new, options.tolerance) < options.tolerance
            and _verified(groups, evaluation, design, options)
        )
        if converged:
            assert design is not None
            return _result(document, robot, groups, design, governed, before, evaluation,
                           options, iteration - 1, history)  # fmt: skip
        design, governed = new, new_governed
        current = sized_document(document, groups, design, options)
        robot = robot_from_dict(current, f"{source} (sized, iteration {iteration})", source_dir)
        evaluation = _evaluate(robot, stances, options, key_of, sized_keys)
        history.append(_history_row(iteration, groups, design, evaluation, options))
        log.info("sizing iteration %d: %s", iteration, history[-1]["least_safety"])
    raise AnalysisError(
        f"sizing did not converge in {options.max_iterations} iterations (the diameters still "
        f"change by {_changed(design, _resize(groups, evaluation, options, key_of)[0], 0):.2g}); "
        "a catalogue choice may alternate between two sizes"
    )


def _history_row(iteration: int, groups: list[_Group], design: dict[str, TubeSize],
                 evaluation: _Evaluation, options: SizingOptions) -> dict[str, object]:  # fmt: skip
    return {
        "iteration": iteration,
        "outer_diameter_m": {k: s.outer_diameter_m for k, s in design.items()},
        "wall_m": {k: s.wall_m for k, s in design.items()},
        "least_safety": {
            g.key: finite_or_none(
                _min_safety(design[g.key].section(), options.material, _rows(evaluation, g.key))
            )
            for g in groups
            if g.sized
        },
        "mass_kg": evaluation.mass_kg,
    }


def _section_dict(section: Section | None) -> dict[str, object] | None:
    if section is None:
        return None
    return {"shape": section.shape, "dimensions_m": dict(section.dimensions)}


def _result(
    document: dict[str, object],
    robot: RobotModel,
    groups: list[_Group],
    design: dict[str, TubeSize],
    governed: dict[str, str],
    before: _Evaluation,
    after: _Evaluation,
    options: SizingOptions,
    iterations: int,
    history: list[dict[str, object]],
) -> SizingResult:
    from legforce.robot.load import robot_from_dict

    input_robot = robot_from_dict(document, "<input>")
    segments = []
    for group in groups:
        segments.append(_group_result(group, input_robot, robot, design, governed, before, after,
                                      options))  # fmt: skip
    deflection = None
    if after.feet:
        worst, foot = _deflections(after, _flex_of(design, options.material))
        deflection = {
            "max_m": worst,
            "stance": None if foot is None else foot.stance,
            "foot": None if foot is None else foot.foot,
            "limit_m": options.max_deflection_m,
        }
    failed = dict(before.failed) | after.failed
    rules = {
        "safety": options.safety,
        "max_deflection_m": options.max_deflection_m,
        "material": options.material.name,
        "shape": "tube",
        "method": options.method,
        "grouping": "one section per segment name" if options.grouping == "name" else "per leg",
        "wall": "catalogue" if options.catalogue is not None else (
            f"fixed thickness {options.wall_m} m" if options.wall_m is not None
            else "fixed D/t (each segment's rule)"),
        "diameter_range_m": None if options.catalogue else list(_bounds(options)),
        "catalogue_sizes": None if options.catalogue is None else len(options.catalogue),
        "masses": "from_section" if options.mass_from_section else "kept as given",
        "safety_band": options.band,
        "min_wall_m": options.min_wall_m,
        "modes": "yield (von Mises, second-order moments, AISC 360-16 App. 8), member buckling "
        "(Johnson parabola on the frame's effective length), local wall buckling (NASA SP-8007 "
        "round tubes, plate k = 4 rectangular), frame buckling (linear eigenvalue), least wall",
        "diameter_tolerance": options.tolerance,
    }  # fmt: skip
    return SizingResult(
        document=sized_document(document, groups, design, options),
        robot=robot,
        segments=tuple(segments),
        iterations=iterations,
        history=history,
        mass_before_kg=input_robot.mass,
        mass_after_kg=robot.mass,
        stances=tuple(dict.fromkeys(f.stance for f in after.feet)),
        failed=failed,
        deflection=deflection,
        frame_buckling=[
            {"stance": label, "factor": finite_or_none(b.factor), "mode": b.location()}
            for label, b in after.buckling.items()
        ],
        rules=rules,
    )


def _group_result(
    group: _Group,
    input_robot: RobotModel,
    robot: RobotModel,
    design: dict[str, TubeSize],
    governed: dict[str, str],
    before: _Evaluation,
    after: _Evaluation,
    options: SizingOptions,
) -> SegmentSizing:
    old_specs = [input_robot.spec.legs[m.leg].segments[m.index] for m in group.members]
    new_specs = [robot.spec.legs[m.leg].segments[m.index] for m in group.members]
    first = old_specs[0]
    section, material = first.beam_section(), first.beam_material()
    tube_before = None
    if group.sized:
        tube_before = sum(
            s.beam_material().density_kg_m3 * s.beam_section().A_m2 * m.length_m
            for s, m in zip(old_specs, group.members, strict=True)
        )
    safety_before = safety_after = critical = None
    section_after = tube_after = compression = modes = governing = None
    if group.sized:
        safety_before = _min_safety(section, material, _rows(before, group.key))
        size = design[group.key]
        rows = _rows(after, group.key)
        safeties = _safeties(size.section(), options.material, rows)
        k = int(np.argmin(safeties))
        safety_after = float(safeties[k])
        if rows.stance:
            critical = {"stance": rows.stance[k], "foot": rows.foot[k], "s_m": float(rows.s_m[k])}
        section_after = _section_dict(size.section())
        length = sum(m.length_m for m in group.members)
        tube_after = options.material.density_kg_m3 * size.area_m2 * length
        compression = max(0.0, -float(rows.resultants[:, 0].min())) if rows.stance else 0.0
        if rows.stance:
            found = mode_safeties(size.section(), options.material, rows.resultants,
                                  rows.factors(), options.min_wall_m)  # fmt: skip
            governing, safety_after = found.governing
            modes = {k: finite_or_none(v) for k, v in found.by_mode.items()}
    return SegmentSizing(
        key=group.key,
        segment=group.members[0].name,
        feet=tuple(m.foot for m in group.members),
        sized=group.sized,
        section_before=_section_dict(section),
        section_after=section_after,
        material_before=None if material is None else material.name,
        material_after=options.material.name if group.sized else None,
        mass_before_kg=float(sum(s.body().mass for s in old_specs)),
        mass_after_kg=float(sum(s.body().mass for s in new_specs)),
        tube_mass_before_kg=tube_before,
        tube_mass_after_kg=tube_after,
        safety_before=finite_or_none(safety_before),
        safety_after=finite_or_none(safety_after),
        critical=critical,
        governed_by=governed.get(group.key, "no section") if group.sized else "no section",
        rule=_rule_text(group, options) if group.sized else None,
        compression_N=compression,
        modes=modes,
        governing_mode=governing,
        wall_m=design[group.key].wall_m if group.sized else None,
        min_wall_m=options.min_wall_m if group.sized else None,
    )
