"""``place``, ``solve``, ``compare``, ``report``, ``stability``, ``overturn``: one stance."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from legforce.cli.common import (
    UsageError,
    add_json_output,
    add_load_option,
    angle_deg,
    emit,
    guard_folder,
    guard_output,
    load_robot_arg,
    log,
    solve_options,
    stance_from_args,
)
from legforce.cli.numbers import GAIT_LENGTH, SPEED
from legforce.core.limits import OVERTURN_SWING_MAX_S
from legforce.forces.methods import METHODS

#: Files ``report`` writes into its folder (the plots' names depend on the stance).
REPORT_FILES = ("report.md", "report.json", "forces.csv", "scene.html", "*.png")


def _cmd_place(args: argparse.Namespace) -> int:
    from legforce.core.io import to_json

    guard_output(args.output, args.robot, args.terrain)
    placement = stance_from_args(args)
    if args.json or args.output:
        emit(to_json(placement.to_dict()), args.output)
    else:
        sys.stdout.write(_placement_table(placement))
    return 0


def _cmd_solve(args: argparse.Namespace) -> int:
    from legforce.core.io import to_json
    from legforce.forces import solve
    from legforce.report.stance import solution_document

    guard_output(args.output, args.robot, args.terrain)
    placement = stance_from_args(args)
    solution = solve(placement, args.method, **solve_options(args, qp=args.method == "qp"))  # type: ignore[arg-type]
    if args.json or args.output:
        emit(to_json(solution_document(placement, solution)), args.output)
        return 0
    sys.stdout.write(_solution_table(placement, solution))
    if args.modes:
        sys.stdout.write(_modes_table(placement, solution))
    return 0


def _modes_table(placement, solution) -> str:
    """``--modes``: every segment's safety factor by failure mode and the frame's buckling."""
    from legforce.beams.structure import build_structure
    from legforce.core.errors import LegforceError
    from legforce.report.structure import failure_modes_document, failure_modes_text

    try:
        document = failure_modes_document(build_structure(placement), solution)
    except LegforceError as exc:
        document = {"unavailable": str(exc)}
    return "\n" + "\n".join(failure_modes_text(document)) + "\n"


def _wrapped(text: str, indent: str = "") -> list[str]:
    """``text`` in lines of at most 100 columns (the continuation lines indented)."""
    import textwrap

    return textwrap.wrap(text, width=100, subsequent_indent=indent, break_on_hyphens=False)


def _solution_table(placement, solution) -> str:
    from legforce.report.notes import FORCE_LEGEND, force_notes
    from legforce.report.stance import format_mm

    lines = [
        f"robot {placement.robot.name} on terrain {placement.surface.name}: {solution.method}",
        f"weight {solution.load.weight_N:.3f} N, equilibrium residual "
        f"{solution.residual.relative:.2e} of the weight",
    ]
    external = solution.load.external
    if external is not None:
        lines.append(f"external load {_vector(external.force)} N at {_vector(external.point)} m")
        if np.any(external.moment):
            lines[-1] += f", moment {_vector(external.moment)} N m"
        if external.module is not None:
            lines[-1] += f", on module {external.module}"
    lines += [
        "",
        f"{'foot':<6} {'Fx [N]':>9} {'Fy [N]':>9} {'Fz [N]':>9} {'N [N]':>9} {'T [N]':>8} "
        f"{'mu':>5} {'T/muN':>7} status",
    ]
    frictional = any(f.moved_m is not None for f in solution.feet)  # unilateral frictional
    if frictional:
        lines[-1] = lines[-1].replace(" status", f" {'slip [mm]':>9} {'gap [mm]':>8} status")
    for f in solution.feet:
        use = f"{f.friction_use:.3f}" if np.isfinite(f.friction_use) else "inf"
        moved = ""
        if f.moved_m is not None:
            moved = f"{format_mm(f.slip_m):>9} {format_mm(f.gap_m):>8} "
        lines.append(
            f"{f.name:<6} {f.force[0]:>9.3f} {f.force[1]:>9.3f} {f.force[2]:>9.3f} {f.N:>9.3f} "
            f"{f.T:>8.3f} {f.mu:>5.2f} {use:>7} {moved}{f.status}"
        )
    lines += ["", *_wrapped(FORCE_LEGEND)]
    if frictional:
        lines += [
            "",
            "slip: each foot's sliding on its foothold, gap: its separation (flow rule: "
            f"{solution.diagnostics['flow_rule']})",
        ]
    notes = force_notes(solution)
    if notes:
        lines.append("")
        for note in notes:
            lines += _wrapped(note, indent="      ")
    errors = solution.diagnostics.get("foothold_errors_m", {})
    if errors:  # then also how sensitive the stance is to them (the matrix is in --json)
        listed = ", ".join(f"{name} {_vector(v)}" for name, v in errors.items())
        lines += ["", f"foothold errors (t1, t2, n) [m]: {listed}"]
        sensitivity = solution.diagnostics.get("sensitivity_N_per_mm")
        if sensitivity is not None and np.any(sensitivity):
            lines.append(_largest_sensitivity([f.name for f in solution.feet], sensitivity))
    rotations = solution.diagnostics.get("joint_rotations_rad", {})
    if rotations:  # compliant inter-module joints
        lines += ["", f"{'spring':<8} {'k [N m/rad]':>12} {'rotation [mrad]':>16} {'M [N m]':>9}"]
        for name, phi in rotations.items():
            k = placement.robot.joint_stiffness[name]
            lines.append(f"{name:<8} {k:>12.4g} {1e3 * phi:>16.4f} {k * phi:>9.4f}")
    return "\n".join(lines) + "\n"


def _largest_sensitivity(feet: list[str], sensitivity) -> str:
    """The largest entry of ``dN_i / dh_j`` [N/mm], named."""
    matrix = np.asarray(sensitivity, dtype=float)
    i, j = np.unravel_index(int(np.argmax(np.abs(matrix))), matrix.shape)
    return (
        f"largest normal-force sensitivity: {feet[i]} changes by {matrix[i, j]:+.3f} N per mm "
        f"{feet[j]} stands low (dN_i/dh_j, the matrix in --json: diagnostics."
        "sensitivity_N_per_mm)"
    )


def _vector(v) -> str:
    return "(" + ", ".join(f"{x:.4g}" for x in v) + ")"


def _cmd_compare(args: argparse.Namespace) -> int:
    from legforce.core.io import to_json
    from legforce.report.stance import compare_methods, comparison_table

    comparison = compare_methods(stance_from_args(args), **solve_options(args))
    if args.json:
        doc = {m: s.to_dict() for m, s in comparison.solutions.items()}
        doc["not_applicable"] = comparison.failures  # type: ignore[assignment]
        sys.stdout.write(to_json(doc))
    else:
        sys.stdout.write(comparison_table(comparison))
    return 0


def _cmd_report(args: argparse.Namespace) -> int:
    from legforce.report.stance import compare_methods, write_report
    from legforce.view.meshes import note_visual_meshes

    folder = Path(args.output)
    guard_folder(args.output, REPORT_FILES, args.robot, args.terrain)
    robot = load_robot_arg(args.robot, args.estimate_sections)
    note_visual_meshes(robot)  # the report's 3-D scene draws them: noted before the work
    comparison = compare_methods(stance_from_args(args, robot), **solve_options(args))
    written = write_report(comparison, folder, args.method)
    for path in written:
        log.info("wrote %s", path)
    sys.stdout.write(f"wrote {len(written)} files to {folder}\n")
    return 0


def _placement_table(placement) -> str:
    p, R = placement.base_position, placement.base_rotation
    lines = [
        f"robot {placement.robot.name} on terrain {placement.surface.name} ({placement.mode})",
        f"base position [m]  {p[0]: .4f} {p[1]: .4f} {p[2]: .4f}",
        f"base z axis        {R[0, 2]: .4f} {R[1, 2]: .4f} {R[2, 2]: .4f}",
        f"residual [m]       {placement.residual_m:.3e}",
        "",
        f"{'foot':<6} {'support':<7} {'x [m]':>9} {'y [m]':>9} {'z [m]':>9} "
        f"{'normal':>24} {'mu':>5} {'distance [m]':>13}",
    ]
    for f in placement.feet:
        c = f.contact
        normal = " ".join(f"{v: .3f}" for v in c.normal)
        lines.append(
            f"{f.name:<6} {'yes' if f.support else 'no':<7} {f.position[0]:>9.4f} "
            f"{f.position[1]:>9.4f} {f.position[2]:>9.4f} {normal:>24} {f.mu:>5.2f} "
            f"{c.signed_distance:>13.2e}"
        )
    return "\n".join(lines) + "\n"


def _cmd_stability(args: argparse.Namespace) -> int:
    from legforce.core.io import to_json
    from legforce.forces import parse_load
    from legforce.stability.margins import stance_stability

    guard_output(args.output, args.robot, args.terrain)
    placement = stance_from_args(args)
    report = stance_stability(placement, parse_load(args.load) if args.load is not None else None)
    if args.json or args.output:
        emit(to_json(report.to_dict()), args.output)
    else:
        from legforce.report.notes import STABILITY_LEGEND

        inner = [f for f in placement.support if f not in report.polygon_feet]
        lines = [
            f"robot {placement.robot.name} on {placement.surface.name}: "
            f"{'statically stable' if report.stable else 'NOT statically stable'}",
            f"support polygon: {', '.join(report.polygon_feet)}"
            + (f" (inside or on its edges: {', '.join(inner)})" if inner else ""),
        ]
        for name, margin in report.margins.items():
            lines.append(
                f"  {name:<18} {margin.value:>12.5g} {margin.unit:<4} edge "
                f"{margin.critical_edge[0]}-{margin.critical_edge[1]}"
            )
        lines += ["", *_wrapped(STABILITY_LEGEND)]
        sys.stdout.write("\n".join(lines) + "\n")
    return 0


def _cmd_overturn(args: argparse.Namespace) -> int:
    from legforce.core.io import to_json
    from legforce.stability.overturning import overturn

    swing = args.step / args.speed
    if swing > OVERTURN_SWING_MAX_S:
        raise UsageError(
            f"--step {args.step:g} m / --speed {args.speed:g} m/s: a swing of {swing:.4g} s; at "
            f"most {OVERTURN_SWING_MAX_S:g} s (see the README, Command-line limits)"
        )
    guard_output(args.output, args.robot, args.terrain)
    tilt_limit_rad = float(np.radians(args.tilt_limit))
    result = overturn(stance_from_args(args), args.step, args.speed, tilt_limit_rad)
    if args.json or args.output:
        emit(to_json(result.to_dict()), args.output)
    else:
        sys.stdout.write(
            f"overturning about {result.axis_feet[0]}-{result.axis_feet[1]}: "
            f"m {result.mass:.3f} kg, "
            f"I {result.inertia:.4g} kg m^2, AG {result.AG:.4f} m, alpha0 {result.alpha0:.4f} rad\n"
            f"swing {result.swing_time:.4f} s at {result.speed:g} m/s: tilt "
            f"{result.tilt_at_swing_end:.4f} rad (limit {result.tilt_limit:g} rad)\n"
            f"the tilt reaches the limit after {result.time_to_limit:.4f} s: walk at least "
            f"{result.min_speed:.3f} m/s to cross the unstable phase within it\n"
        )
    return 0


def add_parsers(sub, stance: argparse.ArgumentParser, forces: argparse.ArgumentParser) -> None:
    """The stance commands' sub-parsers."""
    p = sub.add_parser(
        "place",
        parents=[stance],
        help="put a robot in a stance on a terrain",
        description="Place the robot's nominal stance on the terrain: footholds are the nominal "
        "feet projected vertically; the legs reach them by inverse kinematics (or, with "
        "--keep-joints, the joint angles are kept and the base pose is solved).",
    )
    add_json_output(p)
    p.set_defaults(func=_cmd_place)

    p = sub.add_parser(
        "solve",
        parents=[stance, forces],
        help="foot forces of a stance by one method",
        description="Place the stance, then distribute the load over the support feet.",
    )
    p.add_argument("--method", choices=list(METHODS), default="flexibility", help="force method")
    p.add_argument(
        "--modes",
        "--internal",
        action="store_true",
        help="also print every segment's safety factor by failure mode (yield, second-order "
        "yield, member and frame buckling, local walls; in --json always, as failure_modes)",
    )
    add_json_output(p)
    p.set_defaults(func=_cmd_solve)

    p = sub.add_parser(
        "stability",
        parents=[stance],
        help="static stability margins (McGhee-Frank, longitudinal, energy, force angle)",
        description="Place the stance, then compute its static stability margins: McGhee-Frank "
        "(distance of the projected centre of mass to the support polygon), longitudinal, "
        "energy and force angle; with --load, of the robot carrying it.",
    )
    add_load_option(p)
    add_json_output(p)
    p.set_defaults(func=_cmd_stability)

    p = sub.add_parser(
        "overturn",
        parents=[stance],
        help="rotation about the support line when the centre of mass is outside (eqs. 10-13)",
        description="Place the stance; when its centre of mass lies outside the support "
        "polygon, the robot turns about the line through two support feet (seed 001, eqs. "
        "10-13): the tilt at the end of a swing at --speed, and the least speed that crosses "
        "the unstable phase before the tilt reaches --tilt-limit.",
    )
    p.add_argument(
        "--step",
        type=GAIT_LENGTH,
        default=0.2,
        help=f"step length [m], {GAIT_LENGTH.numeric.bounds[0]} (default 0.2)",
    )
    p.add_argument(
        "--speed",
        type=SPEED,
        default=3.63,
        help=f"forward speed [m/s], {SPEED.numeric.bounds[0]}; --step / --speed at most "
        f"{OVERTURN_SWING_MAX_S:g} s (default 3.63)",
    )
    p.add_argument(
        "--tilt-limit",
        type=angle_deg(0.0, 90.0),
        default=10.0,
        help="largest platform tilt [deg; or 0.17rad], in (0, 90) deg (default 10, the seed's "
        "largest inclination)",
    )
    add_json_output(p)
    p.set_defaults(func=_cmd_overturn)

    p = sub.add_parser(
        "compare",
        parents=[stance, forces],
        help="every force method side by side",
        description="Place the stance and distribute the load by every force method "
        f"({', '.join(METHODS)}); a method that does not apply is named with the reason.",
    )
    p.add_argument("--json", action="store_true", help="JSON on stdout")
    p.set_defaults(func=_cmd_compare)

    p = sub.add_parser(
        "report",
        parents=[stance, forces],
        help="Markdown, JSON, CSV and plots of a stance's forces",
        description="Compare every force method on the stance and write report.md, "
        "report.json, forces.csv and PNG plots into the -o folder (refused when that would "
        "overwrite an input file).",
    )
    p.add_argument("--method", choices=list(METHODS), default="flexibility", help="main method")
    p.add_argument("-o", "--output", required=True, help="folder to write the report into")
    p.set_defaults(func=_cmd_report)
