"""Shared fixtures: shipped robots and terrains, loaded once per session."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import settings

from legforce import load_robot, load_terrain

# Property tests are seeded: the same examples on every run and machine (reproducible CI).
settings.register_profile("legforce", derandomize=True, deadline=None)
settings.load_profile("legforce")

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="session")
def hexapod():
    return load_robot("hexapod")


@pytest.fixture(scope="session")
def quadruped():
    return load_robot("quadruped")


@pytest.fixture(scope="session")
def minipod():
    return load_robot("minipod")


@pytest.fixture(scope="session")
def flat():
    return load_terrain("flat")


@pytest.fixture(scope="session")
def slope():
    return load_terrain("slope-10deg")


@pytest.fixture(scope="session")
def wmr_design():
    from legforce.wmr.design import load_wmr

    return load_wmr("stair_wmr")


@pytest.fixture(scope="session")
def stair_profile():
    return load_terrain("stairs").profile
