"""A foot in tension lifts off, it does not slip; slip and lift-off are shown where forces are
shown (solve, compare, report, gait flags); ``solve`` echoes the external load (issue 9)."""

from __future__ import annotations

import csv
import io
import json

import numpy as np
import pytest
from helpers import run_cli

from legforce.forces.solution import ForceSolution
from legforce.gait import instant_flags
from legforce.stance.contacts import ContactSet
from legforce.stance.load import StanceLoad

WEIGHT_N = 100.0
MU = 0.5


def _solution(forces_world: np.ndarray) -> ForceSolution:
    """Feet on level ground (contact frame = world), ``mu = 0.5``, a 100 N weight."""
    n = len(forces_world)
    x = np.arange(n, dtype=float)
    contacts = ContactSet(
        names=tuple(f"F{k}" for k in range(n)),
        points=np.column_stack([np.cos(x), np.sin(x), np.zeros(n)]),
        rotations=np.repeat(np.eye(3)[None], n, axis=0),
        mu=np.full(n, MU),
    )
    load = StanceLoad(
        weight_N=WEIGHT_N, com=np.zeros(3), gravity=np.array([0.0, 0.0, -9.81]),
        force=np.array([0.0, 0.0, -WEIGHT_N]), moment=np.zeros(3), reference=np.zeros(3),
    )  # fmt: skip
    return ForceSolution.build("flexibility", contacts, np.asarray(forces_world, float), load)


# (force (Fx, Fy, Fz) [N], lift_off, slip, status): T = |(Fx, Fy)|, N = Fz, mu N = 0.5 Fz
CASES = [
    ((3.0, 0.0, 10.0), False, False, "ok"),  # T 3 < mu N 5
    ((3.0, 4.0, 10.0), False, False, "ok"),  # T 5 = mu N 5: on the cone, holds
    ((4.0, 4.0, 10.0), False, True, "slip"),  # T 5.66 > 5
    ((0.0, 0.0, -2.0), True, False, "LIFT-OFF"),  # tension, no friction asked
    ((6.0, 0.0, -2.0), True, False, "LIFT-OFF"),  # tension and friction: still lift-off
    ((1.0, 0.0, 0.0), False, True, "slip"),  # N = 0 holds no tangential force
    ((0.0, 0.0, -1e-15), False, False, "unloaded"),  # rounding (< 1e-9 of the weight): no force
    ((0.0, 0.0, -1e-6), True, False, "LIFT-OFF"),  # a small tension above rounding
]


@pytest.mark.parametrize(("force", "lift_off", "slip", "status"), CASES)
def test_lift_off_and_slip_are_told_apart(force, lift_off, slip, status):
    foot = _solution(np.array([force])).feet[0]
    assert (foot.lift_off, foot.slip, foot.status) == (lift_off, slip, status)
    doc = foot.to_dict()
    assert doc["lift_off"] is lift_off and doc["slip"] is slip


def test_any_slip_and_any_lift_off_each_count_their_own_feet():
    slipping = _solution(np.array([[4.0, 4.0, 10.0], [0.0, 0.0, 20.0]]))
    assert slipping.any_slip and not slipping.any_lift_off
    lifting = _solution(np.array([[6.0, 0.0, -2.0], [0.0, 0.0, 20.0]]))
    assert lifting.any_lift_off and not lifting.any_slip
    both = _solution(np.array([[4.0, 4.0, 10.0], [0.0, 0.0, -2.0]]))
    assert both.any_slip and both.any_lift_off


# A real stance of each kind: the overturn example (centre of mass outside the triangle), a
# lateral push on a three-foot quadruped, and the three-foot quadruped with nothing added.
OVERTURN = ("--support", "RF,LH,RH", "--joints", "LH_hip=35,RH_hip=-35")
PUSH = ("--support", "RF,LH,RH", "--load", "0,30,0@0,0,0.15")
TRIPOD = ("--support", "RF,LH,RH")


@pytest.mark.parametrize(
    ("args", "expected"),
    [
        (OVERTURN, {"RF": "ok", "LH": "ok", "RH": "LIFT-OFF"}),
        (PUSH, {"RF": "ok", "LH": "ok", "RH": "LIFT-OFF"}),
        (TRIPOD, {"RF": "ok", "LH": "ok", "RH": "slip"}),
    ],
)
def test_real_three_foot_stances(args, expected, capsys):
    code, out, err = run_cli(capsys, "solve", "quadruped", "--terrain", "flat", *args, "--json")
    assert code == 0, err
    doc = json.loads(out)
    for foot in doc["feet"]:
        n_force, use = foot["N"], foot["friction_use"]
        assert foot["lift_off"] == (n_force < 0)
        assert foot["slip"] == (n_force >= 0 and use is not None and use > 1.0)
        status = "LIFT-OFF" if foot["lift_off"] else ("slip" if foot["slip"] else "ok")
        assert status == expected[foot["name"]], foot
        if status == "LIFT-OFF":  # the terrain would pull a real amount, not round-off
            assert n_force < -0.05 * doc["weight"]
    code, out, err = run_cli(capsys, "solve", "quadruped", "--terrain", "flat", *args)
    assert code == 0, err
    rows = {w[0]: w[-1] for line in out.splitlines() if (w := line.split()) and w[0] in expected}
    assert rows == expected
    pulling = [foot for foot, status in expected.items() if status == "LIFT-OFF"]
    for foot in pulling:  # the table's note says what a pulling foot means
        assert f"note: {foot} pulls the ground" in out
    assert out.splitlines()[3 + ("--load" in args)].endswith("T/muN status")


