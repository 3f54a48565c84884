"""Capacity queries by the flexibility method (legforce.capacity, issue 27, first part): every
answer checked by independent solves with the load at the answer (the named limit active to
1e-9, every other limit held) and just past it (the named limit exceeded); the linearity the
closed forms rest on; the friction query against the forces' own T / N; bad input in one line."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from helpers import run_cli
from hypothesis import given, settings
from hypothesis import strategies as st

from legforce import ExternalLoad, InputError, capacity, load_robot, load_terrain, place, solve
from legforce.core.library import data_package_available

#: (robot, terrain): the shipped quadruped and hexapod on four terrains, and a URDF robot
STANCES = [
    (robot, terrain)
    for robot in ("hexapod", "quadruped")
    for terrain in ("flat", "slope-10deg", "stairs", "rubble")
] + [("minipod", "flat")]
#: (query, direction)
QUERIES = [("payload", None), ("payload", (0.3, 0.0, -1.0)), ("push", (1.0, 0.0, 0.0)),
           ("push", (0.0, -1.0, 0.0))]  # fmt: skip
#: how far past the answer the named limit must be exceeded (relative)
PAST = 1e-6


@pytest.fixture(scope="module")
def stances():
    cache: dict = {}

    def get(robot: str, terrain: str):
        if (robot, terrain) not in cache:
            cache[robot, terrain] = place(load_robot(robot), load_terrain(terrain))
        return cache[robot, terrain]

    return get


def _uses(placement, solution) -> dict[tuple[str, str], float]:
    """Every limit's use in an independent solve: friction T/(mu N) from the world forces,
    lift-off as the normal force's sign, torque |tau|/effort."""
    out = {}
    contacts = solution.contacts
    local = contacts.to_contact(solution.forces_world)
    for i, name in enumerate(contacts.names):
        t, n = math.hypot(local[i, 0], local[i, 1]), local[i, 2]
        out["friction", name] = t / (contacts.mu[i] * n) if n > 0 else math.inf
        out["lift-off", name] = n
    for joint, effort in placement.robot.effort_limits.items():
        out["torque", joint] = abs(solution.joint_torques[joint]) / effort
    return out


def _held(kind: str, use: float, weight: float) -> bool:
    if kind == "lift-off":
        return use >= -1e-9 * weight
    return use <= 1.0 + 1e-9


@pytest.mark.parametrize("robot, terrain", STANCES)
@pytest.mark.parametrize("query, direction", QUERIES)
def test_the_answer_is_the_load_at_which_the_named_limit_is_reached(
    stances, robot, terrain, query, direction
):
    placement = stances(robot, terrain)
    _check_answer(placement, capacity(placement, query, direction=direction))


@pytest.mark.skipif(not data_package_available("example-robot-data"), reason=(
    "example-robot-data is not installed (pip install legforce[robots]): the library robots' "
    "URDFs are in it"))  # fmt: skip
@pytest.mark.filterwarnings("ignore:robot .* leg sections estimated")
@pytest.mark.parametrize("robot", ["go1", "anymal_c"])
@pytest.mark.parametrize("terrain", ["flat", "slope-10deg", "stairs", "rubble"])
@pytest.mark.parametrize("query, direction", QUERIES[::2])
def test_library_robots_answers_hold_too(stances, robot, terrain, query, direction):
    placement = stances(robot, terrain)
    _check_answer(placement, capacity(placement, query, direction=direction))


def _check_answer(placement, answer) -> None:
    """The named limit active at the answer's load (independent solve), every other held, the
    named one exceeded just past it; the reported uses those of the independent solve."""
    assert answer.unit == "N" and answer.model == "elastic"
    if answer.limit is None:  # no limit along this direction: then none is met far out
        assert math.isinf(answer.value)
        return
    weight = answer.solution.load.weight_N
    if answer.exceeded_unloaded:  # the stance's own weight exceeds a limit: nothing more
        assert answer.value == 0.0
        uses = _uses(placement, solve(placement))
        named = (answer.limit.kind, answer.limit.what)
        assert not _held(named[0], uses[named], 0.0)
        worst = max(v for (k, _), v in uses.items() if k == answer.limit.kind)
        assert answer.limit.kind == "lift-off" or uses[named] == pytest.approx(worst)
        return
    at = solve(placement, load=ExternalLoad(answer.value * answer.direction, answer.point))
    assert at.residual.relative <= 1e-9
    uses = _uses(placement, at)
    named = (answer.limit.kind, answer.limit.what)
    if answer.limit.kind == "lift-off":
        assert abs(uses[named]) <= 1e-9 * weight
    else:
        assert uses[named] == pytest.approx(1.0, abs=1e-9)
    for key, use in uses.items():
        assert _held(key[0], use, weight), (key, use)
    past = solve(placement, load=ExternalLoad(answer.value * (1 + PAST) * answer.direction,
                                              answer.point))  # fmt: skip
    beyond = _uses(placement, past)[named]
    assert beyond < 0.0 if named[0] == "lift-off" else beyond > 1.0
    # the reported margins are the independent solve's
    for m in answer.margins:
        if m.kind != "lift-off":
            assert m.use == pytest.approx(uses[m.kind, m.what], rel=1e-9, abs=1e-12)


