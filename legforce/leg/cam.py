r"""Gravity-compensation cam of the leg mechanism (seed 001, section 8; seed-math 2.8).

The mechanism (seed 001: "the cam is fixed to the link (2); the follower (8) slid along the link
(3)"; the spring or actuator 7 is pinned to the follower at F and to link 2 at H). Everything is
written in the frame of link 2, held in its reference pose: origin at the pin B of link 3, x
horizontal, y up, gravity along -y (an assumption: the seed's gravity terms all carry
:math:`\cos\varphi_3`, i.e. :math:`\varphi_3` is measured from the horizontal).

* link 3 turns about B by :math:`\varphi_3`; unit vectors :math:`e = (\cos\varphi_3,
  \sin\varphi_3)` along it and :math:`n = (-\sin\varphi_3, \cos\varphi_3)` across it; its mass
  :math:`m_3` at :math:`BG_3\,e`;
* the follower 8 slides along link 3; its roller 9 (radius :math:`\rho`, mass :math:`m_9`) turns
  about D, :math:`D = BD\,e`, and rolls on the cam; the follower's mass :math:`m_8` sits at
  :math:`(BD + DG_8)\,e`, the part 4 carrying the spring pin F (mass :math:`m_4`) at
  :math:`F = (BD + DF)\,e`;
* the spring 7 (mass :math:`m_7`, uniform: its centre of mass halfway between F and H) pulls F
  towards H with the force :math:`F_{s7}(L)`, :math:`L = |FH|`.

Static balance from first principles (derived here; the seed's (23) is garbled). The potential
energy of gravity and the spring,

.. math::
    V(\varphi_3, BD) = g\,S(BD)\sin\varphi_3 + \int_{L_0}^{L} F_{s7}(l)\,dl,\qquad
    S = m_3 BG_3 + m_8 (BD + DG_8) + m_9 BD + (m_4 + m_7/2)(BD + DF),

(the constant :math:`m_7 g Y_H/2` dropped). The roller is held on the cam (a frictionless,
workless contact) and the drive at B supplies the moment :math:`M`; by virtual work
:math:`M = dV/d\varphi_3 = V_\varphi + V_{BD}\,BD'`, with

.. math::
    V_\varphi = g S \cos\varphi_3 - \frac{F_{s7}}{L}(BD + DF)(Y_H\cos\varphi_3
                - X_H\sin\varphi_3),\qquad
    V_{BD} = g S'\sin\varphi_3 + \frac{F_{s7}}{L}(BD + DF - X_H\cos\varphi_3
                - Y_H\sin\varphi_3).

The cam compensates gravity when :math:`M \equiv 0`: the ODE

.. math::  \frac{dBD}{d\varphi_3} = -\,V_\varphi / V_{BD},

integrated from :math:`BD(\varphi_{3,0}) = BD_0` (:func:`solve_cam`), or equivalently
:math:`V(\varphi_3, BD(\varphi_3)) = V(\varphi_{3,0}, BD_0)` (energy conservation: the check in
the tests). :math:`-V_{BD}` is the applied force along the slide, so the cam force on the roller
is :math:`R = |V_{BD}|/\cos\alpha` with the pressure angle :math:`\tan\alpha = BD'/BD` (the
seed's :math:`\alpha`), and it acts from the cam side :math:`\operatorname{sign}V_{BD}` (inner
flank when the spring pulls the follower towards B).

Against the seed's printed (23) (see ``docs/leg_cam.md``):

* the spring term :math:`Y_H (BD + DF)\cos\varphi_3\,F_{s7}/FH` matches ours with
  :math:`X_H = 0` (H above B; the seed prints no :math:`X_H` term);
* the gravity term :math:`g[m_3 BG_3 + m_4 (BD + DF) + m_8 (BD + DG_8)]\cos\varphi_3` matches
  ours for :math:`m_3, m_4, m_8`; ours adds the roller :math:`m_9 BD` and half the spring
  :math:`m_7 (BD + DF)/2` (the seed puts :math:`m_9, m_7` only into :math:`R_{29}`);
* the cam term: the moment of the cam force about B is :math:`-R\,BD\sin\alpha` (equal to
  :math:`-V_{BD}BD'`), where the seed prints :math:`-R_{29}BD\cos(\varphi_3 - \alpha)`; and
  :math:`R = [g(m_8 + m_9 + m_4 + m_7/2)\sin\varphi_3 - F_{s7}\cos(\varphi_3 - \psi)]/\cos\alpha`
  (:math:`\psi` the direction of FH) where the seed prints
  :math:`[g(m_8 + m_9 + m_7) - F_{s7}\cos(\varphi_3 - \psi)]/\cos(\varphi_3 - \alpha)`: the spring
  part matches, the gravity part lacks :math:`\sin\varphi_3` and the denominators differ.

The active surface is the offset of the centre curve :math:`D(\varphi_3)` by :math:`\rho` along
its unit normal, the seed's directrix equations (with :math:`Q = \sqrt{BD'^2 + BD^2}`):

.. math::
    R_x = X_D \pm \rho\,(BD'\sin\varphi_3 + X_D)/Q,\qquad
    R_y = Y_D \mp \rho\,(BD'\cos\varphi_3 - Y_D)/Q.
"""