def test_gait_flags_say_lifts_off_or_slips():
    flags = instant_flags(
        0.01, {"LF": True, "RF": False, "LH": False}, 0.5, {"LF": False, "RF": True, "LH": False}
    )
    assert flags == ["foot RF lifts off", "foot LF slips"]
    assert instant_flags(-0.02, {"LF": False}, 1.5, {"LF": False}) == [
        "centre of mass outside the support polygon (margin -0.02 m)",
        "joint torque 1.5 x its limit",
    ]


def _blocks(out: str, feet: tuple[str, ...]) -> tuple[list[str], dict[str, dict[str, list]]]:
    """``compare``'s table: the methods, and each block's (its title's first word) foot rows."""
    lines = out.splitlines()
    methods, blocks, title = lines[0].split(), {}, ""
    for line in lines[1:]:
        first, *cells = line.split()
        if first in feet:
            blocks[title][first] = cells
        elif first in ("N", "T/muN", "slip", "status"):
            title = first
            blocks[title] = {}
    return methods, blocks


def test_compare_marks_the_slipping_feet_on_the_stairs(capsys):
    """Hexapod on the stairs at x = 0.7 m: the flexibility and stiffness methods ask T/(mu N) =
    1.299 of LF and RF (the front feet on the first tread): slip, and marked so; the methods on
    frictional contacts let those feet slide (T/(mu N) = 1, a slip in mm) and keep the rest."""
    code, out, err = run_cli(capsys, "compare", "hexapod", "--terrain", "stairs", "--at", "0.7,0")
    assert code == 0, err
    assert all(len(line) <= 100 for line in out.splitlines())
    methods, blocks = _blocks(out, ("LF", "RF", "LM", "RM", "LH", "RH"))
    assert list(blocks) == ["N", "T/muN", "slip", "status"]
    frictional = {"elastic-friction", "stick-slip"}
    assert frictional <= set(methods)
    seen, sliding = set(), set()
    for foot in ("LF", "RF", "LM", "RM", "LH", "RH"):
        for k, method in enumerate(methods):
            use = blocks["T/muN"][foot][k]
            slip, status = blocks["slip"][foot][k], blocks["status"][foot][k]
            if method in frictional:
                assert float(use) <= 1.0 + 1e-9, (foot, method)
                assert status == ("slides" if float(slip) > 0.0 else "ok"), (foot, method)
                if status == "slides":
                    sliding.add((foot, method))
                continue
            assert slip == "-"
            assert status == ("slip" if float(use) > 1.0 else "ok"), (foot, method)
            if status == "slip":
                seen.add((foot, method))
    assert seen == {(f, m) for f in ("LF", "RF") for m in ("flexibility", "stiffness")}
    assert sliding == {(f, m) for f in ("LF", "RF") for m in frictional}


def test_report_tables_carry_the_status(tmp_path, capsys):
    code, _, err = run_cli(
        capsys, "report", "quadruped", "--terrain", "flat", *OVERTURN, "-o", str(tmp_path)
    )
    assert code == 0, err
    markdown = (tmp_path / "report.md").read_text()
    assert "| T/(mu N) | status |" in markdown
    assert any(line.startswith("| RH |") and "LIFT-OFF" in line for line in markdown.splitlines())
    rows = list(csv.DictReader(io.StringIO((tmp_path / "forces.csv").read_text())))
    for row in rows:
        assert row["lift_off"] == str(int(float(row["N_N"]) < 0))
    assert {r["foot"] for r in rows if r["lift_off"] == "1" and r["method"] == "flexibility"} == {
        "RH"
    }


LOAD = "0,0,-50@-0.35,0,0.1"


def test_solve_echoes_the_external_load(capsys):
    code, out, err = run_cli(capsys, "solve", "hexapod", "--terrain", "flat", "--load", LOAD)
    assert code == 0, err
    assert out.splitlines()[2] == "external load (0, 0, -50) N at (-0.35, 0, 0.1) m"
    code, out, err = run_cli(
        capsys, "solve", "hexapod", "--terrain", "flat", "--load", LOAD, "--json"
    )
    assert code == 0, err
    doc = json.loads(out)
    assert doc["external_load"] == {
        "force": [0.0, 0.0, -50.0], "point": [-0.35, 0.0, 0.1], "moment": [0.0, 0.0, 0.0],
        "module": None,
    }  # fmt: skip
    assert doc["applied_force"][2] == pytest.approx(-doc["weight"] - 50.0, rel=1e-12)


def test_solve_names_the_module_of_a_compliant_robot(capsys):
    argv = ("solve", "hexapod_compliant", "--terrain", "flat", "--load", LOAD)
    code, out, err = run_cli(capsys, *argv)
    assert code == 0, err
    assert out.splitlines()[2].endswith(", on module M3")
    code, out, err = run_cli(capsys, *argv, "--load-module", "M1", "--json")
    assert code == 0, err
    assert json.loads(out)["external_load"]["module"] == "M1"


def test_without_a_load_nothing_is_echoed(capsys):
    code, out, err = run_cli(capsys, "solve", "hexapod", "--terrain", "flat")
    assert code == 0, err
    assert "external load" not in out
    code, out, err = run_cli(capsys, "solve", "hexapod", "--terrain", "flat", "--json")
    assert json.loads(out)["external_load"] is None
