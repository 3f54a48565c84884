"""Kinematics of the leg with its sole rolling without slip (seed 001 eqs. (26)-(27)).

Constraint set (derived here; the printed relations are garbled, seed-math 2.7). Unknowns per
instant: ``phi2, phi3, lam`` and the ground contact's arc length ``s``; given ``A(t)`` and
``phi1(t)``:

1. contact:   ``C + R(phi3) S(lam) = G(s)``                     (2 equations, loop closure (26))
2. tangency:  ``phi3 + beta(lam) = theta_g(s)``                  (the sole's tangent at P is the
   ground's; ``beta`` is the sole's tangent angle in the foot frame; the time derivative of the
   seed's ``tan phi3 = -(dx3/dlam)/(dy3/dlam)`` on flat ground)
3. rolling:   ``s - s0 = sigma(lam) - sigma(lam0)``              (no slip: equal arc lengths)

with ``C = A + AB e(phi1) + BC e(phi2)``: four equations, four unknowns, no freedom left (the
chain A-B-C-foot with A's motion and phi1 prescribed and a rolling contact has 0 DOF). Given
``lam``, 2 and 3 fix the foot's pose completely (``s(lam)``, ``phi3(lam)``,
``C(lam) = G(s) - R(phi3) S(lam)``), so the closure reduces to the scalar equation
``|C(lam) - B(t)| = BC`` and ``phi2 = atan2(C - B)``. Differentiating the foot pose in lam
(derived): ``phi3' = kappa_g sigma' - beta'``, ``C' = tau sigma' - phi3' J R S - R S'``
(``= phi3' J (C - P)``: the foot turns about P), and
``C'' = kappa_g J tau sigma'^2 + tau sigma'' - phi3'' J R S + phi3'^2 R S - 2 phi3' J R S'
- R S''``. The velocities and accelerations solve the differentiated closure exactly (27):
``[BC J e2, -C'] (phi2', lam')^T = -B'`` and
``[BC J e2, -C'] (phi2'', lam'')^T = -B'' + BC e2 phi2'^2 + C'' lam'^2``.
When ``phi3' = 0`` (a flat of the sole flat on flat ground) the rolling pair locks the chain.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from legforce.core.errors import DescriptionError, MechanismError
from legforce.core.roots import bracketed_root
from legforce.leg.ground import Ground
from legforce.leg.model import LegMechanism

__all__ = ["LegKinematics", "foot_pose", "solve_kinematics"]

_J = np.array([[0.0, -1.0], [1.0, 0.0]])
#: Samples of the sole's extended range for bracketing the closure's root.
_GRID = 401
_NEWTON_ITERATIONS = 60


def _e(phi: np.ndarray) -> np.ndarray:
    return np.stack([np.cos(phi), np.sin(phi)])


def _rot(phi: np.ndarray, v: np.ndarray) -> np.ndarray:
    """``R(phi) v`` for (n,) angles and (2, n) vectors."""
    c, s = np.cos(phi), np.sin(phi)
    return np.stack([c * v[0] - s * v[1], s * v[0] + c * v[1]])


def _perp(v: np.ndarray) -> np.ndarray:
    """``J v``: v turned +90 degrees."""
    return np.stack([-v[1], v[0]])


@dataclass(frozen=True)
class FootPose:
    """The foot's pose as a function of the sole parameter (all (n,) or (2, n))."""

    lam: np.ndarray
    s: np.ndarray
    P: np.ndarray
    C: np.ndarray
    phi3: np.ndarray
    dphi3: np.ndarray  # d phi3 / d lam
    ddphi3: np.ndarray
    dC: np.ndarray  # d C / d lam
    ddC: np.ndarray
    dsigma: np.ndarray
    tau: np.ndarray


