"""Derived predicates: the stratification of a domain's axioms.

A derived predicate ``p`` *depends on* each derived predicate ``q`` in the body of one
of its axioms, *strictly* when ``q`` occurs under a negation, in the antecedent of an
``imply`` or inside a ``forall`` (all of which Fast Downward compiles to negations).
A stratification puts every derived predicate in a stratum no lower than those it
depends on, and strictly higher than those it depends on strictly; the axioms of a
stratum are then evaluated to their fixpoint after the strata below. A domain whose
strict dependencies close a cycle has none and is refused (as Fast Downward refuses it).
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from functools import lru_cache

from services.pddl.errors import PddlSemanticError
from services.pddl.model import (
    Add,
    And,
    Assign,
    Atom,
    Axiom,
    Condition,
    Delete,
    Effect,
    Equals,
    Exists,
    Forall,
    ForallEffect,
    Imply,
    Not,
    Or,
    When,
)


def changed_predicates(effects: Sequence[Effect]) -> set[str]:
    """The predicates and functions that ``effects`` add, delete or assign."""
    names: set[str] = set()
    for effect in effects:
        match effect:
            case Add(atom) | Delete(atom):
                names.add(atom.predicate)
            case Assign(fluent, _):
                names.add(fluent.function)
            case When(_, inner) | ForallEffect(_, inner):
                names |= changed_predicates(inner)
    return names


def occurrences(condition: Condition, strict: bool = False) -> Iterator[tuple[str, bool]]:
    """Each predicate of an atom in ``condition``, with whether it occurs strictly."""
    match condition:
        case Atom(predicate, _):
            yield predicate, strict
        case Equals():
            pass
        case Not(body) | Forall(_, body):
            yield from occurrences(body, True)
        case And(parts) | Or(parts):
            for part in parts:
                yield from occurrences(part, strict)
        case Imply(antecedent, consequent):
            yield from occurrences(antecedent, True)
            yield from occurrences(consequent, strict)
        case Exists(_, body):
            yield from occurrences(body, strict)


@lru_cache(maxsize=64)
def stratify(axioms: tuple[Axiom, ...]) -> tuple[tuple[Axiom, ...], ...]:
    """The axioms grouped by stratum, lowest first; raises PddlSemanticError naming the
    predicates that depend on each other through a negation."""
    derived = {axiom.predicate for axiom in axioms}
    edges = [
        (axiom.predicate, predicate, strict)
        for axiom in axioms
        for predicate, strict in occurrences(axiom.body)
        if predicate in derived
    ]
    stratum = dict.fromkeys(sorted(derived), 0)
    changed = True
    while changed:
        changed = False
        for head, body, strict in edges:
            least = stratum[body] + (1 if strict else 0)
            if stratum[head] < least:
                if least > len(derived):
                    raise PddlSemanticError(
                        f"the derived predicates cannot be stratified: {_cycle(edges, head)} "
                        "depend on each other through a negation"
                    )
                stratum[head] = least
                changed = True
    levels = sorted(set(stratum.values()))
    return tuple(tuple(a for a in axioms if stratum[a.predicate] == level) for level in levels)


def _cycle(edges: Sequence[tuple[str, str, bool]], start: str) -> str:
    """The predicates on the dependency cycles through ``start``, for the message."""
    reach: dict[str, set[str]] = {}
    for head, body, _ in edges:
        reach.setdefault(head, set()).add(body)
    around = {start} | _reachable(reach, start)
    return ", ".join(repr(p) for p in sorted(around) if start in _reachable(reach, p))


def _reachable(reach: dict[str, set[str]], start: str) -> set[str]:
    seen: set[str] = set()
    frontier = [start]
    while frontier:
        for successor in reach.get(frontier.pop(), ()):
            if successor not in seen:
                seen.add(successor)
                frontier.append(successor)
    return seen
