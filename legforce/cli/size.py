"""``size``: the lightest round tube per leg segment for a safety factor (issue 11, part 6).

Stances: the placed stance of ``solve`` (its placement options), every instant of a gait
(``--gait`` and the options of ``legforce gait``), or a stances file (``--stances FILE.json``)::

    {"stances": [{"name": "centre"}, {"name": "high", "base_height": 0.14},
                 {"name": "tripod", "support": ["LF", "RM", "LH"], "at": [0.02, 0]}]}

each entry with any of ``name``, ``at [x, y]`` [m], ``yaw`` [deg], ``base_height`` [m],
``support`` (feet), ``keep_joints`` and ``joints {NAME: deg}``, the options of ``legforce
solve``; the command line's load and solver options apply to every stance. The rules of the
sizing are in :mod:`legforce.design.sizing`.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable
from pathlib import Path

from legforce.cli.common import (
    UsageError,
    finite_float,
    guard_folder,
    load_terrain_arg,
    log,
    solve_options,
    stance_from_args,
)
from legforce.cli.numbers import (
    DIAMETER_MAX_M,
    DIAMETER_MIN_M,
    ROBOT_LENGTH,
    SAFETY_MAX,
    WALL_MIN_M,
    WALL_RATIO_MAX,
    Bound,
    Numeric,
    checked_text,
    parse_numbers,
    usage_error,
)
from legforce.core.text import file_stem, markdown_text
from legforce.forces.methods import METHODS

#: the files ``size`` writes into its folder (the robot file named after the robot)
SIZE_FILES = ("*_sized.yaml", "sizing.md", "sizing.json")


def _load_robot_document(arg: str) -> tuple[dict, str, Path]:
    """The robot description as parsed (a mapping), its source label and folder."""
    from legforce.cli.common import _read_stdin
    from legforce.core.description import load_yaml, load_yaml_text
    from legforce.core.library import resolve

    if arg == "-":
        return load_yaml_text(_read_stdin(), "<stdin>"), "<stdin>", Path.cwd()
    path = resolve(arg, "robots")
    return load_yaml(path, what="the robot description"), str(path), path.parent


def _placed_stances(args: argparse.Namespace, robot, surface) -> tuple[list, dict[str, str]]:
    """The stances to size for, and those that could not be placed (label -> reason)."""
    from legforce.cli.stances_file import read_stances
    from legforce.core.errors import PlacementError
    from legforce.design.sizing import SizingStance

    if args.stances is not None:
        stances, failed = [], {}
        for k, entry in enumerate(read_stances(args.stances).stances):
            label = entry.name or f"stances[{k}]"
            options = argparse.Namespace(
                at=",".join(repr(v) for v in entry.at),
                yaw=entry.yaw,
                base_height=entry.base_height,
                support=None if entry.support is None else ",".join(entry.support),
                keep_joints=entry.keep_joints,
                joints=None
                if entry.joints is None
                else ",".join(f"{n}={v!r}" for n, v in entry.joints.items()),
                terrain=args.terrain,
            )
            try:
                stances.append(SizingStance(label, stance_from_args(options, robot, surface)))
            except PlacementError as exc:
                failed[label] = str(exc)
        return stances, failed
    if args.gait is not None:
        from legforce.cli.gait import gait_stances

        return gait_stances(args, robot, surface)
    return [SizingStance("stance", stance_from_args(args, robot, surface))], {}


def _envelope_stances(args: argparse.Namespace, stances: list) -> tuple[list, dict]:
    """Every case of the envelope of ``stances`` (``--envelope``:
    legforce.design.design_envelope), as
    sizing stances, and the ranges."""
    from legforce.cli.envelope import envelope_options
    from legforce.design.design_envelope import envelope_cases
    from legforce.design.sizing import SizingStance

    if args.load is not None or args.foothold_error:
        raise UsageError("--envelope: its --payload and --foothold-tolerance replace --load and "
                         "--foothold-error")  # fmt: skip
    options = envelope_options(args)
    cases = envelope_cases([(s.label, s.placement) for s in stances], options)
    ranges = {
        "foothold_tolerance_m": list(options.foothold_tolerance_m),
        "payload": None if options.payload is None else {
            "force_N": options.payload.force.tolist(), "point_m": options.payload.point.tolist()},
        "dynamic_factor": options.dynamic_factor,
        "cases": len(cases),
        "note": "every vertex of the foothold box, the payload carried or not, every load times "
        "the dynamic factor; the friction range does not change the structure's forces",
    }  # fmt: skip
    return [
        SizingStance(c.label, c.placement, c.offsets_m, c.payload, c.dynamic_factor) for c in cases
    ], ranges


def _check_modes(args: argparse.Namespace) -> None:
    """``--gait`` and ``--stances`` replace the placed stance's options."""
    if args.gait is not None and args.stances is not None:
        raise UsageError("--gait and --stances: give one (or neither: the placed stance)")
    if args.gait is None and args.stances is None:
        return
    mode = "--gait" if args.gait is not None else "--stances"
    given = [
        option
        for option, value in (
            ("--support", args.support),
            ("--at", args.at),
            ("--joints", args.joints),
            ("--keep-joints", args.keep_joints or None),
            ("--yaw", args.yaw or None),
        )
        if value is not None
    ]
    if args.stances is not None and args.base_height is not None:
        given.append("--base-height")
    if given:
        raise UsageError(
            f"{', '.join(given)}: the placed stance's options do not apply with {mode} "
            "(a stances file gives them per stance)"
        )


