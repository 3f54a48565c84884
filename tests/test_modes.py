"""The failure modes beside yield (legforce.beams.modes): closed forms."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from legforce.beams.modes import (
    RowSections,
    local_wall_stress,
    member_buckling_safety,
    mode_safeties,
    poisson_ratio,
    row_safeties,
    second_order_safety,
)
from legforce.sections.materials import MATERIALS
from legforce.sections.shapes import rect, rect_tube, tube

ALU = MATERIALS["aluminium-6061-t6"]


def _yield(section, rows, frame):
    """First- and second-order yield safety factors of ``rows`` of one section."""
    found = row_safeties(RowSections.of(section, ALU, len(rows)), rows, frame)
    return found["yield"], found["yield_2nd_order"]


@settings(max_examples=40, deadline=None)
@given(moment=st.floats(0.01, 100.0), frame=st.floats(1.01, 1e4))
def test_pure_bending_amplified_yield_has_its_closed_form(moment, frame):
    """Pure bending: ``F M B(F) c / I = sigma_y`` with ``B = 1 / (1 - F / lambda)`` gives
    ``F = S1 lambda / (lambda + S1)``, ``S1`` the first-order safety."""
    section = tube(0.02, 0.002)
    rows = np.array([[0.0, 0.0, 0.0, 0.0, moment, 0.0]])
    plain, amplified = _yield(section, rows, frame)
    S1 = float(plain[0])
    assert pytest.approx(ALU.allowable_Pa * section.I_y_m4 / (moment * section.c_y_m)) == S1
    assert float(amplified[0]) == pytest.approx(S1 * frame / (frame + S1), rel=1e-12)


def test_without_a_frame_factor_the_second_order_is_the_first():
    section = tube(0.02, 0.002)
    rows = np.array([[-50.0, 1.0, 2.0, 0.3, 4.0, -1.0], [10.0, 0, 0, 0, 0, 0]])
    plain, amplified = _yield(section, rows, np.inf)
    np.testing.assert_allclose(amplified, plain, rtol=1e-12)
    none = second_order_safety(
        lambda which: lambda r: np.abs(r[:, 0]), np.zeros((1, 6)), 1.0, np.inf
    )
    assert none[0] == math.inf  # unloaded: never reached


def test_johnson_parabola_meets_euler_at_half_the_yield_stress():
    section = tube(0.02, 0.002)
    sigma_y = ALU.allowable_Pa
    N = -1000.0  # N
    sigma = -N / section.A_m2
    for elastic in (0.1, 0.3, 0.5):  # sigma_E / sigma_y
        lam = elastic * sigma_y / sigma
        assert member_buckling_safety(section, ALU, np.array([N]), lam)[0] == pytest.approx(lam)
    lam = 2.0 * sigma_y / sigma  # inelastic: sigma_E = 2 sigma_y
    expected = sigma_y * (1 - 1 / 8) / sigma
    assert member_buckling_safety(section, ALU, np.array([N]), lam)[0] == pytest.approx(expected)
    assert member_buckling_safety(section, ALU, np.array([50.0]), lam)[0] == math.inf  # tension


def test_round_tube_shell_buckling_with_nasa_knockdown():
    D, t = 0.05, 0.0005  # R / t about 49.5
    R = (D - t) / 2
    nu = poisson_ratio(ALU)
    classical = ALU.E_Pa * t / (R * math.sqrt(3 * (1 - nu**2)))
    gamma = 1 - 0.901 * (1 - math.exp(-math.sqrt(R / t) / 16))
    Q = 0.038 * ALU.E_Pa / (ALU.allowable_Pa * D / t) + 2 / 3  # AISC 360-16 E7-7 (slender)
    assert D / t > 0.11 * ALU.E_Pa / ALU.allowable_Pa
    expected = min(gamma * classical, Q * ALU.allowable_Pa)
    assert local_wall_stress(tube(D, t), ALU) == pytest.approx(expected, rel=1e-12)
    assert 0.3 < gamma < 0.7  # SP-8007's knockdown at R/t 50
    thick = tube(0.02, 0.002)  # D/t 10, within AISC's limit: the yield stress
    assert local_wall_stress(thick, ALU) == pytest.approx(ALU.allowable_Pa)
    thin = tube(0.1, 0.0002)  # D/t 500: the elastic shell governs
    R = (0.1 - 0.0002) / 2
    gamma = 1 - 0.901 * (1 - math.exp(-math.sqrt(R / 0.0002) / 16))
    shell = gamma * ALU.E_Pa * 0.0002 / (R * math.sqrt(3 * (1 - nu**2)))
    assert local_wall_stress(thin, ALU) == pytest.approx(shell, rel=1e-12)
    assert local_wall_stress(rect(0.01, 0.02), ALU) is None  # solid: no wall


def test_rectangular_tube_wall_as_a_plate():
    b, h, t = 0.04, 0.02, 0.001
    nu = poisson_ratio(ALU)
    expected = 4 * math.pi**2 * ALU.E_Pa / (12 * (1 - nu**2)) * (t / (b - t)) ** 2
    assert expected < ALU.allowable_Pa  # b/t 39: the plate buckles below yield
    assert local_wall_stress(rect_tube(b, h, t), ALU) == pytest.approx(expected, rel=1e-12)


def test_a_thin_tube_is_governed_by_its_wall_and_the_least_wall_is_reported():
    section = tube(0.05, 0.0003)  # D/t 167
    rows = np.array([[-2000.0, 0, 0, 0, 5.0, 0.0]])
    modes = mode_safeties(section, ALU, rows, 50.0)
    assert modes.governing[0] == "local_wall"
    assert modes.wall_ok is False
    assert mode_safeties(tube(0.02, 0.002), ALU, rows, 50.0).wall_ok is True