def foot_pose(leg: LegMechanism, ground: Ground, lam: np.ndarray, s0: float) -> FootPose:
    """The rolling foot's pose for sole parameters ``lam`` (n,), first contact at ``s0``."""
    sole = leg.sole
    lam = np.atleast_1d(np.asarray(lam, dtype=float))
    S, d1, d2, d3 = sole.curve(lam)
    sigma = sole.arc_length(lam) - sole.arc_length(np.array([leg.lam_start]))[0]
    s = s0 + sigma
    G, tau, kappa = ground.evaluate(s)
    q = d1[0] ** 2 + d1[1] ** 2
    dsigma = np.sqrt(q)
    ddsigma = (d1[0] * d2[0] + d1[1] * d2[1]) / dsigma
    c = d1[0] * d2[1] - d1[1] * d2[0]
    dc = d1[0] * d3[1] - d1[1] * d3[0]
    dq = 2.0 * (d1[0] * d2[0] + d1[1] * d2[1])
    dbeta = c / q
    ddbeta = (dc * q - c * dq) / q**2
    beta = np.arctan2(d1[1], d1[0])
    theta_g = np.arctan2(tau[1], tau[0])
    phi3 = np.unwrap(theta_g - beta) if lam.size > 1 else theta_g - beta
    dphi3 = kappa * dsigma - dbeta
    ddphi3 = kappa * ddsigma - ddbeta
    RS, RS1, RS2 = _rot(phi3, S), _rot(phi3, d1), _rot(phi3, d2)
    C = G - RS
    dC = tau * dsigma - dphi3 * _perp(RS) - RS1
    ddC = (
        kappa * _perp(tau) * dsigma**2
        + tau * ddsigma
        - ddphi3 * _perp(RS)
        + dphi3**2 * RS
        - 2.0 * dphi3 * _perp(RS1)
        - RS2
    )
    return FootPose(lam, s, G, C, phi3, dphi3, ddphi3, dC, ddC, dsigma, tau)


