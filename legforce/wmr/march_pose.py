"""The pose of a march step: the linkage's rows and their Newton solve, the tangent, the
forces (cone and drive law), the speeds, a sample (:class:`~legforce.wmr.march._Marcher`)."""

from __future__ import annotations

import logging
from dataclasses import replace

import numpy as np

from legforce.wmr.contact_statics import (
    ContactForces,
    climbing_contact,
    equilibrium_defect,
    hanging_defect,
    hanging_residual,
    solve_cone_forces,
    solve_contact_forces,
    solve_linear,
)
from legforce.wmr.drive_law import (
    _LINK_ANGLE,
    next_rollers,
    rim_speeds,
    slip_signs,
    solve_drive_forces,
)
from legforce.wmr.march_types import (
    _AXLE,
    _G,
    _R,
    _R3,
    NEWTON_STALL,
    NEWTON_STEP,
    NEWTON_TOL,
    REVERSAL_TOL,
    ROLL_ZERO,
    ClimbSample,
    ContactSet,
    _label_of,
)
from legforce.wmr.servo_law import solve_servo_forces
from legforce.wmr.tyre_law import ROLL, solve_tyre_forces

log = logging.getLogger(__name__)


class _PoseSteps:
    """Methods of :class:`~legforce.wmr.march._Marcher` (its state is set there)."""

    # -- constraints ------------------------------------------------------------------------
    def _rows(self, q: np.ndarray, cset: ContactSet, spare: int = 0):
        """Residuals ``(m + spare,)`` and Jacobian rows ``(m + spare, 6)`` of the closure, the
        set's constraints (and, for a two-support set, its equilibrium condition), with
        ``spare`` trailing zero rows for the caller's own equation; and the points and their
        Jacobian at ``q``."""
        lk, faces = self.linkage, self.faces
        pts, jac = lk.points(q), lk.jacobian(q)
        m = 2 + cset.size + int(cset.size == 2)  # the size counts the contacts and the stop
        res = np.zeros(m + spare)
        rows = np.zeros((m + spare, 6))
        res[:2] = pts[_R] - pts[_R3]
        rows[:2] = jac[_R] - jac[_R3]
        k = len(cset.contacts)
        if k:
            axles = [_AXLE[c.wheel] for c in cset.contacts]
            xy = pts.tolist()
            pairs = zip(cset.contacts, axles, strict=True)
            values = np.array([faces.gap_normal(c.face, *xy[a]) for c, a in pairs])  # gap, n
            res[2 : 2 + k] = values[:, 0]
            rows[2 : 2 + k] = (values[:, None, 1:] @ jac[axles])[:, 0]  # n . d axle / dq
        i = 2 + k
        if cset.stop:
            res[i] = q[2] - q[5] - self.design.theta_max
            rows[i, 2], rows[i, 5] = 1.0, -1.0
            i += 1
        if cset.size == 2:  # the linkage hangs: its configuration is that of equilibrium
            res[i], rows[i] = self._hanging_row(q, cset, pts)
        return res, rows, pts, jac

    def _hanging_row(self, q: np.ndarray, cset: ContactSet, pts: np.ndarray):
        """The equilibrium defect of a two-support set (:func:`hanging_defect`) and its
        gradient in ``q``: forward differences of ``w . (b - A x) / |b|`` with the null vector
        ``w`` and the forces ``x`` of ``q`` held (first order the same as the defect's own,
        without a decomposition per shifted pose)."""
        key = (cset.contacts, cset.stop)
        # the left null vector's sign follows the last one of this set: the defect is then
        # continuous along the march and between Newton's iterations (by the largest
        # component alone its sign could flip where two components are near equal)
        wheels, normals = self._normals(cset, pts)
        d, mu = self.design, self.mu
        value, w, forces = hanging_defect(
            d, pts, wheels, normals, cset.stop, mu, self._hang_reference.get(key)
        )
        self._hang_reference[key] = w
        gradient = np.empty(6)
        for i, h in enumerate(1e-7 / self.metric):
            shifted = q.copy()
            shifted[i] += h
            pts_h = self.linkage.points(shifted)
            wheels, normals = self._normals(cset, pts_h)
            held = hanging_residual(d, pts_h, wheels, normals, cset.stop, mu, forces)
            if held is None:  # the shift changes the unknowns (a climber appears or goes):
                # the defect itself, decomposed again
                shifted_value = self._defect(shifted, cset, pts_h, w)[0]
            else:
                shifted_value = float(w @ held[0]) / held[1]
            gradient[i] = (shifted_value - value) / h
        return value, gradient

    def _defect(self, q, cset, pts, reference):
        pts = self.linkage.points(q) if pts is None else pts
        wheels, normals = self._normals(cset, pts)
        return equilibrium_defect(self.design, pts, wheels, normals, cset.stop, self.mu, reference)

    def _normals(self, cset: ContactSet, pts: np.ndarray) -> tuple[tuple[int, ...], np.ndarray]:
        """The set's wheels and its contacts' outward normals ``(k, 2)`` at the points ``pts``."""
        normals = np.array(
            [self.faces.normal(c.face, pts[_AXLE[c.wheel]]) for c in cset.contacts]
        ).reshape(-1, 2)
        return tuple(c.wheel for c in cset.contacts), normals

    def _solve(self, q0: np.ndarray, cset: ContactSet, extra) -> np.ndarray | None:
        """Newton on the closure, the set's constraints and ``extra(q, pts, jac) -> (r, row)``
        (the progress equation, an event equation or the pin-angle equation)."""
        q = np.array(q0, dtype=float)
        best, stalled = np.inf, 0
        for _ in range(30):
            res, rows, pts, jac = self._rows(q, cset, spare=1)
            if len(res) != 6:
                raise ValueError(f"contact set {cset} does not leave one degree of freedom")
            res[-1], rows[-1] = extra(q, pts, jac)
            size = np.abs(res).max()
            if size < NEWTON_TOL:
                return q
            # no halving of the best residual in NEWTON_STALL iterations: Newton diverges or
            # cycles here (the caller shortens its step)
            stalled = 0 if size < 0.5 * best else stalled + 1
            best = min(best, size)
            if stalled >= NEWTON_STALL:
                return None
            try:
                step = solve_linear(rows, -res)
            except np.linalg.LinAlgError:
                return None
            q = q + step
            size = np.abs(step).max()
            if not np.isfinite(size) or np.abs(step[2:]).max() > 1.0:
                return None
            if size < NEWTON_STEP:
                return q
        res, _, pts, jac = self._rows(q, cset, spare=1)
        res[-1] = extra(q, pts, jac)[0]
        return q if np.abs(res).max() < 1e3 * NEWTON_TOL else None

    @staticmethod
    def _progress(s: float):
        def extra(q, pts, jac):
            return pts[_G, 0] - s, jac[_G, 0]

        return extra

    def _arc(self, anchor: np.ndarray, tangent: np.ndarray, delta: float):
        """The pseudo-arclength equation: the scaled step from ``anchor`` along ``tangent``."""
        row = self.metric**2 * tangent

        def extra(q, pts, jac):
            return float(row @ (q - anchor)) - delta, row

        return extra

    def _tangent(self, q: np.ndarray, cset: ContactSet, previous: np.ndarray | None = None):
        """Unit tangent ``dq/du`` of the set's motion in the scaled metric (:attr:`metric`),
        oriented along ``previous`` or, without one, by the driving rule (:meth:`_drive`);
        ``None`` at a dead point (the constraints lose rank). The last call's is cached (the
        reversal check of a step's end pose and the next step ask for the same tangent)."""
        key = (q.tobytes(), cset, None if previous is None else previous.tobytes())
        if self._last_tangent is not None and self._last_tangent[0] == key:
            return self._last_tangent[1]
        tangent = self._new_tangent(q, cset, previous)
        self._last_tangent = (key, tangent)
        return tangent

    def _new_tangent(self, q: np.ndarray, cset: ContactSet, previous: np.ndarray | None):
        _, rows, pts, jac = self._rows(q, cset, spare=1)
        if len(rows) != 6:
            return None
        if previous is not None:  # one solve: the constraints and the previous direction
            rows[-1] = self.metric**2 * previous
            rhs = np.zeros(6)
            rhs[-1] = 1.0
            try:
                tangent = solve_linear(rows, rhs)
            except np.linalg.LinAlgError:
                return None
            norm = float(np.sqrt(np.sum((self.metric * tangent) ** 2)))
            if not np.isfinite(norm) or norm == 0 or norm > 1e6:
                return None
            return tangent / norm
        _, sigma, vt = np.linalg.svd(rows[:-1] / self.metric)
        if sigma[-1] < 1e-9 * sigma[0]:
            return None
        tangent = vt[-1] / self.metric
        return -tangent if self._drive(pts, jac, cset, tangent) < 0 else tangent

    def _drive(self, pts, jac, cset: ContactSet, tangent: np.ndarray) -> float:
        """Rate at which the robot advances along ``tangent``: the climbing wheel's axle speed
        along its face's tangent (up a riser, over a nosing), else the mean axle speed in x."""
        normals = [self.faces.normal(c.face, pts[_AXLE[c.wheel]]) for c in cset.contacts]
        climber = climbing_contact(np.array(normals).reshape(-1, 2))
        if climber is None:
            return float(np.mean([jac[_AXLE[w], 0] @ tangent for w in (1, 2, 3)]))
        n = normals[climber]
        wheel = cset.contacts[climber].wheel
        return float(np.array([n[1], -n[0]]) @ jac[_AXLE[wheel]] @ tangent)

    # -- forces and the sample --------------------------------------------------------------
    def _forces(self, q: np.ndarray, cset: ContactSet, pts: np.ndarray) -> ContactForces:
        wheels, normals = self._normals(cset, pts)
        if cset.law == "cone":
            return solve_cone_forces(self.design, pts, wheels, normals, cset.stop, self.mu)
        if self.law == "tyre" and cset.size == 3:
            return self._tyre_forces(q, cset, pts, wheels, normals)
        if self.law == "servo" and cset.size == 3:
            return self._servo_forces(q, cset, wheels, normals, pts)
        if self.law == "drive" and cset.size == 3 and climbing_contact(normals) is not None:
            return self._drive_forces(q, cset, pts, wheels, normals)
        return solve_contact_forces(
            self.design, pts, wheels, normals, cset.stop, self.mu, self.thrust_hint
        )

    def _tyre_forces(self, q, cset, pts, wheels, normals) -> ContactForces:
        """The tyre law over the increment from the last accepted pose
        (:func:`~legforce.wmr.tyre_law.solve_tyre_forces`): a contact of that pose on the same
        face or one joining it smoothly (a handover) keeps its friction and needs the rim
        travel ``t . dA + R dtheta_link`` (``t`` of the mean of the two normals) to roll; a new
        contact starts undeflected (also on a new face of the same wheel: a new patch)."""
        k = len(wheels)
        friction0, slip, status0 = np.zeros(k), np.zeros(k), [ROLL] * k
        ref = self.climb.samples[-1] if self.climb.samples else None
        if ref is not None:
            ref_normals = self._normals(ref.contact_set, ref.points)[1]
            tyre = ref.forces.tyre
            for i, contact in enumerate(ref.contact_set.contacts):
                for j, now in enumerate(cset.contacts):
                    if now.wheel != contact.wheel or not (
                        now.face == contact.face or now.face in self.faces.adjacent(contact.face)
                    ):
                        continue
                    limit = self.mu * max(float(ref.forces.normal_N[i]), 0.0)
                    friction0[j] = float(np.clip(ref.forces.friction_N[i], -limit, limit))
                    if tyre is not None:
                        status0[j] = tyre.status[i]
                    n = normals[j] + ref_normals[i]
                    t = np.array([n[1], -n[0]]) / np.hypot(*n)
                    axle, link = _AXLE[now.wheel], _LINK_ANGLE[now.wheel]
                    slip[j] = t @ (pts[axle] - ref.points[axle]) + self.design.R * (
                        q[link] - ref.q[link]
                    )
        return solve_tyre_forces(
            self.design,
            pts,
            wheels,
            normals,
            cset.stop,
            self.mu,
            self.stiffness_N_per_m,
            friction0,
            slip,
            tuple(status0),
        )

    def _servo_forces(self, q, cset, wheels, normals, pts) -> ContactForces:
        """The servo law at the pose (:func:`~legforce.wmr.servo_law.solve_servo_forces`),
        preferring the last accepted pose's statuses when its set is the same."""
        ref = self.climb.samples[-1] if self.climb.samples else None
        status0 = None
        if ref is not None and ref.contact_set == cset and ref.forces.tyre is not None:
            status0 = ref.forces.tyre.status
        speeds = self._speeds(q, cset, wheels, normals)
        return solve_servo_forces(
            self.design,
            pts,
            wheels,
            normals,
            cset.stop,
            self.mu,
            self.servo_gain_N,
            speeds,
            status0,
        )

    def _speeds(self, q, cset, wheels, normals) -> np.ndarray:
        """The contacts' rim speeds ``b_j`` along the set's forward motion
        (:func:`~legforce.wmr.drive_law.rim_speeds`)."""
        tangent = self._tangent(q, cset.with_law("seed"))
        if tangent is None:
            raise np.linalg.LinAlgError("the set cannot move (a dead point)")
        return rim_speeds(self.design, self.linkage.jacobian(q), wheels, normals, tangent)

    def _drive_forces(self, q, cset, pts, wheels, normals) -> ContactForces:
        """The drive law with the set's roller and slip signs, or (none yet) the first wheel
        that can roll, from the fastest (:func:`~legforce.wmr.drive_law.next_rollers`)."""
        speeds = self._speeds(q, cset, wheels, normals)
        args = (self.design, pts, wheels, normals, cset.stop, self.mu)
        if cset.roller in wheels and cset.signs is not None:
            roller = wheels.index(cset.roller)
            return solve_drive_forces(*args, np.array(cset.signs), roller, speeds)
        first = None
        for j in next_rollers(speeds, None, 0.0):
            forces = solve_drive_forces(*args, slip_signs(speeds, j), j, speeds)
            if forces.margin_N >= -self.force_zero:
                return forces
            first = first or forces
        return first

    def _with_roller(self, q: np.ndarray, cset: ContactSet) -> ContactSet:
        """``cset`` with its roller and slip signs fixed (the drive law; the first wheel that
        can roll)."""
        if self.law != "drive" or cset.law == "cone" or cset.size != 3:
            return cset
        wheels = tuple(c.wheel for c in cset.contacts)
        if cset.roller in wheels and cset.signs is not None:
            return cset
        forces = self._forces(q, replace(cset, roller=None, signs=None), self.linkage.points(q))
        if forces.law != "drive":
            return replace(cset, roller=None, signs=None)
        signs = slip_signs(forces.speeds, forces.climber)
        return replace(cset, roller=wheels[forces.climber], signs=tuple(map(float, signs)))

    def _reroll(self, s, q, cset: ContactSet, sample: ClimbSample):
        """The roller slides: the roll passes to the next wheel that can roll (module notes of
        :mod:`legforce.wmr.drive_law`), or, none, the robot stalls (a ``slip`` failure)."""
        pts, forces = sample.points, sample.forces
        wheels, normals = self._normals(cset, pts)
        r = forces.climber
        speeds = self._speeds(q, cset, wheels, normals)
        args = (self.design, pts, wheels, normals, cset.stop, self.mu)
        slid = float(np.sign(forces.friction_N[r]))
        previous = self.climb.events[-1] if self.climb.events else None
        back = (
            previous is not None
            and previous.kind == "roll-change"
            and (abs(previous.progress_m - self.travel) <= 1e-9)
        )
        for j in [] if back else next_rollers(speeds, r, slid):
            # the others' slip relative to the new roller; the old one slides the way it slid,
            # and a wheel as fast as the new roller keeps its direction
            signs = slip_signs(speeds, j)
            for i in range(len(wheels)):
                if i == r:
                    signs[i] = slid
                elif i != j and abs(speeds[i] - speeds[j]) <= REVERSAL_TOL:
                    signs[i] = cset.signs[i]
            if solve_drive_forces(*args, signs, j, speeds).margin_N >= -ROLL_ZERO * self.force_zero:
                new = replace(cset, roller=wheels[j], signs=tuple(signs))
                self._event(
                    "roll-change",
                    s,
                    wheels[j],
                    cset.contacts[j].face,
                    cset,
                    new,
                    f"wheel {wheels[r]} slides (its friction reaches mu N): wheel {wheels[j]} "
                    "rolls",
                )
                return new, q
        contact = cset.contacts[r]
        raise self._slip(
            s,
            cset,
            contact,
            f"wheel {contact.wheel} on {contact.face} slides and no other wheel can roll "
            f"(each would need more friction than mu N): the robot stalls (state "
            f"{sample.label})",
        )

    def _cone_holds(self, q: np.ndarray, cset: ContactSet, pts: np.ndarray) -> float:
        """The cone law's margin ``t*`` [N] of ``cset`` at ``q`` (``-inf`` when it fails, or
        when the march keeps to the seed's law)."""
        if cset.size != 3 or not self.redistribute:
            return -np.inf
        try:
            return self._forces(q, cset.with_law("cone"), pts).cone_margin_N
        except np.linalg.LinAlgError:
            return -np.inf

    def _sample(self, s: float, q: np.ndarray, cset: ContactSet) -> ClimbSample:
        pts = self.linkage.points(q)
        forces = self._forces(q, cset, pts)
        gaps = self.faces.gaps_of(pts[:3])  # wheels 1, 2, 3: axles A, B, C
        return ClimbSample(
            float(pts[_G, 0] - self.x_g0),
            cset,
            q.copy(),
            pts,
            forces,
            _label_of(cset),
            self._clearance_of(gaps, cset),
            gaps,
            float(s),
        )

    def _clearance_of(self, gaps: np.ndarray, cset: ContactSet) -> float:
        """Smallest gap of any wheel to any face it is not in contact with [m]."""
        return float(np.min(np.where(self._masks(cset)[0], np.inf, gaps)))
