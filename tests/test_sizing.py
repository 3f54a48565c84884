"""Leg sizing (issue 11, deliverable 6) and ``mass: from_section`` (deliverable 1).

The sized robot is checked independently of the sizing: its written YAML is loaded as any
robot, every stance placed and solved again, and the internal forces, safety factors and
deflections come from legforce.beams (internal_forces, deflections), not from the sizing's own
bookkeeping. Masses are checked against hand sums and Pinocchio's centres of mass against the
joint origins.
"""

from __future__ import annotations

import hashlib
import json
import math
import re
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from helpers import ROOT, run_cli, shipped, write_yaml

from legforce import load_robot, load_terrain, place, solve
from legforce.beams.deflections import deflections
from legforce.beams.frame_buckling import frame_buckling, load_point
from legforce.beams.internal import internal_forces, von_mises
from legforce.beams.modes import MIN_WALL_M, mode_safeties
from legforce.beams.structure import build_structure
from legforce.core.errors import DescriptionError
from legforce.design.sizing_frame import FRAME_RTOL
from legforce.robot.load import robot_from_dict
from legforce.sections.catalogue import load_catalogue
from legforce.sections.materials import MATERIALS
from legforce.sections.shapes import tube

MATERIAL = "aluminium-6061-t6"
RHO = MATERIALS[MATERIAL].density_kg_m3
SAFETY = 2.0
#: the shipped hexapod's link lengths [m] (robots/hexapod.yaml) and its non-leg masses [kg]
FEMUR_M, TIBIA_M = 0.15, 0.20
PLATFORMS_KG, COXA_KG, FEMUR_KG, TIBIA_KG = 3 * 3.0, 0.15, 0.30, 0.25
#: two stances: all six feet, and a tripod (a stances file, documented in cli/size.py)
STANCES = {"stances": [{"name": "six feet"}, {"name": "tripod", "support": ["LF", "RM", "LH"]}]}


def _tube_area(D: float, t: float) -> float:
    return math.pi / 4 * (D**2 - (D - 2 * t) ** 2)