from __future__ import annotations

import csv
import io
import logging
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicSpline

from legforce.leg.cam_spec import (
    SHIPPED_CAM_YAML,
    CamError,
    CamSpec,
    LinearSpring,
    parse_cam,
)

__all__ = [
    "SHIPPED_CAM_YAML",
    "CamError",
    "CamModel",
    "CamProfile",
    "CamSpec",
    "drive_moment_by_forces",
    "parse_cam",
    "solve_cam",
]

log = logging.getLogger(__name__)


#: Largest residual drive moment with the cam, as a share of the largest without (issue 12).
RESIDUAL_SHARE_MAX = 0.01

#: Relative and absolute tolerances of the BD(phi3) integration (DOP853).
ODE_RTOL = 1e-12

ODE_ATOL_M = 1e-15

#: Step of the complex-step derivatives of the ODE's slope [rad, m]: exact to rounding.
COMPLEX_STEP = 1e-30

#: Fine points per profile interval where the written profile's residual moment is sampled.
RESIDUAL_SUBSAMPLES = 8


@dataclass(frozen=True)
class CamModel:
    """The balance's numbers in SI units and its functions of ``(phi3 [rad], BD [m])``.

    Every function accepts numpy arrays and complex values (for complex-step derivatives).
    """

    g: float
    m3: float
    m4: float
    m7: float
    m8: float
    m9: float
    BG3: float
    DF: float
    DG8: float
    x_H: float
    y_H: float
    linear: bool
    stiffness: float
    preload: float
    L0: float

    @classmethod
    def from_spec(cls, spec: CamSpec) -> CamModel:
        m = spec.masses
        phi0 = math.radians(spec.phi3_range_deg[0])
        a0 = spec.BD_initial + spec.DF
        x_H, y_H = spec.H
        L0 = math.hypot(a0 * math.cos(phi0) - x_H, a0 * math.sin(phi0) - y_H)
        law = spec.force_law
        linear = isinstance(law, LinearSpring)
        return cls(
            g=spec.gravity,
            m3=m.m3,
            m4=m.m4,
            m7=m.m7,
            m8=m.m8,
            m9=m.m9,
            BG3=spec.BG3,
            DF=spec.DF,
            DG8=spec.DG8,
            x_H=x_H,
            y_H=y_H,
            linear=linear,
            stiffness=law.stiffness if linear else 0.0,
            preload=law.preload if linear else law.force,
            L0=L0,
        )

    # -- geometry and force law -----------------------------------------------------------
    def spring_length(self, phi: Any, bd: Any) -> Any:
        """FH [m]."""
        a = bd + self.DF
        dx = a * np.cos(phi) - self.x_H
        dy = a * np.sin(phi) - self.y_H
        return np.sqrt(dx * dx + dy * dy)

    def spring_force(self, length: Any) -> Any:
        """Tension F_s7 of the spring or actuator [N] at length FH [m]."""
        return self.preload + self.stiffness * (length - self.L0)

    def spring_energy(self, length: Any) -> Any:
        """Integral of F_s7 from L0 to ``length`` [J]."""
        stretch = length - self.L0
        return self.preload * stretch + 0.5 * self.stiffness * stretch * stretch

    def first_moment(self, bd: Any) -> Any:
        """S(BD): the moving masses' first moment about B along link 3 [kg m]."""
        return (
            self.m3 * self.BG3
            + self.m8 * (bd + self.DG8)
            + self.m9 * bd
            + (self.m4 + 0.5 * self.m7) * (bd + self.DF)
        )

    @property
    def slide_mass(self) -> float:
        """dS/dBD: the masses that move with the follower (half the spring's) [kg]."""
        return self.m8 + self.m9 + self.m4 + 0.5 * self.m7

    # -- energy and its partial derivatives -----------------------------------------------
    def potential(self, phi: Any, bd: Any) -> Any:
        """V = gravity + spring potential energy [J] (up to a constant)."""
        gravity = self.g * self.first_moment(bd) * np.sin(phi)
        return gravity + self.spring_energy(self.spring_length(phi, bd))

    def gravity_moment(self, phi: Any, bd: Any) -> Any:
        """Drive moment holding link 3 against gravity alone (no spring, no cam) [N m]."""
        return self.g * self.first_moment(bd) * np.cos(phi)

    def v_phi(self, phi: Any, bd: Any) -> Any:
        """dV/dphi3 at constant BD [N m]."""
        length = self.spring_length(phi, bd)
        lever = (bd + self.DF) * (self.y_H * np.cos(phi) - self.x_H * np.sin(phi))
        return self.gravity_moment(phi, bd) - self.spring_force(length) * lever / length

    def v_bd(self, phi: Any, bd: Any) -> Any:
        """dV/dBD at constant phi3 [N]: minus the applied force along the slide."""
        length = self.spring_length(phi, bd)
        along = bd + self.DF - self.x_H * np.cos(phi) - self.y_H * np.sin(phi)
        return self.g * self.slide_mass * np.sin(phi) + self.spring_force(length) * along / length

    def slope(self, phi: Any, bd: Any) -> Any:
        """dBD/dphi3 of the compensating cam [m/rad]: -V_phi / V_BD."""
        return -self.v_phi(phi, bd) / self.v_bd(phi, bd)

    def slope_derivative(self, phi: np.ndarray, bd: np.ndarray) -> np.ndarray:
        """d2BD/dphi3^2 along the solution, f_phi + f_BD f, by complex steps (exact to
        rounding)."""
        h = COMPLEX_STEP
        f = self.slope(phi, bd)
        f_phi = np.imag(self.slope(phi + 1j * h, bd)) / h
        f_bd = np.imag(self.slope(phi, bd + 1j * h)) / h
        return f_phi + f_bd * f


