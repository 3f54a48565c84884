"""MuJoCo's wheel forces against the quasi-static model's where the motion is slow
(:func:`compare`), with the references it takes: state 1's closed form
(:func:`state1_reference`), the march at the simulated pose (:func:`march_reference`), the
robot standing (:func:`flat_reference`).

"Slow" (for the comparison): the inertial load ratio ``sum_i m_i |a_i| / (g sum_i m_i)`` over all
bodies (``a_i`` the acceleration of body i's centre of mass, from ``mj_rnePostConstraint``) is at
most ``slow_ratio`` (default :data:`SLOW_RATIO`, 1 %) at every sample within
:data:`SLOW_WINDOW_S` (0.1 s) either side: the d'Alembert forces the quasi-static model leaves
out are then at most 1 % of the weight, and not only at an instant between two jolts. A
reference (:func:`state1_reference`, :func:`flat_reference`, or any callable) then decides
whether the sample's contact set and friction laws have a quasi-static counterpart.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from legforce.core.errors import InputError
from legforce.terrain.stair_profile import StairProfile
from legforce.wmr.design import WmrDesign
from legforce.wmr.simulate import WHEELS, ContactReading, Sample, SimulationResult

__all__ = [
    "COULOMB_FRACTION",
    "ROLLING_FRACTION",
    "SLIP_SPEED_M_S",
    "SLOW_RATIO",
    "SLOW_WINDOW_S",
    "compare",
    "flat_reference",
    "march_reference",
    "state1_reference",
]

#: slow motion: inertial load ratio at most this
SLOW_RATIO = 0.01
#: ... over the samples within this time either side [s]
SLOW_WINDOW_S = 0.1
#: a wheel contact slides when its slip speed exceeds this [m/s]
SLIP_SPEED_M_S = 0.002
#: a sliding wheel is at its Coulomb limit when its friction is at least this fraction of mu N
COULOMB_FRACTION = 0.98
#: a wheel rolls free (the march's law with nothing to climb) below this fraction of mu N
ROLLING_FRACTION = 0.1

Reference = Callable[[Sample], "dict[int, float] | None"]


def state1_reference(design: WmrDesign, profile: StairProfile, mu: float | None = None):
    """Quasi-static normal forces of state 1 (``state_forces`` at the sample's ``theta1``).

    The sample must show state 1's contact set and friction laws: wheel 1 on riser 0 alone,
    wheels 2 and 3 on tread 0 alone, sliding forward-driven (rim running backwards faster than
    :data:`SLIP_SPEED_M_S`) with their friction at the Coulomb limit (at least
    :data:`COULOMB_FRACTION` of ``mu N``), and ``theta1`` in state 1's domain; otherwise
    ``None``. ``mu`` must be the simulation's friction coefficient (default: the design's).
    """
    from legforce.wmr.kinematics import STATES, solve_configuration
    from legforce.wmr.kinetics import state_forces

    design = design if mu is None else design.replace(mu=mu)
    friction = design.mu
    state = STATES["1"]
    guess: list[np.ndarray | None] = [None]

    def reference(sample: Sample) -> dict[int, float] | None:
        expected = {1: ("riser 0",), 2: ("tread 0",), 3: ("tread 0",)}
        if any(sample.faces(w) != expected[w] for w in WHEELS) or sample.theta1 < 0:
            return None
        for wheel in (2, 3):  # state 1 takes them sliding, driven: F = mu N, forward
            contact = sample.contacts[wheel][0]
            if contact.slip_m_s > -SLIP_SPEED_M_S:
                return None  # the rim does not run backwards over the floor
            if contact.friction_N < COULOMB_FRACTION * friction * contact.normal_N:
                return None  # a momentary stick: friction below its limit
        try:
            pose = solve_configuration(design, profile, state, sample.theta1, guess[0])
        except InputError:
            return None
        from legforce.wmr.kinematics import pose_variables

        guess[0] = pose_variables(pose)
        forces = state_forces(design, pose, state)
        return {w: forces.contact[w][1] for w in WHEELS}

    return reference


def march_reference(
    design: WmrDesign, profile: StairProfile, mu: float, law: str = "seed", **march_options
):
    """Quasi-static normal forces of the climb's march (:func:`legforce.wmr.march.march`) at
    the simulated pose: among the march's poses with the same contact set (each wheel on the
    same faces), the nearest in configuration (``x_C, y_C`` and the angles ``theta1, theta2,
    theta_b`` scaled by the wheelbase L11), interpolated towards its neighbour along the march;
    ``None`` when the nearest is more than 5 mm away; once the simulation has reached the pose
    where the march fails (what follows has no quasi-static counterpart); and where the march's
    friction laws do not hold in the simulation: a wheel the march drives at its Coulomb limit
    (``thrust`` 1) not pushing at it, the climbing wheel spinning at its limit, or, with nothing
    to climb in the march, a wheel pulling more than :data:`ROLLING_FRACTION` of ``mu N``; and
    where the march redistributes the wheel torques (its distribution there is one of many)."""
    from legforce.wmr.march import march

    climb = march(design, profile, mu, law=law, **march_options)
    scale = np.array([1.0, 1.0, *(3 * [design.L[11]])])
    by_set: dict[tuple, list[object]] = {}
    for q_sample in climb.samples:
        key = tuple(
            tuple(str(c.face) for c in q_sample.contact_set.contacts if c.wheel == w)
            for w in WHEELS
        )
        by_set.setdefault(key, []).append(q_sample)

    def pose(q: np.ndarray) -> np.ndarray:
        return scale * np.array([q[0], q[1], q[2], q[3], q[5]])

    # where the march fails (x of G): the simulation's history after it has no counterpart
    end_x = None if climb.climbs else float(climb.samples[-1].points[7, 0])
    passed = [False]

    def reference(sample: Sample) -> dict[int, float] | None:
        if end_x is not None and sample.points["G"][0] >= end_x - 1e-3:
            passed[0] = True
        if passed[0]:
            return None
        rows = by_set.get(tuple(sample.faces(w) for w in WHEELS))
        if not rows:
            return None
        c = sample.points["C"]
        here = scale * np.array([c[0], c[1], sample.theta1, sample.theta2, sample.theta_b])
        poses = np.array([pose(r.q) for r in rows])
        distance = np.linalg.norm(poses - here, axis=1)
        i = int(np.argmin(distance))
        if distance[i] > 0.005:
            return None
        ref = rows[i]
        for contact in ref.contact_set.contacts:
            if not _law_holds(ref, contact, sample.contacts[contact.wheel][0], mu):
                return None
        best = {w: ref.normal(w) for w in WHEELS}
        for j in (i - 1, i + 1):  # interpolate on the segment towards a neighbour
            if not 0 <= j < len(rows):
                continue
            seg = poses[j] - poses[i]
            length2 = float(seg @ seg)
            t = float((here - poses[i]) @ seg / length2) if length2 > 0 else 0.0
            if 0.0 < t <= 1.0:
                return {w: (1 - t) * best[w] + t * rows[j].normal(w) for w in WHEELS}
        return best

    return reference


def _law_holds(ref, contact, reading: ContactReading, mu: float) -> bool:
    """Whether the simulated contact obeys the march's friction law for it (see
    :func:`march_reference`)."""
    limit = mu * reading.normal_N
    if ref.forces.law == "cone":  # redistributed: the march's distribution is a choice
        return False
    if ref.forces.law in ("drive", "tyre", "servo"):  # rollers grip, the others slide
        i = ref.contact_set.contacts.index(contact)
        tyre = ref.forces.tyre
        if i == ref.forces.climber or (tyre is not None and tyre.status[i] == "roll"):
            return abs(reading.friction_N) < COULOMB_FRACTION * limit
        return float(np.sign(ref.forces.friction_N[i])) * reading.friction_N >= (
            COULOMB_FRACTION * limit
        )
    if ref.climber is None:  # nothing resists in the march: the wheels roll free
        return abs(reading.friction_N) <= ROLLING_FRACTION * limit
    if contact == ref.climber:  # the climbing wheel must grip, not spin
        return abs(reading.friction_N) < COULOMB_FRACTION * limit
    if ref.forces.thrust >= 1.0:  # the march's Coulomb wheels must push at their limit
        return reading.friction_N >= COULOMB_FRACTION * limit
    return True


def flat_reference(design: WmrDesign, profile: StairProfile):
    """Static normal forces of the robot standing in its rest pose on the floor (frictionless
    equilibrium of the linkage; it exists: with the three wheels on the floor the linkage keeps
    one freedom, horizontal translation, on which gravity does no work). ``None`` unless all
    three wheels touch tread 0 alone."""
    from legforce.wmr.design import wmr_pose
    from legforce.wmr.kinematics import ContactSpec, StateSpec, rest_guess
    from legforce.wmr.kinetics import state_forces

    state = StateSpec(
        "flat",
        (
            ContactSpec(1, "tread", 0, "unknown"),
            ContactSpec(2, "tread", 0, "coulomb"),
            ContactSpec(3, "tread", 0, "coulomb"),
        ),
    )
    frictionless = design.replace(mu=0.0)
    x_c, y_c, theta1, theta2, theta3, theta_b = rest_guess(design, profile)
    pose = wmr_pose(frictionless, theta1, theta2, theta3, theta_b, np.array([x_c, y_c]))
    forces = state_forces(frictionless, pose, state)
    normals = {w: forces.contact[w][1] for w in WHEELS}

    def reference(sample: Sample) -> dict[int, float] | None:
        if any(sample.faces(w) != ("tread 0",) for w in WHEELS):
            return None
        return normals

    return reference


def _slow(result: SimulationResult, slow_ratio: float, window_s: float) -> np.ndarray:
    """Per sample: the inertial load ratio stays at most ``slow_ratio`` over the samples within
    ``window_s`` either side (a quiet neighbourhood, not an instant between two jolts)."""
    ratios = np.array([s.inertia_ratio for s in result.samples])
    times = result.times()
    quiet = ratios <= slow_ratio
    out = np.zeros(len(ratios), dtype=bool)
    for k, t in enumerate(times):
        lo, hi = np.searchsorted(times, [t - window_s, t + window_s + 1e-12])
        out[k] = bool(quiet[lo:hi].all())
    return out


def compare(
    result: SimulationResult,
    reference: Reference,
    slow_ratio: float = SLOW_RATIO,
    name: str = "quasi-static",
    slow_window_s: float = SLOW_WINDOW_S,
) -> dict[str, object]:
    """MuJoCo's normal forces against a reference's where the motion is slow.

    A sample is compared when its inertial load ratio is at most ``slow_ratio`` and
    ``reference(sample)`` gives forces (the contact set has a quasi-static counterpart).

    Returns
    -------
    dict
        ``compared`` (samples), ``phases`` (contiguous runs of compared samples: ``t_from_s``,
        ``t_to_s``, ``samples``, ``theta1_deg`` range), per wheel ``max_rel_error``,
        ``median_rel_error``, ``N_sim_N`` and ``N_ref_N`` at the worst sample, and
        ``worst_rel_error`` over all wheels (``None`` when nothing was compared).
    """
    rows = []
    slow = _slow(result, slow_ratio, slow_window_s)
    for k, sample in enumerate(result.samples):
        if not slow[k]:
            continue
        expected = reference(sample)
        if expected is None:
            continue
        rows.append((k, sample, expected))
    phases: list[dict[str, object]] = []
    for k, sample, _ in rows:
        if phases and phases[-1]["_last"] == k - 1:
            phase = phases[-1]
            phase["t_to_s"], phase["_last"] = sample.t_s, k
            phase["samples"] += 1  # type: ignore[operator]
            phase["theta1_deg"][1] = float(np.degrees(sample.theta1))  # type: ignore[index]
        else:
            phases.append(
                {
                    "t_from_s": sample.t_s,
                    "t_to_s": sample.t_s,
                    "samples": 1,
                    "theta1_deg": [float(np.degrees(sample.theta1))] * 2,
                    "_last": k,
                }
            )
    for phase in phases:
        del phase["_last"]
    wheels: dict[str, object] = {}
    worst = None
    for wheel in WHEELS:
        errors = []
        for _, sample, expected in rows:
            if wheel in expected and expected[wheel] > 0:
                simulated = sample.normal(wheel)
                errors.append(
                    (
                        abs(simulated - expected[wheel]) / expected[wheel],
                        simulated,
                        expected[wheel],
                        sample.t_s,
                    )
                )
        if not errors:
            continue
        values = np.array([e[0] for e in errors])
        k_max = int(np.argmax(values))
        wheels[str(wheel)] = {
            "max_rel_error": float(values[k_max]),
            "median_rel_error": float(np.median(values)),
            "N_sim_N": errors[k_max][1],
            "N_ref_N": errors[k_max][2],
            "t_s": errors[k_max][3],
        }
        worst = float(values[k_max]) if worst is None else max(worst, float(values[k_max]))
    return {
        "reference": name,
        "slow_ratio": slow_ratio,
        "compared": len(rows),
        "phases": phases,
        "wheels": wheels,
        "worst_rel_error": worst,
    }
