"""Ground semantics: whether a condition holds in a state, and what an action does.

Rules (PDDL's):
- Quantifiers range over the objects of the quantified type (constants included).
- A fluent that is undefined in the state equals nothing, not even another undefined one.
- Every condition of an effect (`when`) is evaluated in the state *before* the action;
  the successor deletes first and then adds, so a fact both deleted and added stays true.
- `assign` removes the fluent's previous value and adds the new one.
- Derived atoms hold by the domain's axioms: every condition is evaluated in the state
  closed under them (:func:`derived_state`), stratum by stratum, each to its least
  fixpoint; a state's own facts of derived predicates are ignored.
- An action's cost is the amount of its `(increase (total-cost) ...)` effect (0 if it has
  none), a fluent amount read from the problem's numeric values; a plan's cost is the sum
  under a `(:metric minimize (total-cost))`, and its number of steps without one (as Fast
  Downward counts).
"""

from __future__ import annotations

import collections
import threading
from collections.abc import Iterable, Iterator, Mapping, Sequence
from itertools import product
from typing import assert_never

from services.pddl.axioms import stratify
from services.pddl.errors import PddlSemanticError
from services.pddl.model import (
    Action,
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
    Fact,
    FluentTerm,
    Forall,
    ForallEffect,
    Imply,
    Not,
    Or,
    Parameter,
    Problem,
    State,
    Term,
    When,
    is_variable,
)

Binding = Mapping[str, str]


def ground(term: Term, binding: Binding) -> str:
    if not is_variable(term):
        return term
    try:
        return binding[term]
    except KeyError:
        raise PddlSemanticError(f"unbound variable {term!r}") from None


def _side(side: Term | FluentTerm, state: State, binding: Binding) -> str | None:
    if isinstance(side, FluentTerm):
        return state.value(side.function, tuple(ground(a, binding) for a in side.args))
    return ground(side, binding)


def _bindings(
    params: tuple[Parameter, ...], problem: Problem, binding: Binding
) -> Iterator[dict[str, str]]:
    domains = [sorted(problem.objects_of_type(p.type)) for p in params]
    for values in product(*domains):
        yield {**binding, **{p.name: v for p, v in zip(params, values, strict=True)}}


def holds(condition: Condition, state: State, problem: Problem, binding: Binding = {}) -> bool:  # noqa: B006
    """Whether `condition` is true in `state` with the variables of `binding`."""
    if problem.domain.axioms:
        state = derived_state(state, problem)
    return _holds(condition, state, problem, binding)


_CLOSED_SIZE = 16
_closed: collections.OrderedDict[tuple[int, State], tuple[Problem, State]] = (
    collections.OrderedDict()
)
_closed_lock = threading.Lock()


def derived_state(state: State, problem: Problem) -> State:
    """`state` with the derived atoms that the domain's axioms make true (the last few
    closures are kept: one state is evaluated many times over)."""
    key = (id(problem), state)
    with _closed_lock:
        cached = _closed.get(key)
        if cached is not None and cached[0] is problem:
            _closed.move_to_end(key)
            return cached[1]
    derived = problem.domain.derived_predicates()
    closed = state.without_facts([f for name in derived for f in state.facts_of(name)])
    for stratum in stratify(problem.domain.axioms):
        closed = _fixpoint(stratum, closed, problem)
    with _closed_lock:
        _closed[key] = (problem, closed)
        if len(_closed) > _CLOSED_SIZE:
            _closed.popitem(last=False)
    return closed


def _fixpoint(axioms: Sequence[Axiom], state: State, problem: Problem) -> State:
    """The least state above `state` closed under one stratum's axioms (naively: every
    binding of every axiom, until a round derives nothing new)."""
    while True:
        new = {
            fact
            for axiom in axioms
            for binding in _bindings(axiom.params, problem, {})
            if (fact := Fact(axiom.predicate, tuple(binding[p.name] for p in axiom.params)))
            not in state
            and _holds(axiom.body, state, problem, binding)
        }
        if not new:
            return state
        state = state.with_facts(new)


