"""The stair-climbing wheeled mobile robot of seed 000: design, climbing states, kinetics,
multi-objective optimisation of the passive linkage."""

from legforce.core.lazy import lazy_exports

#: public name -> the module that defines it (loaded on first use)
EXPORTS = {
    "STATES": "legforce.wmr.kinematics",
    "ContactSpec": "legforce.wmr.kinematics",
    "Evaluation": "legforce.wmr.optimize",
    "OptimizationResult": "legforce.wmr.optimize",
    "ParetoPoint": "legforce.wmr.optimize",
    "StateSpec": "legforce.wmr.kinematics",
    "WmrDesign": "legforce.wmr.design",
    "WmrPose": "legforce.wmr.design",
    "load_wmr": "legforce.wmr.design",
    "solve_configuration": "legforce.wmr.kinematics",
    "sweep": "legforce.wmr.kinematics",
    "wmr_pose": "legforce.wmr.design",
}
__all__ = sorted(EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, EXPORTS)