def _options(args: argparse.Namespace):
    from legforce.design.sizing import DIAMETER_RANGE_M, SizingOptions
    from legforce.sections.catalogue import load_catalogue
    from legforce.sections.materials import material

    if args.catalogue is not None and (
        args.wall is not None or args.wall_ratio is not None or args.diameter_range is not None
    ):
        raise UsageError("--catalogue gives the sizes: no --wall, --wall-ratio or --diameter-range")
    bounds = DIAMETER_RANGE_M
    if args.diameter_range is not None:
        bounds = usage_error(parse_diameter_range, "--diameter-range", args.diameter_range)
    if args.wall is not None and args.wall >= bounds[1] / 2:
        raise UsageError(
            f"--wall {args.wall:g}: expected less than the largest outer radius (--diameter-range "
            f"MAX / 2 = {bounds[1] / 2:g} m)"
        )
    return SizingOptions(
        material=material(args.material),
        safety=args.safety,
        max_deflection_m=args.max_deflection,
        wall_ratio=args.wall_ratio,
        wall_m=args.wall,
        diameter_range_m=(float(bounds[0]), float(bounds[1])),
        catalogue=None if args.catalogue is None else load_catalogue(args.catalogue),
        grouping=args.group,
        mass_from_section=args.mass == "from-section",
        method=args.method,
        solve_options=solve_options(args),
        **({} if args.min_wall is None else {"min_wall_m": args.min_wall}),
    )


#: An outer diameter of ``--diameter-range`` [m].
DIAMETER = Bound(DIAMETER_MIN_M, DIAMETER_MAX_M, unit="m")


def parse_diameter_range(text: str) -> tuple[float, float]:
    """``MIN,MAX`` [m] (``--diameter-range``), each within :data:`DIAMETER`, MIN < MAX."""
    low, high = parse_numbers(text, ("MIN", "MAX"), (DIAMETER, DIAMETER))
    if not low < high:
        raise ValueError(f"expected MIN,MAX [m] with MIN < MAX, got {text!r}")
    return low, high


def _cmd_size(args: argparse.Namespace) -> int:
    from legforce.core.io import to_json, write_atomic
    from legforce.design.sizing import size_robot
    from legforce.robot.load import robot_from_dict

    _check_modes(args)
    if args.estimate_sections is not None:
        raise UsageError(
            "--estimate-sections: size chooses the sections itself; give the robot's "
            "segments a material and a starting section instead"
        )
    inputs = (args.robot, args.terrain, args.stances, args.catalogue)
    guard_folder(args.output, SIZE_FILES, *inputs)
    options = _options(args)
    document, source, folder = _load_robot_document(args.robot)
    robot = robot_from_dict(document, source, folder)
    surface = load_terrain_arg(args.terrain)
    started = time.perf_counter()
    stances, unplaced = _placed_stances(args, robot, surface)
    if not stances:
        from legforce.core.errors import AnalysisError

        listed = "; ".join(f"{k}: {v}" for k, v in list(unplaced.items())[:3])
        raise AnalysisError(f"no stance could be placed ({listed})")
    ranges = None
    if args.envelope:
        stances, ranges = _envelope_stances(args, stances)
    result = size_robot(document, stances, options, source, folder)
    elapsed = time.perf_counter() - started
    report = result.to_dict()
    report["terrain"] = surface.name
    report["input"] = source
    report["stances"]["failed"] = unplaced | report["stances"]["failed"]  # type: ignore[index, operator]
    report["time_s"] = elapsed
    report["envelope"] = ranges
    out = Path(args.output)
    robot_file = out / f"{file_stem(robot.name)}_sized.yaml"
    _refuse_input(robot_file, source)
    report["output"] = str(robot_file)
    write_atomic(robot_file, _robot_yaml(result.document, source, args, report))
    write_atomic(out / "sizing.json", to_json(report))
    write_atomic(out / "sizing.md", _markdown(report))
    for path in (robot_file, out / "sizing.json", out / "sizing.md"):
        log.info("wrote %s", path)
    sys.stdout.write(_table(report) + f"wrote {robot_file}, sizing.md and sizing.json\n")
    return 0