def drive_moment_by_forces(
    model: CamModel, phi: np.ndarray, bd: np.ndarray, dbd: np.ndarray
) -> dict[str, np.ndarray]:
    """The drive moment at B by Newton's laws, independently of the energy (a check).

    The follower assembly (follower 8, roller 9, part 4, the spring's end at F) is balanced
    along the slide by the cam force, which passes through the roller centre D along the
    centre curve's normal; link 3 with that assembly is then balanced in moments about B.

    Parameters
    ----------
    phi, bd, dbd
        phi3 [rad], BD [m] and dBD/dphi3 [m/rad] along the profile.

    Returns
    -------
    dict
        ``moment`` (what the drive applies on link 3, N m), ``cam_force`` (N, > 0 pressing),
        ``side`` (+1: the cam force points along the outward normal, the cam on the inner
        flank), ``spring_moment`` and ``gravity_moment`` about B (N m) as in the seed's (23).
    """
    g = model.g
    e = np.stack([np.cos(phi), np.sin(phi)])
    n = np.stack([-np.sin(phi), np.cos(phi)])
    h = np.array([[model.x_H], [model.y_H]])
    pin = (bd + model.DF) * e
    to_h = h - pin
    length = np.sqrt(np.sum(to_h**2, axis=0))
    spring = model.spring_force(length) * to_h / length + np.array([[0.0], [-0.5 * model.m7 * g]])

    def weight(mass: float) -> np.ndarray:
        return np.array([[0.0], [-mass * g]]) * np.ones_like(phi)

    def cross(r: np.ndarray, f: np.ndarray) -> np.ndarray:
        return r[0] * f[1] - r[1] * f[0]

    applied = spring + weight(model.m4) + weight(model.m8) + weight(model.m9)
    along = np.sum(applied * e, axis=0)
    q = np.sqrt(dbd**2 + bd**2)
    outward = (bd * e - dbd * n) / q
    side = np.where(along < 0, 1.0, -1.0)  # the cam pushes against the applied force
    cam_force = -along * q / (side * bd)
    centre = bd * e
    gravity = (
        cross(model.BG3 * e, weight(model.m3))
        + cross((bd + model.DG8) * e, weight(model.m8))
        + cross(centre, weight(model.m9))
        + cross(pin, weight(model.m4) + np.array([[0.0], [-0.5 * model.m7 * g]]))
    )
    spring_axial = cross(pin, spring - np.array([[0.0], [-0.5 * model.m7 * g]]))
    cam = cross(centre, cam_force * side * outward)
    return {
        "moment": -(gravity + spring_axial + cam),
        "cam_force": cam_force,
        "side": side,
        "spring_moment": spring_axial,
        "gravity_moment": gravity,
    }


