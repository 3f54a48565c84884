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

from legforce.core.lazy import lazy_exports

#: public name -> the module that defines it (loaded on first use)
EXPORTS = {
    "Ground": "legforce.leg.ground",
    "LegForces": "legforce.leg.kinetostatics",
    "LegKinematics": "legforce.leg.kinematics",
    "LegMechanism": "legforce.leg.model",
    "Sole": "legforce.leg.sole",
    "StepResult": "legforce.leg.step",
    "analyse_step": "legforce.leg.step",
    "build_sole": "legforce.leg.sole",
    "ground_of_terrain": "legforce.leg.ground",
    "leg_from_dict": "legforce.leg.model",
    "load_leg": "legforce.leg.model",
    "solve_forces": "legforce.leg.kinetostatics",
    "solve_kinematics": "legforce.leg.kinematics",
}
__all__ = sorted(EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, EXPORTS)
