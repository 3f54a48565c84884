"""Foot-force distribution: flexibility (seed 001), stiffness, least-norm, determinate, QP."""

from legforce.forces.contacts import ContactSet, contact_set, equilibrium_matrix
from legforce.forces.load import ExternalLoad, StanceLoad, parse_load, stance_load
from legforce.forces.qp import QpOptions, installed_solvers
from legforce.forces.solution import EquilibriumResidual, FootForce, ForceSolution
from legforce.forces.solve import METHODS, solve, solve_contacts

__all__ = [
    "METHODS",
    "ContactSet",
    "EquilibriumResidual",
    "ExternalLoad",
    "FootForce",
    "ForceSolution",
    "QpOptions",
    "StanceLoad",
    "contact_set",
    "equilibrium_matrix",
    "installed_solvers",
    "parse_load",
    "solve",
    "solve_contacts",
    "stance_load",
]
