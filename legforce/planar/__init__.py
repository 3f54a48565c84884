"""Planar quasi-static equilibrium of linkages: the stair-climbing wheeled robot of seed 000
and the walking robot's leg mechanism of seed 001 are both built on it.

>>> from legforce.planar import Body, Contact, Load, PlanarSystem
>>> ladder = PlanarSystem(
...     bodies=[Body("ladder", moment_point=(0.0, 0.0))],
...     contacts=[
...         Contact("floor", "ladder", (0.0, 0.0), normal=(0.0, 1.0)),
...         Contact("wall", "ladder", (1.0, 2.0), normal=(-1.0, 0.0), law="frictionless"),
...     ],
...     loads=[Load.weight("ladder", (0.5, 1.0), mass=10.0)],
... )
>>> round(ladder.solve()["F_floor"], 6)  # W/2 cot(angle), cot = 1/2
24.525
"""

from legforce.core.lazy import lazy_exports

#: public name -> the module that defines it (loaded on first use)
EXPORTS = {
    "FRICTION_LAWS": "legforce.planar.elements",
    "Body": "legforce.planar.elements",
    "Contact": "legforce.planar.elements",
    "FrictionLaw": "legforce.planar.elements",
    "Load": "legforce.planar.elements",
    "Pin": "legforce.planar.elements",
    "PlanarSolution": "legforce.planar.assembler",
    "PlanarSystem": "legforce.planar.assembler",
}
__all__ = sorted(EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, EXPORTS)
