"""The failure modes of a leg segment beside yield (issue 22, part 2): second-order moments,
member buckling, local wall buckling and the least wall.

Each mode gives a safety factor, the load factor on the stance's forces at which the mode's
limit is reached (1 / utilisation); a segment's governing mode is its least. legforce's rules,
each with its source:

* **Yield, second order.** The first-order moments of :mod:`legforce.beams.internal`
  amplified by ``B = 1 / (1 - F / lambda)`` at load factor ``F`` (``lambda`` the leg frame's
  elastic buckling factor, :mod:`legforce.beams.frame_buckling`): the approximate second-order
  analysis of AISC 360-16 Appendix 8 (its ``B2 = 1 / (1 - alpha P_story / P_e,story)`` with
  ``alpha = 1`` and ``P_e,story / P_story = lambda``), applied to every bending moment, which is
  conservative for moments the buckling mode does not amplify. The safety factor is the ``F``
  at which the von Mises stress with the amplified moments reaches the allowable stress
  (``F < lambda`` always); torsion and axial force are not amplified.
* **Member buckling.** The Johnson parabola on the segment's elastic critical stress at the
  frame's buckling, ``sigma_E = lambda |N| / A``: ``sigma_cr = sigma_E`` where
  ``sigma_E <= sigma_y / 2``, else ``sigma_y (1 - sigma_y / (4 sigma_E))`` (J. B. Johnson's
  column formula, as in Shigley's *Mechanical Engineering Design*, 10th ed., section 4-12, with
  the effective length the frame's mode implies); ``sigma_y`` is the material's allowable stress
  (the yield strength of the shipped metals). Safety ``sigma_cr A / |N|``; a segment in tension
  cannot buckle.
* **Local wall buckling.** A round tube's wall reaches the lower of two stresses: the
  inelastic local buckling of AISC 360-16 (eq. E7-7: ``Q F_y`` with
  ``Q = 0.038 E / (F_y D / t) + 2 / 3`` beyond the slender limit ``D / t > 0.11 E / F_y``,
  ``Q = 1`` within it), and the elastic shell buckling stress under axial compression
  ``gamma E t / (R sqrt(3 (1 - nu^2)))`` with NASA SP-8007 (1968)'s knockdown
  ``gamma = 1 - 0.901 (1 - exp(-sqrt(R / t) / 16))`` (``R`` the mean radius; the axial
  knockdown, the lower of the axial and bending ones, for the compressed fibre under any
  combination), which governs the thinnest walls. A rectangular tube's widest wall: the yield
  stress or its buckling as a plate simply supported on its edges in uniform compression,
  ``4 pi^2 E / (12 (1 - nu^2)) (t / b)^2`` (``b`` its centreline width; Timoshenko and Gere,
  *Theory of Elastic Stability*, 1961, section 9.2), the lower. ``nu = E / (2 G) - 1``
  where it lies in [0, 0.5), else 0.3 (an orthotropic composite's effective moduli: legforce's
  choice). The safety is the load factor at which the most compressed fibre's stress (axial
  and second-order bending) reaches it. Solid sections have no wall; a section given by its
  constants only (``direct``) is unchecked for it, by name.
* **Least wall.** A tube's wall at least :data:`MIN_WALL_M` (0.5 mm, about the thinnest
  drawn aluminium tube a workshop can machine and join; legforce's choice, configurable): a
  pass or a failure, not a factor.

Not checked: fatigue, welds, fasteners, bearings' ratings, transverse shear, lateral-torsional
buckling of open sections (legforce's sections are closed or solid), and the joints' housings.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from legforce.beams.internal import FibreCoefficients, FibreStress
from legforce.sections.materials import Material
from legforce.sections.shapes import Section

__all__ = [
    "MIN_WALL_M",
    "MODES",
    "NOT_CHECKED",
    "RowSections",
    "least_safeties",
    "local_wall_stress",
    "member_buckling_safety",
    "poisson_ratio",
    "row_safeties",
    "second_order_safety",
    "wall_thickness",
]

#: what no check of legforce covers (module notes), as the outputs say it
NOT_CHECKED = (
    "fatigue, welds, fasteners, bearings' ratings, transverse shear, joint housings; segments "
    "without a section by shape are in the frame's buckling only"
)
#: the least wall of a tube [m] (module notes: legforce's choice)
MIN_WALL_M = 0.5e-3
#: the modes with a safety factor, in the order they are shown
MODES = ("yield", "yield_2nd_order", "member_buckling", "local_wall", "frame_buckling")
#: bisection steps of :func:`second_order_safety` (relative width 2^-60 of the bracket)
_BISECTIONS = 60


def poisson_ratio(material: Material) -> float:
    """``E / (2 G) - 1`` where in [0, 0.5), else 0.3 (module notes)."""
    nu = material.E_Pa / (2.0 * material.G_Pa) - 1.0
    return nu if 0.0 <= nu < 0.5 else 0.3


def wall_thickness(section: Section) -> float | None:
    """The wall of a tube or rectangular tube [m] (``None``: solid, or given by constants)."""
    if section.shape in ("tube", "rect_tube"):
        return float(section.dimensions["wall"])
    return None


def local_wall_stress(section: Section, material: Material) -> float | None:
    """The compressive stress at which the section's wall buckles locally [Pa] (module
    notes; ``None``: no wall, or unchecked)."""
    nu = poisson_ratio(material)
    E = material.E_Pa
    F_y = material.allowable_Pa
    if section.shape == "tube":
        D, t = section.dimensions["outer_diameter"], section.dimensions["wall"]
        R = 0.5 * (D - t)
        gamma = 1.0 - 0.901 * (1.0 - math.exp(-math.sqrt(R / t) / 16.0))
        elastic = gamma * E * t / (R * math.sqrt(3.0 * (1.0 - nu**2)))
        slender = D / t > 0.11 * E / F_y
        Q = 0.038 * E / (F_y * D / t) + 2.0 / 3.0 if slender else 1.0
        return min(Q * F_y, elastic)
    if section.shape == "rect_tube":
        dims = section.dimensions
        t = dims["wall"]
        b = max(dims["b"], dims["h"]) - t
        return min(F_y, 4.0 * math.pi**2 * E / (12.0 * (1.0 - nu**2)) * (t / b) ** 2)
    return None


@dataclass(frozen=True)
class RowSections:
    """Each row's section for the mode checks: one segment's stations (:meth:`of`), or every
    checked segment of a stance at once (:meth:`concatenate`), so that one bisection serves
    them all. Fields are (k,) arrays."""

    fibre: FibreCoefficients
    area_m2: np.ndarray
    allowable_Pa: np.ndarray
    #: the wall's local buckling stress [Pa] (NaN: no wall, or unchecked)
    wall_limit_Pa: np.ndarray

    @classmethod
    def of(cls, section: Section, material: Material, count: int) -> RowSections:
        c = FibreCoefficients.of(section)
        wall = local_wall_stress(section, material)
        return cls(
            FibreCoefficients(*(np.full(count, float(getattr(c, f))) for f in _FIBRE_FIELDS)),
            np.full(count, section.A_m2),
            np.full(count, material.allowable_Pa),
            np.full(count, math.nan if wall is None else wall),
        )

    @classmethod
    def concatenate(cls, parts: list[RowSections]) -> RowSections:
        fibre = FibreCoefficients(
            *(np.concatenate([getattr(p.fibre, f) for p in parts]) for f in _FIBRE_FIELDS)
        )
        rest = (np.concatenate([getattr(p, f) for p in parts]) for f in _ROW_FIELDS)
        return cls(fibre, *rest)


_FIBRE_FIELDS = tuple(f.name for f in dataclasses.fields(FibreCoefficients))
_ROW_FIELDS = ("area_m2", "allowable_Pa", "wall_limit_Pa")


def _rows_of(c: FibreCoefficients, which: np.ndarray) -> FibreCoefficients:
    """The per-row coefficients ``c`` at the rows ``which``."""
    return FibreCoefficients(*(getattr(c, f)[which] for f in _FIBRE_FIELDS))


def _von_mises(fibre: FibreStress, rows: np.ndarray) -> np.ndarray:
    normal, shear = fibre.axial(rows[:, 0], rows[:, 3])
    return fibre.von_mises(normal, shear, rows[:, 4], rows[:, 5])


def _compressed(fibre: FibreStress, rows: np.ndarray) -> np.ndarray:
    """(k,) the most compressed fibre's stress [Pa] (compression positive, 0 where every fibre
    is in tension) of ``N, V_y, V_z, T, M_y, M_z`` rows with their own coefficients."""
    return np.maximum(-rows[:, 0] * fibre.c.inv_A + fibre.bending(rows[:, 4], rows[:, 5]), 0.0)


def _stress_of(c: FibreCoefficients, stress):
    """``which -> (rows -> stress)`` for :func:`second_order_safety`: ``stress(fibre, rows)``
    with the coefficients of the rows ``which``, picked once, not at every bisection."""

    def of(which: np.ndarray):
        fibre = FibreStress(_rows_of(c, which))
        return lambda rows: stress(fibre, rows)

    return of


def _amplified(resultants: np.ndarray, F: np.ndarray, frame_factor: np.ndarray) -> np.ndarray:
    """The rows at load factor ``F`` with their moments amplified by ``1 / (1 - F / lambda)``."""
    out = resultants * F[:, None]
    ratio = np.minimum(F / frame_factor, 1.0 - 1e-15)  # F < lambda: B finite, if huge
    B = 1.0 / (1.0 - ratio)
    out[:, 4:6] *= B[:, None]
    return out


def second_order_safety(
    stress_of,
    resultants: np.ndarray,
    limit_Pa: np.ndarray | float,
    frame_factor: np.ndarray | float,
) -> np.ndarray:
    """(k,) the load factor ``F`` at which ``stress(rows at F, moments amplified)`` reaches
    ``limit_Pa`` (module notes), by bisection on every row at once.

    Parameters
    ----------
    stress_of
        ``which (j,) indices into resultants -> stress``, ``stress`` taking those rows (j, 6)
        to their (j,) stress [Pa] (each row with its own section): homogeneous of degree one
        and increasing in the rows' magnitudes (von Mises, the compressed fibre's).
    resultants
        (k, 6) first-order ``N, V_y, V_z [N], T, M_y, M_z [N m]`` at load factor 1.
    limit_Pa
        (k,) or scalar: the stress of the limit [Pa].
    frame_factor
        (k,) or scalar: the frame's buckling factor of each row's stance (``inf``: none).
    """
    resultants = np.asarray(resultants, dtype=float)
    k = len(resultants)
    lam = np.broadcast_to(np.asarray(frame_factor, dtype=float), (k,)).astype(float)
    limit = np.broadcast_to(np.asarray(limit_Pa, dtype=float), (k,))
    first = stress_of(np.arange(k))(resultants)
    with np.errstate(divide="ignore"):
        high = np.where(first > 0, limit / first, np.inf)  # first order: an upper bound
    high = np.minimum(high, lam)
    finite = np.flatnonzero(np.isfinite(high))
    if not len(finite):
        return high
    hi, lo = high[finite], np.zeros(len(finite))
    rows, lam_f, limit_f = resultants[finite], lam[finite], limit[finite]
    stress = stress_of(finite)
    for _ in range(_BISECTIONS):
        mid = 0.5 * (lo + hi)
        over = stress(_amplified(rows, mid, lam_f)) >= limit_f
        hi = np.where(over, mid, hi)
        lo = np.where(over, lo, mid)
    out = high.copy()
    out[finite] = lo  # the largest factor proved below the limit
    return out


def _member_buckling(
    area_m2: np.ndarray | float, sigma_y: np.ndarray | float, axial_N: np.ndarray, lam
) -> np.ndarray:
    """(k,) the Johnson-parabola safety against member buckling (module notes)."""
    axial_N = np.asarray(axial_N, dtype=float)
    lam = np.broadcast_to(np.asarray(lam, dtype=float), axial_N.shape)
    compression = np.maximum(-axial_N, 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        sigma_E = lam * compression / area_m2
        sigma_cr = np.where(
            sigma_E <= 0.5 * sigma_y, sigma_E, sigma_y * (1.0 - sigma_y / (4.0 * sigma_E))
        )
        out = sigma_cr * area_m2 / compression
    return np.where((compression > 0) & np.isfinite(lam), out, np.inf)


def member_buckling_safety(
    section: Section, material: Material, axial_N: np.ndarray, frame_factor: np.ndarray | float
) -> np.ndarray:
    """(k,) the Johnson-parabola safety against member buckling (module notes; ``inf`` in
    tension or where the frame does not buckle)."""
    return _member_buckling(section.A_m2, material.allowable_Pa, axial_N, frame_factor)


def _yield_rows(
    sections: RowSections, resultants: np.ndarray, lam: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """(k,) first- and second-order yield safety factors of rows of :class:`RowSections`."""
    von_mises = _stress_of(sections.fibre, _von_mises)
    first = von_mises(np.arange(len(resultants)))(resultants)
    with np.errstate(divide="ignore"):
        plain = np.where(first > 0, sections.allowable_Pa / first, np.inf)
    return plain, second_order_safety(von_mises, resultants, sections.allowable_Pa, lam)


def _wall_rows(sections: RowSections, resultants: np.ndarray, lam: np.ndarray) -> np.ndarray:
    """(k,) second-order safety against local wall buckling (NaN where unchecked)."""
    walled = np.flatnonzero(np.isfinite(sections.wall_limit_Pa))
    local = np.full(len(resultants), math.nan)
    if len(walled):
        compressed = _stress_of(_rows_of(sections.fibre, walled), _compressed)
        limit = sections.wall_limit_Pa[walled]
        local[walled] = second_order_safety(compressed, resultants[walled], limit, lam[walled])
    return local


def _rows_input(resultants, frame_factor) -> tuple[np.ndarray, np.ndarray]:
    resultants = np.asarray(resultants, dtype=float).reshape(-1, 6)
    return resultants, np.broadcast_to(np.asarray(frame_factor, dtype=float), (len(resultants),))


def row_safeties(
    sections: RowSections, resultants: np.ndarray, frame_factor: np.ndarray | float
) -> dict[str, np.ndarray]:
    """(k,) each row's safety factor in every mode but the frame's (``local_wall`` NaN where
    the row's wall is unchecked), one bisection per mode for all the rows' sections.

    Parameters
    ----------
    sections
        The rows' sections (:class:`RowSections`).
    resultants
        (k, 6) first-order ``N, V_y, V_z [N], T, M_y, M_z [N m]`` at load factor 1.
    frame_factor
        (k,) or scalar: the frame's buckling factor of each row's stance (``inf``: none).
    """
    resultants, lam = _rows_input(resultants, frame_factor)
    plain, amplified = _yield_rows(sections, resultants, lam)
    return {
        "yield": plain,
        "yield_2nd_order": amplified,
        "member_buckling": _member_buckling(
            sections.area_m2, sections.allowable_Pa, resultants[:, 0], lam
        ),
        "local_wall": _wall_rows(sections, resultants, lam),
    }


@dataclass(frozen=True)
class ModeSafeties:
    """The least safety factor of each mode over some rows (``None``: the mode is unchecked
    for the section; ``inf``: never reached)."""

    by_mode: dict[str, float | None]
    wall_m: float | None
    min_wall_m: float

    @property
    def governing(self) -> tuple[str, float]:
        """The mode with the least safety factor and that factor."""
        checked = {k: v for k, v in self.by_mode.items() if v is not None}
        mode = min(checked, key=lambda k: checked[k])
        return mode, checked[mode]

    @property
    def wall_ok(self) -> bool | None:
        if self.wall_m is None:
            return None
        return self.wall_m >= self.min_wall_m * (1 - 1e-12)


def mode_safeties(
    section: Section,
    material: Material,
    resultants: np.ndarray,
    frame_factor: np.ndarray | float,
    min_wall_m: float = MIN_WALL_M,
) -> ModeSafeties:
    """Every mode's least safety factor over the rows (each row with its stance's frame
    buckling factor)."""
    resultants = np.asarray(resultants, dtype=float).reshape(-1, 6)
    sections = RowSections.of(section, material, len(resultants))
    found = row_safeties(sections, resultants, frame_factor)
    wall_checked = local_wall_stress(section, material) is not None
    return least_safeties(found, frame_factor, wall_checked, wall_thickness(section), min_wall_m)


def least_safeties(
    found: dict[str, np.ndarray],
    frame_factor: np.ndarray | float,
    wall_checked: bool,
    wall_m: float | None,
    min_wall_m: float,
) -> ModeSafeties:
    """:class:`ModeSafeties` of one section's rows from their :func:`row_safeties`."""

    def least(values) -> float:
        return float(np.min(values, initial=math.inf))

    local = found["local_wall"]
    by_mode: dict[str, float | None] = {
        "yield": least(found["yield"]),
        "yield_2nd_order": least(found["yield_2nd_order"]),
        "member_buckling": least(found["member_buckling"]),
        "local_wall": least(local) if wall_checked else None,
        "frame_buckling": least(np.broadcast_to(frame_factor, local.shape)),
    }
    return ModeSafeties(by_mode, wall_m, min_wall_m)