def _refuse_input(target: Path, source: str) -> None:
    if source != "<stdin>" and target.resolve() == Path(source).resolve():
        raise UsageError(f"-o: refusing to overwrite the input robot file {source}")


def _robot_yaml(document: dict, source: str, args: argparse.Namespace, report: dict) -> str:
    import yaml

    class _NoAliases(yaml.SafeDumper):
        """Every mapping and list written out in full (no YAML anchors)."""

        def ignore_aliases(self, data: object) -> bool:
            return True

    doc = dict(document)
    note = (
        f"Legs sized by legforce size for safety {args.safety:g} "
        f"({report['rules']['material']} tubes) from {Path(source).name}."
    )
    doc["provenance"] = f"{doc.get('provenance', '')} {note}".strip()
    header = (
        f"# Written by `legforce size` from {Path(source).name}: every sized segment is a round "
        f"tube\n# of {report['rules']['material']} (outer diameter and wall [m]); the other "
        "numbers are the input's.\n"
        f"# Safety factor >= {args.safety:g} over {len(report['stances']['solved'])} stance(s); "
        "sizing.md and sizing.json beside this file say how.\n"
    )
    body = yaml.dump(
        doc,
        Dumper=_NoAliases,
        sort_keys=False,
        width=100,
        allow_unicode=True,
        default_flow_style=None,
    )
    return header + body


def _mm(section: dict | None) -> str:
    if section is None:
        return "no section"
    dims = section["dimensions_m"]
    if section["shape"] == "tube":
        return f"tube {1e3 * dims['outer_diameter']:.3f} x {1e3 * dims['wall']:.3f}"
    return section["shape"]


def _num(value: float | None, fmt: str = ".3f") -> str:
    return "-" if value is None else format(value, fmt)


def _plain(text: object) -> str:
    return str(text)


def _rows(report: dict, text: Callable[[object], str] = _plain) -> list[list[str]]:
    """The table's rows; ``text`` writes each name (the robot's, a stance's: user text)."""
    rows = []
    for seg in report["segments"]:
        crit = seg["critical"]
        where = (
            "-"
            if crit is None
            else f"{text(crit['stance'])}, {text(crit['foot'])}, s {crit['s_m']:.3f}"
        )
        rows.append(
            [
                text(seg["key"]),
                _mm(seg["section_before"]),
                _mm(seg["section_after"]) if seg["sized"] else "kept",
                seg["rule"] or "-",
                f"{_num(seg['tube_mass_before_kg'], '.4f')} -> "
                f"{_num(seg['tube_mass_after_kg'], '.4f')}",
                f"{seg['mass_before_kg']:.4f} -> {seg['mass_after_kg']:.4f}",
                f"{_num(seg['safety_before'])} -> {_num(seg['safety_after'])}",
                (seg["governing_mode"] or "-").replace("_", " "),
                seg["governed_by"],
                where,
            ]
        )
    return rows


_HEADER = [
    "segment",
    "section before",
    "section after [mm]",
    "rule",
    "tube mass, all legs [kg]",
    "segment mass, all legs [kg]",
    "safety [-]",
    "governing mode",
    "governed by",
    "critical (stance, foot, s [m])",
]


