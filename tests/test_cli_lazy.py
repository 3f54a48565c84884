"""The CLI builds only the parsers of the command it runs (legforce.cli.app.GROUPS): the table
of groups must name exactly the commands each group adds, and a command's parser built alone
must be the one of the whole command line."""

from __future__ import annotations

import argparse

import pytest

from legforce.cli.app import GROUPS, build_parser


def _commands(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    (sub,) = (a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return dict(sub.choices)


def test_groups_name_every_command_in_the_help_order():
    listed = [name for *_, commands in GROUPS for name in commands]
    assert listed == list(_commands(build_parser()))


@pytest.mark.parametrize("group", range(len(GROUPS)))
def test_a_group_built_alone_adds_its_commands(group):
    commands = GROUPS[group][2]
    for command in commands:
        assert list(_commands(build_parser(command))) == list(commands)


@pytest.mark.parametrize("command", [c for *_, commands in GROUPS for c in commands])
def test_a_command_built_alone_has_the_whole_lines_help(command):
    alone = _commands(build_parser(command))[command]
    whole = _commands(build_parser())[command]
    assert alone.format_help() == whole.format_help()


def test_an_unknown_word_builds_the_whole_line():
    assert list(_commands(build_parser("sovle"))) == list(_commands(build_parser()))
