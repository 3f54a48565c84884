"""``robots``, ``terrains``, ``export-urdf``, ``schema``: the catalogue and exports."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from legforce.cli.common import (
    emit,
    guard_output,
    load_robot_arg,
)
from legforce.core.errors import InputError


def _row(path: Path, name: str, library: bool) -> dict:
    """One catalogue row: name, kind, description; a library robot also whether its data
    package is installed (``available``)."""
    from legforce.core.description import load_yaml
    from legforce.core.library import data_package_available

    try:
        data = load_yaml(path)
        data = data if isinstance(data, dict) else {}
        text, extra = data.get("description", ""), data.get("kind", "")
    except InputError as exc:
        data, text, extra = {}, f"(invalid: {exc})", ""
    row = {"name": name, "kind": extra, "description": text}
    if library:
        package = str(data.get("data_package", ""))
        row["library"] = package
        row["available"] = bool(package) and data_package_available(package)
    return row


#: the listings' width [columns]
LIST_COLUMNS = 100


def _wrapped(head: str, text: str) -> list[str]:
    """``head`` then ``text`` (its whitespace collapsed: a YAML block's line breaks are not the
    listing's) in lines of at most :data:`LIST_COLUMNS`, continued under the text's start."""
    import textwrap

    return textwrap.wrap(
        " ".join(text.split()),
        width=LIST_COLUMNS,
        initial_indent=head,
        subsequent_indent=" " * len(head),
        break_on_hyphens=False,
    ) or [head.rstrip()]


def _cmd_list(kind: str, args: argparse.Namespace) -> int:
    from legforce.core.library import EXTRA, LIBRARY_FOLDER, data_dir, list_library, list_shipped

    rows = [_row(data_dir(kind) / f"{name}.yaml", name, False) for name in list_shipped(kind)]
    if kind == "robots":
        folder = data_dir(kind) / LIBRARY_FOLDER
        rows += [_row(folder / f"{name}.yaml", name, True) for name in list_library()]
    if args.json:
        from legforce.core.io import to_json

        sys.stdout.write(to_json(rows))
        return 0
    width = max(len(r["name"]) for r in rows)
    kind_width = max(len(r["kind"]) for r in rows)
    for r in rows:
        missing = "[not installed] " if r.get("available") is False else ""
        head = f"{r['name']:<{width}}  {r['kind']:<{kind_width}}  "
        sys.stdout.write("\n".join(_wrapped(head, missing + str(r["description"]))) + "\n")
    library = [r for r in rows if "available" in r]
    if library:
        missing = [r["name"] for r in library if not r["available"]]
        state = (
            "all installed"
            if not missing
            else f"not installed: {', '.join(missing)} (pip install legforce[{EXTRA}])"
        )
        sys.stdout.write(f"\nrobot library ({len(library)} robots, {state}):\n")
        for r in library:
            mark = "available" if r["available"] else "not installed"
            sys.stdout.write(f"  {r['name']:<{width}}  {mark:<13}  {r['library']}\n")
    return 0


def _cmd_export_urdf(args: argparse.Namespace) -> int:
    from legforce.robot.urdf import export_urdf

    guard_output(args.output, args.robot)
    robot = load_robot_arg(args.robot)
    emit(export_urdf(robot), args.output)
    return 0


def _cmd_schema(args: argparse.Namespace) -> int:
    from legforce.core.io import to_json
    from legforce.schema import robot_schema, terrain_schema

    guard_output(args.output)
    schema = robot_schema() if args.which == "robot" else terrain_schema()
    emit(to_json(schema), args.output)
    return 0


def add_list_parsers(sub) -> None:
    """``robots`` and ``terrains``."""
    for kind, help_text in (
        ("robots", "list the shipped robots and the robot library (installed or not)"),
        ("terrains", "list the shipped terrains"),
    ):
        p = sub.add_parser(kind, help=help_text, description=help_text)
        p.add_argument("--json", action="store_true", help="JSON on stdout")
        p.set_defaults(
            func=lambda a, k=("robots" if kind == "robots" else "terrain"): _cmd_list(k, a)
        )


def add_export_parsers(sub) -> None:
    """``export-urdf`` and ``schema``."""
    p = sub.add_parser(
        "export-urdf",
        help="write the robot's model as URDF",
        description="Write the robot's model, as legforce builds it from the description, as a "
        "URDF file.",
    )
    p.add_argument("robot", help="shipped robot name or robot YAML path")
    p.add_argument("-o", "--output", required=True, help="URDF file to write ('-' for stdout)")
    p.set_defaults(func=_cmd_export_urdf)

    p = sub.add_parser(
        "schema",
        help="JSON Schema of a description format",
        description="The JSON Schema of the robot or terrain description format (for editors "
        "and validators).",
    )
    p.add_argument("which", choices=["robot", "terrain"], help="which description format")
    p.add_argument("-o", "--output", help="write to this file instead of stdout (default: stdout)")
    p.set_defaults(func=_cmd_schema)