@dataclass(frozen=True)
class CamProfile:
    """The compensating cam along its range (arrays over ``phi3``, increasing index = the
    integration's direction from the start of the range).

    Attributes
    ----------
    phi3_rad, bd_m, dbd_m_per_rad, d2bd_m_per_rad2
        The angle, BD and its first two derivatives.
    centre_m
        Roller centre D in the link-2 frame, shape (2, n).
    surface_m, other_flank_m
        The active surface (offset of D by rho towards the cam) and the other flank.
    curvature_per_m
        Signed curvature of the centre curve, > 0 where its centre of curvature lies towards B.
    surface_curvature_per_m
        Signed curvature seen from the cam's side, > 0 where the active surface is convex.
    pressure_angle_deg, spring_length_m, spring_force_n, cam_force_n
        Along the profile.
    moment_without_nm
        The drive's static gravity moment with the spring and the cam removed.
    moment_spring_only_nm
        The drive moment with the spring but no cam, the follower locked at BD_initial (what
        the cam adds to a plain spring balancer).
    moment_with_nm
        The drive moment with the cam as written (a cubic spline through the profile's points),
        at the profile's points.
    residual_moment_max_nm, moment_without_max_nm
        Largest |moment| with the written cam (sampled RESIDUAL_SUBSAMPLES times per interval)
        and without the cam.
    energy_drift_j
        Largest |V - V0| along the integrated solution (its accuracy).
    side
        +1: the cam carries the roller on the inner flank (towards B), -1 the outer.
    ode_evaluations
        Evaluations of the ODE's right-hand side.
    """

    phi3_rad: np.ndarray
    bd_m: np.ndarray
    dbd_m_per_rad: np.ndarray
    d2bd_m_per_rad2: np.ndarray
    centre_m: np.ndarray
    surface_m: np.ndarray
    other_flank_m: np.ndarray
    curvature_per_m: np.ndarray
    surface_curvature_per_m: np.ndarray
    pressure_angle_deg: np.ndarray
    spring_length_m: np.ndarray
    spring_force_n: np.ndarray
    cam_force_n: np.ndarray
    moment_without_nm: np.ndarray
    moment_with_nm: np.ndarray
    moment_spring_only_nm: np.ndarray
    residual_moment_max_nm: float
    moment_without_max_nm: float
    energy_drift_j: float
    side: int
    ode_evaluations: int

    @property
    def residual_share(self) -> float:
        """Largest |moment| with the cam over the largest without [-]."""
        return self.residual_moment_max_nm / self.moment_without_max_nm


