"""legforce: structural and terrain-contact solver for walking robots.

Describe a robot (``robots/*.yaml``) and a terrain (``terrain/*.yaml``), place the robot in a
stance, read back contact points and frames; later: foot forces by the flexibility method
(seed 001), friction-cone QP, joint torques, stability margins.
"""

from __future__ import annotations

__version__ = "0.1.0"

from legforce.errors import (
    AnalysisError,
    DescriptionError,
    InfeasibleError,
    InputError,
    LegforceError,
    LegforceWarning,
    MechanismError,
    PlacementError,
    ReachError,
    SingularFlexibilityError,
    TerrainError,
    TerrainInputError,
    UnknownNameError,
)
from legforce.forces import ExternalLoad, ForceSolution, QpOptions, solve
from legforce.placement import Placement, place, place_on_footholds, place_on_terrain
from legforce.robot.load import load_robot, robot_from_dict
from legforce.robot.model import Foot, RobotModel
from legforce.terrain import ContactFrame, Surface, load_terrain, terrain_from_dict

__all__ = [
    "AnalysisError",
    "ContactFrame",
    "DescriptionError",
    "ExternalLoad",
    "Foot",
    "ForceSolution",
    "InfeasibleError",
    "InputError",
    "LegforceError",
    "LegforceWarning",
    "MechanismError",
    "Placement",
    "PlacementError",
    "QpOptions",
    "ReachError",
    "RobotModel",
    "SingularFlexibilityError",
    "Surface",
    "TerrainError",
    "TerrainInputError",
    "UnknownNameError",
    "__version__",
    "load_robot",
    "load_terrain",
    "place",
    "place_on_footholds",
    "place_on_terrain",
    "robot_from_dict",
    "solve",
    "terrain_from_dict",
]
