"""Beam sections of leg segments from their shape: area, second moments, torsion constant and
the fibre distances and moduli for stresses.

Local axes (architecture.md): x along the segment, y the proximal joint's axis made
perpendicular to x, z = x cross y. ``I_y = int z^2 dA`` resists the bending moment ``M_y``
(stress ``M_y z / I_y``), ``I_z = int y^2 dA`` the moment ``M_z`` (stress ``-M_z y / I_z``).
A rectangle's ``b`` runs along y and ``h`` along z.

Formulas (each exact for its shape unless said): round and tube, the circular section (polar
``J = I_y + I_z``, torsional shear ``T r / J`` at the outer radius); rect, the solid rectangle
with Saint-Venant's torsion constant and maximum shear by Roark's series (Roark's Formulas for
Stress and Strain, 7th ed., table 10.7 case 4; within 0.1 %, the series' own accuracy); rect_tube,
the rectangle less its hole for the area and bending, and Bredt-Batho's thin-walled closed
section for torsion (``J = 4 A_m^2 t / p_m``, ``tau = T / (2 A_m t)`` with ``A_m`` and ``p_m``
the area and perimeter of the wall's mid-line: an approximation that grows worse as the wall
thickens, a few per cent at ``t = b / 10``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from legforce.core.errors import InputError

__all__ = ["Section", "rect", "rect_tube", "round_bar", "section_from_shape", "tube"]


@dataclass(frozen=True)
class Section:
    """Geometric properties of a beam section.

    Attributes
    ----------
    shape
        ``tube``, ``rect_tube``, ``round``, ``rect`` or ``direct``.
    A_m2
        Area [m^2].
    I_y_m4, I_z_m4
        Second moments about local y and z [m^4].
    J_m4
        Torsion constant [m^4].
    c_y_m, c_z_m
        Largest distance of a fibre from the centroid along y and along z [m].
    W_t_m3
        Torsion modulus [m^3]: the largest torsional shear stress is ``T / W_t``.
    round
        Circular (biaxial bending combines to ``sqrt(M_y^2 + M_z^2)`` at one fibre).
    dimensions
        The shape's own dimensions [m], as given.
    """

    shape: str
    A_m2: float
    I_y_m4: float
    I_z_m4: float
    J_m4: float
    c_y_m: float
    c_z_m: float
    W_t_m3: float
    round: bool
    dimensions: dict[str, float]

    def to_dict(self) -> dict[str, object]:
        return {
            "shape": self.shape,
            "dimensions_m": dict(self.dimensions),
            "A_m2": self.A_m2,
            "I_y_m4": self.I_y_m4,
            "I_z_m4": self.I_z_m4,
            "J_m4": self.J_m4,
            "c_y_m": self.c_y_m,
            "c_z_m": self.c_z_m,
            "W_t_m3": self.W_t_m3,
        }


def _positive(shape: str, **values: float) -> None:
    for key, value in values.items():
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
            raise InputError(f"section {shape}: {key} must be a positive length [m], got {value!r}")


def tube(outer_diameter: float, wall: float) -> Section:
    """Circular tube of outer diameter ``D`` and wall ``t`` [m] (``t < D / 2``)."""
    _positive("tube", outer_diameter=outer_diameter, wall=wall)
    if wall >= outer_diameter / 2:
        raise InputError(
            f"section tube: wall {wall!r} m must be less than the outer radius "
            f"{outer_diameter / 2!r} m (a solid bar is shape round)"
        )
    return _circle(
        "tube",
        outer_diameter,
        outer_diameter - 2 * wall,
        {"outer_diameter": outer_diameter, "wall": wall},
    )


def round_bar(d: float) -> Section:
    """Solid circular bar of diameter ``d`` [m]."""
    _positive("round", d=d)
    return _circle("round", d, 0.0, {"d": d})


def _circle(shape: str, D: float, d: float, dims: dict[str, float]) -> Section:
    area = math.pi / 4 * (D**2 - d**2)
    second = math.pi / 64 * (D**4 - d**4)
    polar = 2 * second
    return Section(shape, area, second, second, polar, D / 2, D / 2, polar / (D / 2), True, dims)


def rect(b: float, h: float) -> Section:
    """Solid rectangle, ``b`` along local y and ``h`` along local z [m]."""
    _positive("rect", b=b, h=h)
    long, short = max(b, h) / 2, min(b, h) / 2  # Roark's half-sides a >= b
    ratio = short / long
    K = long * short**3 * (16 / 3 - 3.36 * ratio * (1 - ratio**4 / 12))
    factor = 1 + 0.6095 * ratio + 0.8865 * ratio**2 - 1.8023 * ratio**3 + 0.9100 * ratio**4
    tau_per_T = 3 * factor / (8 * long * short**2)
    return Section(
        "rect",
        b * h,
        b * h**3 / 12,
        h * b**3 / 12,
        K,
        b / 2,
        h / 2,
        1 / tau_per_T,
        False,
        {"b": b, "h": h},
    )


def rect_tube(b: float, h: float, wall: float) -> Section:
    """Rectangular tube of outer sides ``b`` (along y) and ``h`` (along z) and wall ``t`` [m]."""
    _positive("rect_tube", b=b, h=h, wall=wall)
    if wall >= min(b, h) / 2:
        raise InputError(
            f"section rect_tube: wall {wall!r} m must be less than half the shorter side "
            f"{min(b, h) / 2!r} m (a solid bar is shape rect)"
        )
    bi, hi = b - 2 * wall, h - 2 * wall
    mid_area = (b - wall) * (h - wall)
    mid_perimeter = 2 * ((b - wall) + (h - wall))
    return Section(
        "rect_tube",
        b * h - bi * hi,
        (b * h**3 - bi * hi**3) / 12,
        (h * b**3 - hi * bi**3) / 12,
        4 * mid_area**2 * wall / mid_perimeter,
        b / 2,
        h / 2,
        2 * mid_area * wall,
        False,
        {"b": b, "h": h, "wall": wall},
    )


def section_from_shape(spec: dict[str, object]) -> Section:
    """A :class:`Section` from a description's ``section`` mapping: ``{shape: tube,
    outer_diameter, wall}``, ``{shape: rect_tube, b, h, wall}``, ``{shape: round, d}``,
    ``{shape: rect, b, h}`` or ``{shape: direct, A, I_y, I_z, J, c_y, c_z}`` (``W_y, W_z`` the
    section moduli in place of the fibre distances; ``W_t`` optional, else ``J / max(c)``)."""
    shape = spec.get("shape")
    dims = {k: v for k, v in spec.items() if k != "shape"}
    makers = {"tube": tube, "rect_tube": rect_tube, "round": round_bar, "rect": rect}
    if shape in makers:
        try:
            return makers[shape](**dims)  # type: ignore[operator]
        except TypeError:
            need = {
                "tube": "outer_diameter, wall",
                "rect_tube": "b, h, wall",
                "round": "d",
                "rect": "b, h",
            }[shape]
            raise InputError(
                f"section {shape}: give exactly {need} [m], got {sorted(dims)}"
            ) from None
    if shape == "direct":
        return _direct(dims)
    raise InputError(f"section shape {shape!r} is not one of tube, rect_tube, round, rect, direct")


def _direct(dims: dict[str, object]) -> Section:
    required = ("A", "I_y", "I_z", "J")
    missing = [k for k in required if k not in dims]
    if missing:
        raise InputError(f"section direct: missing {', '.join(missing)}")
    _positive("direct", **{k: dims[k] for k in required})  # type: ignore[arg-type]
    I_y, I_z = float(dims["I_y"]), float(dims["I_z"])  # type: ignore[arg-type]
    if "c_y" in dims and "c_z" in dims:
        _positive("direct", c_y=dims["c_y"], c_z=dims["c_z"])  # type: ignore[arg-type]
        c_y, c_z = float(dims["c_y"]), float(dims["c_z"])  # type: ignore[arg-type]
    elif "W_y" in dims and "W_z" in dims:
        _positive("direct", W_y=dims["W_y"], W_z=dims["W_z"])  # type: ignore[arg-type]
        c_z, c_y = I_y / float(dims["W_y"]), I_z / float(dims["W_z"])  # type: ignore[arg-type]
    else:
        raise InputError(
            "section direct: give the fibre distances c_y, c_z or the moduli W_y, W_z [m, m^3]"
        )
    J = float(dims["J"])  # type: ignore[arg-type]
    W_t = float(dims["W_t"]) if "W_t" in dims else J / max(c_y, c_z)  # type: ignore[arg-type]
    extra = set(dims) - {"A", "I_y", "I_z", "J", "c_y", "c_z", "W_y", "W_z", "W_t"}
    if extra:
        raise InputError(f"section direct: unknown keys {sorted(extra)}")
    return Section("direct", float(dims["A"]), I_y, I_z, J, c_y, c_z, W_t, False, {})  # type: ignore[arg-type]
