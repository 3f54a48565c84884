"""Foot-force distribution: flexibility (seed 001), stiffness, least-norm, determinate, QP."""

from legforce.core.lazy import lazy_exports

#: public name -> the module that defines it (loaded on first use)
EXPORTS = {
    "METHODS": "legforce.forces.distribute",
    "ContactSet": "legforce.stance.contacts",
    "EquilibriumResidual": "legforce.forces.solution",
    "ExternalLoad": "legforce.stance.load",
    "FootForce": "legforce.forces.solution",
    "ForceSolution": "legforce.forces.solution",
    "QpOptions": "legforce.forces.qp",
    "StanceLoad": "legforce.stance.load",
    "contact_set": "legforce.stance.contacts",
    "equilibrium_matrix": "legforce.stance.contacts",
    "installed_solvers": "legforce.forces.qp",
    "parse_load": "legforce.stance.load",
    "solve": "legforce.forces.distribute",
    "solve_contacts": "legforce.forces.distribute",
    "stance_load": "legforce.stance.load",
}
__all__ = sorted(EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, EXPORTS)