def _summary(report: dict, text: Callable[[object], str] = _plain) -> list[str]:
    """The summary lines; ``text`` writes each name (user text)."""
    rules = report["rules"]
    solved, failed = report["stances"]["solved"], report["stances"]["failed"]
    limit = rules["max_deflection_m"]
    lines = [
        f"{text(report['robot'])} on {text(report['terrain'])}: {len(solved)} stance(s)"
        + (f" ({len(failed)} failed, listed in sizing.json)" if failed else "")
        + f", {rules['method']} method, {text(rules['material'])} tubes, "
        f"safety >= {rules['safety']:g}"
        + ("" if limit is None else f", foot deflection <= {1e3 * limit:g} mm"),
        f"converged after {report['iterations']} iteration(s) in {report['time_s']:.2f} s; robot "
        f"mass {report['mass_before_kg']:.4f} -> {report['mass_after_kg']:.4f} kg "
        f"(segment masses {rules['masses']}); {rules['grouping']}",
    ]
    deflection = report["deflection"]
    if deflection is not None:
        lines.append(
            f"largest support-foot deflection relative to its hip {1e3 * deflection['max_m']:.4f} "
            f"mm ({text(deflection['stance'])}, foot {text(deflection['foot'])})"
        )
    return lines


#: the modes of the sizing's table (legforce.beams.modes.MODES)
MODE_NAMES = ("yield", "yield_2nd_order", "member_buckling", "local_wall", "frame_buckling")


def _frame_lines(report: dict, text: Callable[[object], str] = _plain) -> list[str]:
    """The leg frame's least buckling factor, where its mode bends, and what is not checked."""
    frames = [b for b in report["frame_buckling"] if b["factor"] is not None]
    lines = []
    if frames:
        least = min(frames, key=lambda b: b["factor"])
        lines.append(
            f"leg frame buckling factor {least['factor']:.4g} [-] at least "
            f"({text(least['stance'])}; the mode bends {text(least['mode'])}), >= safety "
            f"{report['rules']['safety']:g}"
        )
    else:
        lines.append("leg frame buckling: no stance compresses its legs")
    lines.append(f"checked: {report['rules']['modes']}; not checked: {report['not_checked']}")
    return lines


def _table(report: dict) -> str:
    rows = [_HEADER, *_rows(report)]
    widths = [max(len(r[k]) for r in rows) for k in range(len(_HEADER))]
    lines = [*_summary(report), *_frame_lines(report), ""]
    for row in rows:
        lines.append("  ".join(c.ljust(w) for c, w in zip(row, widths, strict=True)).rstrip())
    return "\n".join(lines) + "\n"


def _markdown(report: dict) -> str:
    md = markdown_text
    rules = {**report["rules"], "material": md(report["rules"]["material"])}
    lines = [f"# Leg sizing: {md(report['robot'])}", ""]
    lines += [*(f"{s}  " for s in _summary(report, md)), ""]
    lines += [
        "| " + " | ".join(_HEADER) + " |",
        "|" + "---|" * len(_HEADER),
        *("| " + " | ".join(r) + " |" for r in _rows(report, md)),
        "",
        "Rules: " + "; ".join(f"{k} {v}" for k, v in rules.items() if v is not None) + ".",
        "Tube mass: density x area x length of the sections; segment mass: the robot's "
        "segments (kept as given unless from_section). Safety before: the least over every "
        "stance, leg and station of yield (von Mises, moments amplified by the input robot's "
        "frame buckling factors) and local wall buckling, of the input robot under its own "
        "forces; after: the sized robot's least safety factor over every mode below (the "
        "governing mode), under its own forces and frame buckling factors.",
    ]
    lines += ["", "## Failure modes", "", *(f"* {n}" for n in _frame_lines(report, md))]
    lines += ["", "| segment | " + " | ".join(f"{m} [-]" for m in MODE_NAMES) + " | wall [mm] |",
              "|---|" + "---|" * (len(MODE_NAMES) + 1)]  # fmt: skip
    for seg in report["segments"]:
        modes = seg["modes"] or {}
        wall = "-" if seg["wall_m"] is None else f"{1e3 * seg['wall_m']:.3f}"
        cells = [_num(modes.get(m), ".4g") if m in modes else "-" for m in MODE_NAMES]
        lines.append(f"| {md(seg['key'])} | " + " | ".join(cells) + f" | {wall} |")
    failed = report["stances"]["failed"]
    if failed:
        lines += ["", "## Stances that failed", ""]
        lines += [f"* {md(label)}: {md(reason)}" for label, reason in failed.items()]
    lines += ["", "## Iterations", "", "| iteration | least safety per segment [-] | mass [kg] |",
              "|---|---|---|"]  # fmt: skip
    for row in report["history"]:
        least = ", ".join(f"{md(k)} {_num(v, '.4f')}" for k, v in row["least_safety"].items())
        lines.append(f"| {row['iteration']} | {least} | {row['mass_kg']:.4f} |")
    return "\n".join(lines) + "\n"