def _integrate(model: CamModel, spec: CamSpec, phi: np.ndarray) -> tuple[np.ndarray, int]:
    """BD at ``phi`` by DOP853 from BD_initial; CamError where the follower leaves its stroke
    or the balance becomes singular (V_BD = 0: the cam cannot change the spring's moment)."""
    bd_min, bd_max = spec.stroke if spec.stroke is not None else (1e-9, math.inf)
    side0 = float(np.sign(model.v_bd(phi[0], spec.BD_initial)))
    if side0 == 0:
        raise CamError(
            f"cam: no balance at phi3 = {spec.phi3_range_deg[0]:g} deg: the applied force along "
            "the slide is zero, the cam cannot change the moment",
            spec.phi3_range_deg[0],
        )

    def singular(p: float, y: np.ndarray) -> float:
        return side0 * model.v_bd(p, y[0])

    def below(p: float, y: np.ndarray) -> float:
        return y[0] - bd_min

    def above(p: float, y: np.ndarray) -> float:
        return bd_max - y[0] if math.isfinite(bd_max) else 1.0

    events = [singular, below, above]
    for event in events:
        event.terminal = True  # type: ignore[attr-defined]
    result = solve_ivp(
        lambda p, y: [model.slope(p, y[0])],
        (phi[0], phi[-1]),
        [spec.BD_initial],
        method="DOP853",
        t_eval=phi,
        rtol=ODE_RTOL,
        atol=ODE_ATOL_M,
        events=events,
    )
    reasons = (
        "the balance is singular (no force along the slide: the cam cannot change the moment)",
        f"BD falls below the stroke's {bd_min:g} m",
        f"BD exceeds the stroke's {bd_max:g} m",
    )
    for reason, hits in zip(reasons, result.t_events, strict=True):
        if len(hits):
            at = math.degrees(hits[0])
            raise CamError(f"cam: no profile beyond phi3 = {at:.4g} deg: {reason}", at)
    if result.status != 0 or len(result.t) != len(phi):
        at = math.degrees(result.t[-1]) if len(result.t) else spec.phi3_range_deg[0]
        raise CamError(
            f"cam: no profile beyond phi3 = {at:.4g} deg: the integration of BD(phi3) stops "
            f"({result.message}): the required dBD/dphi3 grows without bound, the spring "
            "cannot balance gravity there",
            at,
        )
    return result.y[0], int(result.nfev)


def _check(spec: CamSpec, profile: CamProfile) -> None:
    """CamError at the first angle with an undercut, a slack spring or too steep a cam."""
    phi_deg = np.degrees(profile.phi3_rad)
    rho = spec.roller_radius
    # The active surface, offset towards the cam, loses its shape (undercut: it runs backwards
    # and cuts itself) where it is offset towards the centre of curvature by at least the
    # radius of curvature; a groove's other flank where the curve bends the other way.
    bending = profile.surface_curvature_per_m
    if spec.groove:
        bending = np.abs(bending)
    undercut = np.nonzero(rho * bending >= 1.0)[0]
    if len(undercut):
        i = int(undercut[0])
        flank = "active" if profile.surface_curvature_per_m[i] > 0 else "other"
        raise CamError(
            f"cam: undercut at phi3 = {phi_deg[i]:.4g} deg ({flank} flank): the centre curve's "
            f"radius of curvature {1.0 / bending[i]:.4g} m is not above the roller radius "
            f"{rho:g} m",
            phi_deg[i],
        )
    slack = np.nonzero(profile.spring_force_n <= 0)[0]
    if len(slack):
        i = int(slack[0])
        raise CamError(
            f"cam: the spring goes slack at phi3 = {phi_deg[i]:.4g} deg "
            f"(F_s7 = {profile.spring_force_n[i]:.4g} N)",
            phi_deg[i],
        )
    steep = np.nonzero(np.abs(profile.pressure_angle_deg) > spec.pressure_angle_max_deg)[0]
    if len(steep):
        i = int(steep[0])
        raise CamError(
            f"cam: pressure angle {profile.pressure_angle_deg[i]:.4g} deg at phi3 = "
            f"{phi_deg[i]:.4g} deg exceeds pressure_angle_max_deg "
            f"{spec.pressure_angle_max_deg:g} deg",
            phi_deg[i],
        )


def _check_finite(profile: CamProfile) -> None:
    """CamError at the first angle where the geometry degenerates (the pin F on the anchor H:
    FH = 0; the roller centre on B: BD = 0), so that no NaN reaches an output."""
    columns = (
        profile.dbd_m_per_rad,
        profile.curvature_per_m,
        profile.spring_force_n,
        profile.cam_force_n,
        profile.moment_with_nm,
        profile.surface_m[0],
        profile.surface_m[1],
    )
    bad = ~np.logical_and.reduce([np.isfinite(c) for c in columns])
    if bad.any():
        i = int(np.argmax(bad))
        at = math.degrees(profile.phi3_rad[i])
        raise CamError(
            f"cam: the geometry degenerates at phi3 = {at:.4g} deg (FH = "
            f"{profile.spring_length_m[i]:.3g} m, BD = {profile.bd_m[i]:.3g} m)",
            at,
        )


