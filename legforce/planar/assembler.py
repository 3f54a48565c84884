"""Generic planar quasi-static equilibrium: assemble ``A x = b`` from bodies, pins, contacts
and loads, solve it, and check the result.

Every body contributes three rows, ``<body>.Fx``, ``<body>.Fy`` (sums of forces [N]) and
``<body>.M`` (sum of moments [N m] about the body's moment point, CCW positive). A column holds
the coefficients of one unknown; ``b`` is minus the contribution of the known loads (weights,
d'Alembert inertia loads, known friction forces). With the rows and columns in the order of
seed 000 eq. (15) this reproduces that 12 x 12 system coefficient by coefficient; the walking
robot's leg mechanism (seed 001 eqs. (28)-(30)) is another instance.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from legforce.core.constants import PLANAR_RESIDUAL_RTOL, PLANAR_SINGULAR_RTOL
from legforce.core.errors import AnalysisError, InputError, PlanarMechanismError
from legforce.planar.elements import Body, Contact, Load, Pin, Vector2

__all__ = ["PlanarSolution", "PlanarSystem"]


class _Term(NamedTuple):
    """One force/couple on one body: per unit of ``unknown``, or known when ``unknown`` is None."""

    body: str
    unknown: str | None
    force: Vector2
    couple: float
    point: Vector2


def _moment(point: Vector2, about: Vector2, force: Vector2) -> float:
    """z-moment [N m] of ``force`` through ``point`` about ``about``: ``(p - o) x f``."""
    dx, dy = point[0] - about[0], point[1] - about[1]
    return dx * force[1] - dy * force[0]


def _ordered(default: tuple[str, ...], order: Sequence[str] | None, what: str) -> tuple[str, ...]:
    if order is None:
        return default
    order = tuple(order)
    missing = [n for n in default if n not in order]
    extra = [n for n in order if n not in default]
    repeated = sorted({n for n in order if order.count(n) > 1})
    if missing or extra or repeated:
        parts = [f"missing {missing}" if missing else "", f"unknown {extra}" if extra else ""]
        parts.append(f"repeated {repeated}" if repeated else "")
        raise InputError(
            f"{what} must list each of {list(default)} once: " + "; ".join(p for p in parts if p)
        )
    return order


def _combination(vector: np.ndarray, names: Sequence[str]) -> dict[str, float]:
    """A null vector as {name: weight}, largest weight +1, negligible weights dropped."""
    k = int(np.argmax(np.abs(vector)))
    v = vector / vector[k]
    return {n: float(w) for n, w in zip(names, v, strict=True) if abs(w) > 1e-9}


def _describe(combination: Mapping[str, float]) -> str:
    return " ".join(f"{w:+.4g} {n}" for n, w in combination.items()).lstrip("+")


@dataclass(frozen=True)
class PlanarSystem:
    """A planar quasi-static equilibrium problem.

    Parameters
    ----------
    bodies
        The rigid bodies, each giving the rows ``.Fx``, ``.Fy``, ``.M``.
    pins, contacts, loads
        Pin joints (unknowns ``P.x``, ``P.y``), contacts with the fixed environment (unknowns
        ``N_<c>``, ``F_<c>`` by their friction law) and known loads.
    equation_order
        Row order by equation name (``"link1.Fx"``); default: bodies in order, each Fx, Fy, M.
    unknown_order
        Column order by unknown name; default: contacts in order (``F_c`` before ``N_c``), then
        pins in order (``.x``, ``.y``, ``.M``).
    """

    bodies: Sequence[Body]
    pins: Sequence[Pin] = ()
    contacts: Sequence[Contact] = ()
    loads: Sequence[Load] = ()
    equation_order: Sequence[str] | None = None
    unknown_order: Sequence[str] | None = None

    def __post_init__(self) -> None:
        for attr, kind in (("bodies", Body), ("pins", Pin), ("contacts", Contact), ("loads", Load)):
            items = tuple(getattr(self, attr))
            for item in items:
                if not isinstance(item, kind):
                    raise InputError(f"{attr} must hold {kind.__name__} objects, got {item!r}")
            object.__setattr__(self, attr, items)
        if not self.bodies:
            raise InputError("a planar system needs at least one body")
        names = [b.name for b in self.bodies]
        if len(set(names)) != len(names):
            raise InputError(f"body names must be unique, got {names}")
        known = set(names)

        def check(body: str | None, owner: str) -> None:
            if body is not None and body not in known:
                raise InputError(f"{owner} refers to unknown body {body!r} (bodies: {names})")

        for p in self.pins:
            check(p.body, f"pin {p.name}")
            check(p.other, f"pin {p.name}")
        for c in self.contacts:
            check(c.body, f"contact {c.name}")
        for ld in self.loads:
            check(ld.body, f"load {ld.name or '<unnamed>'}")
        element_names = [p.name for p in self.pins] + [c.name for c in self.contacts]
        if len(set(element_names)) != len(element_names):
            raise InputError(f"pin and contact names must be unique, got {element_names}")
        default_unknowns = tuple(u for c in self.contacts for u in c.unknowns) + tuple(
            u for p in self.pins for u in p.unknowns
        )
        if len(set(default_unknowns)) != len(default_unknowns):
            raise InputError(f"unknown names collide: {list(default_unknowns)}")
        default_equations = tuple(e for b in self.bodies for e in b.equations)
        object.__setattr__(
            self, "unknown_order", _ordered(default_unknowns, self.unknown_order, "unknown_order")
        )
        object.__setattr__(
            self,
            "equation_order",
            _ordered(default_equations, self.equation_order, "equation_order"),
        )

    @property
    def unknowns(self) -> tuple[str, ...]:
        """Unknown names in column order."""
        return tuple(self.unknown_order)  # type: ignore[arg-type]

    @property
    def equations(self) -> tuple[str, ...]:
        """Equation names in row order."""
        return tuple(self.equation_order)  # type: ignore[arg-type]

    def body(self, name: str) -> Body:
        """The body called ``name``."""
        for b in self.bodies:
            if b.name == name:
                return b
        raise InputError(f"no body {name!r} (bodies: {[b.name for b in self.bodies]})")

    def _terms(self) -> Iterator[_Term]:
        for p in self.pins:
            for sign, owner in ((1.0, p.body), (-1.0, p.other)):
                if owner is None:
                    continue
                if p.known_x is None:
                    yield _Term(owner, f"{p.name}.x", (sign, 0.0), 0.0, p.point)
                else:
                    yield _Term(owner, None, (sign * p.known_x, 0.0), 0.0, p.point)
                if p.known_y is None:
                    yield _Term(owner, f"{p.name}.y", (0.0, sign), 0.0, p.point)
                else:
                    yield _Term(owner, None, (0.0, sign * p.known_y), 0.0, p.point)
                if p.torque:
                    yield _Term(owner, f"{p.name}.M", (0.0, 0.0), sign, p.point)
        for c in self.contacts:
            n, t = c.normal, c.tangent
            assert t is not None  # filled in by Contact.__post_init__
            if c.law == "unknown":
                yield _Term(c.body, c.friction_unknown, t, 0.0, c.point)
            elif c.law == "fixed":
                f = float(c.friction)  # type: ignore[arg-type]
                yield _Term(c.body, None, (f * t[0], f * t[1]), 0.0, c.point)
            mu = float(c.mu) if c.law == "coulomb" else 0.0  # type: ignore[arg-type]
            yield _Term(
                c.body, c.normal_unknown, (n[0] + mu * t[0], n[1] + mu * t[1]), 0.0, c.point
            )
        for ld in self.loads:
            yield _Term(ld.body, None, ld.force, ld.moment, ld.point)

    def assemble(self) -> tuple[np.ndarray, np.ndarray, list[str], list[str]]:
        """Build the equilibrium system.

        Returns
        -------
        A
            (m, n) float: coefficient of unknown j in equation i (m = 3 bodies, n unknowns).
        b
            (m,) float: minus the known loads' force sums [N] and moments [N m].
        unknowns, equations
            Column and row names.
        """
        unknowns, equations = self.unknowns, self.equations
        col = {u: j for j, u in enumerate(unknowns)}
        row = {e: i for i, e in enumerate(equations)}
        A = np.zeros((len(equations), len(unknowns)))
        b = np.zeros(len(equations))
        moment_points = {bd.name: bd.moment_point for bd in self.bodies}
        for term in self._terms():
            rows = (row[f"{term.body}.Fx"], row[f"{term.body}.Fy"], row[f"{term.body}.M"])
            m = _moment(term.point, moment_points[term.body], term.force) + term.couple
            entries = (term.force[0], term.force[1], m)
            if term.unknown is None:
                b[list(rows)] -= entries
            else:
                A[list(rows), col[term.unknown]] += entries
        return A, b, list(unknowns), list(equations)

    def residuals(self, values: Mapping[str, float]) -> tuple[dict[str, np.ndarray], np.ndarray]:
        """Equilibrium residuals of a set of unknown values, summed element by element.

        Returns
        -------
        per_body
            {body: (3,) float}: resultant force (Fx, Fy) [N] and moment [N m] about the body's
            moment point of everything acting on the body.
        whole
            (3,) float: the sum over all bodies of forces and moments about the origin; pin
            forces cancel in pairs, so it is the balance of the external loads and contacts.
        """
        per_body = {bd.name: np.zeros(3) for bd in self.bodies}
        whole = np.zeros(3)
        moment_points = {bd.name: bd.moment_point for bd in self.bodies}
        for term in self._terms():
            scale = 1.0 if term.unknown is None else float(values[term.unknown])
            f = (scale * term.force[0], scale * term.force[1])
            c = scale * term.couple
            m = _moment(term.point, moment_points[term.body], f) + c
            per_body[term.body] += (f[0], f[1], m)
            whole += (f[0], f[1], _moment(term.point, (0.0, 0.0), f) + c)
        return per_body, whole

    def solve(self) -> PlanarSolution:
        """Solve the square system and check the equilibrium of every body.

        Raises
        ------
        InputError
            The numbers of unknowns and equations differ.
        PlanarMechanismError
            (a :class:`~legforce.core.errors.MechanismError`) The matrix is rank-deficient: the
            error names a free motion and an undetermined combination of unknowns.
        AnalysisError
            The solution leaves a body out of equilibrium (an ill-conditioned system).
        """
        A, b, unknowns, equations = self.assemble()
        m, n = A.shape
        if m != n:
            kind = "statically indeterminate" if n > m else "a mechanism or over-constrained"
            raise InputError(
                f"{n} unknowns ({', '.join(unknowns)}) but {m} equations ({', '.join(equations)}):"
                f" the planar system is {kind}; change friction laws, pins or bodies"
            )
        if n == 0:
            raise InputError("the planar system has no unknowns")
        U, s, Vt = np.linalg.svd(A)
        rank = int(np.sum(s > PLANAR_SINGULAR_RTOL * s[0])) if s[0] > 0.0 else 0
        if rank < n:
            motion = [_combination(U[:, k], equations) for k in range(rank, n)]
            undetermined = [_combination(Vt[k], unknowns) for k in range(rank, n)]
            raise PlanarMechanismError(
                f"singular planar system (rank {rank} of {n}): a mechanism. Free motion, as "
                f"weights of the equations (virtual velocities vx, vy, omega per body): "
                f"{_describe(motion[0])}; undetermined combination of unknowns: "
                f"{_describe(undetermined[0])}",
                rank,
                n,
                motion,
                undetermined,
            )
        x = np.linalg.solve(A, b)
        values = dict(zip(unknowns, (float(v) for v in x), strict=True))
        per_body, whole = self.residuals(values)
        scale = np.abs(A) @ np.abs(x) + np.abs(b)
        for i, eq in enumerate(equations):
            body, kind = eq.rsplit(".", 1)
            r = per_body[body][("Fx", "Fy", "M").index(kind)]
            if abs(r) > PLANAR_RESIDUAL_RTOL * max(scale[i], 1e-300):
                raise AnalysisError(
                    f"equation {eq} is left unbalanced by {r:.3g} (scale {scale[i]:.3g}): the "
                    f"planar system is ill-conditioned (condition number {s[0] / s[-1]:.3g})"
                )
        return PlanarSolution(
            system=self,
            unknowns=tuple(unknowns),
            equations=tuple(equations),
            A=A,
            b=b,
            x=x,
            values=values,
            body_residuals=per_body,
            system_residual=whole,
            condition_number=float(s[0] / s[-1]),
        )


@dataclass(frozen=True)
class PlanarSolution:
    """The solved planar system.

    Attributes
    ----------
    system
        The problem solved.
    unknowns, equations
        Column and row names of ``A``.
    A, b, x
        (n, n), (n,), (n,) float: the system and its solution.
    values
        {unknown: value}: forces [N], couples [N m].
    body_residuals
        {body: (3,) float}: (Fx [N], Fy [N], M [N m] about the body's moment point).
    system_residual
        (3,) float: sum over all bodies of forces [N] and moments about the origin [N m].
    condition_number
        2-norm condition number of ``A`` (depends on the units: rows mix N and N m).
    """

    system: PlanarSystem
    unknowns: tuple[str, ...]
    equations: tuple[str, ...]
    A: np.ndarray = field(repr=False)
    b: np.ndarray = field(repr=False)
    x: np.ndarray = field(repr=False)
    values: dict[str, float]
    body_residuals: dict[str, np.ndarray] = field(repr=False)
    system_residual: np.ndarray = field(repr=False)
    condition_number: float

    def __getitem__(self, name: str) -> float:
        try:
            return self.values[name]
        except KeyError:
            raise InputError(f"no unknown {name!r} (unknowns: {list(self.unknowns)})") from None

    def _contact(self, name: str) -> Contact:
        for c in self.system.contacts:
            if c.name == name:
                return c
        raise InputError(f"no contact {name!r}")

    def pin_force(self, name: str) -> np.ndarray:
        """(2,) force [N] of pin ``name`` on its ``body`` from its ``other`` (a known component
        as given)."""
        pin = next((p for p in self.system.pins if p.name == name), None)
        if pin is None:
            raise InputError(f"no pin {name!r}")
        x = self[f"{name}.x"] if pin.known_x is None else pin.known_x
        y = self[f"{name}.y"] if pin.known_y is None else pin.known_y
        return np.array([x, y])

    def contact_force(self, name: str) -> tuple[float, float]:
        """``(N, F)`` [N] of a contact, its friction law applied (``F = mu N`` for coulomb)."""
        c = self._contact(name)
        N = self.values[c.normal_unknown]
        return N, c.friction_value(N, self.values.get(c.friction_unknown))

    def contact_force_world(self, name: str) -> np.ndarray:
        """(2,) contact force on the body [N], world x and y: ``N normal + F tangent``."""
        c = self._contact(name)
        N, F = self.contact_force(name)
        return N * np.asarray(c.normal) + F * np.asarray(c.tangent)

    def friction_margins(self, mu: float | Mapping[str, float] | None = None) -> dict[str, float]:
        """Coulomb margins ``mu N - |F|`` [N] of the contacts of law ``"unknown"``.

        ``mu`` is one coefficient for all, or one per contact name; missing ones come from the
        contact's own ``mu``. A negative margin means the contact would slip. (Seed 000's OF1,
        eq. (50), is the one-sided ``mu N_W1 - F_W1``; it equals this margin when F >= 0.)
        """
        margins = {}
        for c in self.system.contacts:
            if c.law != "unknown":
                continue
            m = mu.get(c.name, c.mu) if isinstance(mu, Mapping) else (c.mu if mu is None else mu)
            if m is None:
                raise InputError(f"contact {c.name}: no mu for its Coulomb margin")
            N, F = self.contact_force(c.name)
            margins[c.name] = float(m) * N - abs(F)
        return margins
