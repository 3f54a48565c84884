"""The stair-climbing wheeled mobile robot of seed 000: design, climbing states, kinetics."""

from legforce.wmr.design import WmrDesign, WmrPose, load_wmr, wmr_pose
from legforce.wmr.kinematics import STATES, ContactSpec, StateSpec, solve_configuration, sweep

__all__ = [
    "STATES",
    "ContactSpec",
    "StateSpec",
    "WmrDesign",
    "WmrPose",
    "load_wmr",
    "solve_configuration",
    "sweep",
    "wmr_pose",
]
