"""Action instances that mutex groups rule out, as inequalities on their parameters.

Two atoms of one conjunction of an action, its precondition or its adds (what holds
after it: the goal a menu makes of it), are *mutex* when they fall in one instance of an
invariant (:mod:`services.pddl.invariants`) and are different atoms. Neither kind of
instance ever happens in a state reached from one where the invariant holds: the
precondition can never hold, and the adds would break the invariant. Taken lifted, a
pair gives a condition on the action's parameters:

- the instances always coincide and the atoms always differ: the action is impossible;
- they coincide exactly when two terms are equal (``stack ?x ?y``: ``holding(?x)`` and
  ``clear(?y)`` share ``{clear(X), on(*, X), holding(X)}`` when ``?x = ?y``): a
  *separation*, the inequality ``(not (= ?x ?y))``;
- anything else (two equalities at once, or atoms that differ only for some bindings) is
  left alone: the pruning stays an under-approximation of what is impossible.

:func:`state_mutexes` gives them for the invariants that hold in a state; the goal
menus apply them to their queries (:mod:`services.goals.mutexes`).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from itertools import combinations

from services.pddl.invariants import Invariant, holds_in, synthesise
from services.pddl.model import Problem, State, Term
from services.pddl.schemas import FlatAtom, FlatSchema, Typing, flatten


@dataclass(frozen=True, slots=True)
class ActionMutexes:
    """What the invariants rule out of one action."""

    impossible: bool
    separations: tuple[tuple[Term, Term], ...]  # pairs of terms that must differ


def action_mutexes(problem: Problem, invariants: Sequence[Invariant]) -> dict[str, ActionMutexes]:
    """The impossible actions and separations of every action (module docstring)."""
    typing = Typing(problem)
    result: dict[str, ActionMutexes] = {}
    for action in problem.domain.actions.values():
        schema = flatten(action)
        impossible = False
        found: dict[frozenset[Term], tuple[Term, Term]] = {}
        for conjunction in (schema.pre, schema.adds):
            for first, second in combinations(conjunction, 2):
                for invariant in invariants:
                    equal = _clash(invariant, first, second, schema, typing)
                    if equal is None:
                        continue
                    if not equal:
                        impossible = True
                    elif len(equal) == 1:
                        key = frozenset(equal[0])
                        if key not in schema.distinct:
                            found.setdefault(key, equal[0])
        result[action.name] = ActionMutexes(
            impossible, tuple(found[k] for k in sorted(found, key=sorted))
        )
    return result


def _clash(
    invariant: Invariant,
    first: FlatAtom,
    second: FlatAtom,
    schema: FlatSchema,
    typing: Typing,
) -> list[tuple[Term, Term]] | None:
    """The equalities under which ``first`` and ``second`` are mutex for sure, or None
    when no such simple condition exists."""
    group_first = invariant.atom_of(first[0])
    group_second = invariant.atom_of(second[0])
    if group_first is None or group_second is None:
        return None
    equal = [
        (x, y)
        for x, y in zip(
            invariant.instance(group_first, first[1]),
            invariant.instance(group_second, second[1]),
            strict=True,
        )
        if x != y
    ]
    if not all(typing.may_equal(x, y, schema.types) for x, y in equal):
        return None
    if group_first == group_second:
        # One group atom: the atoms differ where their counted arguments do.
        counted = [
            (x, y)
            for x, y, role in zip(first[1], second[1], group_first.roles, strict=True)
            if role < 0 and x != y
        ]
        sure = any(
            not typing.may_equal(x, y, schema.types) or frozenset((x, y)) in schema.distinct
            for x, y in counted
        )
        if not sure:
            return None
    return list(dict.fromkeys(equal))


def valid_invariants(problem: Problem, state: State) -> tuple[Invariant, ...]:
    """The domain's invariants (synthesised once per problem) that hold in ``state``."""
    return tuple(i for i in _synthesised(problem) if holds_in(i, state))


def state_mutexes(problem: Problem, state: State) -> dict[str, ActionMutexes]:
    """:func:`action_mutexes` of the invariants that hold in ``state``."""
    return action_mutexes(problem, valid_invariants(problem, state))


_CACHE_SIZE = 8
_cache: list[tuple[Problem, frozenset[tuple[str, str]], tuple[Invariant, ...]]] = []


def _synthesised(problem: Problem) -> tuple[Invariant, ...]:
    objects = frozenset(problem.objects.items())
    for cached, cached_objects, invariants in _cache:
        if cached.domain is problem.domain and cached_objects == objects:
            return invariants
    invariants = synthesise(problem)
    _cache.insert(0, (problem, objects, invariants))
    del _cache[_CACHE_SIZE:]
    return invariants


def describe(invariants: Iterable[Invariant]) -> list[str]:
    """The invariants as text, one per group (for reports and tests)."""
    return sorted(str(i) for i in invariants)
