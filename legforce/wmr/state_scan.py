"""The whole climb of one step, the objectives OF1..OF4 and the largest climbable riser.

A climb runs the kinetically dominant states that legforce models, in order (1, 3-1, 3-2, 7, 10;
seed 000, Fig. 5), each over the connected range of its progress variable where the linkage
assembles with the state's contacts; state 3-1 has one configuration (the pin reaching its limit
with three contacts; it does not occur when state 3's free-pin family never reaches the limit). At
every sampled configuration the forces are solved and checked:

* the friction margin ``mu N - F`` of the wheel whose friction is not at its limit is >= 0
  (eq. 22), else the robot slides back;
* every normal force is >= 0, else that wheel lifts off (the state cannot hold);
* the limited pin holds: ``theta1 - theta_b <= theta_max`` (eq. 23) in state 1, else link 1
  over-rotates against the wall: the sticking of the seed's Fig. 3. In the later free-pin states
  (3-2, 10) the limit bounds the state's domain instead: beyond it the pin holds link 1 and the
  robot is in a pin-limit state.

The objectives are those margins at the states' critical points: OF1 = ``mu N_W1 - F_W1`` in
state 1 at its smallest, which is at ``theta1 = 0`` (eq. 50) when the margin grows with
``theta1`` as the seed shows (Fig. 8), and legforce takes the minimum over the state so that a
design whose margin falls later is not rated by its start; OF2 = the smallest margin of state 3:
``mu N_W2 - F_W2`` over state 3-2 (the seed's definition) and ``mu N_W3 - F_W3`` of state 3-1
(legforce's addition [I]: the seed's objectives as printed leave 3-1 out, and the two change sign
together at the configuration they share, so an optimiser pressing on OF2 alone drives 3-1 to a
knife edge);
OF3, OF4 = the smallest ``mu N_W3 - F_W3`` over states 7 and 10 ([I]: the printed text is cut
after OF2; these are the analogous margins of the rear wheel).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field

import numpy as np

from legforce.errors import InputError
from legforce.progress import Progress, no_progress
from legforce.terrain.stair_profile import StairProfile
from legforce.wmr.design import WmrDesign, WmrPose
from legforce.wmr.kinematics import (
    PROGRESS_GRID_DEG,
    STATES,
    StateSpec,
    pose_variables,
    solve_configuration,
    solve_point_state,
    state_guess,
)
from legforce.wmr.kinetics import StateForces, state_forces

__all__ = [
    "CLIMB_SEQUENCE",
    "ClimbResult",
    "StateScan",
    "climb",
    "max_step",
    "objectives",
    "scan_state",
]

log = logging.getLogger(__name__)

CLIMB_SEQUENCE = ("1", "3-1", "3-2", "7", "10")
#: the state-1 grid starts at theta1 = 0, wheel 1 just at the riser (eq. 50) [deg]
STATE1_GRID_DEG = PROGRESS_GRID_DEG[PROGRESS_GRID_DEG >= 0.0]


@dataclass(frozen=True)
class StateScan:
    """A state over its domain: the forces at each sampled progress value and what failed."""

    state: str
    forces: tuple[StateForces, ...]
    failures: tuple[str, ...]
    skipped: str | None = None  # why a state that need not occur did not
    failure_kinds: tuple[str, ...] = ()  # of each failure: slip, lift-off <wheel>, sticking, ...

    @property
    def reached(self) -> bool:
        return bool(self.forces)

    @property
    def passed(self) -> bool:
        """Reached without failure, or a state that does not occur for this design."""
        return not self.failures and (self.reached or self.skipped is not None)

    @property
    def min_margin(self) -> float:
        return min((f.margin for f in self.forces), default=-np.inf)

    def progress_range_deg(self) -> tuple[float, float] | None:
        if not self.forces:
            return None
        name = STATES[self.state].progress or "theta1"
        values = [np.degrees(getattr(f.pose, name)) for f in self.forces]
        return float(min(values)), float(max(values))

    def to_dict(self) -> dict[str, object]:
        return {
            "state": self.state,
            "reached": self.reached,
            "progress": STATES[self.state].progress,
            "range_deg": self.progress_range_deg(),
            "min_margin": self.min_margin if self.reached else None,
            "failures": list(self.failures),
            "skipped": self.skipped,
        }


def _checks(design: WmrDesign, state: StateSpec, result: StateForces) -> list[tuple[str, str]]:
    """``(kind, message)`` of every check the configuration fails: ``slip``, ``lift-off <wheel>``
    or ``sticking``."""
    pose, name = result.pose, STATES[state.name].progress or "theta1"
    where = f"state {state.name} at {name} = {np.degrees(getattr(pose, name)):.2f} deg"
    out = []
    if result.margin < 0:
        message = f"{where}: friction margin mu N - F = {result.margin:.3g} N < 0 (slides back)"
        if result.stop_moment_range is not None:
            low, high = result.stop_moment_range
            message += (
                f"; a stop moment in [{low:.3g}, {high:.3g}] N m would hold it, which the rigid "
                "model cannot decide"
            )
        out.append(("slip", message))
    for wheel, (_, normal) in sorted(result.contact.items()):
        if normal < 0:
            out.append(
                (
                    f"lift-off {wheel}",
                    f"{where}: wheel {wheel} normal force {normal:.3g} N < 0 (lifts off)",
                )
            )
    if state.name == "1" and pose.theta1 - pose.theta_b > design.theta_max + 1e-12:
        out.append(
            (
                "sticking",
                f"{where}: theta1 - theta_b = {np.degrees(pose.theta1 - pose.theta_b):.2f} deg "
                f"exceeds theta_max = {np.degrees(design.theta_max):.2f} deg (sticking)",
            )
        )
    return out


def scan_state(
    design: WmrDesign,
    profile: StairProfile,
    state: StateSpec,
    grid_deg: np.ndarray = PROGRESS_GRID_DEG,
) -> StateScan:
    """Forces over the first connected range of ``grid_deg`` where the state assembles (the one
    configuration of a state without a progress variable)."""
    if state.progress is None:
        return _scan_point_state(design, profile, state)
    poses = _domain_poses(design, profile, state, np.radians(grid_deg))
    forces: list[StateForces] = []
    failures: list[str] = []
    kinds: list[str] = []
    for pose in poses:
        result = state_forces(design, pose, state)
        forces.append(result)
        for kind, message in _checks(design, state, result):
            if kind not in kinds:  # the first of each kind: where the state first fails
                kinds.append(kind)
                failures.append(message)
    if not forces:
        kinds.append("unreached")
        failures.append(f"state {state.name}: the linkage never assembles with its contacts")
    return StateScan(state.name, tuple(forces), tuple(failures), failure_kinds=tuple(kinds))


#: bisection steps that place each end of a state's domain between two grid points
#: (2 deg / 2**6 = 0.03 deg)
DOMAIN_END_STEPS = 6


def _in_domain(
    design: WmrDesign, profile: StairProfile, state: StateSpec, value: float, guess: np.ndarray
) -> WmrPose | None:
    """The state's pose at ``value`` [rad] of its progress variable, or None outside its domain
    (no assembly, a contact off its face, or, for a free-pin state other than 1, the pin beyond
    its limit: that configuration belongs to a pin-limit state such as 3-1 or 7)."""
    try:
        pose = solve_configuration(design, profile, state, value, guess)
    except InputError:
        return None
    over_limit = pose.theta1 - pose.theta_b > design.theta_max + 1e-12
    if over_limit and state.name != "1" and not state.pin_at_limit:
        return None
    return pose


def _domain_poses(
    design: WmrDesign, profile: StairProfile, state: StateSpec, values: np.ndarray
) -> list[WmrPose]:
    """Poses over the first connected run of ``values`` inside the domain (by continuation),
    with each end of the run moved by bisection to the domain's edge between grid points."""
    guess, run, before, after = state_guess(design, profile, state), [], None, None
    for k, value in enumerate(values):
        pose = _in_domain(design, profile, state, float(value), guess)
        if pose is None:
            if run:
                after = float(value)
                break
            continue
        if not run and k > 0:
            before = float(values[k - 1])
        guess = pose_variables(pose)
        run.append(pose)
    if not run:
        return []
    if before is not None:
        run.insert(0, _domain_edge(design, profile, state, run[0], before))
    if after is not None:
        run.append(_domain_edge(design, profile, state, run[-1], after))
    return run


