"""The adaptive Petri net APN = (P, T, A, M0, Lambda, C) of paper Section II-A.

On top of a :class:`~compskill.petri.net.PetriNet` an APN holds, per transition, a firing
probability lambda_i (Lambda) and a firing condition c_i (C), plus what the learner and the
executor need: the names of the state variables the conditions read, each place's role
(normal / terminal success / terminal failure), each transition's policy metadata
(:class:`~compskill.petri.net.TransitionInfo`) and the audit log of adaptations.

Decision epochs (docs/design.md, "Execution semantics of the net") use
:meth:`AdaptivePetriNet.decide`:
for each enabled transition, ``d_i`` is its condition on the current state, ``p_i`` a
Bernoulli(lambda_i) draw and ``mu_i = d_i p_i``, Eq. (2). mu is boolean, so a transition starts
at most once per decision epoch even when its input places hold tokens for several firings.

**Random stream.** Each decision draws exactly one uniform number per transition
(``rng.random(n_t)``), ``p_i = u_i < lambda_i``, whatever is enabled, so the stream consumed does
not depend on the state: the same seed and the same states give the same decisions.

**Conflict rule.** Transitions with ``mu_i = 1`` may compete for the same tokens. They are
considered in order of decreasing ``priority`` (:class:`TransitionInfo`, default 0; the shipped
skill files give stop-motion transitions priority 1), ties broken by declaration order, and each
is accepted if the tokens left by the transitions accepted before it still enable it. The rule
is deterministic given mu, so the seed alone fixes the outcome, and the accepted set satisfies
``pre @ mu <= M``: markings never go negative.

**Place time.** ``place_elapsed`` is either one number (the time since the current place was
entered) or an array with one entry per place; then a transition sees the smallest entry over
its input places (the time since it became enabled by its last-arriving token). A place's clock
restarts when a token enters it from *another* place (see
:meth:`~compskill.petri.net.PetriNet.entered_places`); a self-loop (a repeated swing, P1 -> P1)
does not restart it, so a timeout on the place still measures the time spent in it.

Modify an APN through :mod:`compskill.petri.adapt`, which keeps the matrices consistent and
appends every change to the audit log.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from compskill._validation import as_generator
from compskill.petri._audit import AdaptationRecord
from compskill.petri._edits import NetEdits
from compskill.petri.conditions import Always, CompiledCondition, Condition
from compskill.petri.net import PetriNet, PlaceInfo, TransitionInfo

__all__ = ["AdaptivePetriNet", "Decision"]


@dataclass(frozen=True, eq=False)
class Decision:
    """The full record of one decision epoch (see `AdaptivePetriNet.explain_decision`).

    Attributes
    ----------
    enabled, d, p, mu : numpy.ndarray of bool, shape (n_t,)
        Enabling, decision values d_i (False where not enabled), Bernoulli draws p_i and
        ``mu = d p`` (Eq. (2)).
    chosen : tuple of str
        The transitions to start, after the conflict rule.
    """

    enabled: np.ndarray
    d: np.ndarray
    p: np.ndarray
    mu: np.ndarray
    chosen: tuple[str, ...]


def _per_transition(value: Any, names: tuple[str, ...], what: str, default: Any) -> list[Any]:
    if value is None:
        return [default(t) for t in names]
    if isinstance(value, Mapping):
        unknown = sorted(set(value) - set(names))
        if unknown:
            raise ValueError(f"{what}: unknown transitions {unknown}")
        return [value[t] if t in value else default(t) for t in names]
    out = list(value)
    if len(out) != len(names):
        raise ValueError(
            f"{what}: expected {len(names)} entries (one per transition), got {len(out)}"
        )
    return out


class AdaptivePetriNet(NetEdits, PetriNet):
    """An adaptive Petri net APN = (P, T, A, M0, Lambda, C).

    Parameters
    ----------
    places, transitions, pre, post, initial_marking
        As for :class:`~compskill.petri.net.PetriNet`.
    fire_probs : sequence of float (n_t,) or mapping name -> float, optional
        Lambda, each in [0, 1]; default 1.
    conditions : sequence of Condition (n_t,) or mapping name -> Condition, optional
        C; default `Always`.
    state_names : sequence of str
        Names of the state vector's components; every variable a condition or a termination
        condition reads must be among them.
    place_info : mapping name -> PlaceInfo, optional
        Roles and descriptions; default role "normal".
    transition_info : mapping name -> TransitionInfo, optional
        Policy metadata; default ``TransitionInfo(policy=name)``.
    initial_fire_probs : sequence or mapping, optional
        The mentor's lambda_i, to which an Eq. (4) condition update resets; default
        ``fire_probs``.
    audit : sequence of AdaptationRecord
        The audit log so far.

    Raises
    ------
    ValueError, TypeError
        Naming the bad argument, as for `PetriNet`, or if a probability is outside [0, 1] or a
        condition reads an undeclared variable.
    """

    def __init__(
        self,
        places: Sequence[str],
        transitions: Sequence[str],
        pre: Any,
        post: Any,
        initial_marking: Any,
        *,
        fire_probs: Sequence[float] | Mapping[str, float] | None = None,
        conditions: Sequence[Condition] | Mapping[str, Condition] | None = None,
        state_names: Sequence[str] = (),
        place_info: Mapping[str, PlaceInfo] | None = None,
        transition_info: Mapping[str, TransitionInfo] | None = None,
        initial_fire_probs: Sequence[float] | Mapping[str, float] | None = None,
        audit: Sequence[AdaptationRecord] = (),
    ) -> None:
        super().__init__(places, transitions, pre, post, initial_marking)
        names = self.transitions
        self._state_names = tuple(state_names)
        if len(set(self._state_names)) != len(self._state_names) or not all(
            isinstance(s, str) and s for s in self._state_names
        ):
            raise ValueError(f"state_names: expected unique names, got {list(self._state_names)}")
        probs = _per_transition(fire_probs, names, "fire_probs", lambda t: 1.0)
        self._lam = np.array(
            [self._check_prob(p, f"fire_probs.{t}") for p, t in zip(probs, names, strict=True)]
        )
        init = _per_transition(
            initial_fire_probs, names, "initial_fire_probs", lambda t: self._lam[names.index(t)]
        )
        self._lam0 = np.array(
            [
                self._check_prob(p, f"initial_fire_probs.{t}")
                for p, t in zip(init, names, strict=True)
            ]
        )
        conds = _per_transition(conditions, names, "conditions", lambda t: Always())
        tinfo = _per_transition(
            transition_info, names, "transition_info", lambda t: TransitionInfo(policy=t)
        )
        self._conds = [
            self._check_condition(c, f"conditions.{t}") for c, t in zip(conds, names, strict=True)
        ]
        self._tinfo = [
            self._check_tinfo(i, f"transition_info.{t}") for i, t in zip(tinfo, names, strict=True)
        ]
        pinfo = dict(place_info or {})
        unknown = sorted(set(pinfo) - set(self.places))
        if unknown:
            raise ValueError(f"place_info: unknown places {unknown}")
        self._pinfo = [pinfo.get(p, PlaceInfo()) for p in self.places]
        for p, info in zip(self.places, self._pinfo, strict=True):
            if not isinstance(info, PlaceInfo):
                raise TypeError(f"place_info.{p}: expected a PlaceInfo, got {info!r}")
        self._audit: list[AdaptationRecord] = []
        for i, rec in enumerate(audit):
            if not isinstance(rec, AdaptationRecord):
                raise TypeError(f"audit[{i}]: expected an AdaptationRecord, got {rec!r}")
            self._audit.append(rec)
        self._invalidate()

    # -- checks ---------------------------------------------------------------------------
    @staticmethod
    def _check_prob(p: Any, name: str) -> float:
        from compskill._validation import check_real

        return check_real(p, name, low=0.0, high=1.0)

    def _check_condition(self, c: Any, name: str) -> Condition:
        if not isinstance(c, Condition):
            raise TypeError(f"{name}: expected a Condition, got {c!r}")
        unknown = sorted(c.variables() - set(self._state_names))
        if unknown:
            raise ValueError(
                f"{name}: reads undeclared state variables {unknown} "
                f"(state_names: {list(self._state_names)})"
            )
        return c

    def _check_tinfo(self, info: Any, name: str) -> TransitionInfo:
        if not isinstance(info, TransitionInfo):
            raise TypeError(f"{name}: expected a TransitionInfo, got {info!r}")
        if info.termination is not None:
            self._check_condition(info.termination, f"{name}.termination")
        return info

    def _invalidate(self) -> None:
        self._compiled: list[CompiledCondition] | None = None
        self._compiled_term: list[CompiledCondition | None] | None = None
        self._order = sorted(range(self.n_transitions), key=lambda j: (-self._tinfo[j].priority, j))

    def _reindex(self) -> None:
        super()._reindex()
        if hasattr(self, "_tinfo"):
            self._invalidate()

    # -- Lambda, C and metadata -----------------------------------------------------------
    @property
    def state_names(self) -> tuple[str, ...]:
        """Names of the state vector's components."""
        return self._state_names

    @property
    def fire_probs(self) -> np.ndarray:
        """Lambda: a copy, float array of shape (n_t,)."""
        return self._lam.copy()

    @property
    def initial_fire_probs(self) -> np.ndarray:
        """The mentor's lambda_i (reset values): a copy, float array of shape (n_t,)."""
        return self._lam0.copy()

    @property
    def conditions(self) -> tuple[Condition, ...]:
        """C: one condition per transition."""
        return tuple(self._conds)

    @property
    def audit(self) -> tuple[AdaptationRecord, ...]:
        """The audit log, oldest first."""
        return tuple(self._audit)

    def fire_prob(self, transition: str | int) -> float:
        """lambda_i of ``transition``."""
        return float(self._lam[self.transition_index(transition)])

    def condition(self, transition: str | int) -> Condition:
        """c_i of ``transition``."""
        return self._conds[self.transition_index(transition)]

    def transition_info(self, transition: str | int) -> TransitionInfo:
        """Policy metadata of ``transition``."""
        return self._tinfo[self.transition_index(transition)]

    def place_info(self, place: str | int) -> PlaceInfo:
        """Role and description of ``place``."""
        return self._pinfo[self.place_index(place)]

    def places_with_role(self, role: str) -> tuple[str, ...]:
        """Names of the places whose role is ``role`` (one of `ROLES`)."""
        return tuple(p for p, i in zip(self.places, self._pinfo, strict=True) if i.role == role)

    def outcome(self, marking: Any) -> str | None:
        """``"success"`` or ``"failure"`` if a terminal place of that role holds a token, else None.

        A success place wins if both hold tokens.
        """
        m = self.check_marking(marking)
        roles = {self._pinfo[i].role for i in np.flatnonzero(m)}
        for role in ("success", "failure"):
            if role in roles:
                return role
        return None

    # -- compiled fast paths --------------------------------------------------------------
    def compiled_conditions(self) -> tuple[CompiledCondition, ...]:
        """Each c_i compiled against `state_names` (cached until the net changes)."""
        if self._compiled is None:
            self._compiled = [c.compile(self._state_names) for c in self._conds]
        return tuple(self._compiled)

    def compiled_termination(self, transition: str | int) -> CompiledCondition | None:
        """The termination condition of ``transition`` compiled, or None if it has none."""
        if self._compiled_term is None:
            self._compiled_term = [
                None if i.termination is None else i.termination.compile(self._state_names)
                for i in self._tinfo
            ]
        return self._compiled_term[self.transition_index(transition)]

    # -- decisions, Eq. (2) ---------------------------------------------------------------
    def _place_elapsed(self, pe: Any, j: int, skill_elapsed: float) -> float:
        if not isinstance(pe, np.ndarray):
            return float(pe)
        idx = self._input_idx[j]
        return float(np.min(pe[idx])) if len(idx) else float(skill_elapsed)

    def decide_indices(
        self,
        marking: Any,
        x: np.ndarray,
        place_elapsed: float | np.ndarray,
        skill_elapsed: float,
        rng: np.random.Generator,
    ) -> list[int]:
        """Like `decide`, returning transition indices (the executor's fast path)."""
        if self._compiled is None:
            self.compiled_conditions()
        conds = self._compiled
        if not isinstance(rng, np.random.Generator):
            raise TypeError(
                f"rng: expected a numpy.random.Generator (one stream for the whole episode), "
                f"got {rng!r}"
            )
        if len(x) != len(self._state_names):
            raise ValueError(f"x: expected shape ({len(self._state_names)},), got {len(x)} entries")
        m = marking.tolist() if isinstance(marking, np.ndarray) else list(marking)
        if len(m) != self.n_places:
            raise ValueError(f"marking: expected shape ({self.n_places},), got {len(m)} entries")
        if isinstance(place_elapsed, (np.ndarray, list, tuple)):
            place_elapsed = np.asarray(place_elapsed, dtype=float)
            if place_elapsed.shape != (self.n_places,):
                raise ValueError(
                    f"place_elapsed: expected a float or shape ({self.n_places},), "
                    f"got shape {place_elapsed.shape}"
                )
        scalar_pe = not isinstance(place_elapsed, (np.ndarray, list, tuple))
        pel = float(place_elapsed) if scalar_pe else place_elapsed.tolist()
        p = (rng.random(self.n_transitions) < self._lam).tolist()
        chosen: list[int] = []
        for j in self._order:
            if not p[j]:
                continue
            ins = self._inputs[j]
            if not all(m[i] >= w for i, w in ins):
                continue
            if scalar_pe:
                pe = pel
            else:
                pe = min(pel[i] for i, _ in ins) if ins else float(skill_elapsed)
            if conds[j](x, pe, skill_elapsed):
                for i, w in ins:
                    m[i] -= w
                chosen.append(j)
        return chosen

    def decide(
        self,
        marking: Any,
        x: np.ndarray,
        place_elapsed: float | np.ndarray,
        skill_elapsed: float,
        rng: np.random.Generator,
    ) -> list[str]:
        """Decide which transitions to start at this decision epoch, Eq. (2) plus the conflict rule.

        Parameters
        ----------
        marking : array-like of int, shape (n_p,)
            The current marking (tokens of running actions already taken, see `start`).
        x : numpy.ndarray of shape (len(state_names),)
            The current state.
        place_elapsed : float or numpy.ndarray of shape (n_p,)
            Seconds since the enabling tokens entered their places (see the module docstring).
        skill_elapsed : float
            Seconds since the skill started.
        rng : numpy.random.Generator
            Source of the Bernoulli draws; exactly ``n_t`` uniforms are drawn.

        Returns
        -------
        list of str
            The transitions to start now, in the order the conflict rule accepted them; pass
            them to `start`. Empty when nothing fires.

        Raises
        ------
        ValueError
            If ``marking`` or ``place_elapsed`` has the wrong shape.
        """
        names = self.transitions
        return [
            names[j] for j in self.decide_indices(marking, x, place_elapsed, skill_elapsed, rng)
        ]

    def explain_decision(
        self,
        marking: Any,
        x: Any,
        place_elapsed: float | np.ndarray,
        skill_elapsed: float,
        rng: np.random.Generator | int | None,
    ) -> Decision:
        """Reference implementation of `decide` that returns enabled, d, p and mu as well.

        Draws from ``rng`` exactly as `decide` does, so with equal generators both choose the
        same transitions. Conditions are evaluated with `Condition.evaluate` on the named state.
        """
        rng = as_generator(rng)
        m = self.check_marking(marking)
        x = np.asarray(x, dtype=float)
        if x.shape != (len(self._state_names),):
            raise ValueError(f"x: expected shape ({len(self._state_names)},), got {x.shape}")
        state = dict(zip(self._state_names, x.tolist(), strict=True))
        p = rng.random(self.n_transitions) < self._lam
        enabled = np.all(m[:, None] >= self.pre, axis=0)
        if isinstance(place_elapsed, (list, tuple)):
            place_elapsed = np.asarray(place_elapsed, dtype=float)
        d = np.array(
            [
                bool(enabled[j])
                and self._conds[j].evaluate(
                    state, self._place_elapsed(place_elapsed, j, skill_elapsed), skill_elapsed
                )
                for j in range(self.n_transitions)
            ],
            dtype=bool,
        )
        mu = d & p
        left = m.copy()
        chosen = []
        for j in self._order:
            if mu[j] and np.all(left >= self.pre[:, j]):
                left -= self.pre[:, j]
                chosen.append(self.transitions[j])
        return Decision(enabled, d, p, mu, tuple(chosen))

    # -- copies and equality --------------------------------------------------------------
    def copy(self) -> AdaptivePetriNet:
        """An independent copy (conditions and records are immutable and shared)."""
        return AdaptivePetriNet(
            self.places,
            self.transitions,
            self.pre,
            self.post,
            self._m0,
            fire_probs=self._lam,
            conditions=self._conds,
            state_names=self._state_names,
            place_info=dict(zip(self.places, self._pinfo, strict=True)),
            transition_info=dict(zip(self.transitions, self._tinfo, strict=True)),
            initial_fire_probs=self._lam0,
            audit=self._audit,
        )

    def equals(self, other: object, *, audit: bool = True) -> bool:
        """Value equality; with ``audit=False`` the audit logs are not compared."""
        if not isinstance(other, AdaptivePetriNet):
            return False
        return (
            self.places == other.places
            and self.transitions == other.transitions
            and np.array_equal(self.pre, other.pre)
            and np.array_equal(self.post, other.post)
            and np.array_equal(self._m0, other._m0)
            and np.array_equal(self._lam, other._lam)
            and np.array_equal(self._lam0, other._lam0)
            and self._conds == other._conds
            and self._state_names == other._state_names
            and self._pinfo == other._pinfo
            and self._tinfo == other._tinfo
            and (not audit or self._audit == other._audit)
        )

    def __eq__(self, other: object) -> bool:
        return self.equals(other, audit=True)

    __hash__ = None  # type: ignore[assignment]
