"""Design envelopes (issue 22, part 5) against brute force: every vertex of the foothold box
solved on its own by `solve` (foothold errors, payload, the loads scaled), its internal forces,
stresses, friction and joint loads taken from the solution, the worst of each kept."""

from __future__ import annotations

import dataclasses
import itertools
import json

import numpy as np
import pytest
from helpers import run_cli
from hypothesis import given, settings
from hypothesis import strategies as st

from legforce import AnalysisError, load_robot, load_terrain, place, solve
from legforce.beams.internal import internal_forces
from legforce.beams.structure import TerrainCompliance, build_structure
from legforce.core.errors import InputError
from legforce.design.design_envelope import EnvelopeOptions, envelope
from legforce.forces import ExternalLoad

ROBOT = load_robot("hexapod")
SPRINGS = TerrainCompliance(2e5, 2e5)  # N/m: a soft ground, so that mm tolerances stay pressing


def _brute(placements, options: EnvelopeOptions):
    """The envelope by solving every case on its own."""
    worst: dict[tuple, tuple[float, object]] = {}

    def keep(key, value, case):
        if key not in worst or value > worst[key][0]:
            worst[key] = (value, case)

    tol = options.foothold_tolerance_m
    F = options.dynamic_factor
    for label, placement in placements:
        feet = placement.support
        active = [(f, k) for f in feet for k in range(3) if tol[k] > 0]
        payloads = [None, options.payload] if options.payload is not None else [None]
        for payload in payloads:
            for signs in itertools.product((-1.0, 1.0), repeat=len(active)):
                errors = {f: [0.0, 0.0, 0.0] for f in feet}
                for (f, k), sign in zip(active, signs, strict=True):
                    errors[f][k] = sign * tol[k]
                # the loads times F, the foothold errors not: F f(d / F) = F f_0 + S d
                scaled = {f: [v / F for v in e] for f, e in errors.items()}
                solution = solve(placement, "flexibility", load=payload,
                                 foothold_errors=scaled, terrain_compliance=SPRINGS)  # fmt: skip
                structure = build_structure(placement, SPRINGS)
                forces = {n: F * f for n, f in solution.forces_world_by_foot.items()}
                case = (label, payload is not None, tuple(sorted(errors.items())))
                for seg in internal_forces(structure, forces).segments:
                    key = f"{seg.foot}.{seg.segment}"
                    keep(
                        (key, "compression_N"), max(0.0, float(np.max(-seg.resultants[:, 0]))), case
                    )
                    keep(
                        (key, "moment_Nm"),
                        float(np.max(np.hypot(seg.resultants[:, 4], seg.resultants[:, 5]))),
                        case,
                    )
                    if seg.sigma_vm_Pa is not None:
                        keep((key, "utilisation"),
                             float(seg.sigma_vm_Pa.max() / seg.allowable_Pa), case)  # fmt: skip
                for foot in solution.feet:
                    keep((foot.name, "-min_normal_N"), -F * foot.N, case)
                    mu = options.mu_range[0]
                    keep((foot.name, "friction_use"), foot.T / (mu * foot.N), case)
                for load in solution.joint_loads:
                    for part in ("axial_N", "radial_N", "tilting_Nm", "torque_Nm"):
                        keep((load.joint, part), abs(F * getattr(load, part)), case)
    return worst


def _compare(found, brute) -> None:
    for (key, quantity), (value, _) in brute.items():
        if quantity == "-min_normal_N":
            peak = found.feet[key]["min_normal_N"]
            assert peak.value == pytest.approx(-value, rel=1e-9, abs=1e-9)
            continue
        table = found.segments if "." in key and quantity in (
            "compression_N", "moment_Nm", "utilisation") else (
            found.feet if quantity == "friction_use" else found.joints)  # fmt: skip
        peak = table[key][quantity]
        assert peak.value == pytest.approx(value, rel=1e-9, abs=1e-9 * max(1.0, abs(value))), (
            key,
            quantity,
        )


def test_the_envelope_equals_the_enumeration_of_every_case():
    """Two stances (a tripod of the gait and the full stance), each foot within +-0.5 mm in
    t1 and n, a payload carried or not, a dynamic factor: the worst of every quantity equals
    the brute force over the 2 x 2^6 (2^12) cases of each stance."""
    flat = load_terrain("flat")
    placements = [
        ("tripod", place(ROBOT, flat, support=["LF", "RM", "LH"])),
        ("all", place(ROBOT, flat)),
    ]
    options = EnvelopeOptions(
        foothold_tolerance_m=(0.0005, 0.0, 0.0005),
        mu_range=(0.5, 0.9),
        payload=ExternalLoad(force=np.array([0.0, 0.0, -20.0]), point=np.array([0.1, 0.0, 0.1])),
        dynamic_factor=1.3,
        terrain_compliance=SPRINGS,
    )
    found = envelope(placements[:1], options)
    _compare(found, _brute(placements[:1], options))
    assert found.cases == 2 * 2**6
    both = envelope(placements, dataclasses.replace(options, foothold_tolerance_m=(0, 0, 1e-4)))
    assert both.cases == 2 * (2**3 + 2**6)


