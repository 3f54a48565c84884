"""The events of a march: which contacts open, close, slip or collide along a step, and
where each happens (:class:`~legforce.wmr.march._Marcher`)."""

from __future__ import annotations

import logging

import numpy as np

from legforce.wmr.march_types import (
    _AXLE,
    _FAILURE_EVENTS,
    _GEOMETRIC_EVENTS,
    CONTACT_TOL_M,
    EVENT_TIE_M,
    EVENT_TOL_M,
    JUMP_MIN,
    MAX_RELOCATE,
    REVERSAL_TOL,
    ClimbSample,
    Contact,
    ContactSet,
    _contact_value,
    _same_branch,
)

log = logging.getLogger(__name__)


class _EventSteps:
    """Methods of :class:`~legforce.wmr.march._Marcher` (its state is set there)."""

    # -- event functions --------------------------------------------------------------------
    def _events(self, sample: ClimbSample) -> list[tuple[str, float, object]]:
        """Event functions at a sample: (kind, value, what); an event fires when value < 0.
        Read through :meth:`_event_map`, which keeps them."""
        out: list[tuple[str, float, object]] = []
        cset, pts, f = sample.contact_set, sample.points, sample.forces
        cone = f.law == "cone"
        for i, contact in enumerate(cset.contacts):
            axle = pts[_AXLE[contact.wheel]]
            out.append(("handover", self.faces.extent(contact.face, axle), contact))
            if not cone:
                out.append(("lift-off", f.normal_N[i] + self.force_zero, contact))
        if cone:  # one event for every force condition: the best distribution's margin
            # (fired at t* < 0, not -force_zero: the programme's polish moves the forces by
            # ~1e-11 N, so a pose at the threshold keeps every normal force above -force_zero)
            out.append(("cone", f.cone_margin_N, None))
        out.extend(self._contact_events(sample.gaps_m, cset))
        out.append(("collision", self._collision_value(pts), None))
        if cset.stop and not cone:
            out.append(("stop-release", -f.stop_moment_Nm + self.moment_zero, None))
        elif not cset.stop:
            out.append(("stop-engage", self._engage_value(sample.q), None))
        if f.climber is not None and not cone:  # both sides of the climber's cone
            climber = cset.contacts[f.climber]
            out.append(("slip", f.margin_N + self.force_zero, climber))
            if f.law != "drive":  # (the drive law's margin mu N - |F| is two-sided already)
                brake = self.mu * f.normal_N[f.climber] + f.friction_N[f.climber]
                out.append(("slip-brake", float(brake) + self.force_zero, climber))
        if f.law in ("tyre", "servo"):  # every tyre would slide: no rim travel moves it on
            out.append(("stall", f.margin_N + self.force_zero, None))
        if f.law == "drive" and f.speeds is not None:  # a wheel's slip reverses
            r = f.climber
            for j, contact in enumerate(cset.contacts):
                if j != r:
                    sign = cset.signs[j]
                    value = sign * (f.speeds[r] - f.speeds[j]) + REVERSAL_TOL
                    out.append(("reversal", float(value), contact))
        return out

    def _event_map(self, sample: ClimbSample, tangent=None) -> dict[tuple[str, object], float]:
        """``{(kind, what): value}`` of the event functions at ``sample``, in
        :meth:`_events`' order, with the motion's reversal first where a ``tangent`` is given.
        Kept for the last few samples (events depend on the sample alone): a step's end is
        asked for by :meth:`_dip` and then for its first event, and each accepted pose again
        by the dip checks of the next two steps."""
        hit = self._event_maps.get(id(sample))
        if hit is not None and hit[0] is sample:
            values = hit[1]
        else:
            values = {(k, w): v for k, v, w in self._events(sample)}
            if len(self._event_maps) >= 8:  # the oldest out: a step needs the last three
                del self._event_maps[next(iter(self._event_maps))]
            self._event_maps[id(sample)] = (sample, values)
        reverse = None if tangent is None else self._reverse_value(sample, tangent)
        return values if reverse is None else {("reverse", None): reverse, **values}

    def _reverse_value(self, sample: ClimbSample, tangent) -> float | None:
        """The drive along the motion's direction at ``sample`` (the reversal event's
        function), ``None`` where the set cannot move there."""
        local = self._tangent(sample.q, sample.contact_set, tangent)
        if local is None:
            return None
        jac = self.linkage.jacobian(sample.q)
        return self._drive(sample.points, jac, sample.contact_set, local)

    def _masks(self, cset: ContactSet) -> tuple[np.ndarray, np.ndarray]:
        """(3, n_faces) boolean masks of ``cset``: the faces each wheel touches, and those
        plus their smooth joins (reached by a handover, not by a new contact). Cached."""
        cached = self._mask_cache.get(cset)
        if cached is None:
            touched = np.zeros((3, len(self.faces.faces)), dtype=bool)
            joined = touched.copy()
            for contact in cset.contacts:
                touched[contact.wheel - 1, self.faces.slot(contact.face)] = True
                joined[contact.wheel - 1, self.faces.slot(contact.face)] = True
                for face in self.faces.adjacent(contact.face):
                    joined[contact.wheel - 1, self.faces.slot(face)] = True
            cached = self._mask_cache[cset] = (touched, joined)
        return cached

    def _contact_events(self, all_gaps: np.ndarray, cset: ContactSet):
        """The gap (plus :data:`CONTACT_TOL_M`) of every wheel to every face it does not touch
        (the nearest per wheel, and every one already below zero)."""
        out = []
        gaps = np.where(self._masks(cset)[1], np.inf, all_gaps) + CONTACT_TOL_M
        for w in range(3):
            row = gaps[w]
            j_min = int(np.argmin(row))
            if not np.isfinite(row[j_min]):
                continue
            picks = np.flatnonzero(row < 0.0) if row[j_min] < 0 else (j_min,)
            for j in picks:
                out.append(("contact", float(row[j]), Contact(w + 1, self.faces.faces[j])))
        return out

    def _event_value(self, sample: ClimbSample, kind: str, what: object, tangent=None) -> float:
        if kind == "contact":
            return _contact_value(sample.gaps_m[what.wheel - 1, self.faces.slot(what.face)])
        values = self._event_map(sample, tangent if kind == "reverse" else None)
        return float(values.get((kind, what), -1.0))

    def _first_event(self, sample: ClimbSample, tangent=None) -> tuple[str, object] | None:
        return next((key for key, v in self._event_map(sample, tangent).items() if v < 0), None)

    def _locate(self, u0, q0, tangent, ds, end: ClimbSample, cset):
        """The first event inside the step to the sample ``end``: regula falsi (Illinois) on
        each fired event's function over the step's arclength, to :data:`EVENT_TOL_M`; returns
        the last pose before it as ``(delta, q, sample, event)``.

        Every event function is then evaluated at that pose: one already negative there
        crossed zero earlier in the step although it was not negative at the step's end (it
        dipped and came back, or it is undefined past the event found, as a nosing contact's
        friction past the nosing's end), and the step is located again up to that pose, until
        no function is negative at the located one."""
        for _ in range(MAX_RELOCATE):
            self._jump_note = ""
            delta, q_event, sample, event = self._locate_once(u0, q0, tangent, ds, end, cset)
            if delta == 0.0 or self._first_event(sample, tangent) is None:
                break
            ds, end = delta, sample  # an earlier crossing: locate within [0, delta]
        return delta, q_event, sample, event

    def _dip(self, u0, q0, tangent, ds, end: ClimbSample, cset):
        """A step end at a predicted dip of an event function, or ``None``.

        For every event function with values ``>= 0`` at the previous pose of the same set,
        the step's start and its end, the parabola through the three (in arclength) is
        checked: where its minimum lies inside the step and is below zero, the function may
        cross zero and come back within the step, unseen at its ends. The pose at the
        earliest such minimum is solved; returned as ``(ds, q, sample)`` when some event
        fires there (the march takes the shorter step, whose end then fires), else ``None``."""
        samples = self.climb.samples
        if len(samples) < 2:
            return None
        prev, start = samples[-2], samples[-1]
        s_m, s_0, s_1 = prev.arclength_m, u0, u0 + ds
        if (
            prev.contact_set != cset
            or start.contact_set != cset
            or not np.array_equal(start.q, q0)
            or not s_m < s_0
        ):
            return None
        values = [self._event_map(x) for x in (prev, start, end)]
        best = None
        for key, f1 in values[2].items():
            fm, f0 = values[0].get(key), values[1].get(key)
            if fm is None or f0 is None or not min(fm, f0, f1) >= 0:
                continue
            d1, d2 = (f0 - fm) / (s_0 - s_m), (f1 - f0) / (s_1 - s_0)
            a = (d2 - d1) / (s_1 - s_m)
            if not a > 0:
                continue
            s_star = 0.5 * (s_0 + s_1) - d2 / (2 * a)
            if not s_0 + EVENT_TIE_M < s_star < s_1 - EVENT_TIE_M:
                continue
            if f0 + d2 * (s_star - s_0) + a * (s_star - s_0) * (s_star - s_1) < 0:
                best = s_star if best is None else min(best, s_star)
        if best is None:
            return None
        delta = best - s_0
        q = self._solve(q0 + delta * tangent, cset, self._arc(q0, tangent, delta))
        if q is None or not _same_branch(q0, q):
            return None
        try:
            sample = self._sample(u0 + delta, q, cset)
        except np.linalg.LinAlgError:
            return None
        if self._first_event(sample, tangent) is None:
            return None
        return delta, q, sample

    def _locate_once(self, u0, q0, tangent, ds, end: ClimbSample, cset):
        """One pass of :meth:`_locate`: the first of the events fired at ``end``."""
        start = self.climb.samples[-1]  # the step's start pose, accepted
        if start.contact_set != cset or not np.array_equal(start.q, q0):
            start = self._sample(u0, q0, cset)
        q1 = end.q
        fired = [key for key, v in self._event_map(end, tangent).items() if v < 0]
        # failures first: a slip crossing zero at the same pose as a handover is a slip
        fired.sort(key=lambda e: e[0] not in _FAILURE_EVENTS)
        located = []  # (arclength, q, event, jumps): each fired event's last pose before it
        for kind, what in fired:
            lo = (0.0, q0, self._event_value(start, kind, what, tangent))
            hi = (ds, q1, self._event_value(end, kind, what, tangent))
            if lo[2] < 0:  # already fired at the start (a set entered on its boundary)
                return 0.0, q0, start, (kind, what)
            value_at = self._value_function(kind, what, tangent, cset)
            f_lo, f_hi, last = lo[2], hi[2], 0
            while hi[0] - lo[0] > EVENT_TOL_M:
                mid = lo[0] + (hi[0] - lo[0]) * f_lo / (f_lo - f_hi)
                if not np.isfinite(mid):
                    mid = 0.5 * (lo[0] + hi[0])
                mid = min(max(mid, lo[0] + 0.4 * EVENT_TOL_M), hi[0] - 0.4 * EVENT_TOL_M)
                weight = (mid - lo[0]) / (hi[0] - lo[0])
                guess = lo[1] + weight * (hi[1] - lo[1])
                q_mid = self._solve(guess, cset, self._arc(q0, tangent, mid))
                if q_mid is None:
                    break
                value = value_at(u0 + mid, q_mid)
                if value < 0:
                    hi, f_hi = (mid, q_mid, value), value
                    if last == -1:
                        f_lo *= 0.5  # Illinois: the kept end's value halved
                    last = -1
                else:
                    lo, f_lo = (mid, q_mid, value), value
                    if last == 1:
                        f_hi *= 0.5
                    last = 1
            jumps = hi[0] - lo[0] <= 2 * EVENT_TOL_M and lo[2] - hi[2] > JUMP_MIN
            located.append((lo[0], lo[1], (kind, what), (lo[2], hi[2]) if jumps else None))
        delta, q_event, event, jumps = min(located, key=lambda e: e[0])
        if jumps and event[0] != "handover":
            # the function jumps rather than crosses zero: the set's own law changes there.
            # At a handover's pose that is the handover's doing (on a nosing's end the normal
            # turns vertical and the climber is lost): take the handover, at the last pose
            # before the jump (the two are within EVENT_TIE_M; the smooth join's faces agree
            # there to second order); the new set's forces are then checked (the chained
            # resolution in :meth:`_advance`)
            at = [e for e in located if e[2][0] == "handover" and e[0] - delta <= EVENT_TIE_M]
            if at:
                event = at[0][2]
            else:  # said in the event's detail: its function did not pass through zero
                self._jump_note = (
                    f" (located on a jump of its function, from {jumps[0]:.3g} to "
                    f"{jumps[1]:.3g}, not through zero: the set's forces or motion are "
                    "discontinuous here)"
                )
        sample = start if delta == 0.0 else self._sample(u0 + delta, q_event, cset)
        return delta, q_event, sample, event

    def _value_function(self, kind: str, what: object, tangent, cset: ContactSet):
        """``value(s, q)`` of one event's function along the step: from the pose's geometry
        alone where the event is geometric (no force solve), else from its sample."""
        if kind not in _GEOMETRIC_EVENTS:
            return lambda s, q: self._event_value(self._sample(s, q, cset), kind, what, tangent)
        return lambda s, q: self._geometric_value(kind, what, q, self.linkage.points(q))

    def _geometric_value(self, kind: str, what, q: np.ndarray, pts: np.ndarray) -> float:
        """The function of a geometric event (:data:`_GEOMETRIC_EVENTS`) at the pose ``q``."""
        if kind == "contact":
            gap = self.faces.gaps(pts[_AXLE[what.wheel]])[self.faces.slot(what.face)]
            return _contact_value(gap)
        if kind == "handover":
            return self.faces.extent(what.face, pts[_AXLE[what.wheel]])
        if kind == "collision":
            return self._collision_value(pts)
        return self._engage_value(q)

    def _collision_value(self, pts: np.ndarray) -> float:
        """Distance of wheels 2 (on link 1) and 3 (on link 2) less 2 R [m]: they must not
        overlap."""
        bc = pts[1] - pts[2]
        return float(np.hypot(bc[0], bc[1])) - 2 * self.design.R

    def _engage_value(self, q: np.ndarray) -> float:
        """``theta_max`` less the pin angle [rad]: the stop engages at zero."""
        return self.design.theta_max - float(q[2] - q[5])
