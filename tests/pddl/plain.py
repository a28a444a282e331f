"""A plain, tuple-based relaxed reachability: the reference for the factorised one.

It relaxes with the same :mod:`services.pddl.relaxation` rules and bodies (an action's
instances are the union over its precondition's alternatives), then applies
them naively: every ground atom is a tuple of names, a body is solved by backtracking
through its atoms one tuple at a time (most bound atom first), all rules fire until a round adds nothing, and
the relaxed-applicable instances of each action are listed outright. Small worlds only.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping, Sequence, Set

from services.pddl import Fact, Problem, State
from services.pddl.model import ROOT_TYPE, is_variable
from services.pddl.relaxation import (
    Body,
    action_rules,
    axiom_rules,
    changed_names,
    relax_alternatives,
)

Atoms = dict[str, set[tuple[str, ...]]]


class PlainReachability:
    def __init__(self, problem: Problem, state: State | None = None) -> None:
        domain = problem.domain
        self._problem = problem
        static = (frozenset(domain.predicates) | frozenset(domain.functions)) - changed_names(
            domain
        )
        self._initial: Atoms = {}
        for fact in problem.init if state is None else state:
            self._initial.setdefault(fact.predicate, set()).add(tuple(fact.args))
        self.atoms: Atoms = {p: set(atoms) for p, atoms in self._initial.items()}
        rules = [rule for a in domain.actions.values() for rule in action_rules(a, static)]
        rules += axiom_rules(domain, static)
        grown = True
        while grown:
            grown = False
            for rule in rules:
                for binding in list(self._solutions(rule.body)):
                    for head in rule.heads:
                        atom = tuple(binding.get(t, t) for t in head.terms)
                        known = self.atoms.setdefault(head.predicate, set())
                        if atom not in known:
                            known.add(atom)
                            grown = True
        self.instances: dict[str, set[tuple[str, ...]]] = {}
        for name, action in domain.actions.items():
            self.instances[name] = {
                tuple(b.get(placement[p.name], placement[p.name]) for p in action.params)
                for _, body, placement in relax_alternatives(
                    action.precondition, action.params, static
                )
                for b in self._solutions(body)
            }

    def facts(self) -> set[Fact]:
        return {Fact(p, args) for p, atoms in self.atoms.items() for args in atoms}

    def candidates(self, action: str, index: int, chosen: Sequence[Set[str] | None]):
        return {args[index] for args in self.within(action, chosen)}

    def within(self, action: str, chosen: Sequence[Set[str] | None]) -> set[tuple[str, ...]]:
        return {
            args
            for args in self.instances[action]
            if all(c is None or a in c for a, c in zip(args, chosen, strict=True))
        }

    def _objects(self, types: Sequence[str]) -> set[str]:
        objects = set(self._problem.all_objects())
        for type_name in types:
            if type_name != ROOT_TYPE:
                objects &= self._problem.objects_of_type(type_name)
        return objects

    def _solutions(self, body: Body) -> Iterator[Mapping[str, str]]:
        domain, objects = self._problem.domain, self._problem.all_objects()
        if not body.satisfiable or not all(
            domain.is_subtype(objects[c], t) for c, t in body.constant_types
        ):
            return
        allowed = {v: self._objects(types) for v, types in body.types.items()}

        def extend(binding: dict[str, str], todo: tuple) -> Iterator[dict[str, str]]:
            if not todo:
                yield from free(binding, [v for v in allowed if v not in binding])
                return
            # The atom with the most bound variables next, to keep the search small.
            pattern = max(todo, key=lambda p: sum(t in binding for t in p.terms))
            rest = tuple(p for p in todo if p is not pattern)
            for atom in self.atoms.get(pattern.predicate, ()):
                grown = dict(binding)
                for term, value in zip(pattern.terms, atom, strict=True):
                    if not is_variable(term):
                        if term != value:
                            break
                    elif grown.setdefault(term, value) != value or value not in allowed[term]:
                        break
                else:
                    yield from extend(grown, rest)

        def free(binding: dict[str, str], rest: list[str]) -> Iterator[dict[str, str]]:
            if rest:
                for value in sorted(allowed[rest[0]]):
                    yield from free({**binding, rest[0]: value}, rest[1:])
            elif self._tests_pass(body, binding):
                yield binding

        yield from extend({}, body.atoms)

    def _tests_pass(self, body: Body, binding: Mapping[str, str]) -> bool:
        for left, right in body.distinct:
            if binding.get(left, left) == binding.get(right, right):
                return False
        for pattern in body.absent:
            atom = tuple(binding.get(t, t) for t in pattern.terms)
            if atom in self._initial.get(pattern.predicate, ()):
                return False
        return True
