"""An independent buckling analysis of a stance's leg frame with PyNite's matrices (test-only).

PyNite (``pip install PyNiteFEA``) builds the frame from legforce's printed structure
(``StanceStructure.to_dict()``: segment ends, local y axes, stiffnesses): each segment split
into ``parts`` PyNite members, the rigid platform a star of stiff members from the load's
reference point to every hip (clamped joints), every foot pinned. PyNite's linear analysis
under the stance's load (its own reactions, its own member axial forces), then PyNite's global
``Ke`` and ``Kg``, the supported DOFs removed, and the least positive eigenvalue of
``(Ke + lambda Kg) phi = 0`` by scipy. Nothing of legforce's frame or element code is used.

The star's members carry the forces from the hips to the load point, so their geometric
stiffness adds the rigid platform's own second-order terms that legforce leaves out (module
notes of :mod:`legforce.beams.frame_buckling`): small where the load point lies near the hips'
plane, which the tests' tolerance states.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.linalg

#: stiffness of the platform's members over the stiffest leg segment's
PLATFORM_STIFFNESS_RATIO = 1e4
#: axial stiffness given to an axially rigid segment over its bending stiffness 12 EI / L^2
RIGID_AXIAL_RATIO = 1e6


def pynite_buckling(structure: dict, load_point, load_wrench, parts: int = 8) -> dict:
    """``{"factor", "reactions"}`` of the frame ``structure`` (a ``StanceStructure.to_dict()``)
    under the wrench ``load_wrench`` (force [N], moment [N m] about ``load_point``)."""
    model, feet = _model(structure, load_point, load_wrench, parts)
    model.analyze_linear(check_stability=False)
    reactions = np.array(
        [[model.nodes[f].RxnFX["Combo 1"], model.nodes[f].RxnFY["Combo 1"],
          model.nodes[f].RxnFZ["Combo 1"]] for f in feet]
    )  # fmt: skip
    K = np.asarray(model.Ke("Combo 1", sparse=False, check_stability=False))
    Kg = np.asarray(model.Kg("Combo 1", sparse=False, first_step=False))
    fixed = set()
    for foot in feet:
        ID = model.nodes[foot].ID
        fixed.update(6 * ID + k for k in range(3))
    free = np.array([i for i in range(len(K)) if i not in fixed])
    K, Kg = K[np.ix_(free, free)], Kg[np.ix_(free, free)]
    scale = np.sqrt(np.diag(K))
    K, Kg = K / np.outer(scale, scale), Kg / np.outer(scale, scale)
    mu = scipy.linalg.eigh(-0.5 * (Kg + Kg.T), 0.5 * (K + K.T), eigvals_only=True)
    largest = float(mu.max())
    return {"factor": 1.0 / largest if largest > 0 else math.inf, "reactions": reactions}


def pynite_hip_moments(structure: dict, load_point, load_wrench, parts: int = 8) -> dict:
    """``{"first", "second"}``: each leg's bending moment at its hip [N m] by PyNite's linear
    analysis and by its P-Delta analysis (iterated geometric stiffness), same model."""
    out = {}
    for name in ("first", "second"):
        model, _ = _model(structure, load_point, load_wrench, parts)
        if name == "first":
            model.analyze_linear(check_stability=False)
        else:
            model.analyze_PDelta(check_stability=False)
        out[name] = np.array([
            math.hypot(model.members[f"L{n}S0E1"].moment("My", 0.0, "Combo 1"),
                       model.members[f"L{n}S0E1"].moment("Mz", 0.0, "Combo 1"))
            for n in range(len(structure["legs"]))
        ])  # fmt: skip
    return out


def _model(structure: dict, load_point, load_wrench, parts: int):
    """PyNite's model of the frame (module notes) and its feet's node names."""
    from Pynite import FEModel3D

    model = FEModel3D()
    E, G = 1.0, 1.0  # stiffnesses go into the sections: A = EA, I = EI, J = GJ
    model.add_material("unit", E, G, 0.3, 1.0)
    model.add_node("P", *map(float, load_point))
    stiffest = 0.0
    feet = []
    for n, leg in enumerate(structure["legs"]):
        segments = leg["segments"]
        hip = f"L{n}N0"
        model.add_node(hip, *map(float, segments[0]["start"]))
        node = 0
        for s, seg in enumerate(segments):
            start, end = np.array(seg["start"]), np.array(seg["end"])
            L = float(np.linalg.norm(end - start)) / parts
            EA = seg["EA"] or RIGID_AXIAL_RATIO * 12 * max(seg["EI_y"], seg["EI_z"]) / L**2
            stiffest = max(stiffest, seg["EI_y"], seg["EI_z"])
            name = f"L{n}S{s}"
            model.add_section(name, EA, seg["EI_y"], seg["EI_z"], seg["GI_x"])
            for j in range(1, parts + 1):
                node += 1
                model.add_node(f"L{n}N{node}", *map(float, start + j / parts * (end - start)))
                member = f"L{n}S{s}E{j}"
                model.add_member(member, f"L{n}N{node - 1}", f"L{n}N{node}", "unit", name)
                _align(model, member, np.array(seg["y_axis"]))
        foot = f"L{n}N{node}"
        model.def_support(foot, True, True, True, False, False, False)
        feet.append(foot)
    big = PLATFORM_STIFFNESS_RATIO * stiffest
    model.add_section("platform", big * 1e3, big, big, big)
    for n in range(len(structure["legs"])):
        model.add_member(f"P{n}", "P", f"L{n}N0", "unit", "platform")
    for value, direction in zip(load_wrench, ("FX", "FY", "FZ", "MX", "MY", "MZ"), strict=True):
        model.add_node_load("P", direction, float(value))
    model.add_load_combo("Combo 1", {"Case 1": 1.0})
    return model, feet


def _align(model, member: str, y_axis: np.ndarray) -> None:
    """Turn the PyNite member about its axis until its local y is ``y_axis``."""
    m = model.members[member]
    T = m.T()[:3, :3]
    x, y = T[0], T[1]
    angle = math.degrees(math.atan2(np.cross(y, y_axis) @ x, y @ y_axis))
    for candidate in (angle, -angle):
        m.rotation = candidate
        if np.allclose(m.T()[1, :3], y_axis, atol=1e-9):
            return
    raise AssertionError(f"could not align {member}'s local y with {y_axis}")