def _written_cam(model: CamModel, phi: np.ndarray, bd: np.ndarray) -> CubicSpline:
    """The written cam: a cubic spline through the profile's points, its end slopes those of
    the balance."""
    order = np.argsort(phi)
    ends = ((1, float(model.slope(phi[order][0], bd[order][0]))),)
    ends += ((1, float(model.slope(phi[order][-1], bd[order][-1]))),)
    return CubicSpline(phi[order], bd[order], bc_type=ends)


def solve_cam(spec: CamSpec, *, check: bool = True) -> CamProfile:
    """The compensating cam of ``spec``: BD(phi3) from the balance ODE, its geometry and
    forces, and the drive's residual moment.

    Parameters
    ----------
    spec
        The validated ``cam:`` block.
    check
        Raise :class:`CamError` on an undercut, a slack spring or a pressure angle beyond
        ``pressure_angle_max_deg`` (``False``: return the profile anyway, for plots).

    Raises
    ------
    CamError
        Naming the angle where the cam fails.
    """
    model = CamModel.from_spec(spec)
    start, end = (math.radians(a) for a in spec.phi3_range_deg)
    phi = np.linspace(start, end, spec.samples)
    bd, steps = _integrate(model, spec, phi)
    dbd = model.slope(phi, bd)
    d2bd = model.slope_derivative(phi, bd)
    e = np.stack([np.cos(phi), np.sin(phi)])
    n = np.stack([-np.sin(phi), np.cos(phi)])
    centre = bd * e
    q = np.sqrt(dbd**2 + bd**2)
    outward = (bd * e - dbd * n) / q  # the directrices' (dBD sin + X_D, -(dBD cos - Y_D)) / Q
    forces = drive_moment_by_forces(model, phi, bd, dbd)
    side = int(forces["side"][0])
    rho = spec.roller_radius
    surface = centre - side * rho * outward
    other = centre + side * rho * outward
    curvature = (bd**2 + 2 * dbd**2 - bd * d2bd) / q**3
    length = model.spring_length(phi, bd)
    spline = _written_cam(model, phi, bd)
    fine = np.linspace(start, end, (spec.samples - 1) * RESIDUAL_SUBSAMPLES + 1)
    bd_fine = spline(fine)
    residual_fine = model.v_phi(fine, bd_fine) + model.v_bd(fine, bd_fine) * spline(fine, 1)
    residual_nodes = model.v_phi(phi, bd) + model.v_bd(phi, bd) * spline(phi, 1)
    potential = model.potential(phi, bd)
    profile = CamProfile(
        phi3_rad=phi,
        bd_m=bd,
        dbd_m_per_rad=dbd,
        d2bd_m_per_rad2=d2bd,
        centre_m=centre,
        surface_m=surface,
        other_flank_m=other,
        curvature_per_m=curvature,
        surface_curvature_per_m=side * curvature,
        pressure_angle_deg=np.degrees(np.arctan2(dbd, bd)),
        spring_length_m=length,
        spring_force_n=model.spring_force(length),
        cam_force_n=forces["cam_force"],
        moment_without_nm=model.gravity_moment(phi, bd),
        moment_with_nm=residual_nodes,
        moment_spring_only_nm=model.v_phi(phi, np.full_like(phi, spec.BD_initial)),
        residual_moment_max_nm=float(np.max(np.abs(residual_fine))),
        moment_without_max_nm=float(np.max(np.abs(model.gravity_moment(fine, bd_fine)))),
        energy_drift_j=float(np.max(np.abs(potential - potential[0]))),
        side=side,
        ode_evaluations=steps,
    )
    _check_finite(profile)
    if check:
        _check(spec, profile)
    return profile


