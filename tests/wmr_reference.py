"""Independent reference of the seed-000 state-1 kinetics (seed-math 1.5, 1.6), for the tests.

Designs are plain dicts ``{"L1": .., ..., "L12": .., "R": .., "mu": .., "M_W1": .., "M_W2": ..,
"M_b": ..}``; nothing here imports legforce.
"""

from __future__ import annotations

import math

G = 9.81


def link3_length(d):
    return math.hypot(d["L7"] + d["L9"] - d["R"], d["L8"] - d["L10"])  # eq. (10)


def coefficients(d, th1, th2, th3, thb):
    """The C-coefficient table of seed-math 1.5 (C37 and C12,6 with the signs of (3), (13))."""
    R, mu, L = d["R"], d["mu"], link3_length(d)
    L1, L2, L3, L4, L5, L6 = (d[f"L{i}"] for i in range(1, 7))
    L7, L8, L9, L10, L11, L12 = (d[f"L{i}"] for i in range(7, 13))
    c1, s1, c2, s2, cb, sb = (f(t) for t in (th1, th2, thb) for f in (math.cos, math.sin))
    return {
        "C31": -L5 * s1 + L6 * c1 + R,
        "C32": L5 * c1 + L6 * s1,
        "C33": -L5 * (mu * c1 + s1) + (L12 - L6) * (mu * s1 - c1) + mu * R,
        "C37": -(L3 + L5 - R) * c1 - (L4 + L6 - L11) * s1,
        "C38": -(L3 + L5 - R) * s1 + (L4 + L6 - L11) * c1,
        "C313": -2 * L5 * s1 + (2 * L6 - L12) * c1,
        "C64": mu * R,
        "C67": (L3 - R) * c2 + L4 * s2,
        "C68": (L3 - R) * s2 - L4 * c2,
        "C69": -(L7 - R) * c2 - L8 * s2,
        "C610": -(L7 - R) * s2 + L8 * c2,
        "C99": L * math.cos(th3),
        "C910": L * math.sin(th3),
        "C125": (L11 - L6 - L10) * sb + (L9 - L5) * cb,
        "C126": -(L11 - L6 - L10) * cb + (L9 - L5) * sb,
        "C1213": (L2 - L10) * cb - (L1 + L9 - R) * sb,
    }


def closed_form(d, C):
    """The clean elimination of (15), seed-math 1.6."""
    mu, g = d["mu"], G
    W = (2 * d["M_W1"] + d["M_W2"] + d["M_b"] / 2) * g
    A1 = C["C33"] - C["C31"] + mu * C["C32"]
    A2 = mu * C["C67"] + C["C64"] + C["C68"]
    A3 = C["C126"] * C["C99"] - C["C125"] * C["C910"]
    A5 = C["C99"] * (C["C610"] + C["C68"]) - C["C910"] * (C["C69"] + C["C67"])
    Ry = -(d["M_b"] * g / 2) * C["C99"] * (C["C126"] + C["C1213"]) / A3
    Rx = -(C["C910"] / C["C99"]) * Ry
    NW3 = (C["C68"] * d["M_W2"] * g - (A5 / C["C99"]) * Ry) / A2
    NW2 = (
        d["M_W1"] * g * C["C313"] + C["C38"] * d["M_W2"] * g - C["C31"] * W
        - C["C37"] * Rx - C["C38"] * Ry
        - (mu * C["C32"] - C["C31"] + mu * C["C37"] + C["C38"]) * NW3
    ) / A1  # fmt: skip
    out = {"F_W1": W - NW2 - NW3, "N_W1": mu * (NW2 + NW3), "N_W2": NW2, "N_W3": NW3}
    out |= {"R.x": Rx, "R.y": Ry, "S.x": Rx, "S.y": Ry, "P.x": -Rx, "P.y": -Ry - d["M_b"] * g / 2}
    out |= {"Q.x": mu * NW3 + Rx, "Q.y": NW3 + Ry - d["M_W2"] * g}
    return out
