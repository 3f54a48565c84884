"""Gaits (seed 001, section 5): plans (tripod, wave, swinging, the waved gait's body shift), the
analysis of every instant (placement, forces, margins, torques, utilisation) and its summaries,
and the failure modes over a gait."""

from legforce.core.lazy import lazy_exports

#: public name -> the module that defines it (loaded on first use)
EXPORTS = {
    "GAITS": "legforce.gait.plan",
    "GaitParameters": "legforce.gait.plan",
    "GaitPlan": "legforce.gait.plan",
    "gait_phases": "legforce.gait.plan",
    "plan_gait": "legforce.gait.plan",
    "GaitInstant": "legforce.gait.instant",
    "analyse_instant": "legforce.gait.instant",
    "instant_flags": "legforce.gait.instant",
    "pose_of": "legforce.gait.instant",
    "torque_ratio": "legforce.gait.instant",
    "GAIT_UNITS": "legforce.gait.analyse",
    "analyse_gait": "legforce.gait.analyse",
    "analyse_plan": "legforce.gait.analyse",
    "gait_joint_load_envelope": "legforce.gait.analyse",
    "gait_summary": "legforce.gait.analyse",
    "worst_instant": "legforce.gait.analyse",
    "gait_modes": "legforce.gait.modes",
}
__all__ = sorted(EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, EXPORTS)
