"""Small matplotlib helpers shared by the report, gait and WMR plots: the Agg backend, legends
outside the data area, round reference values for arrow scales, foot labels that do not overlap."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

__all__ = ["foot_label_offsets", "legend_outside", "pyplot", "reference_value"]

#: Legend font size of every legforce plot.
LEGEND_FONTSIZE = 8


def pyplot() -> Any:
    """``matplotlib.pyplot`` on the non-interactive Agg backend (no display needed), with
    mathtext off: a ``$`` in a name from a user's file is a dollar sign, never TeX markup
    (legforce's own labels use none)."""
    import matplotlib

    matplotlib.use("Agg")
    matplotlib.rcParams["text.parse_math"] = False
    import matplotlib.pyplot as plt

    return plt


def legend_outside(ax: Any, side: str = "right", **options: Any) -> Any:
    """A legend beside ``ax`` (``side``: ``"right"`` or ``"below"``), outside the axes so that
    it never covers data; the figure's layout engine (``constrained``) or the tight bounding box
    of the saved PNG makes room for it. Returns the legend (``None`` without labelled artists)."""
    handles, labels = ax.get_legend_handles_labels()
    handles = options.pop("handles", handles)
    labels = options.pop("labels", labels)
    if not handles:
        return None
    options.setdefault("fontsize", LEGEND_FONTSIZE)
    if side == "right":
        placement = {"loc": "upper left", "bbox_to_anchor": (1.02, 1.0), "borderaxespad": 0.0}
    elif side == "below":
        placement = {"loc": "upper center", "bbox_to_anchor": (0.5, -0.14), "borderaxespad": 0.0}
    else:
        raise ValueError(f"legend side {side!r}: expected 'right' or 'below'")
    return ax.legend(handles, labels, **placement, **options)


def reference_value(largest: float) -> float:
    """The largest round value (1, 2 or 5 times a power of ten) not above half of ``largest``:
    it lies between 0.2 and 0.5 of ``largest`` (the length of a scale arrow). ``largest <= 0``
    or not finite gives 1."""
    if not np.isfinite(largest) or largest <= 0:
        return 1.0
    target = 0.5 * largest
    power = 10.0 ** math.floor(math.log10(target))
    for mantissa in (5.0, 2.0, 1.0):
        if mantissa * power <= target:
            return mantissa * power
    return power  # pragma: no cover (mantissa 1 always fits)


def foot_label_offsets(
    points_2d: np.ndarray,
    sides: np.ndarray | None = None,
    arrows_2d: np.ndarray | None = None,
    distance_pt: float = 7.0,
) -> list[tuple[tuple[float, float], str, str]]:
    """Offsets [points] and alignments (``xytext``, ``ha``, ``va``) of foot labels.

    Without ``sides`` each label goes radially outward from the centroid of ``points_2d`` (a top
    view: the feet ring the body). With ``sides`` (+1 / -1 per foot, e.g. the sign of the foot's
    lateral coordinate in a side view, where a left and a right foot project onto one point)
    the +1 labels go left of their point and the -1 labels right of it, so the two never meet.
    With ``arrows_2d`` (the arrows drawn from the points, same units as ``points_2d``) a label
    goes opposite to its arrow where the arrow is longer than a tenth of the longest one.
    """
    points_2d = np.asarray(points_2d, dtype=float)
    out = []
    if sides is not None:
        for side in sides:
            if side > 0:
                out.append(((-distance_pt, 0.0), "right", "center"))
            else:
                out.append(((distance_pt, 0.0), "left", "center"))
        return out
    centre = points_2d.mean(axis=0)
    span = max(np.ptp(points_2d, axis=0).max(), 1e-12)
    lengths = np.zeros(len(points_2d))
    if arrows_2d is not None:
        arrows_2d = np.asarray(arrows_2d, dtype=float)
        lengths = np.hypot(arrows_2d[:, 0], arrows_2d[:, 1])
    longest = lengths.max(initial=0.0)
    for k, p in enumerate(points_2d):
        if longest > 0 and lengths[k] > 0.1 * longest:
            d = -arrows_2d[k] / lengths[k]  # type: ignore[index]
        else:
            d = (p - centre) / span
        norm = float(np.hypot(*d))
        u = d / norm if norm > 1e-9 else np.array([0.0, 1.0])
        ha = "left" if u[0] > 0.3 else ("right" if u[0] < -0.3 else "center")
        va = "bottom" if u[1] > 0.3 else ("top" if u[1] < -0.3 else "center")
        out.append(((distance_pt * u[0], distance_pt * u[1]), ha, va))
    return out
