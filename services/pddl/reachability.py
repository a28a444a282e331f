"""Relaxed reachability: what a problem can reach when nothing is ever deleted.

"Reachable" here means reachable in the delete relaxation, further relaxed as described
in :mod:`services.pddl.relaxation` (disjunctions, universal conditions and dynamic
negations count as true). It is an over-approximation: every fact that some real plan
makes true, and every action instance that some real plan applies, is reachable; the
converse need not hold. Fluent values are facts too (``(position cup1) = shelf1`` is the
atom ``position(cup1, shelf1)``), so after relaxation a fluent may have several
reachable values at once.

The computation is lifted: atoms are derived by the semi-naive fixpoint of
:mod:`services.pddl.fixpoint`, and action instances are answered by constraint
propagation in :mod:`services.pddl.instances`; ground actions are never enumerated.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence, Set
from functools import reduce

from services.pddl.fixpoint import saturate
from services.pddl.instances import ActionInstances
from services.pddl.model import ROOT_TYPE, Fact, Problem, State, is_variable
from services.pddl.relations import Args, Relations
from services.pddl.relaxation import Body, action_rules, changed_names, relax_condition


class Reachability:
    """The relaxed-reachable atoms of a problem and queries on its action instances.

    ``chosen`` arguments of the queries hold one entry per action parameter: a set of
    objects the argument must come from, or None for no restriction beyond its type.
    """

    def __init__(self, problem: Problem, state: State | None = None) -> None:
        """Explore from ``state`` (default: the problem's initial state)."""
        domain = problem.domain
        self.problem = problem
        self._objects = frozenset(problem.all_objects())
        static = frozenset(domain.predicates) | frozenset(domain.functions)
        static -= changed_names(domain)
        self._static = static
        self._initial = _relations(problem.init if state is None else state)
        rules = [
            rule
            for action in domain.actions.values()
            for rule in action_rules(action, static)
            if self._constants_typed(rule.body)
        ]
        guarded = [(rule, self._guards(rule.body)) for rule in rules]
        declared = self._declared_types(guarded)

        def typed(predicate: str, position: int, allowed: Set[str]) -> bool:
            types = declared.get(predicate)
            return types is not None and problem.objects_of_type(types[position]) <= allowed

        self._reached = saturate(guarded, self._initial, sorted(self._objects), typed)
        self._instances: dict[str, ActionInstances] = {}

    # --- atoms ----------------------------------------------------------------------

    def holds(self, fact: Fact) -> bool:
        """Whether ``fact`` (a predicate atom or a fluent value) is reachable."""
        return tuple(fact.args) in self._reached.atoms(fact.predicate)

    def args_of(self, predicate: str) -> Set[tuple[str, ...]]:
        """The reachable argument tuples of a predicate or function (value last)."""
        return self._reached.atoms(predicate)

    def facts(self) -> Iterator[Fact]:
        for predicate in self._reached.predicates():
            for args in self._reached.atoms(predicate):
                yield Fact(predicate, args)

    def fact_count(self) -> int:
        return len(self._reached)

    # --- action instances -----------------------------------------------------------

    def candidates(
        self, action: str, index: int, chosen: Sequence[Set[str] | None]
    ) -> frozenset[str]:
        """Objects ``o`` such that some relaxed-applicable instance of ``action`` has
        argument ``index`` equal to ``o`` and every argument ``j`` in ``chosen[j]``."""
        return self._action(action).candidates(index, chosen)

    def has_instance(self, action: str, chosen: Sequence[Set[str] | None]) -> bool:
        return self._action(action).has_instance(chosen)

    def instance_count(
        self, action: str, chosen: Sequence[Set[str] | None], limit: int | None = None
    ) -> int:
        """The number of relaxed-applicable instances (distinct argument tuples)
        within ``chosen``, counted without listing them; with ``limit``, at most that."""
        return self._action(action).instance_count(chosen, limit)

    def _action(self, name: str) -> ActionInstances:
        instances = self._instances.get(name)
        if instances is None:
            action = self.problem.domain.actions[name]
            body, placement = relax_condition(action.precondition, action.params, self._static)
            if not self._constants_typed(body):
                body = Body((), {}, satisfiable=False)
            domains = {}
            for variable, types in body.types.items():
                objects = self._domain(types)
                domains[variable] = self._objects if objects is None else objects
            params = tuple(p.name for p in action.params)
            instances = ActionInstances(
                params, placement, body, domains, self._reached, self._initial
            )
            self._instances[name] = instances
        return instances

    # --- types ----------------------------------------------------------------------

    def _domain(self, types: Sequence[str]) -> frozenset[str] | None:
        """Objects of all ``types``; None if that is every object."""
        specific = [t for t in types if t != ROOT_TYPE]
        if not specific:
            return None
        return reduce(frozenset.intersection, map(self.problem.objects_of_type, specific))

    def _guards(self, body: Body) -> dict[str, frozenset[str] | None]:
        return {variable: self._domain(types) for variable, types in body.types.items()}

    def _declared_types(self, guarded) -> dict[str, tuple[str, ...]]:
        """Argument types of each predicate and function (value type last) whose atoms
        are sure to respect them: the initial ones do (the parser checks them), derived
        ones do if every effect on the name writes objects of the declared types."""
        domain = self.problem.domain
        declared = {p.name: tuple(x.type for x in p.params) for p in domain.predicates.values()}
        for function in domain.functions.values():
            declared[function.name] = (*(x.type for x in function.params), function.value_type)
        for rule, guards in guarded:
            types = declared.get(rule.head.predicate)
            if types is None:
                continue
            for term, required in zip(rule.head.terms, types, strict=True):
                objects = self.problem.objects_of_type(required)
                values = guards.get(term) if is_variable(term) else {term}
                if required != ROOT_TYPE and (values is None or not values <= objects):
                    del declared[rule.head.predicate]
                    break
        return declared

    def _constants_typed(self, body: Body) -> bool:
        domain = self.problem.domain
        objects = self.problem.all_objects()
        return all(domain.is_subtype(objects[c], t) for c, t in body.constant_types)


def _relations(state: State) -> Relations:
    relations = Relations()
    groups: dict[str, list[Args]] = {}
    for fact in state:
        groups.setdefault(fact.predicate, []).append(tuple(fact.args))
    for predicate, atoms in groups.items():
        relations.add(predicate, atoms)
    return relations


def relaxed_reachability(problem: Problem, state: State | None = None) -> Reachability:
    """Explore ``problem`` from ``state`` (default: its initial state)."""
    return Reachability(problem, state)