def _holds(condition: Condition, state: State, problem: Problem, binding: Binding) -> bool:
    match condition:
        case Atom(predicate, args):
            return Fact(predicate, tuple(ground(a, binding) for a in args)) in state
        case Equals(left, right):
            value = _side(left, state, binding)
            return value is not None and value == _side(right, state, binding)
        case Not(body):
            return not _holds(body, state, problem, binding)
        case And(parts):
            return all(_holds(p, state, problem, binding) for p in parts)
        case Or(parts):
            return any(_holds(p, state, problem, binding) for p in parts)
        case Imply(antecedent, consequent):
            return not _holds(antecedent, state, problem, binding) or _holds(
                consequent, state, problem, binding
            )
        case Exists(params, body):
            return any(_holds(body, state, problem, b) for b in _bindings(params, problem, binding))
        case Forall(params, body):
            return all(_holds(body, state, problem, b) for b in _bindings(params, problem, binding))
    raise TypeError(f"not a condition: {condition!r}")


def action_binding(action: Action, args: Sequence[str], problem: Problem) -> dict[str, str]:
    """The parameter binding of `action(args)`; checks arity, objects and types."""
    if len(args) != len(action.params):
        raise PddlSemanticError(
            f"action {action.name!r} takes {len(action.params)} arguments, "
            f"got {len(args)}: {' '.join(args)}"
        )
    objects = problem.all_objects()
    for param, arg in zip(action.params, args, strict=True):
        if arg not in objects:
            raise PddlSemanticError(f"unknown object {arg!r} for {param.name} of {action.name!r}")
        if arg not in problem.objects_of_type(param.type):
            raise PddlSemanticError(
                f"object {arg!r} of type {objects[arg]!r} cannot be "
                f"{param.name} - {param.type} of {action.name!r}"
            )
    return {p.name: a for p, a in zip(action.params, args, strict=True)}


def is_applicable(action: Action, args: Sequence[str], state: State, problem: Problem) -> bool:
    return holds(action.precondition, state, problem, action_binding(action, args, problem))


def effects(
    action: Action, args: Sequence[str], state: State, problem: Problem
) -> tuple[frozenset[Fact], frozenset[Fact]]:
    """(adds, deletes) of `action(args)` applied in `state` (preconditions not checked)."""
    adds: set[Fact] = set()
    deletes: set[Fact] = set()

    def collect(effect: Effect, binding: Binding) -> None:
        match effect:
            case Add(atom):
                adds.add(Fact(atom.predicate, tuple(ground(a, binding) for a in atom.args)))
            case Delete(atom):
                deletes.add(Fact(atom.predicate, tuple(ground(a, binding) for a in atom.args)))
            case Assign(fluent, value):
                args = tuple(ground(a, binding) for a in fluent.args)
                old = state.value(fluent.function, args)
                if old is not None:
                    deletes.add(Fact(fluent.function, (*args, old)))
                adds.add(Fact(fluent.function, (*args, ground(value, binding))))
            case When(condition, inner):
                if holds(condition, state, problem, binding):
                    for e in inner:
                        collect(e, binding)
            case ForallEffect(params, inner):
                for b in _bindings(params, problem, binding):
                    for e in inner:
                        collect(e, b)
            case _:
                assert_never(effect)

    binding = action_binding(action, args, problem)
    for effect in action.effects:
        collect(effect, binding)
    return frozenset(adds), frozenset(deletes - adds)


def action_cost(action: Action, args: Sequence[str], problem: Problem) -> int:
    """What `action(args)` adds to total-cost; raises PddlSemanticError if its cost is
    a fluent that the problem gives no value."""
    cost = action.cost
    if cost is None or isinstance(cost, int):
        return cost or 0
    binding = action_binding(action, args, problem)
    fluent = Fact(cost.function, tuple(ground(a, binding) for a in cost.args))
    value = problem.numbers.get(fluent)
    if value is None:
        raise PddlSemanticError(
            f"the cost of ({action.name} {' '.join(args)}) is {fluent}, which has no value "
            f"in the problem's :init"
        )
    return value


def plan_cost(problem: Problem, steps: Iterable[tuple[str, Sequence[str]]]) -> int:
    """The cost of a plan given as (action name, args) pairs: the sum of its actions'
    costs under the problem's metric, else its number of steps."""
    steps = list(steps)
    if problem.metric is None:
        return len(steps)
    actions = problem.domain.actions
    return sum(action_cost(actions[name], args, problem) for name, args in steps)


def successor(action: Action, args: Sequence[str], state: State, problem: Problem) -> State:
    """The state after `action(args)`; raises PddlSemanticError if it is not applicable."""
    if not is_applicable(action, args, state, problem):
        raise PddlSemanticError(
            f"({action.name} {' '.join(args)}) is not applicable: its precondition does not hold"
        )
    adds, deletes = effects(action, args, state, problem)
    return state.apply(adds, deletes)