def add_parsers(sub, stance: argparse.ArgumentParser, forces: argparse.ArgumentParser) -> None:
    """The ``size`` sub-parser."""
    from legforce.cli.envelope import add_envelope_options
    from legforce.cli.gait import add_gait_options

    p = sub.add_parser(
        "size",
        parents=[stance, forces],
        help="lightest tube per leg segment for a safety factor over every stance",
        description="Size the legs: the lightest round tube of --material per segment (one per "
        "segment name, over every leg) such that over every stance the safety factor is at "
        "least --safety (and each support foot's deflection relative to its hip at most "
        "--max-deflection), iterated to a fixed point (the forces follow the stiffnesses, the "
        "weight the masses). Stances: the placed stance (as solve), every instant of --gait "
        "(as gait), or --stances FILE.json. Writes <robot>_sized.yaml, sizing.md and "
        "sizing.json into the -o folder; exit 1 when no section can meet the safety factor.",
    )
    p.add_argument("--method", choices=list(METHODS), default="flexibility", help="force method")
    p.add_argument(
        "--material", required=True, help="shipped material of the tubes (legforce/beams)"
    )
    p.add_argument("--shape", choices=["tube"], default="tube", help="section shape")
    p.add_argument(
        "--safety",
        type=finite_float(0.0, SAFETY_MAX, high_inclusive=True),
        required=True,
        help=f"least safety factor [-], > 0 and <= {SAFETY_MAX:g}",
    )
    p.add_argument(
        "--max-deflection",
        type=ROBOT_LENGTH,
        metavar="M",
        help=f"largest support-foot deflection relative to its hip [m], "
        f"{ROBOT_LENGTH.numeric.bounds[0]} (default: no limit)",
    )
    p.add_argument(
        "--catalogue",
        metavar="FILE.yaml",
        help="choose from a catalogue of tube sizes (a YAML file, or the shipped round_tubes) "
        "(default: none, a continuous diameter)",
    )
    p.add_argument(
        "--wall-ratio",
        type=finite_float(2.0, WALL_RATIO_MAX, high_inclusive=True, example="10"),
        metavar="D/T",
        help=f"fixed outer diameter over wall, > 2 and <= {WALL_RATIO_MAX:g} (default: each "
        "segment's own where it is a tube, else 10)",
    )
    p.add_argument(
        "--wall",
        type=finite_float(
            WALL_MIN_M, DIAMETER_MAX_M / 2, low_inclusive=True, unit="m", example="0.001"
        ),
        metavar="M",
        help=f"fixed wall thickness [m], >= {WALL_MIN_M:g} and less than the largest outer "
        "radius (default: none)",
    )
    p.add_argument(
        "--min-wall",
        type=finite_float(
            WALL_MIN_M, DIAMETER_MAX_M / 2, low_inclusive=True, unit="m", example="0.0005"
        ),
        default=None,
        metavar="M",
        help=f"least wall of a sized tube [m], >= {WALL_MIN_M:g} (default 0.0005: about the "
        "thinnest drawn aluminium tube a workshop machines and joins)",
    )
    p.add_argument(
        "--diameter-range",
        type=checked_text(
            parse_diameter_range, Numeric("{},{}", ("0.002", "0.1"), (DIAMETER, DIAMETER))
        ),
        metavar="MIN,MAX",
        help=f"bounds of the outer diameter [m], each {DIAMETER}, MIN < MAX (default 0.002,0.1)",
    )
    p.add_argument(
        "--group",
        choices=["name", "leg"],
        default="name",
        help="one section per segment name over every leg, or per leg",
    )
    p.add_argument(
        "--mass",
        choices=["keep", "from-section"],
        default="keep",
        help="the sized segments' masses: kept as given, or density x area x length",
    )
    p.add_argument(
        "--gait",
        help="size over every instant of this gait (tripod, wave, swinging) with the gait "
        "options below (default: none, the placed stance)",
    )
    add_gait_options(p)
    p.add_argument(
        "--envelope",
        action="store_true",
        help="size over every case of the design envelope of the stances: each support foot "
        "anywhere within --foothold-tolerance, the --payload carried or not, every load times "
        "--dynamic-factor (see legforce envelope)",
    )
    add_envelope_options(p)
    p.add_argument(
        "--stances",
        metavar="FILE.json",
        help="size over the stances of this file (see README; default: none)",
    )
    p.add_argument("-o", "--output", required=True, help="folder for the sized robot and report")
    p.set_defaults(func=_cmd_size)