@settings(max_examples=20, deadline=None)
@given(t=st.floats(0.0, 300.0), dx=st.floats(-1, 1), dz=st.floats(-1, -0.1))
def test_the_flexibility_forces_are_linear_in_the_load(hexapod_slope, t, dx, dz):
    """The premise of the closed forms: f(t) = f(0) + t g (one solve at another load gives g)."""
    d = np.array([dx, 0.0, dz]) / math.hypot(dx, dz)
    com = solve(hexapod_slope).load.com
    f0 = solve(hexapod_slope).forces_world
    g = (solve(hexapod_slope, load=ExternalLoad(100.0 * d, com)).forces_world - f0) / 100.0
    ft = solve(hexapod_slope, load=ExternalLoad(t * d, com)).forces_world
    assert np.abs(ft - (f0 + t * g)).max() <= 1e-9 * max(1.0, np.abs(ft).max())


@pytest.fixture(scope="module")
def hexapod_slope():
    return place(load_robot("hexapod"), load_terrain("slope-10deg"))


@pytest.mark.parametrize("robot, terrain", STANCES)
def test_the_friction_query_is_the_largest_tangential_to_normal_ratio(stances, robot, terrain):
    placement = stances(robot, terrain)
    answer = capacity(placement, "friction")
    local = answer.solution.contacts.to_contact(answer.solution.forces_world)
    ratio = np.hypot(local[:, 0], local[:, 1]) / local[:, 2]
    assert answer.unit == "-" and answer.value == pytest.approx(ratio.max(), rel=1e-12)
    assert answer.limit.what == answer.solution.contacts.names[int(np.argmax(ratio))]


def test_a_limit_left_out_is_not_the_answer(hexapod_slope):
    """With torque left out, the vertical payload on the slope reaches no limit: friction use
    and the normal forces scale with the load (a limit is never reached along it)."""
    every = capacity(hexapod_slope, "payload")
    assert every.limit.kind == "torque"
    no_torque = capacity(hexapod_slope, "payload", limits=("friction", "lift-off"))
    assert no_torque.limit is None and math.isinf(no_torque.value)
    assert all(m.at_N is None or math.isinf(m.at_N) for m in no_torque.margins)


@pytest.mark.parametrize(
    "options, message",
    [
        ({"query": "slope"}, "not built yet"),
        ({"model": "best"}, "not built yet"),
        ({"limits": ("strength",)}, "not built yet"),
        ({"query": "push"}, "needs its direction"),
        ({"query": "push", "direction": (1.0, 0.0, 1.0)}, "not horizontal"),
        ({"direction": (0.0, 0.0, 0.0)}, "not all 0"),
    ],
)
def test_bad_queries_are_refused_with_the_reason(hexapod_slope, options, message):
    with pytest.raises(InputError, match=message):
        capacity(hexapod_slope, **options)


def test_the_command_line_gives_the_answer_and_its_json(capsys):
    code, out, err = run_cli(capsys, "capacity", "quadruped", "--terrain", "flat", "--query",
                             "push", "--direction", "1,0,0", "--json")  # fmt: skip
    assert code == 0, err
    data = json.loads(out)
    placement = place(load_robot("quadruped"), load_terrain("flat"))
    assert data["value"] == pytest.approx(capacity(placement, "push", direction=(1, 0, 0)).value)
    assert data["limit"]["kind"] in ("friction", "lift-off", "torque")
    assert data["residual"]["relative"] <= 1e-9
    for argv, words in (
        (["--limits", "tip"], "--limits"),
        (["--query", "push"], "--direction"),
        (["--direction", "0,0,0"], "--direction"),
        (["--query", "friction", "--payload-at", "0,0,0"], "--payload-at"),
    ):
        code, out, err = run_cli(capsys, "capacity", "quadruped", "--terrain", "flat", *argv)
        assert code == 2 and out == "" and len(err.strip().splitlines()) == 1 and words in err


def test_the_command_lines_limit_names_are_the_librarys():
    """The CLI names the limits without importing the library (cheap parser): the same names."""
    from legforce.carry.elastic import LIMITS
    from legforce.cli.capacity import LIMIT_NAMES

    assert LIMIT_NAMES == LIMITS
