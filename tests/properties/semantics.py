"""A naive, independent reading of referring expressions, to check the goal engine against.

It walks the facts of a :class:`State` directly (no index, no masks), following the
rules written in ``services.goals.references``: a relation holds for ``o`` if some fact
of the symbol has ``o`` at the position and matches every other argument (an object
equal, ``ANY`` anything, a nested reference any object it denotes); an action atom is
the conjunction of the action's positive top-level effects that mention ``x``, each with
its free parameters existential on its own.
"""

from __future__ import annotations

from services.goals.references import (
    AbsentAtom,
    ActionAtom,
    AnyTerm,
    IdentityAtom,
    NestedTerm,
    NotAtom,
    ObjectTerm,
    Reference,
    RelationAtom,
    TypeAtom,
)
from services.pddl import Add, Assign, Problem, State, is_variable


def denotes(reference: Reference, obj: str, problem: Problem, state: State) -> bool:
    """True if ``reference`` holds with ``x = obj``."""
    return all(_holds(atom, obj, problem, state) for atom in reference.atoms)


def _term_matches(term, value: str, problem: Problem, state: State) -> bool:
    match term:
        case ObjectTerm(name):
            return value == name
        case AnyTerm():
            return True
        case NestedTerm(reference):
            return denotes(reference, value, problem, state)
    raise TypeError(f"not a term: {term!r}")


def _relation(symbol, position, args, obj, problem, state) -> bool:
    for fact in state.facts_of(symbol):
        if len(fact.args) != len(args) + 1 or fact.args[position] != obj:
            continue
        rest = fact.args[:position] + fact.args[position + 1 :]
        if all(_term_matches(t, v, problem, state) for t, v in zip(args, rest, strict=True)):
            return True
    return False


def _holds(atom, obj: str, problem: Problem, state: State) -> bool:
    match atom:
        case IdentityAtom(name):
            return obj == name
        case TypeAtom(type_name):
            domain = problem.domain
            return type_name in domain.types and domain.is_subtype(problem.type_of(obj), type_name)
        case RelationAtom(symbol, position, args):
            return _relation(symbol, position, args, obj, problem, state)
        case AbsentAtom(symbol, position):
            return not any(
                f.args[position] == obj for f in state.facts_of(symbol) if len(f.args) > position
            )
        case NotAtom(inner):
            return not _holds(inner, obj, problem, state)
        case ActionAtom(action_name, position, args):
            return _action_holds(action_name, position, args, obj, problem, state)
    raise TypeError(f"not an atom: {atom!r}")


def _action_holds(action_name, position, args, obj, problem, state) -> bool:
    action = problem.domain.actions[action_name]
    variable = action.params[position].name
    others = [p.name for i, p in enumerate(action.params) if i != position]
    bound = dict(zip(others, args, strict=True))
    for effect in action.effects:
        match effect:
            case Add(atom):
                symbol, fact_args = atom.predicate, atom.args
            case Assign(fluent, value):
                symbol, fact_args = fluent.function, (*fluent.args, value)
            case _:
                continue
        if variable not in fact_args:
            continue
        at = fact_args.index(variable)
        terms = tuple(
            bound.get(a, AnyTerm()) if is_variable(a) else ObjectTerm(a)
            for a in fact_args[:at] + fact_args[at + 1 :]
        )
        if not _relation(symbol, at, terms, obj, problem, state):
            return False
    return True
