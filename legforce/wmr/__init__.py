"""The stair-climbing wheeled mobile robot of seed 000: design, climbing states, kinetics,
multi-objective optimisation of the passive linkage."""

from legforce.wmr.design import WmrDesign, WmrPose, load_wmr, wmr_pose
from legforce.wmr.kinematics import STATES, ContactSpec, StateSpec, solve_configuration, sweep
from legforce.wmr.optimize import Evaluation, OptimizationResult, ParetoPoint, optimize

__all__ = [
    "STATES",
    "ContactSpec",
    "Evaluation",
    "OptimizationResult",
    "ParetoPoint",
    "StateSpec",
    "WmrDesign",
    "WmrPose",
    "load_wmr",
    "optimize",
    "solve_configuration",
    "sweep",
    "wmr_pose",
]
