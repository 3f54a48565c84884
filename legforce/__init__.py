"""legforce: structural and terrain-contact solver for walking robots.

Describe a robot (``robots/*.yaml``, or any URDF with a sidecar) and a terrain
(``terrain/*.yaml``), place the robot in a stance, and distribute its weight over the feet by
the flexibility method (seed 001), a friction-cone QP or the other methods of
:mod:`legforce.forces`; the results carry joint torques and loads and the equilibrium residual.

The names below load on first use (:mod:`legforce.core.lazy`): ``import legforce`` is cheap, and
the packages by role (``core``, ``sections``, ``robot``, ``terrain``, ``stance``, ``beams``,
``forces``, ``stability``, ``carry``, ``design``, ``gait``, ``report``, ``view``, ``planar``,
``leg``, ``wmr``, ``cli``) are described in docs/architecture.md.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from legforce.core.lazy import lazy_exports

__version__ = "0.1.0"

#: public name -> the module that defines it (loaded on first use)
EXPORTS = {
    "AnalysisError": "legforce.core.errors",
    "Capacity": "legforce.carry",
    "ContactFrame": "legforce.terrain",
    "DescriptionError": "legforce.core.errors",
    "ExternalLoad": "legforce.forces",
    "Foot": "legforce.robot.model",
    "ForceSolution": "legforce.forces",
    "InfeasibleError": "legforce.core.errors",
    "InputError": "legforce.core.errors",
    "LegforceError": "legforce.core.errors",
    "LegforceWarning": "legforce.core.errors",
    "MechanismError": "legforce.core.errors",
    "Placement": "legforce.stance.placement",
    "PlacementError": "legforce.core.errors",
    "QpOptions": "legforce.forces",
    "ReachError": "legforce.core.errors",
    "RobotModel": "legforce.robot.model",
    "SingularFlexibilityError": "legforce.core.errors",
    "Surface": "legforce.terrain",
    "TerrainError": "legforce.core.errors",
    "TerrainInputError": "legforce.core.errors",
    "UnknownNameError": "legforce.core.errors",
    "load_robot": "legforce.robot.load",
    "load_terrain": "legforce.terrain",
    "capacity": "legforce.carry",
    "place": "legforce.stance.placement",
    "place_on_footholds": "legforce.stance.placement",
    "place_on_terrain": "legforce.stance.placement",
    "robot_from_dict": "legforce.robot.load",
    "solve": "legforce.forces",
    "terrain_from_dict": "legforce.terrain",
}
__all__ = [
    "AnalysisError",
    "Capacity",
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
    "capacity",
    "load_robot",
    "load_terrain",
    "place",
    "place_on_footholds",
    "place_on_terrain",
    "robot_from_dict",
    "solve",
    "terrain_from_dict",
]
__getattr__, __dir__ = lazy_exports(__name__, EXPORTS)

if TYPE_CHECKING:  # the same names, eagerly, for type checkers and editors
    from legforce.carry import Capacity, capacity
    from legforce.core.errors import (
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
    from legforce.robot.load import load_robot, robot_from_dict
    from legforce.robot.model import Foot, RobotModel
    from legforce.stance.placement import Placement, place, place_on_footholds, place_on_terrain
    from legforce.terrain import ContactFrame, Surface, load_terrain, terrain_from_dict
