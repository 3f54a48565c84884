"""The planar leg mechanism of seed 001 sect. 8: a link AB from the hip, a link BC and a foot
pinned at C whose curved sole rolls on the ground; kinematics with the rolling sole (eqs.
(26)-(27)), kinetostatics with inertia (eqs. (28)-(30)), slip, lift-off and tipping over a stance
phase, the choice of the sole's shape, and the gravity-compensation cam
(:mod:`legforce.leg.cam`, seed-math 2.8).

>>> from legforce.leg import analyse_step, ground_of_terrain, load_leg
>>> from legforce.terrain.load import load_terrain
>>> result = analyse_step(load_leg("leg_mechanism"), ground_of_terrain(load_terrain("flat")))
>>> result.summary()["power_residual_max_rel"] < 1e-8
True
"""

from __future__ import annotations

from legforce.leg.ground import Ground, ground_of_terrain
from legforce.leg.kinematics import LegKinematics, solve_kinematics
from legforce.leg.kinetostatics import LegForces, solve_forces
from legforce.leg.model import LegMechanism, leg_from_dict, load_leg
from legforce.leg.sole import Sole, build_sole
from legforce.leg.step import StepResult, analyse_step

__all__ = [
    "Ground",
    "LegForces",
    "LegKinematics",
    "LegMechanism",
    "Sole",
    "StepResult",
    "analyse_step",
    "build_sole",
    "ground_of_terrain",
    "leg_from_dict",
    "load_leg",
    "solve_forces",
    "solve_kinematics",
]
