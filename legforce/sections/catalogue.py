"""Tube catalogues for leg sizing: a YAML list of round tube sizes ``{outer_diameter, wall}``
[m] (legforce ships ``round_tubes``, its choice of common metric sizes: the file says so)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from legforce.core import validation
from legforce.core.description import PositiveRobotLength, Strict, load_yaml, validate
from legforce.sections.shapes import Section, tube

__all__ = ["SHIPPED_CATALOGUES", "TubeSize", "load_catalogue"]

_DATA = Path(__file__).resolve().parent / "data"
#: shipped catalogue name -> file
SHIPPED_CATALOGUES = {p.stem: p for p in sorted(_DATA.glob("*.yaml"))}


@dataclass(frozen=True)
class TubeSize:
    """A round tube of outer diameter ``outer_diameter_m`` and wall ``wall_m`` [m]."""

    outer_diameter_m: float
    wall_m: float

    def section(self) -> Section:
        return tube(self.outer_diameter_m, self.wall_m)

    @property
    def area_m2(self) -> float:
        D, d = self.outer_diameter_m, self.outer_diameter_m - 2 * self.wall_m
        return math.pi / 4 * (D**2 - d**2)


class _SizeSpec(Strict):
    outer_diameter: PositiveRobotLength = validation.Field(description="outer diameter [m]")
    wall: PositiveRobotLength = validation.Field(description="wall thickness [m]")

    @validation.model_validator(mode="after")
    def _wall_inside(self) -> _SizeSpec:
        if self.wall >= self.outer_diameter / 2:
            raise ValueError(
                f"wall {self.wall!r} m must be less than the outer radius "
                f"{self.outer_diameter / 2!r} m"
            )
        return self


class _CatalogueSpec(Strict):
    source: str = validation.Field(description="where the sizes come from")
    sizes: list[_SizeSpec] = validation.Field(min_length=1, description="the tube sizes")


def load_catalogue(name_or_path: str) -> tuple[TubeSize, ...]:
    """The sizes of a shipped catalogue (``round_tubes``) or a catalogue file, lightest (least
    area) first, the larger diameter first among equal areas.

    Raises
    ------
    InputError
        No such file or shipped name, or an invalid catalogue (the key path named).
    """
    from legforce.core.errors import UnknownNameError

    path = Path(name_or_path)
    if not path.is_file():
        if path.suffix or name_or_path not in SHIPPED_CATALOGUES:
            raise UnknownNameError(
                f"--catalogue {name_or_path}: no such file or shipped catalogue (shipped: "
                f"{', '.join(SHIPPED_CATALOGUES)})"
            )
        path = SHIPPED_CATALOGUES[name_or_path]
    spec = validate(_CatalogueSpec, load_yaml(path, what="the tube catalogue"), str(path))
    sizes = {TubeSize(float(s.outer_diameter), float(s.wall)) for s in spec.sizes}
    return tuple(sorted(sizes, key=lambda s: (s.area_m2, -s.outer_diameter_m)))
