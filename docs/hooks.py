"""MkDocs hook: the reference pages generated at build time, so that they cannot drift.

* ``cli.md``: the help of every command and sub-command, from ``legforce.cli.app.build_parser()``
  (the parsers the command line runs), in place of the ``<!-- cli-reference -->`` marker.
* ``api.md``: one mkdocstrings ``::: module.Name`` block per name of the public API
  (``legforce.__all__``, each from the module that defines it), in place of the
  ``<!-- api-reference -->`` marker.
"""

from __future__ import annotations

import argparse
import os

CLI_MARKER = "<!-- cli-reference -->"
API_MARKER = "<!-- api-reference -->"
HELP_WIDTH = "100"


def _subparsers(parser: argparse.ArgumentParser) -> list[tuple[str, argparse.ArgumentParser]]:
    """(name, parser) of each sub-command, in the order of the help, aliases once."""
    found, seen = [], set()
    for action in parser._actions:  # argparse keeps its sub-commands only here
        if isinstance(action, argparse._SubParsersAction):
            for name, child in action.choices.items():
                if id(child) not in seen:
                    seen.add(id(child))
                    found.append((name, child))
    return found


def _help_sections(parser: argparse.ArgumentParser, words: list[str], level: int) -> list[str]:
    title = " ".join(words)
    lines = [f"{'#' * level} `{title}`", "", "```text", parser.format_help().rstrip(), "```", ""]
    for name, child in _subparsers(parser):
        lines += _help_sections(child, [*words, name], min(level + 1, 4))
    return lines


def cli_reference() -> str:
    """The Markdown of every command's ``--help``, the whole tree."""
    from legforce.cli.app import build_parser

    previous = os.environ.get("COLUMNS")
    os.environ["COLUMNS"] = HELP_WIDTH  # argparse wraps to the terminal: one width for the site
    try:
        return "\n".join(_help_sections(build_parser(), ["legforce"], 2))
    finally:
        if previous is None:
            os.environ.pop("COLUMNS", None)
        else:
            os.environ["COLUMNS"] = previous


def api_reference() -> str:
    """mkdocstrings blocks for the public API, grouped by the module that defines each name."""
    import legforce

    by_module: dict[str, list[str]] = {}
    for name in legforce.__all__:
        if name.startswith("__"):
            continue  # __version__: a string
        obj = getattr(legforce, name)  # its defining module: EXPORTS may name a lazy package face
        module = getattr(obj, "__module__", None) or legforce.EXPORTS[name]
        by_module.setdefault(module, []).append(getattr(obj, "__qualname__", name))
    lines = []
    for module in sorted(by_module):
        lines += [f"## `{module}`", ""]
        for name in sorted(by_module[module]):
            lines += [f"::: {module}.{name}", "    options:", "      heading_level: 3", ""]
    return "\n".join(lines)


def on_page_markdown(markdown: str, page, config, files) -> str:
    """The MkDocs hook: the reference markers replaced by their generated Markdown."""
    if CLI_MARKER in markdown:
        markdown = markdown.replace(CLI_MARKER, cli_reference())
    if API_MARKER in markdown:
        markdown = markdown.replace(API_MARKER, api_reference())
    return markdown
