"""The names of the foot-force methods (a leaf module: the CLI's parsers import it without
loading the solvers)."""

from __future__ import annotations

__all__ = ["ELASTIC_METHODS", "METHODS"]

METHODS = (
    "flexibility",
    "stiffness",
    "least-norm",
    "determinate",
    "qp",
    "elastic-friction",
    "stick-slip",
)
#: the methods that solve the legs' elastic structure (they take foothold errors)
ELASTIC_METHODS = ("flexibility", "stiffness", "elastic-friction", "stick-slip")
