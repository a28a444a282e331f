"""Relaxed reachability: what a problem can reach when nothing is ever deleted.

"Reachable" here means reachable in the delete relaxation, further relaxed as described
in :mod:`services.pddl.relaxation` (universal conditions and dynamic negations count as
true; disjunctions are split into alternatives, as Fast Downward's translator splits
them). Derived atoms are reachable when an axiom's body is. It is an over-approximation:
every fact that some real plan makes true, and every action instance that some real plan
applies, is reachable; the converse need not hold. Fluent values are facts too (``(position cup1) = shelf1`` is the
atom ``position(cup1, shelf1)``), so after relaxation a fluent may have several
reachable values at once.

The computation is lifted and factorised: objects get dense ids
(:mod:`services.pddl.objectsets`), every reachable relation is a union of cross products
of object sets (:mod:`services.pddl.factorised`) derived by the semi-naive fixpoint of
:mod:`services.pddl.fixpoint`, and action instances are answered by constraint
propagation over those products in :mod:`services.pddl.instances` (one network per
alternative of the precondition, :mod:`services.pddl.disjunctive`); neither ground
actions nor, unless asked for by :meth:`Reachability.facts`, reachable atoms are ever
enumerated.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping, Sequence, Set
from dataclasses import dataclass

from services.pddl.disjunctive import DisjunctiveInstances
from services.pddl.factorised import Factorised
from services.pddl.fixpoint import Domains, saturate
from services.pddl.instances import ActionInstances
from services.pddl.model import ROOT_TYPE, Action, And, Fact, Problem, State, Term, is_variable
from services.pddl.objectsets import Bits, ObjectIndex
from services.pddl.relations import Relations
from services.pddl.relaxation import (
    Body,
    Rule,
    action_rules,
    axiom_rules,
    changed_names,
    relax_alternatives,
    relax_condition,
)

_INTERMEDIATE = "#"
"""Names of the fixpoint's intermediate relations start with this."""


@dataclass(frozen=True, slots=True)
class StoreSize:
    """The size of the reachable relations, the fixpoint's intermediate ones included:
    the tuples they denote, and the boxes (cross products) that store them."""

    tuples: int
    boxes: int


