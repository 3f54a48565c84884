"""A batch of stances of one robot as stacked arrays of their leg frames: foot points, contact
frames, segment ends and axes, the segments' compliances, the terrain's, and each stance's
applied wrench. The batched kernels (:mod:`legforce.forces.batch`,
:mod:`legforce.beams.internal`) work on it."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from legforce.beams.structure import StanceStructure, leg_flexibilities, terrain_diagonals
from legforce.core.errors import InputError
from legforce.stance.contacts import ContactSet
from legforce.stance.load import StanceLoad

__all__ = ["StanceArrays", "stack_stances"]


@dataclass(frozen=True)
class StanceArrays:
    """A batch of N stances of one robot with n support feet and s segments per leg.

    Attributes
    ----------
    foot_points
        (N, n, 3) foot points [m].
    rotations
        (N, n, 3, 3) contact frames (columns t1, t2, n).
    starts, ends, y_axes
        (N, n, s, 3) segment ends [m] and unit local y axes.
    flexibility
        (n, s, 3) ``1/GI_x, 1/EI_y, 1/EI_z`` [1/(N m^2)].
    axial
        (n, s) ``1/EA`` [1/N] (0 for axially rigid).
    terrain
        (n, 3) ``1/k_t, 1/k_t, 1/k_n`` [m/N] (0 for rigid terrain).
    wrench
        (N, 6) applied force and moment about ``reference``.
    reference
        (N, 3) moment reference points [m].
    """

    foot_points: np.ndarray
    rotations: np.ndarray
    starts: np.ndarray
    ends: np.ndarray
    y_axes: np.ndarray
    flexibility: np.ndarray
    axial: np.ndarray
    terrain: np.ndarray
    wrench: np.ndarray
    reference: np.ndarray

    def __len__(self) -> int:
        return self.foot_points.shape[0]


def stack_stances(
    items: list[tuple[ContactSet, StanceLoad, StanceStructure]],
) -> StanceArrays:
    """Stack stances of one robot (same support feet and segment sections) into arrays.

    Raises
    ------
    InputError
        A stance has compliant inter-module joints: the batch models a rigid platform only
        (solve such stances one at a time,
        :func:`~legforce.forces.flexibility.solve_flexibility`).
    """
    if any(structure.joints for _, _, structure in items):
        raise InputError(
            "the batched flexibility method models a rigid platform only; stances with "
            "compliant inter-module joints are solved one at a time"
        )
    legs = items[0][2].legs
    flexibility, axial = leg_flexibilities(legs)
    return StanceArrays(
        foot_points=np.array([c.points for c, _, _ in items]),
        rotations=np.array([c.rotations for c, _, _ in items]),
        starts=np.array(
            [[[s.start for s in leg.segments] for leg in st.legs] for _, _, st in items]
        ),
        ends=np.array([[[s.end for s in leg.segments] for leg in st.legs] for _, _, st in items]),
        y_axes=np.array(
            [[[s.y_axis for s in leg.segments] for leg in st.legs] for _, _, st in items]
        ),
        flexibility=flexibility,
        axial=axial,
        terrain=terrain_diagonals(legs),
        wrench=np.array([load.wrench for _, load, _ in items]),
        reference=np.array([load.reference for _, load, _ in items]),
    )
