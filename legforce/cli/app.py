"""Command-line interface: ``legforce COMMAND ...`` (or ``python cli.py``, ``python -m legforce``).

Exit codes: 0 success; 1 the analysis says no (infeasible, unstable) or failed; 2 bad input.
Errors are one line on stderr, never a traceback. JSON goes to stdout, or atomically to ``-o``.
"""

from __future__ import annotations

import argparse
import importlib
import sys
import warnings
from collections.abc import Callable, Sequence

from legforce import __version__
from legforce.cli.common import Parser, forces_parent, join_option_values, stance_parent
from legforce.cli.messages import WarningLines, configure_logging, one_line, one_line_warning
from legforce.core.errors import InputError, LegforceError
from legforce.core.reads import reading

__all__ = ["main"]


#: the command groups in the order ``legforce --help`` lists them: each group's adder (the
#: ``legforce.cli`` module and its ``add_parsers(sub)``, or with the shared stance and forces
#: options) and the commands it adds (tests/test_cli_lazy.py holds the table to the parsers); a
#: module is imported only when its group's parsers are built
GROUPS: tuple[tuple[str, str, tuple[str, ...]], ...] = (
    ("catalog:add_list_parsers", "", ("robots", "terrains")),
    ("stance:add_parsers", "stance forces",
     ("place", "solve", "stability", "overturn", "compare", "report")),
    ("capacity:add_parsers", "stance", ("capacity",)),
    ("gait:add_parsers", "", ("gait",)),
    ("size:add_parsers", "stance forces", ("size",)),
    ("envelope:add_parsers", "stance", ("envelope",)),
    ("view:add_parsers", "stance forces", ("view",)),
    ("wmr:add_parsers", "", ("wmr",)),
    ("leg:add_parsers", "", ("leg",)),
    ("catalog:add_export_parsers", "", ("export-urdf", "schema")),
)  # fmt: skip


def _adder(name: str) -> Callable[..., None]:
    """The parser adder ``module:function`` of :data:`GROUPS`, its module imported now."""
    module, function = name.split(":")
    return getattr(importlib.import_module(f"legforce.cli.{module}"), function)


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The command line: one sub-parser per command, grouped by module; with ``command`` (a
    command's name) only its group's sub-parsers (a run builds the parsers it uses, not all
    sixteen: a fifth of a CLI start's own work)."""
    parser = Parser(
        prog="legforce",
        description="Foot forces, placement and stability of walking robots on real terrain.",
        epilog="Exit codes: 0 success, 1 the analysis says no, 2 bad input. The methods follow "
        "two seed texts (a stair-climbing wheeled robot; 'Modular Walking Robots'): full "
        "citations in docs/references.md.",
    )
    parser.add_argument("--version", action="version", version=f"legforce {__version__}")
    parser.add_argument("-v", "--verbose", action="store_true", help="log progress on stderr")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)
    sub.required = True
    known = any(command in commands for *_, commands in GROUPS)
    parents: dict[str, argparse.ArgumentParser] = {}
    for add, shared, commands in GROUPS:
        if known and command not in commands:
            continue
        if "stance" in shared and "stance" not in parents:
            parents["stance"], parents["forces"] = stance_parent(), forces_parent()
        _adder(add)(sub, *(parents[name] for name in shared.split()))
    return parser


def _command_name(args: argparse.Namespace) -> str:
    """``solve``, ``wmr forces``: the command as typed, for messages."""
    sub = getattr(args, "wmr_command", None) or getattr(args, "leg_command", None)
    return f"{args.command} {sub}" if sub else str(args.command)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI; returns the exit code (0 ok, 1 analysis says no, 2 bad input)."""
    words = list(argv) if argv is not None else sys.argv[1:]
    parser = build_parser(next((w for w in words if not w.startswith("-")), None))
    args = parser.parse_args(join_option_values(parser, words))
    command = _command_name(args)
    lines = WarningLines(command)
    configure_logging(args.verbose, lines)
    failure = None  # the one stderr line after the warnings, if the command fails
    try:
        with warnings.catch_warnings(), reading():  # a record of the files this command reads
            warnings.showwarning = one_line_warning(lines)
            code = int(args.func(args))
    except InputError as exc:
        code, failure = 2, f"error: {one_line(exc)}"
    except LegforceError as exc:
        code, failure = 1, one_line(exc)
    except BrokenPipeError:
        return 0
    except OSError as exc:  # a file legforce reads or writes that the checks did not catch
        reason = exc.strerror or one_line(exc) or type(exc).__name__
        code, failure = (2, f"error: {exc.filename}: {reason}") if exc.filename else (1, reason)
    lines.flush()
    if failure is not None:
        sys.stderr.write(f"legforce {command}: {failure}\n")
    return code
