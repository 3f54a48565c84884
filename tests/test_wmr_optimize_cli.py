"""legforce wmr optimize end to end on a tiny budget: files, reproducibility, Pareto property."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from helpers import run_cli

ROBOTS = Path(__file__).resolve().parents[1] / "robots"


def climber_yaml(tmp_path):
    """The test fixture design of tests/test_wmr_climb.py (climbs the 150/260 mm step at mu
    0.7) as a design file."""
    import yaml
    from test_wmr_climb import CLIMBER

    spec = yaml.safe_load((ROBOTS / "stair_wmr_optimized.yaml").read_text())
    spec.update({k: v for k, v in CLIMBER.items() if k != "theta_max"})
    spec.update(name="climber", theta_max=float(np.degrees(CLIMBER["theta_max"])))
    path = tmp_path / "climber.yaml"
    path.write_text(yaml.safe_dump(spec))
    return path


def run(tmp_path, capsys, name, seed, *extra, code_expected=0):
    folder = tmp_path / name
    argv = [
        "wmr",
        "optimize",
        str(climber_yaml(tmp_path)),
        "--spread",
        "0.03",
        "--risers",
        "3",
        "--treads",
        "0.26",
        "--mus",
        "0.7",
        "--flight-steps",
        "1",
        "--stair",
        "stairs",
        "-o",
        str(folder),
        "--weights",
        "2",
        "--population",
        "5",
        "--generations",
        "1",
        "--initial",
        "6",
        "--seed",
        str(seed),
        "--workers",
        "2",
        *extra,
    ]
    code, out, err = run_cli(capsys, *argv)
    assert code == code_expected, err
    assert "designs evaluated" in out
    run.out = out
    return folder


def test_optimize_writes_a_pareto_front_and_is_reproducible(tmp_path, capsys):
    first = run(tmp_path, capsys, "a", seed=3)
    doc = json.loads((first / "pareto.json").read_text())
    # the base design (the optimised one, which climbs) is evaluated too: a front exists
    assert doc["pareto"], "no feasible design near the optimised one"
    assert {p.name for p in first.iterdir()} >= {"pareto.json", "pareto.csv", "pareto.png"}
    assert doc["evaluations"] == 1 + 6 + 2 * 5 * 2  # the base design, the sample, DE
    objectives = np.array([list(p["objectives"].values()) for p in doc["pareto"]])
    for k, row in enumerate(objectives):  # no front member dominates another
        others = np.delete(objectives, k, axis=0)
        assert not np.any(np.all(others >= row, axis=1) & np.any(others > row, axis=1))
    second = run(tmp_path, capsys, "b", seed=3)
    assert json.loads((second / "pareto.json").read_text())["pareto"] == doc["pareto"]
    assert "compromise" in doc  # a front exists, so a compromise does
    assert (first / "compromise.yaml").is_file() and (first / "compromise_climb.png").is_file()
    _, out, _ = run_cli(
        capsys,
        "wmr",
        "climb",
        str(first / "compromise.yaml"),
        "--stair",
        "stairs",
        "--json",
    )
    assert json.loads(out)["climbs"] == doc["compromise"]["climb"]["climbs"]


def never_feasible(x: dict[str, float], base, cases):
    """Stands in for evaluate_design: every design breaks a constraint (no climb is run)."""
    from legforce.wmr.optimize import Evaluation

    return Evaluation((float("nan"),) * 4, violation=1.0 + abs(x["L1"]))


def test_no_feasible_design_exits_1_and_says_what_to_try(tmp_path, capsys, monkeypatch):
    import legforce.wmr.evaluate

    monkeypatch.setattr(legforce.wmr.evaluate, "evaluate_design", never_feasible)
    folder = tmp_path / "none"
    argv = ["wmr", "optimize", "stair_wmr", "--stair", "stairs", "-o", str(folder)]
    budget = ["--weights", "1", "--population", "5", "--generations", "1", "--initial", "2"]
    code, out, err = run_cli(capsys, *argv, *budget, "--seed", "4", "--workers", "1")
    assert code == 1, err
    assert "13 designs evaluated" in out and "Pareto front 0 designs" in out
    hints = [line for line in err.splitlines() if "no feasible design" in line]
    assert hints == [
        "legforce wmr optimize: no feasible design among the 13 evaluated (Pareto front empty, "
        "no compromise): try a larger budget (--population, --generations; now 5 and 1), "
        "another --seed (now 4), a start design closer to feasibility (e.g. "
        "robots/stair_wmr_optimized.yaml) or a wider --spread (now 0.35)"
    ]
    doc = json.loads((folder / "pareto.json").read_text())
    assert doc["feasible"] == 0 and doc["pareto"] == [] and "compromise" not in doc
    assert hints[0].endswith(doc["hint"]) and doc["executor"] == "process"
    assert {p.name for p in folder.iterdir()} == {"pareto.json", "pareto.csv"}


def test_optimize_confirm_simulates_the_compromise_over_the_contact_range(
    tmp_path, capsys, monkeypatch
):
    """With a fake simulation that stalls at the stiff contact: the compromise's corner flight
    (one, the set being one stair) is run at the 6 settings, the lines say where it stalls,
    pareto.json carries them, and the exit is 1."""
    from test_wmr_robust_sim import history

    import legforce.wmr.simulate as simulate_module
    from legforce.wmr.mjcf import SOFT_TYRE

    def simulate(design, profile, steps=None, mu=None, contact=SOFT_TYRE, **_):
        result = history(0.0, 0.0)
        if contact.time_constant_s == 0.02:
            result.outcome = {"result": "stalls", "detail": "no progress", "t_s": 9.0}
        return result

    monkeypatch.setattr(simulate_module, "simulate", simulate)
    monkeypatch.setattr(simulate_module, "import_mujoco", lambda: None)
    folder = run(tmp_path, capsys, "c", 3, "--confirm", code_expected=1)
    assert "compromise design:" in run.out and "climbs at 4 of 6 settings" in run.out
    dynamic = json.loads((folder / "pareto.json").read_text())["compromise"]["dynamic"]
    assert len(dynamic) == 1 and dynamic[0]["climbs"] is False
    assert [r["outcome"] for r in dynamic[0]["runs"]].count("stalls") == 2