@pytest.fixture(scope="module")
def stances_file(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("stances") / "stances.json"
    path.write_text(json.dumps(STANCES))
    return path


def _size(capsys, out: Path, *extra: str, robot: str = "hexapod") -> tuple[int, str, str]:
    return run_cli(capsys, "size", robot, "--terrain", "flat", "--material", MATERIAL,
                   "--shape", "tube", "--safety", str(SAFETY), "-o", str(out), *extra)  # fmt: skip


def _resolved(sized: Path, stances: list[dict]) -> list:
    """Every stance of the stances file placed and solved again with the sized robot."""
    robot, flat = load_robot(sized), load_terrain("flat")
    out = []
    for entry in stances:
        placement = place(robot, flat, support=entry.get("support"))
        solution = solve(placement, "flexibility")
        structure = build_structure(placement)
        forces = dict(zip(solution.contacts.names, solution.forces_world, strict=True))
        out.append((placement, solution, structure, internal_forces(structure, forces)))
    return out


def _least_all_modes(solved: list) -> dict[str, float]:
    """Least safety factor per segment name over every mode (legforce.beams.modes), from the
    re-solve: each stance's frame buckling factor, each segment's rows with it."""
    rows: dict[str, list] = {}
    sections = {}
    for _, solution, structure, internal in solved:
        forces = np.array([solution.forces_world_by_foot[leg.foot] for leg in structure.legs])
        factor = frame_buckling(structure, forces, load_point(solution.load)).factor
        for leg in structure.legs:
            for seg in leg.segments:
                if seg.section is not None:
                    sections[seg.name] = (seg.section, seg.material)
        for seg in internal.segments:
            rows.setdefault(seg.segment, []).append((seg.resultants, factor))
    least = {}
    for name, (section, material) in sections.items():
        resultants = np.vstack([r for r, _ in rows[name]])
        lam = np.concatenate([np.full(len(r), f) for r, f in rows[name]])
        least[name] = mode_safeties(section, material, resultants, lam).governing[1]
    return least


def _sized_tube(segment: dict):
    """The sized tube of a report's segment."""
    dims = segment["section_after"]["dimensions_m"]
    return tube(dims["outer_diameter"], dims["wall"])


def _least_safety(solved: list) -> dict[str, float]:
    """Least safety factor per segment name over every stance, leg and station."""
    least: dict[str, float] = {}
    for *_, internal in solved:
        for seg in internal.segments:
            if seg.safety is not None:
                least[seg.segment] = min(least.get(seg.segment, np.inf), float(seg.safety.min()))
    return least


def _max_deflection(solved: list) -> float:
    worst = 0.0
    for _placement, solution, structure, _ in solved:
        doc = deflections(
            structure, solution.contacts, solution.forces_world, solution.load.reference
        )
        for foot in doc["feet"].values():
            worst = max(worst, float(np.linalg.norm(foot["leg_m"])))
    return worst


# -- mass: from_section ---------------------------------------------------------------------------
def _from_section_hexapod(knee_d: float = 0.0, knee_alpha_deg: float = 0.0) -> dict:
    data = shipped("robots", "hexapod")
    for leg in data["legs"]:
        leg["joints"][1]["d"], leg["joints"][1]["alpha"] = knee_d, knee_alpha_deg
        for seg, D, t in ((leg["segments"][1], 0.020, 0.002), (leg["segments"][2], 0.016, 0.0015)):
            name = seg["name"]
            seg.clear()
            seg.update({"name": name, "mass": "from_section", "material": MATERIAL,
                        "section": {"shape": "tube", "outer_diameter": D, "wall": t}})  # fmt: skip
    return data


def test_from_section_mass_com_and_inertia():
    robot = robot_from_dict(_from_section_hexapod(), "from_section.yaml")
    femur = robot.spec.legs[0].segments[1].body()
    m_femur = RHO * _tube_area(0.020, 0.002) * FEMUR_M
    m_tibia = RHO * _tube_area(0.016, 0.0015) * TIBIA_M
    assert femur.mass == pytest.approx(m_femur, rel=1e-12)
    assert femur.com == pytest.approx((-FEMUR_M / 2, 0.0, 0.0), abs=1e-15)
    # the prismatic bar: the rod's m L^2 / 12 plus the section's rotary term rho L I
    I_area = math.pi / 64 * (0.020**4 - 0.016**4)
    Ixx, Iyy, Izz = femur.inertia[:3]
    assert Ixx == pytest.approx(RHO * FEMUR_M * 2 * I_area, rel=1e-12)
    assert (
        Iyy == Izz == pytest.approx(m_femur * FEMUR_M**2 / 12 + RHO * FEMUR_M * I_area, rel=1e-12)
    )
    hand = PLATFORMS_KG + 6 * (COXA_KG + m_femur + m_tibia)
    assert robot.mass == pytest.approx(hand, rel=1e-12)  # Pinocchio's total


@pytest.mark.parametrize("knee_d, knee_alpha", [(0.0, 0.0), (0.012, 30.0)])
def test_from_section_com_at_mid_length_in_the_world(knee_d, knee_alpha):
    """Each from_section segment's centre of mass, as Pinocchio places it, is the midpoint of
    the joint origins (or of the ankle and the foot) the structure's segment runs between."""
    robot = robot_from_dict(_from_section_hexapod(knee_d, knee_alpha), "offset.yaml")
    model, data = robot.model, robot.model.createData()
    q = robot.q_stance
    pin.forwardKinematics(model, data, q)
    pin.updateFramePlacements(model, data)
    for foot in robot.feet:
        knee, ankle = (model.getJointId(j) for j in foot.leg_joints[1:])
        foot_point = data.oMf[foot.frame_id].translation
        for jid, end in ((knee, data.oMi[ankle].translation), (ankle, foot_point)):
            com = data.oMi[jid].act(model.inertias[jid].lever)
            mid = 0.5 * (data.oMi[jid].translation + end)
            assert np.allclose(com, mid, atol=1e-12 * np.linalg.norm(mid) + 1e-15)


def test_from_section_needs_a_section_and_no_com():
    data = shipped("robots", "hexapod")
    data["legs"][3]["segments"][0]["mass"] = "from_section"  # the coxa: stiffnesses only
    with pytest.raises(
        DescriptionError, match=r"legs\[3\]\.segments\[0\]: mass: from_section needs"
    ):
        robot_from_dict(data, "bad.yaml")
    data = _from_section_hexapod()
    data["legs"][1]["segments"][2]["com"] = [0, 0, 0]
    with pytest.raises(DescriptionError, match=r"legs\[1\]\.segments\[2\]: .*remove com"):
        robot_from_dict(data, "bad.yaml")


# -- continuous sizing: convergence and the independent re-solve ----------------------------------
def test_sizing_converges_and_the_sized_robot_meets_the_safety_factor(
    capsys, tmp_path, stances_file
):
    source = ROOT / "robots" / "hexapod.yaml"
    digest = hashlib.sha256(source.read_bytes()).hexdigest()
    code, out, err = _size(capsys, tmp_path, "--stances", str(stances_file))
    assert code == 0, err
    assert "[mm]" in out and "[kg]" in out and "iteration" in out
    report = json.loads((tmp_path / "sizing.json").read_text())
    assert report["converged"] and 1 <= report["iterations"] < 30
    assert (tmp_path / "sizing.md").read_text().startswith("# Leg sizing")
    assert hashlib.sha256(source.read_bytes()).hexdigest() == digest  # input untouched
    sized = tmp_path / "hexapod_sized.yaml"
    solved = _resolved(sized, STANCES["stances"])
    least = _least_safety(solved)
    assert set(least) == {"middle", "lower"}  # the coxa has no section: no stresses
    assert min(least.values()) >= SAFETY * (1 - 1e-9)  # first-order yield
    by_key = {s["key"]: s for s in report["segments"]}
    assert by_key["upper"]["governed_by"] == "no section" and not by_key["upper"]["sized"]
    # every mode, from the re-solve: the frame's buckling of each stance and each segment's
    # modes with its stance's factor
    factors = {}
    for _, solution, structure, internal in solved:
        forces = np.array([solution.forces_world_by_foot[leg.foot] for leg in structure.legs])
        factors[id(internal)] = frame_buckling(structure, forces, load_point(solution.load)).factor
        assert factors[id(internal)] >= SAFETY * (1 + FRAME_RTOL) * (1 - 1e-9)
    reported = sorted(b["factor"] for b in report["frame_buckling"])
    assert reported == pytest.approx(sorted(factors.values()), rel=1e-9)
    for name in least:
        rows = [(seg.resultants, factors[id(internal)]) for *_, internal in solved
                for seg in internal.segments if seg.segment == name]  # fmt: skip
        resultants = np.vstack([r for r, _ in rows])
        lam = np.concatenate([np.full(len(r), f) for r, f in rows])
        modes = mode_safeties(_sized_tube(by_key[name]), MATERIALS[MATERIAL], resultants, lam)
        mode, value = modes.governing
        assert value >= SAFETY * (1 - 1e-9), (name, modes)
        assert by_key[name]["governing_mode"] == mode
        assert by_key[name]["safety_after"] == pytest.approx(value, rel=1e-9)
        assert by_key[name]["wall_m"] >= MIN_WALL_M
        compression = max(0.0, float(-resultants[:, 0].min()))
        assert by_key[name]["compression_N"] == pytest.approx(compression, rel=1e-9, abs=1e-9)
    # the critical segment within 1 % of S, in its governing mode
    assert min(s["safety_after"] for s in by_key.values() if s["sized"]) <= SAFETY * 1.01
    # the iterations converge: the last two diameters agree to the tolerance
    history = report["history"]
    if len(history) > 1:
        for key, D in history[-1]["outer_diameter_m"].items():
            assert abs(D / history[-2]["outer_diameter_m"][key] - 1) < 1e-3


def test_gait_sizing_meets_the_safety_factor_at_every_instant(capsys, tmp_path):
    from legforce.gait import GaitParameters, analyse_gait

    code, _, err = _size(capsys, tmp_path, "--gait", "tripod", "--instants", "8")
    assert code == 0, err
    robot = load_robot(tmp_path / "hexapod_sized.yaml")
    flat = load_terrain("flat")
    instants = analyse_gait(robot, flat, "tripod", GaitParameters(instants=8), batched=False)
    solved = []
    for instant in instants:
        assert instant.placement is not None
        solution = solve(instant.placement, "flexibility")
        structure = build_structure(instant.placement)
        forces = dict(zip(solution.contacts.names, solution.forces_world, strict=True))
        solved.append((instant.placement, solution, structure, internal_forces(structure, forces)))
    assert min(_least_safety(solved).values()) >= SAFETY * (1 - 1e-9)  # first-order yield
    least = min(_least_all_modes(solved).values())  # every mode: the critical one at S
    assert SAFETY * (1 - 1e-9) <= least <= SAFETY * 1.01


# -- catalogue ------------------------------------------------------------------------------------
def _with_size(sized: Path, segment: str, D: float, t: float, folder: Path) -> Path:
    """A copy of the sized robot with every ``segment`` a D x t tube."""
    from legforce.core.description import load_yaml

    data = json.loads(json.dumps(load_yaml(sized)))
    for leg in data["legs"]:
        for seg in leg["segments"]:
            if seg["name"] == segment:
                seg["section"] = {"shape": "tube", "outer_diameter": D, "wall": t}
    return write_yaml(folder / f"lighter_{segment}.yaml", data)


def test_catalogue_picks_the_lightest_size_that_passes(capsys, tmp_path, stances_file):
    code, _, err = _size(
        capsys, tmp_path, "--stances", str(stances_file), "--catalogue", "round_tubes"
    )
    assert code == 0, err
    sized = tmp_path / "hexapod_sized.yaml"
    solved = _resolved(sized, STANCES["stances"])
    report = json.loads((tmp_path / "sizing.json").read_text())
    assert min(_least_all_modes(solved).values()) >= SAFETY
    sizes = load_catalogue("round_tubes")
    areas = [s.area_m2 for s in sizes]
    assert areas == sorted(areas)
    spec = load_robot(sized).spec
    checked = 0
    for name in ("middle", "lower"):
        dims = spec.legs[0].segments[("upper", "middle", "lower").index(name)].section
        chosen = next(
            k for k, s in enumerate(sizes)
            if (s.outer_diameter_m, s.wall_m) == (dims["outer_diameter"], dims["wall"])
        )  # fmt: skip
        lighter = [s for s in sizes[:chosen] if s.area_m2 < sizes[chosen].area_m2]
        if not lighter:
            assert chosen == 0  # the catalogue's lightest: nothing lighter to fail
            continue
        step = lighter[-1]  # the next lighter size fails on its own robot's forces
        trial = _with_size(sized, name, step.outer_diameter_m, step.wall_m, tmp_path)
        lighter_least = _least_all_modes(_resolved(trial, STANCES["stances"]))
        by_key = {s["key"]: s for s in report["segments"]}
        if by_key[name]["governed_by"] == "frame buckling":
            # the frame step steps every group up together (a heuristic, not the least mass):
            # a lighter size of one group may pass; the robot's least safety still falls
            assert min(lighter_least.values()) < min(_least_all_modes(solved).values())
        else:
            assert lighter_least[name] < SAFETY
        checked += 1
    assert checked >= 1


# -- deflection limit, from_section masses --------------------------------------------------------
def test_deflection_limit_is_active_and_met(capsys, tmp_path, stances_file):
    free = tmp_path / "free"
    assert _size(capsys, free, "--stances", str(stances_file))[0] == 0
    unlimited = _max_deflection(_resolved(free / "hexapod_sized.yaml", STANCES["stances"]))
    limit = 0.5 * unlimited
    limited = tmp_path / "limited"
    code, _, err = _size(
        capsys, limited, "--stances", str(stances_file), "--max-deflection", repr(limit)
    )
    assert code == 0, err
    solved = _resolved(limited / "hexapod_sized.yaml", STANCES["stances"])
    worst = _max_deflection(solved)
    assert limit * (1 - 2e-3) <= worst <= limit * (1 + 1e-9)  # active: at the limit
    assert min(_least_all_modes(solved).values()) >= SAFETY * (1 - 1e-9)
    report = json.loads((limited / "sizing.json").read_text())
    assert report["deflection"]["max_m"] == pytest.approx(worst, rel=1e-9)
    assert "deflection" in {s["governed_by"] for s in report["segments"]}


def test_mass_from_section_feeds_the_weight(capsys, tmp_path, stances_file):
    code, _, err = _size(capsys, tmp_path, "--stances", str(stances_file), "--mass", "from-section")
    assert code == 0, err
    sized = tmp_path / "hexapod_sized.yaml"
    robot = load_robot(sized)
    hand = PLATFORMS_KG
    for leg in robot.spec.legs:
        upper, middle, lower = leg.segments
        assert middle.from_section and lower.from_section and not upper.from_section
        hand += COXA_KG
        for seg, length in ((middle, FEMUR_M), (lower, TIBIA_M)):
            hand += RHO * _tube_area(seg.section["outer_diameter"], seg.section["wall"]) * length
    report = json.loads((tmp_path / "sizing.json").read_text())
    assert robot.mass == pytest.approx(hand, rel=1e-12)
    assert report["mass_after_kg"] == pytest.approx(hand, rel=1e-12)
    assert report["mass_before_kg"] == pytest.approx(
        PLATFORMS_KG + 6 * (COXA_KG + FEMUR_KG + TIBIA_KG)
    )
    least = _least_all_modes(_resolved(sized, STANCES["stances"]))
    assert SAFETY * (1 - 1e-9) <= min(least.values()) <= SAFETY * 1.01


# -- what the analysis refuses (exit 1) and bad input (exit 2) -----------------------------------
def test_infeasible_sizing_names_the_segment_and_the_best_safety(capsys, tmp_path):
    code, out, err = _size(capsys, tmp_path, "--diameter-range", "0.002,0.005")
    assert code == 1 and out == ""
    assert err.count("\n") == 1 and "Traceback" not in err
    match = re.search(r"segment (\w+): .* the best is ([0-9.e+-]+) \(D 5 mm x 0\.5 mm", err)
    assert match, err
    segment, best = match.group(1), float(match.group(2))
    # independently: the input robot's forces on a 5 x 0.5 mm tube (the first sizing step)
    placement = place(load_robot("hexapod"), load_terrain("flat"))
    solution = solve(placement, "flexibility")
    structure = build_structure(placement)
    forces = dict(zip(solution.contacts.names, solution.forces_world, strict=True))
    section = tube(0.005, 0.0005)
    least = min(
        MATERIALS[MATERIAL].allowable_Pa / von_mises(section, seg.resultants).max()
        for seg in internal_forces(structure, forces).segments
        if seg.segment == segment
    )
    assert best == pytest.approx(least, rel=1e-3)
    assert not (tmp_path / "hexapod_sized.yaml").exists()


@pytest.mark.parametrize(
    "extra, expected",
    [
        (("--material", "unobtainium"), "unknown material 'unobtainium'; shipped: "),
        (("--safety", "-2"), "argument --safety: expected a finite number > 0"),
        (("--safety", "0"), "argument --safety: expected a finite number > 0"),
        (("--stances", "no_such_stances.json"), "--stances no_such_stances.json: no such file"),
        (("--diameter-range", "0.01,0.005"), "--diameter-range: expected MIN,MAX"),
        (("--wall-ratio", "1.5"), "argument --wall-ratio"),
        (("--gait", "tripod", "--at", "0.1,0"), "--at: the placed stance's options do not apply"),
    ],
)
def test_bad_input_exits_2_with_one_line(capsys, tmp_path, extra, expected):
    argv = ["size", "hexapod", "--terrain", "flat", "--material", MATERIAL, "--safety", "2",
            "-o", str(tmp_path / "out"), *extra]  # fmt: skip
    code, out, err = run_cli(capsys, *argv)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and "Traceback" not in err
    assert expected in err
    if "unknown material" in expected:
        assert all(name in err for name in MATERIALS)


def test_catalogue_with_wall_not_below_the_radius_exits_2(capsys, tmp_path):
    bad = tmp_path / "catalogue.yaml"
    bad.write_text("source: test\nsizes:\n  - {outer_diameter: 0.01, wall: 0.001}\n"
                   "  - {outer_diameter: 0.01, wall: 0.005}\n")  # fmt: skip
    code, _, err = _size(capsys, tmp_path / "out", "--catalogue", str(bad))
    assert code == 2 and err.count("\n") == 1
    assert "sizes[1]: wall 0.005 m must be less than the outer radius 0.005 m" in err


def test_bad_stances_file_and_overwriting_the_input_exit_2(capsys, tmp_path):
    bad = tmp_path / "stances.json"
    bad.write_text(json.dumps({"stances": [{"name": "a", "base_hieght": 0.1}]}))
    code, _, err = _size(capsys, tmp_path / "out", "--stances", str(bad))
    assert code == 2 and "stances[0].base_hieght: unknown key" in err
    robot = tmp_path / "hexapod_sized.yaml"
    robot.write_text((ROOT / "robots" / "hexapod.yaml").read_text())
    before = robot.read_text()
    code, _, err = _size(capsys, tmp_path, robot=str(robot))
    assert code == 2 and "would overwrite the input file" in err
    assert robot.read_text() == before