@dataclass(frozen=True)
class LegKinematics:
    """Positions, angles and their first two time derivatives at n instants.

    Points are (2, n) world [m] (x forward, y up); angles (n,) [rad], rates [rad/s],
    accelerations [rad/s^2]. ``phi`` is (3, n): phi1, phi2, phi3; ``dphi``, ``ddphi`` likewise.
    ``lam`` (n,) with ``dlam``, ``ddlam``; ``s`` (n,) the contact's arc length on the ground;
    ``normal``, ``tangent`` (2, n) the ground's unit normal and tangent at P;
    ``closure_residual`` (n,) [m] ``| |C - B| - BC |``; ``anchor_x`` [m] the hip path's shift.
    """

    t: np.ndarray
    A: np.ndarray
    dA: np.ndarray
    ddA: np.ndarray
    B: np.ndarray
    C: np.ndarray
    P: np.ndarray
    phi: np.ndarray
    dphi: np.ndarray
    ddphi: np.ndarray
    lam: np.ndarray
    dlam: np.ndarray
    ddlam: np.ndarray
    s: np.ndarray
    normal: np.ndarray
    tangent: np.ndarray
    closure_residual: np.ndarray
    anchor_x: float
    s0: float

    def com(self, leg: LegMechanism) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Centres of mass G1, G2, G3: positions, velocities, accelerations, each (3, 2, n)."""
        origins = (self.A, self.B, self.C)
        pos, vel, acc = [], [], []
        dB = self.dA + leg.AB * self.dphi[0] * _perp(_e(self.phi[0]))
        ddB = self.ddA + leg.AB * (
            self.ddphi[0] * _perp(_e(self.phi[0])) - self.dphi[0] ** 2 * _e(self.phi[0])
        )
        dC = dB + leg.BC * self.dphi[1] * _perp(_e(self.phi[1]))
        ddC = ddB + leg.BC * (
            self.ddphi[1] * _perp(_e(self.phi[1])) - self.dphi[1] ** 2 * _e(self.phi[1])
        )
        dorigins, ddorigins = (self.dA, dB, dC), (self.ddA, ddB, ddC)
        for j, body in enumerate(leg.links):
            Rg = _rot(self.phi[j], np.broadcast_to(body.com[:, None], self.A.shape))
            pos.append(origins[j] + Rg)
            vel.append(dorigins[j] + self.dphi[j] * _perp(Rg))
            acc.append(ddorigins[j] + self.ddphi[j] * _perp(Rg) - self.dphi[j] ** 2 * Rg)
        return np.array(pos), np.array(vel), np.array(acc)


def _hip(leg: LegMechanism, ground: Ground, t: np.ndarray, anchor: float):
    X, dX, ddX = leg.hip_x.derivatives(t)
    Y, dY, ddY = leg.hip_y.derivatives(t)
    b0, b1 = ground.base
    x = anchor + X
    A = np.stack([x, b0 + b1 * x + Y])
    dA = np.stack([dX, b1 * dX + dY])
    ddA = np.stack([ddX, b1 * ddX + ddY])
    return A, dA, ddA


def _check_limits(leg: LegMechanism, t: np.ndarray, phi1: np.ndarray) -> None:
    lo, hi = leg.phi1_limits_rad
    bad = (phi1 < lo) | (phi1 > hi)
    if np.any(bad):
        k = int(np.argmax(bad))
        raise DescriptionError(
            leg.source,
            "drive.phi1",
            f"phi1 = {np.degrees(phi1[k]):.4g} deg at t = {t[k]:.6g} s is outside the joint "
            f"limits drive.limits_deg [{np.degrees(lo):g}, {np.degrees(hi):g}]",
        )


def _place(leg: LegMechanism, ground: Ground, t0: float) -> float:
    """The hip path's shift ``anchor`` [m] along x putting the first contact (sole parameter
    ``lam_start``) at the ground's ``target_s``; of the closures found, the one with the hip
    nearest above the contact."""
    pose = foot_pose(leg, ground, np.array([leg.lam_start]), ground.target_s)
    C, P = pose.C[:, 0], pose.P[:, 0]
    phi1 = leg.phi1.derivatives(np.array([t0]))[0][0]
    reach = 3.0 * (leg.AB + leg.BC)
    X0 = leg.hip_x.derivatives(np.array([t0]))[0][0]
    anchors = P[0] - X0 + np.linspace(-reach, reach, 4001)

    def gap(anchor: np.ndarray) -> np.ndarray:
        A, _, _ = _hip(leg, ground, np.full(anchor.shape, t0), 0.0)
        A = A + np.stack([anchor, ground.base[1] * anchor])
        B = A + leg.AB * _e(np.full(anchor.shape, phi1))
        return np.hypot(C[0] - B[0], C[1] - B[1]) - leg.BC

    g = gap(anchors)
    idx = np.nonzero(np.sign(g[:-1]) * np.sign(g[1:]) <= 0)[0]
    if idx.size == 0:
        raise DescriptionError(
            leg.source,
            "drive.phi1",
            f"the linkage cannot close at t = {t0:.6g} s with the sole at lam = "
            f"{leg.lam_start:g} on terrain {ground.name}: gap {np.min(np.abs(g)):.4g} m",
        )
    roots = [
        bracketed_root(
            lambda a: float(gap(np.array([a]))[0]), anchors[i], anchors[i + 1], xtol=1e-15
        )
        for i in idx
    ]
    return float(min(roots, key=lambda a: abs(a + X0 - P[0])))


def _roots(leg: LegMechanism, ground: Ground, B: np.ndarray, t: np.ndarray, s0: float):
    """Per instant the bracket of the closure's root nearest the previous instant's."""
    lo, hi = leg.sole.extended_range
    grid = np.linspace(lo, hi, _GRID)
    pose = foot_pose(leg, ground, grid, s0)
    g = np.hypot(pose.C[0][None, :] - B[0][:, None], pose.C[1][None, :] - B[1][:, None]) - leg.BC
    change = np.sign(g[:, :-1]) * np.sign(g[:, 1:]) <= 0
    brackets = np.empty((t.size, 2))
    previous = leg.lam_start
    for i in range(t.size):
        k = np.nonzero(change[i])[0]
        if k.size == 0:
            raise DescriptionError(
                leg.source,
                "drive.phi1",
                f"the linkage cannot close at t = {t[i]:.6g} s (instant {i}) on terrain "
                f"{ground.name}: gap {np.min(np.abs(g[i])):.4g} m between |BC| and the rolling "
                "foot's pin",
            )
        mid = 0.5 * (grid[k] + grid[k + 1])
        j = k[int(np.argmin(np.abs(mid - previous)))]
        brackets[i] = grid[j], grid[j + 1]
        previous = 0.5 * (grid[j] + grid[j + 1])
    return brackets


def _refine(leg, ground, B, brackets, s0):
    """Safeguarded Newton on ``|C(lam) - B| - BC`` inside each bracket (vectorised)."""
    a, b = brackets[:, 0].copy(), brackets[:, 1].copy()

    def f(lam):
        pose = foot_pose(leg, ground, lam, s0)
        d = pose.C - B
        r = np.hypot(d[0], d[1])
        return r - leg.BC, (d[0] * pose.dC[0] + d[1] * pose.dC[1]) / r

    fa, _ = f(a)
    lam = 0.5 * (a + b)
    for _ in range(_NEWTON_ITERATIONS):
        val, der = f(lam)
        same = np.sign(val) == np.sign(fa)
        a, fa = np.where(same, lam, a), np.where(same, val, fa)
        b = np.where(same, b, lam)
        with np.errstate(all="ignore"):
            step = lam - val / der
        inside = np.isfinite(step) & (step > np.minimum(a, b)) & (step < np.maximum(a, b))
        new = np.where(inside, step, 0.5 * (a + b))
        if np.all(np.abs(new - lam) <= 1e-15 * (1.0 + np.abs(lam))):
            lam = new
            break
        lam = new
    return lam


def solve_kinematics(
    leg: LegMechanism, ground: Ground, t: np.ndarray, t_start: float = 0.0
) -> LegKinematics:
    """Positions, velocities and accelerations at the instants ``t`` (n,) [s], the foot placed
    (contact at ``lam_start`` on the ground's ``target_s``) at ``t_start`` [s].

    Raises
    ------
    DescriptionError
        phi1 outside its limits, or the linkage cannot close at an instant (the message names
        the instant and the gap in metres).
    MechanismError
        The rolling pair locks the chain (``dphi3/dlam = 0``: a flat sole flat on flat ground),
        or link BC is aligned with the foot's instantaneous motion (a singular pose).
    """
    t = np.asarray(t, dtype=float)
    phi1, dphi1, ddphi1 = leg.phi1.derivatives(t)
    _check_limits(leg, t, phi1)
    s0 = ground.target_s
    anchor = _place(leg, ground, float(t_start))
    A, dA, ddA = _hip(leg, ground, t, anchor)
    e1 = _e(phi1)
    B = A + leg.AB * e1
    dB = dA + leg.AB * dphi1 * _perp(e1)
    ddB = ddA + leg.AB * (ddphi1 * _perp(e1) - dphi1**2 * e1)
    lam = _refine(leg, ground, B, _roots(leg, ground, B, t, s0), s0)
    pose = foot_pose(leg, ground, lam, s0)
    d = pose.C - B
    phi2 = np.unwrap(np.arctan2(d[1], d[0]))
    e2 = _e(phi2)
    locked = np.abs(pose.dphi3) * np.hypot(*(pose.C - pose.P)) <= 1e-9
    if np.any(locked):
        k = int(np.argmax(locked))
        raise MechanismError(
            f"at t = {t[k]:.6g} s the sole touches with zero relative curvature (lam = "
            f"{lam[k]:.6g}: a flat of the sole lies flat on the ground): the rolling pair locks "
            "the chain and A(t), phi1(t) cannot both be prescribed"
        )
    M = np.empty((t.size, 2, 2))
    M[:, :, 0] = (leg.BC * _perp(e2)).T
    M[:, :, 1] = -pose.dC.T
    det = np.linalg.det(M)
    scale = leg.BC * np.hypot(pose.dC[0], pose.dC[1])
    if np.any(np.abs(det) <= 1e-12 * scale):
        k = int(np.argmax(np.abs(det) <= 1e-12 * scale))
        raise MechanismError(
            f"at t = {t[k]:.6g} s link BC points at the foot's instantaneous centre P: a "
            "singular pose (the velocities are not determined)"
        )
    x1 = np.linalg.solve(M, (-dB).T[..., None])[..., 0]
    dphi2, dlam = x1[:, 0], x1[:, 1]
    rhs = -ddB + leg.BC * e2 * dphi2**2 + pose.ddC * dlam**2
    x2 = np.linalg.solve(M, rhs.T[..., None])[..., 0]
    ddphi2, ddlam = x2[:, 0], x2[:, 1]
    dphi3 = pose.dphi3 * dlam
    ddphi3 = pose.ddphi3 * dlam**2 + pose.dphi3 * ddlam
    closure = np.abs(np.hypot(d[0], d[1]) - leg.BC)
    return LegKinematics(
        t=t,
        A=A,
        dA=dA,
        ddA=ddA,
        B=B,
        C=pose.C,
        P=pose.P,
        phi=np.stack([phi1, phi2, pose.phi3]),
        dphi=np.stack([dphi1, dphi2, dphi3]),
        ddphi=np.stack([ddphi1, ddphi2, ddphi3]),
        lam=lam,
        dlam=dlam,
        ddlam=ddlam,
        s=pose.s,
        normal=_perp(pose.tau),
        tangent=pose.tau,
        closure_residual=closure,
        anchor_x=anchor,
        s0=s0,
    )
