"""Materials of leg segments: a small shipped table, each value with its source.

The seeds give no materials. These are handbook or data-sheet values chosen by legforce as
plausible choices for a walking robot's legs; ``allowable_Pa`` is the stress a safety factor is
taken against (the yield strength of the metals, a design allowable for the composite and the
tensile strength of the printed polymer), not a design stress.
"""

from __future__ import annotations

from dataclasses import dataclass

from legforce.core.errors import InputError

__all__ = ["MATERIALS", "Material", "inline_material", "material"]


@dataclass(frozen=True)
class Material:
    """An isotropic (or, for a composite tube, effective) linear-elastic material.

    Attributes
    ----------
    name
        Key in :data:`MATERIALS`, or ``inline``.
    E_Pa, G_Pa
        Young's and shear moduli [Pa].
    density_kg_m3
        Density [kg/m^3].
    allowable_Pa
        Stress the safety factor is taken against [Pa] (see the module notes).
    source
        Where the values come from.
    """

    name: str
    E_Pa: float
    G_Pa: float
    density_kg_m3: float
    allowable_Pa: float
    source: str

    def __post_init__(self) -> None:
        for key in ("E_Pa", "G_Pa", "density_kg_m3", "allowable_Pa"):
            value = getattr(self, key)
            if not (value > 0 and value < float("inf")):
                raise InputError(
                    f"material {self.name}: {key} must be positive and finite, got {value!r}"
                )

    def to_dict(self) -> dict[str, object]:
        return {
            "name": self.name,
            "E_Pa": self.E_Pa,
            "G_Pa": self.G_Pa,
            "density_kg_m3": self.density_kg_m3,
            "allowable_Pa": self.allowable_Pa,
            "source": self.source,
        }


MATERIALS: dict[str, Material] = {
    m.name: m
    for m in (
        Material(
            "aluminium-6061-t6",
            68.9e9,
            26.0e9,
            2700.0,
            276e6,
            "ASM Aerospace Specification Metals data sheet for 6061-T6 (E 68.9 GPa, G 26 GPa, "
            "density 2.70 g/cm^3, tensile yield 276 MPa)",
        ),
        Material(
            "aluminium-7075-t6",
            71.7e9,
            26.9e9,
            2810.0,
            503e6,
            "ASM Aerospace Specification Metals data sheet for 7075-T6 (E 71.7 GPa, G 26.9 GPa, "
            "density 2.81 g/cm^3, tensile yield 503 MPa)",
        ),
        Material(
            "steel-s355",
            210e9,
            81e9,
            7850.0,
            355e6,
            "EN 10025-2 S355 (yield 355 MPa for thickness <= 16 mm); E 210 GPa, G 81 GPa and "
            "density 7850 kg/m^3 from EN 1993-1-1 clause 3.2.6",
        ),
        Material(
            "cfrp-tube",
            70e9,
            20e9,
            1550.0,
            400e6,
            "legforce's choice for a roll-wrapped carbon-fibre tube with 0 and +-45 deg plies "
            "(typical of manufacturers' data sheets: axial E 60-90 GPa, shear G 15-25 GPa, "
            "density 1.5-1.6 g/cm^3); 400 MPa is a design allowable well below the ~1 GPa "
            "failure stress of such tubes, not a measured value",
        ),
        Material(
            "pa12-printed",
            1.65e9,
            0.59e9,
            930.0,
            48e6,
            "EOS PA 2200 (laser-sintered PA12) material data sheet: E 1650 MPa, tensile "
            "strength 48 MPa, density 0.93 g/cm^3; G from E / (2 (1 + nu)) with nu = 0.4 "
            "(legforce's assumption)",
        ),
    )
}


def material(name: str) -> Material:
    """The shipped material ``name`` (:data:`MATERIALS`); raises :class:`InputError` naming
    the shipped ones."""
    try:
        return MATERIALS[name]
    except KeyError:
        raise InputError(
            f"unknown material {name!r}; shipped: {', '.join(sorted(MATERIALS))} "
            "(or give E, G, density and allowable inline)"
        ) from None


def inline_material(spec: dict[str, object]) -> Material:
    """A :class:`Material` from a description's inline ``{E, G, density, allowable[, source]}``
    [Pa, Pa, kg/m^3, Pa]."""
    keys = {"E": "E_Pa", "G": "G_Pa", "density": "density_kg_m3", "allowable": "allowable_Pa"}
    missing = [k for k in keys if k not in spec]
    extra = sorted(set(spec) - set(keys) - {"source"})
    if missing or extra:
        raise InputError(
            "inline material: give E, G [Pa], density [kg/m^3] and allowable [Pa] (and "
            f"optionally source); missing {missing}, unknown {extra}"
        )
    values = {}
    for key, field_name in keys.items():
        value = spec[key]
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise InputError(f"inline material: {key} must be a number, got {value!r}")
        values[field_name] = float(value)
    return Material("inline", source=str(spec.get("source", "given inline")), **values)
