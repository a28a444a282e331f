"""Which instances of one action are relaxed-applicable, without listing them.

An action's relaxed precondition is a constraint network: one variable per parameter
(after unification), each with a domain (its type's objects, cut down to the argument set
the caller chose), and one constraint per reachable atom pattern, static negative test
and inequality. Queries run generalised arc consistency (GAC), which deletes every value
that no tuple of some constraint supports, looking tuples up in hash indexes instead of
building products of domains.

Exactness: when the network is Berge-acyclic (no cycle through variables and
constraints, as in every action of the household domain), GAC leaves exactly the values
that occur in some solution, so :meth:`candidates` is one GAC pass. Otherwise each value
left by GAC is confirmed by a search for a solution. Counting branches on one variable at
a time and multiplies the counts of the independent parts that remain, so a variable
that no constraint ties to an unassigned one adds a factor of its domain size instead of
being enumerated.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence, Set
from dataclasses import dataclass

from services.pddl.model import Term, is_variable
from services.pddl.relations import Args, Relations
from services.pddl.relaxation import Body, Pattern

Domains = dict[str, frozenset[str]]


@dataclass(frozen=True, slots=True)
class _Constraint:
    """A pattern that must match an atom of ``relations`` (``positive``) or must not
    match an atom of it; an inequality is a negative constraint on ``=``."""

    pattern: Pattern
    positive: bool
    variables: tuple[str, ...]


_EQUALITY = "="


class ActionInstances:
    """The relaxed-applicable instances of one action over fixed reachable atoms."""

    def __init__(
        self,
        params: tuple[str, ...],
        placement: Mapping[str, Term],
        body: Body,
        type_domains: Mapping[str, frozenset[str]],
        reached: Relations,
        initial: Relations,
    ) -> None:
        self._params = params
        self._placement = placement
        self._satisfiable = body.satisfiable
        self._type_domains = type_domains
        self._reached = reached
        self._initial = initial
        constraints = [_Constraint(p, True, p.variables()) for p in body.atoms]
        constraints += [_Constraint(p, False, p.variables()) for p in body.absent]
        for left, right in body.distinct:
            pattern = Pattern(_EQUALITY, (left, right))
            constraints.append(_Constraint(pattern, False, pattern.variables()))
        self._constraints = tuple(c for c in constraints if c.variables)
        # A ground negative test is on a static predicate, so reached atoms are initial ones.
        self._ground_holds = all(
            (c.pattern.terms in reached.atoms(c.pattern.predicate)) == c.positive
            for c in constraints
            if not c.variables and c.pattern.predicate != _EQUALITY
        )
        self._acyclic = _berge_acyclic(self._constraints)
        self._watchers: dict[str, list[int]] = {v: [] for v in type_domains}
        for i, constraint in enumerate(self._constraints):
            for variable in constraint.variables:
                self._watchers[variable].append(i)

    # --- public queries -------------------------------------------------------------

    def candidates(self, index: int, chosen: Sequence[Set[str] | None]) -> frozenset[str]:
        domains = self._propagate(self._initial_domains(chosen))
        if domains is None:
            return frozenset()
        target = self._placement[self._params[index]]
        if not is_variable(target):
            return frozenset({target})
        if self._acyclic:
            return domains[target]
        return frozenset(v for v in domains[target] if self._extends(domains, target, v))

    def has_instance(self, chosen: Sequence[Set[str] | None]) -> bool:
        return self.instance_count(chosen, limit=1) > 0

    def instance_count(self, chosen: Sequence[Set[str] | None], limit: int | None = None) -> int:
        """The number of distinct argument tuples; with ``limit``, at most ``limit``
        (counting stops as soon as it is reached)."""
        domains = self._propagate(self._initial_domains(chosen))
        count = 0 if domains is None else self._count(domains, limit)
        return count if limit is None else min(count, limit)

    # --- domains and propagation ----------------------------------------------------

    def _initial_domains(self, chosen: Sequence[Set[str] | None]) -> Domains | None:
        if not self._satisfiable or len(chosen) != len(self._params):
            if self._satisfiable:
                raise ValueError(f"expected {len(self._params)} argument sets, got {len(chosen)}")
            return None
        if not self._ground_holds:
            return None
        domains = dict(self._type_domains)
        for param, allowed in zip(self._params, chosen, strict=True):
            if allowed is None:
                continue
            target = self._placement[param]
            if is_variable(target):
                domains[target] = domains[target] & frozenset(allowed)
            elif target not in allowed:
                return None
        return domains

    def _propagate(self, domains: Domains | None) -> Domains | None:
        """GAC to a fixpoint; None as soon as some domain is empty."""
        if domains is None or not all(domains.values()):
            return None
        domains = dict(domains)
        queue = list(range(len(self._constraints)))
        queued = set(queue)
        while queue:
            current = queue.pop()
            queued.discard(current)
            for variable, values in self._revise(self._constraints[current], domains).items():
                if not values:
                    return None
                domains[variable] = values
                for i in self._watchers[variable]:
                    if i != current and i not in queued:
                        queue.append(i)
                        queued.add(i)
        return domains

    def _revise(self, constraint: _Constraint, domains: Domains) -> dict[str, frozenset[str]]:
        """The shrunken domains of the constraint's variables (only those that shrank)."""
        if constraint.positive:
            supported = self._positive_support(constraint, domains)
        else:
            supported = {}
            current = domains
            for variable in constraint.variables:
                supported[variable] = frozenset(
                    v
                    for v in current[variable]
                    if self._negative_support(constraint, variable, v, current)
                )
                current = {**current, variable: supported[variable]}
        return {v: s for v, s in supported.items() if len(s) < len(domains[v])}

    def _positive_support(self, constraint: _Constraint, domains: Domains):
        """Per variable, the values that some matching reachable atom supports.

        Either scan the atoms indexed under the values of the smallest domain (one pass
        serves every variable), or look up each value of each domain and stop at its first
        matching atom, whichever touches fewer atoms by a cheap estimate."""
        terms = constraint.pattern.terms
        predicate = constraint.pattern.predicate
        pivot = min(constraint.variables, key=lambda v: len(domains[v]))
        pivot_index = self._reached.index(predicate, (terms.index(pivot),))
        scan_cost = sum(len(pivot_index.get((v,), ())) for v in domains[pivot])
        lookup_cost = sum(len(domains[v]) for v in constraint.variables)
        if scan_cost <= lookup_cost:
            atoms = [
                atom
                for value in domains[pivot]
                for atom in pivot_index.get((value,), ())
                if _matches(terms, atom, domains)
            ]
            return {
                v: frozenset(atom[terms.index(v)] for atom in atoms) for v in constraint.variables
            }
        supported = {}
        for variable in constraint.variables:
            index = self._reached.index(predicate, (terms.index(variable),))
            supported[variable] = frozenset(
                value
                for value in domains[variable]
                if any(_matches(terms, atom, domains) for atom in index.get((value,), ()))
            )
        return supported

    def _negative_support(self, constraint: _Constraint, variable: str, value: str, domains):
        """Some assignment of the other variables avoids the forbidden atoms: there are
        more assignments than forbidden ones."""
        total = 1
        for other in constraint.variables:
            if other != variable:
                total *= len(domains[other])
        fixed = {**domains, variable: frozenset({value})}
        pattern = constraint.pattern
        if pattern.predicate == _EQUALITY:
            left, right = pattern.terms
            forbidden = len(fixed.get(left, {left}) & fixed.get(right, {right}))
        else:
            index = self._initial.index(pattern.predicate, (pattern.terms.index(variable),))
            forbidden = len(
                {a for a in index.get((value,), ()) if _matches(pattern.terms, a, fixed)}
            )
        return total > forbidden

    # --- counting -------------------------------------------------------------------

    def _count(self, domains: Domains, limit: int | None, scope=None) -> int:
        """Distinct parameter tuples over GAC-consistent ``domains``, restricted to the
        variables in ``scope`` (all if None): split into independent components and
        branch on a parameter variable in each."""
        param_variables = {t for t in self._placement.values() if is_variable(t)}
        total = 1
        for component in self._components(domains, scope):
            total *= self._count_component(component, domains, param_variables, limit)
            if total == 0 or (limit is not None and total >= limit):
                return total
        return total

    def _count_component(self, component, domains, param_variables, limit) -> int:
        branching = [v for v in component if v in param_variables]
        if len(component) == 1:
            return len(domains[component[0]]) if branching else 1
        if not branching:
            return int(self._acyclic or self._solvable(component, domains))
        variable = min(branching, key=lambda v: len(domains[v]))
        count = 0
        for value in sorted(domains[variable]):
            reduced = self._propagate({**domains, variable: frozenset({value})})
            if reduced is not None:
                remaining = None if limit is None else limit - count
                count += self._count(reduced, remaining, set(component))
            if limit is not None and count >= limit:
                break
        return count

    def _extends(self, domains: Domains, variable: str, value: str) -> bool:
        reduced = self._propagate({**domains, variable: frozenset({value})})
        return reduced is not None and self._count(reduced, limit=1) > 0

    def _solvable(self, component, domains) -> bool:
        """Whether the (non-parameter) variables of a component have some solution."""
        variable = min(component, key=lambda v: len(domains[v]))
        scope = set(component)
        for value in sorted(domains[variable]):
            reduced = self._propagate({**domains, variable: frozenset({value})})
            if reduced is not None and all(
                self._solvable(c, reduced) for c in self._components(reduced, scope) if len(c) > 1
            ):
                return True
        return False

    def _components(self, domains: Domains, scope=None) -> list[list[str]]:
        """The open variables (more than one value) of ``scope``, grouped by the
        constraints that link them."""
        open_variables = [
            v for v in domains if len(domains[v]) > 1 and (scope is None or v in scope)
        ]
        parent = {v: v for v in open_variables}

        def find(v: str) -> str:
            while parent[v] != v:
                parent[v] = parent[parent[v]]
                v = parent[v]
            return v

        for constraint in self._constraints:
            linked = [v for v in constraint.variables if v in parent]
            for other in linked[1:]:
                parent[find(other)] = find(linked[0])
        groups: dict[str, list[str]] = {}
        for v in open_variables:
            groups.setdefault(find(v), []).append(v)
        return list(groups.values())


def _matches(terms: tuple[Term, ...], atom: Args, domains: Mapping[str, Set[str]]) -> bool:
    """The atom fits the pattern: constants equal, a repeated variable has one value,
    every variable's value in its domain."""
    seen: dict[str, str] = {}
    for term, value in zip(terms, atom, strict=True):
        if not is_variable(term):
            if term != value:
                return False
        elif seen.setdefault(term, value) != value or value not in domains[term]:
            return False
    return True


def _berge_acyclic(constraints: Sequence[_Constraint]) -> bool:
    """No cycle in the bipartite graph of variables and constraints."""
    parent: dict[object, object] = {}

    def find(node):
        parent.setdefault(node, node)
        while parent[node] != node:
            node = parent[node]
        return node

    for i, constraint in enumerate(constraints):
        for variable in constraint.variables:
            a, b = find(("c", i)), find(("v", variable))
            if a == b:
                return False
            parent[a] = b
    return True
