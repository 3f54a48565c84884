"""The transitions of a march: the contact set after an event, the forces redistributed,
the admissible sets, the releases and drops (:class:`~legforce.wmr.march._Marcher`)."""

from __future__ import annotations

import logging
from dataclasses import replace

import numpy as np

from legforce.wmr.contact_statics import (
    OPPOSING_NORMAL_X,
    ContactForces,
)
from legforce.wmr.march_types import (
    _AXLE,
    _G,
    ACTIVE_GAP_M,
    DRIVE_MIN,
    ClimbEvent,
    ClimbSample,
    Contact,
    ContactSet,
    MarchFailureError,
    _add,
    _subsets,
    _without,
)

log = logging.getLogger(__name__)


class _TransitionSteps:
    """Methods of :class:`~legforce.wmr.march._Marcher` (its state is set there)."""

    # -- transitions ------------------------------------------------------------------------
    def _transition(self, s, q, cset, kind, what, sample):
        if kind == "cone":
            return self._cone_limit(s, q, cset, sample)
        if kind == "stall":
            return self._stall(s, cset, sample)
        if kind in ("slip", "slip-brake") and sample.normal(what.wheel) <= 1e3 * self.force_zero:
            kind = "lift-off"  # its forces vanish together: the wheel leaves the face
        if kind == "slip" and sample.forces.law == "drive":
            return self._reroll(s, q, cset, sample)
        if kind == "reversal":
            j = cset.contacts.index(what)
            signs = list(cset.signs)
            signs[j] = -signs[j]
            new = replace(cset, signs=tuple(signs))
            way = "is dragged and brakes" if signs[j] < 0 else "is outrun by its drive and pushes"
            self._event(
                "reversal",
                s,
                what.wheel,
                what.face,
                cset,
                new,
                f"wheel {what.wheel}'s rim speed crosses the roller's: it now {way}",
            )
            return new, q
        if kind in ("lift-off", "stop-release"):
            redistributed = self._redistribute_instead(s, q, cset, kind, what, sample)
            if redistributed is not None:
                return redistributed, q
        if kind == "slip":
            redistributed = self._redistribute_shared_climb(s, q, cset, what, sample)
            if redistributed is not None:
                return redistributed, q
            raise self._slip(
                s,
                cset,
                what,
                f"wheel {what.wheel} on {what.face} needs more friction than mu N along the "
                f"face: its margin mu N - F falls below 0 N (state {sample.label})",
            )
        if kind == "slip-brake":
            return self._overrun(s, q, cset, what, sample)
        if kind == "collision":
            raise MarchFailureError(
                self._failure(
                    "collision",
                    s,
                    2,
                    None,
                    cset,
                    "wheels 2 and 3 would overlap (their axles come closer than 2 R): the "
                    "linkage folds onto itself",
                )
            )
        if kind == "reverse":
            raise MarchFailureError(
                self._failure(
                    "stuck",
                    s,
                    None,
                    None,
                    cset,
                    f"the motion of state {sample.label} turns back (the climbing wheel would "
                    "have to go down): the robot sticks",
                )
            )
        if kind == "handover":
            contact = what
            axle = sample.points[_AXLE[contact.wheel]]
            nxt = self.faces.neighbour(contact.face, axle)
            if nxt is None:
                raise MarchFailureError(
                    self._failure(
                        "stuck", s, contact.wheel, contact.face, cset, "contact leaves the stair"
                    )
                )
            moved = Contact(contact.wheel, nxt)
            contacts = tuple(sorted(moved if c == contact else c for c in cset.contacts))
            signs = None
            if cset.signs is not None:
                sign_of = dict(zip(cset.contacts, cset.signs, strict=True))
                sign_of[moved] = sign_of.pop(contact)
                signs = tuple(sign_of[c] for c in contacts)
            new = replace(cset, contacts=contacts, law="seed", signs=signs)
            if cset.law == "cone" and self._seed_refusal(q, sample.points, new)[0]:
                new = new.with_law("cone")  # the seed's law still fails: stay redistributed
            self._event("handover", s, contact.wheel, nxt, cset, new, f"{contact} -> {moved}")
            return new, q
        if kind == "contact":
            active = _add(cset, what)
            return self._resolve(s, q, cset, active, f"wheel {what.wheel} meets {what.face}", what)
        if kind == "stop-engage":
            active = ContactSet(cset.contacts, True)
            return self._resolve(s, q, cset, active, "the pin reaches its stop", None)
        if kind == "lift-off":
            return self._lose(s, q, cset, what, "")
        if kind == "stop-release":
            return self._lose(s, q, cset, None, "")
        raise AssertionError(kind)

    def _stall(self, s, cset: ContactSet, sample: ClimbSample):
        """The tyre law's stall: the last rolling tyre reaches its limit and no assignment of
        the tyres balances the loads (every one would slide): a ``slip`` failure."""
        f = sample.forces
        rolling = f.tyre.rolling
        j = max(rolling, key=lambda j: self.mu * f.normal_N[j] - abs(f.friction_N[j]), default=0)
        contact = cset.contacts[j]
        raise self._slip(
            s,
            cset,
            contact,
            f"every tyre would slide (wheel {contact.wheel} on {contact.face}, the last to roll, "
            "at its limit): no commanded rim travel moves the robot on, it stalls "
            f"(state {sample.label})",
        )

    def _lose(self, s, q, cset: ContactSet, contact: Contact | None, why: str):
        """A lift-off of ``contact`` (or, ``None``, the stop's release; ``why`` qualifies the
        reason): the event, then the linkage hangs on the rest or drops (:meth:`_release`)."""
        rest = _without(cset, contact)
        if contact is None:
            self._event(
                "stop-release",
                s,
                None,
                None,
                cset,
                rest,
                f"the stop's moment would pull{why}: the pin leaves its stop",
            )
            return self._release(s, q, rest, None)
        self._event(
            "lift-off",
            s,
            contact.wheel,
            contact.face,
            cset,
            rest,
            f"wheel {contact.wheel}'s normal force on {contact.face} falls to 0 N{why}",
        )
        return self._release(s, q, rest, contact)

    def _redistribute_instead(self, s, q, cset, kind, what, sample) -> ContactSet | None:
        """A seed-law lift-off or stop release after which the linkage could not hang (it
        would drop): the set redistributed, when the cone law holds it, else ``None``."""
        lost = what if kind == "lift-off" else None
        if self._hangs(q, _without(cset, lost), lost):
            return None
        why = (
            f"wheel {lost.wheel} would lift off {lost.face}"
            if lost
            else ("the pin would leave its stop")
        )
        return self._redistribute(
            s, q, cset, sample, lost,
            why + " with the seed's law and the linkage could not hang on the rest",
        )  # fmt: skip

    def _redistribute_shared_climb(self, s, q, cset, what, sample) -> ContactSet | None:
        """A seed-law slip in a set with two climbing contacts (two normals opposing the
        motion: wheel 1 at the next riser with wheel 3 at the first): the seed's law has one
        climbing wheel with its friction free and the others at ``mu N`` (its states never
        have two), and which of the two is the climber is legforce's choice (the more opposing
        normal), so its slip is not the seed's failure here. The set goes on redistributed
        when the cone law holds it, else ``None`` (the slip stands)."""
        if not self._shares_climb(cset, sample.points):
            return None
        return self._redistribute(
            s, q, cset, sample, what,
            f"wheel {what.wheel} would slip on {what.face} with the seed's law, whose single "
            "climbing wheel this set of two climbing wheels does not have",
        )  # fmt: skip

    def _overrun(self, s, q, cset: ContactSet, what: Contact, sample: ClimbSample):
        """The climber's friction falls below ``-mu N``: it would have to brake the robot
        harder than its cone allows (the other side of the seed's slip). A set of three
        supports reduces the others' thrust before that (``thrust`` in
        :func:`~legforce.wmr.contact_statics.solve_contact_forces`), so here it brakes at
        thrust -1 or the linkage hangs on two supports, whose pose is that of the full thrust
        (its thrust is not reduced: the hanging pose would move with it). Redistributed when
        the cone law holds a set of three, else a ``slip`` failure: the climber is pushed
        forward along its face (it slides down a riser or forward over a nosing)."""
        redistributed = self._redistribute(
            s, q, cset, sample, what,
            f"wheel {what.wheel} would brake past -mu N on {what.face} with the seed's law",
        )  # fmt: skip
        if redistributed is not None:
            return redistributed, q
        hangs = " (the linkage hangs on two supports at full thrust)" if cset.size == 2 else ""
        raise self._slip(
            s,
            cset,
            what,
            f"wheel {what.wheel} on {what.face} would have to brake harder than mu N: its "
            f"friction F falls below -mu N{hangs}, and the others' thrust pushes it forward "
            f"along the face (state {sample.label})",
        )

    def _redistribute(self, s, q, cset, sample, contact: Contact | None, why: str):
        """``cset`` redistributed (the event, ``why`` it is) when the cone law holds it, else
        ``None``."""
        if self._cone_holds(q, cset, sample.points) <= self.force_zero:
            return None
        new = cset.with_law("cone")
        wheel, face = (contact.wheel, contact.face) if contact else (None, None)
        detail = why + ": the wheel torques are redistributed inside the friction cones"
        self._event("redistribute", s, wheel, face, cset, new, detail)
        return new

    def _shares_climb(self, cset: ContactSet, pts: np.ndarray) -> bool:
        """Two or more of the set's contacts oppose the motion (normals with ``n_x < 0``)."""
        _, normals = self._normals(cset, pts)
        return int(np.sum(normals[:, 0] < OPPOSING_NORMAL_X)) >= 2

    def _cone_limit(self, s, q, cset: ContactSet, sample: ClimbSample):
        """The redistributed set's margin falls through zero: what limits it
        (:attr:`ContactForces.binding`) lifts off (a support), releases (the stop) or slips."""
        kind, j = sample.forces.binding
        every = " for every distribution of the wheel torques"
        if kind == "normal":
            return self._lose(s, q, cset, cset.contacts[j], every)
        if kind == "stop":
            return self._lose(s, q, cset, None, every)
        contact = cset.contacts[j]
        raise self._slip(
            s,
            cset,
            contact,
            f"no distribution of the wheel torques inside the friction cones balances the "
            f"loads: wheel {contact.wheel} on {contact.face} slips first (state "
            f"{sample.label})",
        )

    def _slip(self, s, cset: ContactSet, contact: Contact, detail: str) -> MarchFailureError:
        """The ``slip`` failure of ``contact`` (to raise)."""
        return MarchFailureError(
            self._failure("slip", s, contact.wheel, contact.face, cset, detail)
        )

    def _event(self, kind, s, wheel, face, before, after, detail) -> None:
        detail, self._jump_note = detail + self._jump_note, ""
        self.climb.events.append(
            ClimbEvent(kind, self.travel, wheel, face, str(before), str(after), detail)
        )

    def _active(self, q: np.ndarray, pts: np.ndarray, base: ContactSet) -> ContactSet:
        """``base`` plus every other constraint that is geometrically active at ``q``."""
        contacts = set(base.contacts)
        for wheel in (1, 2, 3):
            gaps = self.faces.gaps(pts[_AXLE[wheel]])
            for contact in base.contacts:
                if contact.wheel == wheel:  # the smooth joins of a held contact are the same one
                    for face in self.faces.adjacent(contact.face):
                        gaps[self.faces.slot(face)] = np.inf
            for j in np.flatnonzero(gaps < ACTIVE_GAP_M):
                contacts.add(Contact(wheel, self.faces.faces[j]))
        stop = base.stop or (q[2] - q[5] - self.design.theta_max) > -1e-9
        return ContactSet(tuple(sorted(contacts)), stop)

    def _resolve(self, s, q, before, active, why, new_contact):
        """Choose the set that continues from the active constraints (module notes)."""
        pts = self.linkage.points(q)
        active = self._active(q, pts, active)
        self.thrust_hint = 1.0  # a new set starts on the seed's full-thrust branch
        candidates, reasons = [], []
        for keep in _subsets(active, 3):
            verdict, keep, reason = self._admissible(q, pts, active, keep)
            if verdict is not None:
                candidates.append((verdict, keep))
            else:
                reasons.append(reason)
        if not candidates:
            if active.size <= 2:
                return self._drop(s, q, active)
            raise MarchFailureError(
                self._failure(
                    "jam",
                    s,
                    new_contact.wheel if new_contact else None,
                    new_contact.face if new_contact else None,
                    active,
                    f"{why}: no contact set can carry the loads and move forward "
                    f"(active: {active}; " + "; ".join(reasons) + "); the robot jams",
                )
            )
        candidates.sort(key=lambda c: -c[0])
        chosen = candidates[0][1]
        note = (
            f" ({len(candidates)} admissible sets; the one with the largest smallest "
            "normal force taken)"
            if len(candidates) > 1
            else ""
        )
        chosen = self._with_roller(q, chosen)
        kind = "contact" if new_contact else "stop-engage"
        self._event(
            kind,
            s,
            new_contact.wheel if new_contact else None,
            new_contact.face if new_contact else None,
            before,
            chosen,
            why + note,
        )
        return chosen, q

    def _admissible(self, q, pts, active: ContactSet, keep: ContactSet):
        """``(score, set, why not)``: the score is the smallest normal force [N] of ``keep``
        with the seed's law; where that law fails (a support or the stop would pull, or the
        climber slips) the set may continue redistributed (the cone law, scored below every
        seed-law set by its margin ``t*``); ``None`` when it cannot continue."""
        tangent = self._tangent(q, keep)
        if tangent is None:
            return None, keep, f"{keep} cannot move forward"
        jac = self.linkage.jacobian(q)
        for contact in set(active.contacts) - set(keep.contacts):
            axle = pts[_AXLE[contact.wheel]]
            rate = self.faces.normal(contact.face, axle) @ jac[_AXLE[contact.wheel]] @ tangent
            if rate < -1e-9:
                return (
                    None,
                    keep,
                    f"{keep}: moving forward would push wheel {contact.wheel} into {contact.face}",
                )
        if active.stop and not keep.stop and tangent[2] - tangent[5] > 1e-9:
            return None, keep, f"{keep}: moving forward would turn the pin past its stop"
        if self._drive(pts, jac, keep, tangent) < DRIVE_MIN:
            return None, keep, f"{keep}: its climbing wheel cannot move along its face"
        why, forces = self._seed_refusal(q, pts, keep)
        if not why:
            return (float(np.min(forces.normal_N)) if len(forces.normal_N) else 0.0), keep, ""
        slips = why.endswith(" slips")  # the seed's own failure: not redistributed away,
        # but with two climbing wheels the seed's law does not apply
        # (:meth:`_redistribute_shared_climb`)
        if not slips or self._shares_climb(keep, pts):
            cone = self._cone_holds(q, keep, pts)
            if cone > self.force_zero:
                return -1e6 + cone, keep.with_law("cone"), ""
        if slips:  # taken only when nothing else can go on (it then fails at once)
            return -1e9 + float(forces.margin_N), keep, why
        return None, keep, why + " (and no distribution of the wheel torques holds it)"

    def _seed_refusal(self, q, pts, keep: ContactSet) -> tuple[str, ContactForces | None]:
        """``(why, forces)``: why the seed's law cannot carry ``keep`` here ('' when it can: a
        singular equilibrium, forces of a million half weights near a pole, a support or the
        stop pulling, or the climber slipping) and its forces (``None`` when singular)."""
        try:
            forces = self._forces(q, keep, pts)
        except np.linalg.LinAlgError:
            return f"{keep} cannot carry the loads", None
        return self._refusal_of(keep, forces), forces

    def _refusal_of(self, keep: ContactSet, forces: ContactForces) -> str:
        if not np.all(np.abs(forces.normal_N) < 1e6 * self.design.half_weight):
            return f"{keep} cannot carry the loads (its equilibrium is singular here)"
        if np.any(forces.normal_N < -self.force_zero):
            worst = int(np.argmin(forces.normal_N))
            return f"{keep}: {keep.contacts[worst]} would pull ({forces.normal_N[worst]:.3g} N)"
        if keep.stop and forces.stop_moment_Nm > self.moment_zero:
            return f"{keep}: the stop would pull ({forces.stop_moment_Nm:.3g} N m)"
        if forces.climber is not None and forces.margin_N < -self.force_zero:
            return f"{keep}: wheel {keep.contacts[forces.climber].wheel} slips"
        if forces.law in ("tyre", "servo") and forces.margin_N < -self.force_zero:
            return f"{keep}: every tyre slides, wheel {keep.contacts[0].wheel} first: it slips"
        c = forces.climber
        if c is not None and self.mu * forces.normal_N[c] + forces.friction_N[c] < -self.force_zero:
            return f"{keep}: wheel {keep.contacts[c].wheel} would brake past -mu N"
        return ""

    def _release(self, s, q, rest: ContactSet, lost: Contact | None):
        """After a lift-off (``lost``) or a stop release (``lost`` None): the lost constraint
        carried zero, so the remaining ones balance the loads. With two left the linkage hangs
        on them (the march goes on with their equilibrium condition) when that motion moves
        the lost constraint away (the wheel rises off its face, the pin turns off its stop);
        otherwise the climb ends (:meth:`_drop`)."""
        if self._hangs(q, rest, lost):
            # the lost constraint was released at a threshold (a force or moment of order
            # 1e-8), not at zero: settle the pose onto the two supports' exact equilibrium,
            # at the same x of G (it moves by ~1e-10, away from the lost constraint)
            settled = self._solve(q, rest, self._progress(float(self.linkage.points(q)[_G, 0])))
            return rest, q if settled is None else settled
        return self._drop(s, q, rest)

    def _hangs(self, q, rest: ContactSet, lost: Contact | None) -> bool:
        """The linkage can hang on the two constraints ``rest`` (see :meth:`_release`)."""
        if rest.size != 2:
            return False
        defect, _ = self._defect(q, rest, None, None)
        if abs(defect) > 1e-9:  # lost with a force on it (a set that broke at once): no
            return False  # equilibrium on the two left
        tangent = self._tangent(q, rest)
        if tangent is None:
            return False
        pts = self.linkage.points(q)
        jac = self.linkage.jacobian(q)
        if lost is not None:
            axle = pts[_AXLE[lost.wheel]]
            rate = self.faces.normal(lost.face, axle) @ jac[_AXLE[lost.wheel]] @ tangent
        else:
            rate = -(tangent[2] - tangent[5])
        return bool(rate > 0)

    def _drop(self, s, q, rest: ContactSet):
        """The remaining constraints cannot hold the robot in equilibrium while it moves on (a
        support or the stop was lost with the linkage free to swing): the linkage would swing
        or fall, a dynamic event the quasi-static march does not follow. The climb ends here
        as a failure (``drop``); ``legforce wmr simulate`` follows such motions."""
        raise MarchFailureError(
            self._failure(
                "drop",
                s,
                None,
                None,
                rest,
                f"only {rest} hold the robot and they cannot balance it as it moves on: the "
                "linkage would swing or fall (a dynamic event the quasi-static climb does "
                "not follow; see legforce wmr simulate)",
            )
        )