class Reachability:
    """The relaxed-reachable atoms of a problem and queries on its action instances.

    ``chosen`` arguments of the queries hold one entry per action parameter: a set of
    objects the argument must come from, or None for no restriction beyond its type.
    """

    def __init__(self, problem: Problem, state: State | None = None) -> None:
        """Explore from ``state`` (default: the problem's initial state)."""
        domain = problem.domain
        self.problem = problem
        state = problem.init if state is None else state
        objects = problem.all_objects()
        # A state may name objects the problem does not declare; they get ids too, but
        # no type, so no variable ranges over them.
        undeclared = sorted({a for fact in state for a in fact.args if a not in objects})
        self._index = ObjectIndex([*ObjectIndex.ordered(objects), *undeclared])
        self._objects = self._index.bits(objects)
        self._type_bits: dict[str, Bits] = {}
        static = frozenset(domain.predicates) | frozenset(domain.functions)
        static -= changed_names(domain)
        self._static = static
        self._initial = _relations(state, self._index)
        rules = [
            rule
            for action in domain.actions.values()
            for rule in action_rules(action, static)
            if self._constants_typed(rule.body)
        ]
        rules += [r for r in axiom_rules(domain, static) if self._constants_typed(r.body)]
        guarded = [(rule, self._guards(rule.body)) for rule in rules]
        declared = self._declared_types(guarded)

        def typed(predicate: str, position: int, allowed: Bits) -> bool:
            types = declared.get(predicate)
            return types is not None and not self._objects_of(types[position]) & ~allowed

        self._reached = saturate(guarded, self._initial, self._index, self._objects, typed)
        self._instances: dict[str, DisjunctiveInstances] = {}

    # --- atoms ----------------------------------------------------------------------

    def holds(self, fact: Fact) -> bool:
        """Whether ``fact`` (a predicate atom or a fluent value) is reachable."""
        return tuple(fact.args) in self.args_of(fact.predicate)

    def args_of(self, predicate: str) -> Set[tuple[str, ...]]:
        """The reachable argument tuples of a predicate or function (value last): a
        read-only view that answers ``in`` and ``len`` from the products and lists
        tuples only when iterated."""
        return _Atoms(self._reached.get(predicate), self._index)

    def facts(self) -> Iterator[Fact]:
        """Every reachable fact, listed one by one (for tests and small worlds)."""
        for predicate in self._reached.names():
            if not predicate.startswith(_INTERMEDIATE):
                for args in self.args_of(predicate):
                    yield Fact(predicate, args)

    def fact_count(self) -> int:
        """The number of reachable facts, counted from the products."""
        return sum(
            relation.count()
            for name, relation in self._reached.items()
            if not name.startswith(_INTERMEDIATE)
        )

    def store_size(self) -> StoreSize:
        """How big the stored relations are, as tuples and as boxes."""
        return StoreSize(self._reached.tuple_count(), self._reached.box_count())

    # --- action instances -----------------------------------------------------------

    def candidates(
        self, action: str, index: int, chosen: Sequence[Set[str] | None]
    ) -> frozenset[str]:
        """Objects ``o`` such that some relaxed-applicable instance of ``action`` has
        argument ``index`` equal to ``o`` and every argument ``j`` in ``chosen[j]``."""
        bits = self._action(action).candidates(index, self._chosen(chosen))
        return self._index.names(bits)

    def has_instance(self, action: str, chosen: Sequence[Set[str] | None]) -> bool:
        return self._action(action).has_instance(self._chosen(chosen))

    def instance_count(
        self, action: str, chosen: Sequence[Set[str] | None], limit: int | None = None
    ) -> int:
        """The number of relaxed-applicable instances (distinct argument tuples)
        within ``chosen``, counted without listing them; with ``limit``, at most that."""
        return self._action(action).instance_count(self._chosen(chosen), limit)

    def _chosen(self, chosen: Sequence[Set[str] | None]) -> list[Bits | None]:
        return [None if allowed is None else self._index.bits(allowed) for allowed in chosen]

    def _action(self, name: str) -> DisjunctiveInstances:
        instances = self._instances.get(name)
        if instances is None:
            action = self.problem.domain.actions[name]
            relaxed = relax_alternatives(action.precondition, action.params, self._static)
            parts = [self._network(action, body, placement) for _, body, placement in relaxed]

            def conjoined(indexes: frozenset[int]) -> ActionInstances:
                conjunction = And(tuple(p for i in sorted(indexes) for p in relaxed[i][0]))
                body, placement = relax_condition(conjunction, action.params, self._static)
                return self._network(action, body, placement)

            instances = DisjunctiveInstances(parts, conjoined)
            self._instances[name] = instances
        return instances

    def _network(
        self, action: Action, body: Body, placement: Mapping[str, Term]
    ) -> ActionInstances:
        """The constraint network of one relaxed alternative of ``action``'s precondition."""
        if not self._constants_typed(body):
            body = Body((), {}, satisfiable=False)
        domains = {}
        for variable, types in body.types.items():
            objects = self._domain(types)
            domains[variable] = self._objects if objects is None else objects
        params = tuple(p.name for p in action.params)
        return ActionInstances(
            params, placement, body, domains, self._reached, self._initial, self._index
        )

    # --- types ----------------------------------------------------------------------

    def _objects_of(self, type_name: str) -> Bits:
        bits = self._type_bits.get(type_name)
        if bits is None:
            bits = self._index.bits(self.problem.objects_of_type(type_name))
            self._type_bits[type_name] = bits
        return bits

    def _domain(self, types: Sequence[str]) -> Bits | None:
        """Objects of all ``types``; None if that is every object."""
        specific = [t for t in types if t != ROOT_TYPE]
        if not specific:
            return None
        bits = self._objects
        for type_name in specific:
            bits &= self._objects_of(type_name)
        return bits

    def _guards(self, body: Body) -> dict[str, Bits | None]:
        return {variable: self._domain(types) for variable, types in body.types.items()}

    def _declared_types(
        self, guarded: Sequence[tuple[Rule, Domains]]
    ) -> dict[str, tuple[str, ...]]:
        """Argument types of each predicate and function (value type last) whose atoms
        are sure to respect them: the initial ones do (the parser checks them), derived
        ones do if every effect on the name writes objects of the declared types."""
        domain = self.problem.domain
        declared = {p.name: tuple(x.type for x in p.params) for p in domain.predicates.values()}
        for function in domain.functions.values():
            declared[function.name] = (*(x.type for x in function.params), function.value_type)
        for rule, guards in guarded:
            for head in rule.heads:
                types = declared.get(head.predicate)
                if types is None:
                    continue
                for term, required in zip(head.terms, types, strict=True):
                    objects = self._objects_of(required)
                    values = guards.get(term) if is_variable(term) else 1 << self._index.id(term)
                    if required != ROOT_TYPE and (values is None or values & ~objects):
                        del declared[head.predicate]
                        break
        return declared

    def _constants_typed(self, body: Body) -> bool:
        domain = self.problem.domain
        objects = self.problem.all_objects()
        return all(domain.is_subtype(objects[c], t) for c, t in body.constant_types)


class _Atoms(Set[tuple[str, ...]]):
    """The tuples of a factorised relation, as object names."""

    def __init__(self, relation: Factorised | None, index: ObjectIndex) -> None:
        self._relation = relation
        self._index = index

    def __contains__(self, args: object) -> bool:
        if self._relation is None or not isinstance(args, tuple):
            return False
        if len(args) != self._relation.arity:
            return False
        ids: list[int] = []
        for name in args:
            object_id = self._index.get(name)
            if object_id is None:
                return False
            ids.append(object_id)
        return self._relation.contains(ids)

    def __iter__(self) -> Iterator[tuple[str, ...]]:
        if self._relation is not None:
            name = self._index.name
            for ids in self._relation.tuples():
                yield tuple(name(i) for i in ids)

    def __len__(self) -> int:
        return 0 if self._relation is None else self._relation.count()


def _relations(state: State, index: ObjectIndex) -> Relations:
    relations = Relations()
    groups: dict[str, list[tuple[int, ...]]] = {}
    for fact in state:
        groups.setdefault(fact.predicate, []).append(tuple(map(index.id, fact.args)))
    for predicate, atoms in groups.items():
        relations.add(predicate, Factorised.from_tuples(len(atoms[0]), atoms))
    return relations


def relaxed_reachability(problem: Problem, state: State | None = None) -> Reachability:
    """Explore ``problem`` from ``state`` (default: its initial state)."""
    return Reachability(problem, state)
