"""What a stance's foot forces mean, in words, where they are printed (issue 25, item 1): the
force table's legend and a one-line note for each answer a newcomer would not expect, naming
the method that answers the question it raises.

The notes, each from the solution alone (no other method is run):

* a support foot that pulls the ground (``N < 0``): a foot cannot pull; the pinned methods
  (:data:`PINNED_METHODS`, the only ones with notes) treat contacts as bilateral,
  ``--method elastic-friction`` as unilateral;
* a support foot that carries almost nothing (``N`` below :data:`LIGHT_SHARE` of an even share
  ``W / n``);
* a friction use ``T / (mu N)`` above :data:`HIGH_FRICTION_USE` where the ground at the foot
  is tilted less than :data:`GENTLE_SLOPE_DEG` (the tilt alone needs ``tan(slope) / mu``, far
  less): the loaded legs push the pinned feet apart along the ground, and every foot is held
  there by friction.

The thresholds are this project's choices (not the seeds'): 1 % of an even share is well below
any foothold error's effect on a hexapod (tens of newtons per millimetre, see the sensitivity
in ``solve --json``); 0.9 leaves a tenth of the cone; 15 degrees needs ``tan 15 = 0.27`` of
friction, a third of the usual ``mu`` of 0.6-0.8.
"""

from __future__ import annotations

import math

import numpy as np

from legforce.core.vec import angle_deg
from legforce.forces.solution import ForceSolution

__all__ = [
    "FORCE_LEGEND",
    "GENTLE_SLOPE_DEG",
    "HIGH_FRICTION_USE",
    "LIGHT_SHARE",
    "PINNED_METHODS",
    "STABILITY_LEGEND",
    "force_notes",
]

#: a support foot with N below this share of an even share W / n carries "almost nothing"
LIGHT_SHARE = 0.01
#: a friction use above this is worth a note on gentle ground
HIGH_FRICTION_USE = 0.9
#: ground at a foot tilted less than this [deg] is gentle
GENTLE_SLOPE_DEG = 15.0

#: the force table's columns, in words (under the table, as the CLI and the report print it)
FORCE_LEGEND = (
    "Fx Fy Fz: the terrain's force on the foot, world axes; N: its normal component (pressing "
    "the foot on the ground), T: its tangential one, in the contact plane; mu: the friction "
    "coefficient; T/muN: friction use (1 = at the edge of the friction cone); status: ok, slip "
    "(T > mu N: friction cannot hold it), LIFT-OFF (N < 0: the ground would have to pull), "
    "unloaded (no force)"
)

STABILITY_LEGEND = (
    "support polygon: its corners, the support feet projected along gravity; ssm: the shortest "
    "distance from the centre of mass's "
    "projection to an edge (positive inside); longitudinal: that distance along the heading; "
    "energy: the least work that tips the robot over an edge, energy_normalized: the rise of the "
    "centre of mass it takes; force_angle: Papadopoulos and Rey's measure (the smallest tipping "
    "angle [rad] times the centre of mass's distance to that edge [m] times the net force [N]); "
    "edge: the edge that sets the margin. Statically stable: ssm and force_angle above 0"
)

#: the methods whose answers get notes: they pin the feet (contacts bilateral, no sliding), so a
#: high T/muN is a demand on friction and a negative N a pull no foot can give
PINNED_METHODS = ("flexibility", "stiffness", "least-norm", "determinate")


def force_notes(solution: ForceSolution) -> list[str]:
    """One line for each surprising answer of ``solution`` (module notes), in the feet's order:
    pulling feet, then feet that carry almost nothing, then high friction use on gentle ground
    (one line for all such feet, naming the largest)."""
    feet = solution.feet
    if not feet or solution.method not in PINNED_METHODS:
        return []  # a QP's or an elastic-friction run's friction use is its answer, not a quirk
    even_N = solution.load.weight_N / len(feet)
    gravity = np.asarray(solution.load.gravity, dtype=float)
    up = -gravity / math.sqrt(float(gravity @ gravity))  # a terrain's gravity is never zero
    notes = [_pulls(f, solution.method) for f in feet if f.lift_off]
    notes += [
        _light(f, even_N, len(feet))
        for f in feet
        if not f.lift_off and 0.0 <= f.N < LIGHT_SHARE * even_N
    ]
    gentle = [
        (f, angle_deg(f.normal, up))  # the ground's tilt at the foot
        for f in feet
        if f.N > 0.0 and f.friction_use > HIGH_FRICTION_USE
    ]
    gentle = [(f, slope) for f, slope in gentle if slope < GENTLE_SLOPE_DEG]
    if gentle:
        notes.append(_high_use(gentle, solution.method))
    return notes


def _pulls(foot, method: str) -> str:
    return (
        f"note: {foot.name} pulls the ground (N = {foot.N:.3g} N): a foot cannot pull, and the "
        f"{method} method holds the feet on the ground both ways, so this stance holds only if "
        f"{foot.name} were held down. Whether it holds without: --method elastic-friction "
        "(unilateral contacts with friction) and legforce stability"
    )


def _light(foot, even_N: float, count: int) -> str:
    share = 100.0 * foot.N / even_N
    return (
        f"note: {foot.name} carries almost nothing (N = {foot.N:.3g} N, {share:.2g} % of an even "
        f"share W/{count}): the legs' stiffnesses send the load to the other feet, and a "
        "millimetre of foothold error changes it (sensitivity in --json); the most even "
        "sharing statics allows: --method least-norm"
    )


def _high_use(feet_slopes: list, method: str) -> str:
    foot, slope = max(feet_slopes, key=lambda fs: fs[0].friction_use)
    others = len(feet_slopes) - 1
    which = foot.name + (f" (and {others} more)" if others else "")
    return (
        f"note: T/muN reaches {foot.friction_use:.3f} at {which} on ground tilted only "
        f"{slope:.1f} deg: the {method} method pins the feet, and the loaded legs push them "
        "apart along the ground, every foot held there by friction. The least friction any "
        "distribution needs: --method qp --objective min-friction; whether the feet would "
        "slide: --method elastic-friction"
    )
