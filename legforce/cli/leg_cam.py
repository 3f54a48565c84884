"""``leg cam ROBOT -o DIR``: the gravity-compensation cam of a leg description's ``cam:`` block
(seed 001, section 8; :mod:`legforce.leg.cam`).

The description (kind leg_mechanism) is loaded and validated whole, its ``cam:`` block with it.
``add_cam_parser`` adds the subcommand to the ``leg`` group's subparsers; ``run_cam`` is its
body.
"""

from __future__ import annotations

import argparse
import sys

from legforce.cli.common import guard_folder

__all__ = ["add_cam_parser", "run_cam"]


def _cam_lines(summary: dict) -> list[str]:
    pressure = summary["pressure_angle_max_deg"]
    radius = summary["centre_curve_radius_min_m"]
    radius_text = (
        f"{radius['value']:.4g} m at phi3 = {radius['phi3_deg']:.4g} deg"
        if radius["value"] is not None
        else "none (the centre curve never bends towards the cam)"
    )
    verdict = "compensated" if summary["compensated"] else "NOT compensated"
    return [
        f"cam over phi3 = {summary['phi3_range_deg'][0]:g}..{summary['phi3_range_deg'][1]:g} deg"
        f" ({summary['samples']} points), {summary['active_flank']} flank, roller radius "
        f"{summary['roller_radius_m']:g} m",
        f"  BD {summary['BD_min_m']:.5g}..{summary['BD_max_m']:.5g} m; largest pressure angle "
        f"{pressure['value']:.3g} deg at phi3 = {pressure['phi3_deg']:.4g} deg",
        f"  smallest centre-curve radius towards the cam: {radius_text}",
        f"  spring force {summary['spring_force_N']['min']:.4g}..."
        f"{summary['spring_force_N']['max']:.4g} N; largest cam force "
        f"{summary['cam_force_max_N']['value']:.4g} N",
        f"  static drive moment: {summary['moment_without_cam_max_Nm']:.4g} N m without the cam"
        f" (spring with the follower locked: {summary['moment_spring_only_max_Nm']:.3g} N m), "
        f"residual {summary['residual_moment_max_Nm']:.3g} N m with it "
        f"({100 * summary['residual_share']:.3g} % <= {100 * summary['residual_share_max']:g} %:"
        f" {verdict}); energy drift {summary['energy_drift_J']:.2g} J",
    ]


def run_cam(args: argparse.Namespace) -> int:
    """``leg cam``: solve the cam of ``args.robot``'s ``cam:`` block and write ``args.output``.

    Returns 0 when the cam keeps the static drive moment within 1 % of that without it, else 1
    (a cam that cannot be made raises :class:`~legforce.leg.cam.CamError`, exit 1; bad input
    raises :class:`~legforce.core.errors.DescriptionError`, exit 2).
    """
    from legforce.core.errors import DescriptionError
    from legforce.leg.cam_outputs import CAM_FILES, write_cam_outputs
    from legforce.leg.model import load_leg

    guard_folder(args.output, CAM_FILES, args.robot)
    leg = load_leg(args.robot)  # the whole description, the cam block with it, validated once
    if leg.cam is None:
        raise DescriptionError(leg.source, "cam", "missing required key (the cam's block)")
    spec = leg.cam
    summary = write_cam_outputs(spec, args.output)
    sys.stdout.write("\n".join(_cam_lines(summary)) + "\n")
    return 0 if summary["compensated"] else 1


def add_cam_parser(subparsers) -> argparse.ArgumentParser:
    """Add ``cam`` to the ``leg`` group's ``subparsers``; returns its parser."""
    text = "the gravity-compensation cam: BD(phi3), profile CSV, plot, residual moment"
    p = subparsers.add_parser(
        "cam",
        help=text,
        description="The gravity-compensation cam of the leg (seed 001, section 8): the "
        "follower position BD(phi3) that balances gravity with the spring over the range, the "
        "cam's active surface (offset of the roller-centre curve by the roller radius), its "
        "undercut check, and the static drive moment with and without the cam. Writes "
        + ", ".join(("cam_profile.csv", "cam.json", "cam.png"))
        + " into DIR.",
    )
    p.add_argument("robot", help="leg description with a cam: block: shipped name or YAML path")
    p.add_argument("-o", "--output", required=True, metavar="DIR", help="output folder")
    p.set_defaults(func=run_cam)
    return p