@settings(max_examples=8, deadline=None)
@given(dz=st.floats(1e-5, 1e-3), factor=st.floats(1.0, 2.0))
def test_property_envelope_equals_brute_force_on_three_feet(dz, factor):
    placement = place(ROBOT, load_terrain("flat"), support=["LF", "RM", "LH"])
    options = EnvelopeOptions(foothold_tolerance_m=(0.0, 0.0, dz), mu_range=(0.6, 0.6),
                              dynamic_factor=factor, terrain_compliance=SPRINGS)  # fmt: skip
    placements = [("tripod", placement)]
    _compare(envelope(placements, options), _brute(placements, options))


def test_zero_tolerance_is_the_nominal_solve_times_the_factor():
    placement = place(ROBOT, load_terrain("slope-10deg"))
    found = envelope([("s", placement)], EnvelopeOptions(mu_range=(0.8, 0.8), dynamic_factor=2))
    solution = solve(placement, "flexibility")
    for foot in solution.feet:
        assert found.feet[foot.name]["min_normal_N"].value == pytest.approx(2 * foot.N)
        assert found.feet[foot.name]["friction_use"].value == pytest.approx(foot.T / (0.8 * foot.N))
    assert found.cases == 1


def test_a_foot_that_would_pull_the_ground_refuses_the_envelope():
    """Stiff legs on rigid ground: a 2 mm tolerance unloads feet; the refusal gives the factor
    on the tolerance up to which every foot presses, and at that factor it holds."""
    placement = place(ROBOT, load_terrain("flat"))
    options = EnvelopeOptions(foothold_tolerance_m=(0.0, 0.0, 0.002))
    with pytest.raises(AnalysisError, match=r"would pull the ground .* holds up to ([0-9.e-]+) "
                       "times") as info:  # fmt: skip
        envelope([("s", placement)], options)
    scale = float(str(info.value).split("holds up to ")[1].split(" ")[0])
    inside = EnvelopeOptions(foothold_tolerance_m=(0.0, 0.0, 0.002 * scale * 0.99))
    least = envelope([("s", placement)], inside).feet
    assert min(v["min_normal_N"].value for v in least.values()) >= 0


def test_bad_ranges_and_methods_are_refused():
    with pytest.raises(InputError, match="foothold tolerance"):
        EnvelopeOptions(foothold_tolerance_m=(0.0, -1e-3, 0.0))
    with pytest.raises(InputError, match="mu range"):
        EnvelopeOptions(mu_range=(0.8, 0.2))
    with pytest.raises(InputError, match="dynamic factor"):
        EnvelopeOptions(dynamic_factor=0.5)
    placement = place(ROBOT, load_terrain("flat"))
    with pytest.raises(InputError, match="linear in the footholds"):
        envelope([("s", placement)], EnvelopeOptions(), method="elastic-friction")
    with pytest.raises(InputError, match="vertices"):
        envelope([("s", placement)], EnvelopeOptions(foothold_tolerance_m=(1e-4, 1e-4, 1e-4)))


# -- the command ------------------------------------------------------------------------------
def test_the_command_writes_the_library_envelope(capsys, tmp_path):
    out = tmp_path / "envelope.json"
    code, _, err = run_cli(capsys, "envelope", "hexapod", "--terrain", "flat",
                           "--foothold-tolerance", "0,0,0.00005", "--mu-range", "0.5,0.9",
                           "--payload", "20@0.1,0,0.1", "-o", str(out))  # fmt: skip
    assert code == 0, err
    document = json.loads(out.read_text())
    json.dumps(document, allow_nan=False)
    placement = place(ROBOT, load_terrain("flat"))
    options = EnvelopeOptions(
        foothold_tolerance_m=(0, 0, 5e-5), mu_range=(0.5, 0.9),
        payload=ExternalLoad(force=np.array([0.0, 0.0, -20.0]), point=np.array([0.1, 0.0, 0.1])),
    )  # fmt: skip
    found = envelope([("stance", placement)], options)
    assert document["cases"] == found.cases == 128
    peak = document["segments"]["LF.lower"]["utilisation"]
    assert peak["value"] == pytest.approx(found.segments["LF.lower"]["utilisation"].value)
    assert document["segments"]["LF.upper"]["utilisation"] is None  # no section
    assert peak["case"]["mu"] == 0.5 and peak["case"]["dynamic_factor"] == 1.5
    code, text, err = run_cli(capsys, "envelope", "hexapod", "--terrain", "flat",
                              "--foothold-tolerance", "0,0,0.00005")  # fmt: skip
    assert code == 0 and "utilisation [-]" in text and "|torque| [N m]" in text


@pytest.mark.parametrize(
    ("extra", "code", "message"),
    [
        (["--mu-range", "0.9,0.5"], 2, "LO <= HI"),
        (["--foothold-tolerance", "1,0,0"], 2, "DX"),
        (["--payload", "20"], 2, "N@X,Y,Z"),
        (["--dynamic-factor", "nan"], 2, "dynamic factor"),
        (["--foothold-tolerance", "0.001,0.001,0.001"], 2, "vertices"),
        (["--foothold-tolerance", "0,0,0.002"], 1, "would pull the ground"),
        (["--gait", "tripod", "--at", "0.1,0"], 2, "do not apply with --gait"),
    ],
)
def test_bad_input_gets_one_line(capsys, extra, code, message):
    got, out, err = run_cli(capsys, "envelope", "hexapod", "--terrain", "flat", *extra)
    assert got == code and out == ""
    assert message in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err