def profile_csv(profile: CamProfile) -> str:
    """The profile as CSV, one row per angle, units in the header."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(
        [
            "phi3_deg",
            "BD_m",
            "dBD_dphi3_m_per_rad",
            "centre_x_m",
            "centre_y_m",
            "surface_x_m",
            "surface_y_m",
            "other_flank_x_m",
            "other_flank_y_m",
            "curvature_1_per_m",
            "curvature_radius_m",
            "pressure_angle_deg",
            "spring_length_m",
            "spring_force_N",
            "cam_force_N",
            "moment_without_cam_Nm",
            "moment_spring_only_Nm",
            "moment_with_cam_Nm",
        ]
    )
    for i, phi in enumerate(profile.phi3_rad):
        kappa = float(profile.curvature_per_m[i])
        writer.writerow(
            [
                f"{math.degrees(phi):.10g}",
                f"{profile.bd_m[i]:.12g}",
                f"{profile.dbd_m_per_rad[i]:.12g}",
                f"{profile.centre_m[0, i]:.12g}",
                f"{profile.centre_m[1, i]:.12g}",
                f"{profile.surface_m[0, i]:.12g}",
                f"{profile.surface_m[1, i]:.12g}",
                f"{profile.other_flank_m[0, i]:.12g}",
                f"{profile.other_flank_m[1, i]:.12g}",
                f"{kappa:.12g}",
                f"{1.0 / abs(kappa):.12g}" if kappa != 0 else "",
                f"{profile.pressure_angle_deg[i]:.10g}",
                f"{profile.spring_length_m[i]:.12g}",
                f"{profile.spring_force_n[i]:.10g}",
                f"{profile.cam_force_n[i]:.10g}",
                f"{profile.moment_without_nm[i]:.10g}",
                f"{profile.moment_spring_only_nm[i]:.10g}",
                f"{profile.moment_with_nm[i]:.6g}",
            ]
        )
    return buffer.getvalue()


def _at(profile: CamProfile, values: np.ndarray, pick: Any) -> dict[str, float]:
    i = int(pick(values))
    return {"value": float(values[i]), "phi3_deg": float(math.degrees(profile.phi3_rad[i]))}


def cam_summary(spec: CamSpec, profile: CamProfile) -> dict[str, Any]:
    """The figures of the cam, JSON-ready (every number finite, units in the keys)."""
    convex = profile.surface_curvature_per_m
    sharpest = _at(profile, convex, np.argmax)
    surface_radius = 1.0 / sharpest["value"] - spec.roller_radius if sharpest["value"] > 0 else None
    sharpest_any = _at(profile, np.abs(profile.curvature_per_m), np.argmax)
    return {
        "phi3_range_deg": list(spec.phi3_range_deg),
        "samples": spec.samples,
        "roller_radius_m": spec.roller_radius,
        "active_flank": "inner" if profile.side > 0 else "outer",
        "BD_min_m": float(np.min(profile.bd_m)),
        "BD_max_m": float(np.max(profile.bd_m)),
        "pressure_angle_max_deg": _at(profile, np.abs(profile.pressure_angle_deg), np.argmax),
        "centre_curve_radius_min_m": {
            "value": float(1.0 / sharpest["value"]) if sharpest["value"] > 0 else None,
            "phi3_deg": sharpest["phi3_deg"],
            "note": "smallest radius of curvature where the centre curve bends towards the cam "
            "(undercut if not above the roller radius); null: nowhere",
        },
        "surface_radius_min_m": surface_radius,
        "centre_curve_radius_min_either_side_m": {
            "value": float(1.0 / sharpest_any["value"]),
            "phi3_deg": sharpest_any["phi3_deg"],
        },
        "groove": spec.groove,
        "spring_force_N": {
            "min": float(np.min(profile.spring_force_n)),
            "max": float(np.max(profile.spring_force_n)),
        },
        "cam_force_max_N": _at(profile, profile.cam_force_n, np.argmax),
        "moment_without_cam_max_Nm": profile.moment_without_max_nm,
        "moment_spring_only_max_Nm": float(np.max(np.abs(profile.moment_spring_only_nm))),
        "residual_moment_max_Nm": profile.residual_moment_max_nm,
        "residual_share": profile.residual_share,
        "residual_share_max": RESIDUAL_SHARE_MAX,
        "compensated": bool(profile.residual_share <= RESIDUAL_SHARE_MAX),
        "energy_drift_J": profile.energy_drift_j,
        "ode": {"method": "DOP853", "rtol": ODE_RTOL, "atol_m": ODE_ATOL_M},
        "ode_evaluations": profile.ode_evaluations,
    }
