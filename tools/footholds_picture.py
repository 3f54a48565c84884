"""Make ``docs/placement_footholds_stairs.png``: ANYmal C (the robot library's URDF) placed at
``--at 0.7,0`` on the shipped stairs, side view of its left legs, with the nominal footholds
(``--footholds nominal``: the front foot on the second step's nosing) beside the chosen ones
(the default: the front foot back on the first tread), each contact's normal drawn and its tilt
from the vertical written by it.

Needs the ``robots`` extra (example-robot-data)::

    python tools/footholds_picture.py [OUT.png]
"""

from __future__ import annotations

import sys
import warnings
from pathlib import Path

import numpy as np
import pinocchio as pin

from legforce import load_robot, load_terrain, place
from legforce.core.errors import LegforceWarning

ROOT = Path(__file__).resolve().parents[1]
ROBOT, TERRAIN, AT_XY = "anymal_c", "stairs", (0.7, 0.0)
LEGS = ("LF", "LH")  # the left legs (the right ones mirror them)
OUT_NAME = "placement_footholds_stairs.png"
NORMAL_LENGTH_M = 0.12  # drawn length of a contact normal [m]


def _tilt_deg(normal: np.ndarray) -> float:
    return float(np.degrees(np.arccos(np.clip(normal[2], -1.0, 1.0))))


def _panel(ax, robot, surface, footholds: str, title: str) -> None:
    placement = place(robot, surface, at_xy=AT_XY, footholds=footholds)
    feet = {f.name: f for f in placement.feet}
    y_m = feet[LEGS[0]].position[1]
    x_m = np.linspace(0.15, 1.45, 1300)
    ax.fill_between(x_m, [surface.height(x, y_m) for x in x_m], -0.05, color="#c9bfae", lw=0)
    data = robot.model.createData()
    pin.forwardKinematics(robot.model, data, placement.q)
    for leg in LEGS:
        joints = [data.oMi[robot.model.getJointId(f"{leg}_{j}")].translation for j in
                  ("HAA", "HFE", "KFE")]  # fmt: skip
        foot = feet[leg]
        chain = np.array([*joints, foot.position])
        ax.plot(chain[:, 0], chain[:, 2], "-o", color="#2f6db5", ms=4, lw=2.5)
        normal = foot.contact.normal
        tip = foot.position + NORMAL_LENGTH_M * normal
        ax.annotate("", tip[[0, 2]], foot.position[[0, 2]],
                    arrowprops={"arrowstyle": "-|>", "color": "#d62020", "lw": 1.8})  # fmt: skip
        label_at = foot.position[[0, 2]] + (0.02, 0.04)
        ax.text(*label_at, f"{leg}: {_tilt_deg(normal):.0f} deg", color="#a01010")
    hips = np.array([data.oMi[robot.model.getJointId(f"{leg}_HAA")].translation for leg in LEGS])
    ax.plot(hips[:, 0], hips[:, 2], color="#2f6db5", lw=7, solid_capstyle="round")  # the body
    ax.set_title(title, fontsize=10)
    ax.set_aspect("equal")
    ax.set_xlim(0.15, 1.45)
    ax.set_ylim(-0.05, 0.85)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("z [m]")


def run(out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from legforce.core.io import save_figure_atomic

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", LegforceWarning)  # the estimated sections: not drawn
        robot = load_robot(ROBOT)
    surface = load_terrain(TERRAIN)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), sharey=True)
    _panel(axes[0], robot, surface, "nominal", "--footholds nominal: LF on the second nosing")
    _panel(axes[1], robot, surface, "best", "default (best): LF back on the first tread")
    fig.suptitle(f"{ROBOT} on {TERRAIN} at --at 0.7,0: left legs, contact normals (red)")
    fig.tight_layout()
    save_figure_atomic(fig, out, dpi=110)
    print(f"wrote {out}")


if __name__ == "__main__":
    run(Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "docs" / OUT_NAME)
