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

import math
from dataclasses import dataclass

import numpy as np

from legforce.beams.internal import von_mises
from legforce.sections.materials import Material
from legforce.sections.shapes import Section

__all__ = [
    "MIN_WALL_M",
    "MODES",
    "NOT_CHECKED",
    "compressed_fibre_stress",
    "local_wall_stress",
    "member_buckling_safety",
    "poisson_ratio",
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


def compressed_fibre_stress(section: Section, resultants: np.ndarray) -> np.ndarray:
    """(k,) the most compressed fibre's stress [Pa] (compression positive, 0 where every fibre
    is in tension) from ``N, V_y, V_z, T, M_y, M_z`` rows."""
    N, My, Mz = resultants[:, 0], resultants[:, 4], resultants[:, 5]
    if section.round:
        bending = np.hypot(My, Mz) * section.c_y_m / section.I_y_m4
    else:
        bending = np.abs(My) * section.c_z_m / section.I_y_m4
        bending = bending + np.abs(Mz) * section.c_y_m / section.I_z_m4
    return np.maximum(-N / section.A_m2 + bending, 0.0)


def _amplified(resultants: np.ndarray, F: np.ndarray, frame_factor: np.ndarray) -> np.ndarray:
    """The rows at load factor ``F`` with their moments amplified by ``1 / (1 - F / lambda)``."""
    out = resultants * F[:, None]
    ratio = np.minimum(F / frame_factor, 1.0 - 1e-15)  # F < lambda: B finite, if huge
    B = 1.0 / (1.0 - ratio)
    out[:, 4:6] *= B[:, None]
    return out


def second_order_safety(
    stress,
    resultants: np.ndarray,
    limit_Pa: float,
    frame_factor: np.ndarray | float,
) -> np.ndarray:
    """(k,) the load factor ``F`` at which ``stress(rows at F, moments amplified)`` reaches
    ``limit_Pa`` (module notes), by bisection on every row at once.

    Parameters
    ----------
    stress
        ``(k, 6) rows -> (k,) stress [Pa]``: homogeneous of degree one and increasing in the
        rows' magnitudes (von Mises, the compressed fibre's).
    resultants
        (k, 6) first-order ``N, V_y, V_z [N], T, M_y, M_z [N m]`` at load factor 1.
    limit_Pa
        The stress of the limit [Pa].
    frame_factor
        (k,) or scalar: the frame's buckling factor of each row's stance (``inf``: none).
    """
    resultants = np.asarray(resultants, dtype=float)
    k = len(resultants)
    lam = np.broadcast_to(np.asarray(frame_factor, dtype=float), (k,)).astype(float)
    first = stress(resultants)
    with np.errstate(divide="ignore"):
        high = np.where(first > 0, limit_Pa / first, np.inf)  # first order: an upper bound
    high = np.minimum(high, lam)
    low = np.zeros(k)
    finite = np.isfinite(high)
    if not finite.any():
        return high
    hi, lo = high[finite], low[finite]
    rows, lam_f = resultants[finite], lam[finite]
    for _ in range(_BISECTIONS):
        mid = 0.5 * (lo + hi)
        over = stress(_amplified(rows, mid, lam_f)) >= limit_Pa
        hi = np.where(over, mid, hi)
        lo = np.where(over, lo, mid)
    out = high.copy()
    out[finite] = lo  # the largest factor proved below the limit
    return out


def member_buckling_safety(
    section: Section, material: Material, axial_N: np.ndarray, frame_factor: np.ndarray | float
) -> np.ndarray:
    """(k,) the Johnson-parabola safety against member buckling (module notes; ``inf`` in
    tension or where the frame does not buckle)."""
    axial_N = np.asarray(axial_N, dtype=float)
    lam = np.broadcast_to(np.asarray(frame_factor, dtype=float), axial_N.shape)
    compression = np.maximum(-axial_N, 0.0)
    sigma_y = material.allowable_Pa
    with np.errstate(divide="ignore", invalid="ignore"):
        sigma_E = lam * compression / section.A_m2
        sigma_cr = np.where(
            sigma_E <= 0.5 * sigma_y, sigma_E, sigma_y * (1.0 - sigma_y / (4.0 * sigma_E))
        )
        out = sigma_cr * section.A_m2 / compression
    return np.where((compression > 0) & np.isfinite(lam), out, np.inf)


def yield_safeties(
    section: Section, material: Material, resultants: np.ndarray, frame_factor
) -> tuple[np.ndarray, np.ndarray]:
    """(k,) first- and second-order yield safety factors of the rows."""
    first = von_mises(section, resultants)
    with np.errstate(divide="ignore"):
        plain = np.where(first > 0, material.allowable_Pa / first, np.inf)
    amplified = second_order_safety(
        lambda r: von_mises(section, r), resultants, material.allowable_Pa, frame_factor
    )
    return plain, amplified


def local_wall_safety(
    section: Section, material: Material, resultants: np.ndarray, frame_factor
) -> np.ndarray | None:
    """(k,) the second-order safety against local wall buckling (``None``: unchecked)."""
    limit = local_wall_stress(section, material)
    if limit is None:
        return None
    return second_order_safety(
        lambda r: compressed_fibre_stress(section, r), resultants, limit, frame_factor
    )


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
    lam = np.broadcast_to(np.asarray(frame_factor, dtype=float), (len(resultants),))
    plain, amplified = yield_safeties(section, material, resultants, lam)
    local = local_wall_safety(section, material, resultants, lam)
    member = member_buckling_safety(section, material, resultants[:, 0], lam)

    def least(values) -> float:
        return float(np.min(values, initial=math.inf))

    by_mode: dict[str, float | None] = {
        "yield": least(plain),
        "yield_2nd_order": least(amplified),
        "member_buckling": least(member),
        "local_wall": None if local is None else least(local),
        "frame_buckling": least(lam),
    }
    return ModeSafeties(by_mode, wall_thickness(section), min_wall_m)