def _domain_edge(
    design: WmrDesign, profile: StairProfile, state: StateSpec, inside: WmrPose, outside: float
) -> WmrPose:
    """The pose nearest the domain's edge between ``inside`` and the progress value ``outside``
    [rad] that is out of it."""
    name = state.progress
    assert name is not None
    good, bad = inside, outside
    for _ in range(DOMAIN_END_STEPS):
        mid = 0.5 * (getattr(good, name) + bad)
        pose = _in_domain(design, profile, state, mid, pose_variables(good))
        if pose is None:
            bad = mid
        else:
            good = pose
    return good


def _scan_point_state(design: WmrDesign, profile: StairProfile, state: StateSpec) -> StateScan:
    try:
        pose = solve_point_state(design, profile, state)
    except InputError as exc:
        return StateScan(state.name, (), (), skipped=str(exc))
    result = state_forces(design, pose, state)
    checks = _checks(design, state, result)
    return StateScan(
        state.name,
        (result,),
        tuple(message for _, message in checks),
        failure_kinds=tuple(kind for kind, _ in checks),
    )


@dataclass(frozen=True)
class ClimbResult:
    """A climb of one step: per-state scans, success, and the first failure."""

    scans: tuple[StateScan, ...]
    riser_height_m: float
    wheel_radius_m: float
    objectives: tuple[float, ...] = field(default=())

    @property
    def climbs(self) -> bool:
        return all(scan.passed for scan in self.scans)

    @property
    def first_failure(self) -> str | None:
        for scan in self.scans:
            if scan.failures:
                return scan.failures[0]
        return None

    def to_dict(self) -> dict[str, object]:
        return {
            "climbs": self.climbs,
            "riser_height": self.riser_height_m,
            "riser_over_R": self.riser_height_m / self.wheel_radius_m,
            "first_failure": self.first_failure,
            "states": [s.to_dict() for s in self.scans],
            "objectives": dict(zip(("OF1", "OF2", "OF3", "OF4"), self.objectives, strict=False)),
        }


def _objectives(scans: dict[str, StateScan]) -> tuple[float, ...]:
    state3 = scans["3-2"].min_margin
    if scans["3-1"].reached:
        state3 = min(state3, scans["3-1"].min_margin)
    return (scans["1"].min_margin, state3, scans["7"].min_margin, scans["10"].min_margin)


def climb(design: WmrDesign, profile: StairProfile) -> ClimbResult:
    """Run the modelled states of one step and check every configuration (module docstring)."""
    scans = {
        name: scan_state(
            design, profile, STATES[name], STATE1_GRID_DEG if name == "1" else PROGRESS_GRID_DEG
        )
        for name in CLIMB_SEQUENCE
    }
    ordered = tuple(scans[name] for name in CLIMB_SEQUENCE)
    return ClimbResult(ordered, profile.riser_height_m, design.R, _objectives(scans))


def objectives(design: WmrDesign, profile: StairProfile) -> tuple[float, ...]:
    """OF1..OF4 [N] of the design on the stair (to maximise)."""
    return climb(design, profile).objectives


def max_step(
    design: WmrDesign,
    profile: StairProfile,
    low_m: float | None = None,
    high_m: float | None = None,
    tol_m: float = 1e-3,
    grid_step_R: float = 0.25,
    progress: Progress | None = None,
) -> tuple[float, ClimbResult | None]:
    """Largest riser height the design climbs [m].

    Climbing is not monotone in the riser height (a design tuned for one stair may fail on a much
    lower one), so the heights from ``low_m`` (default 1.05 R) to ``high_m`` (default 8 R) are
    scanned on a grid of ``grid_step_R`` wheel radii, plus the profile's own riser height, first;
    the bisection then refines the boundary above the highest climbing height, to ``tol_m``.

    Returns the height and the climb at that height (``(0, None)`` if no grid height climbs).
    ``progress(done, total)`` is called after each climb; ``total`` counts the grid and the
    most bisection steps a grid interval needs, and the last call, ``(done, done)``, gives the
    climbs actually made.
    """
    from dataclasses import replace

    low = low_m if low_m is not None else 1.05 * design.R
    high = high_m if high_m is not None else 8.0 * design.R
    grid = np.arange(low, high + 1e-12, grid_step_R * design.R)
    heights = np.unique(np.append(grid, profile.riser_height_m))  # the given stair too
    bisections = max(0, int(np.ceil(np.log2(grid_step_R * design.R / tol_m))))
    total, done = len(heights) + bisections, 0
    report = progress or no_progress

    def attempt(height: float) -> ClimbResult:
        nonlocal done
        result = climb(design, replace(profile, riser_height_m=height))
        done += 1
        report(min(done, total - 1), total)
        return result

    results = [attempt(h) for h in heights]
    climbing = [k for k, r in enumerate(results) if r.climbs]
    if not climbing:
        report(done, done)
        return 0.0, None
    k = climbing[-1]
    best_height, best = float(heights[k]), results[k]
    if k == len(heights) - 1:
        report(done, done)
        return best_height, best
    top = float(heights[k + 1])
    while top - best_height > tol_m:
        mid = 0.5 * (best_height + top)
        result = attempt(mid)
        if result.climbs:
            best_height, best = mid, result
        else:
            top = mid
        log.info("max-step: riser %.4f m %s", mid, "climbs" if result.climbs else "fails")
    report(done, done)
    return best_height, best
