"""Which instances of one action are relaxed-applicable, without listing them.

An action's relaxed precondition is a constraint network: one variable per parameter
(after unification), each with a domain (a bitset of its type's objects, cut down to the
argument set the caller chose), and one constraint per reachable atom pattern, static
negative test and inequality (:mod:`services.pddl.constraints`; a test whose variables
all occur in one atom pattern is folded into that pattern's boxes). Queries run
generalised arc consistency (GAC), which deletes every value that no tuple of some
constraint supports, box by box, without looking at single tuples.

Exactness: when the network is Berge-acyclic (no cycle through variables and
constraints, as in every action of the household domain but ``approach``), GAC leaves
exactly the values that occur in some solution, so :meth:`candidates` is one GAC pass.
Otherwise each value left by GAC is confirmed by a search for a solution.

Counting splits the open variables (more than one value left) into parts that no
constraint links, and multiplies their counts: a lone variable adds a factor of its
domain size; a part whose links form a tree is counted by passing messages along the
tree (per value, how many ways the subtree below extends it), unless existential
variables stand between parameters; any other part branches on one parameter at a time
and recurses.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence, Set

import numpy as np

from services.pddl.boxes import match, terms_of
from services.pddl.constraints import Constraint, Kind, berge_acyclic, merged, message, revise
from services.pddl.objectsets import Bits, ObjectIndex, ids_array, members
from services.pddl.relations import Relations
from services.pddl.relaxation import Body, Pattern

Domains = dict[str, Bits]

_INT64_BELOW = 2**62
"""Counts bounded by this are passed in int64 arrays; larger ones in Python ints."""


class ActionInstances:
    """The relaxed-applicable instances of one action over fixed reachable atoms."""

    def __init__(
        self,
        params: tuple[str, ...],
        placement: Mapping[str, str],
        body: Body,
        type_domains: Mapping[str, Bits],
        reached: Relations,
        initial: Relations,
        index: ObjectIndex,
    ) -> None:
        self._params = params
        self._placement = dict(zip(placement, terms_of(placement.values(), index), strict=True))
        self._satisfiable = body.satisfiable
        self._type_domains = dict(type_domains)
        self._ground_holds = True
        constraints = []
        for kind, patterns, relations in (
            (Kind.REACHED, body.atoms, reached),
            (Kind.ABSENT, body.absent, initial),
        ):
            for pattern in patterns:
                terms = terms_of(pattern.terms, index)
                relation = relations.get(pattern.predicate)
                boxes = tuple(match(relation.boxes(), terms, {})) if relation else ()
                if pattern.variables():
                    constraints.append(Constraint(kind, pattern.variables(), terms, boxes))
                elif bool(boxes) != (kind is Kind.REACHED):
                    self._ground_holds = False
        for left, right in body.distinct:
            terms = terms_of((left, right), index)
            variables = Pattern("=", (left, right)).variables()
            constraints.append(Constraint(Kind.DISTINCT, variables, terms, ()))
        self._constraints = merged(constraints)
        self._acyclic = berge_acyclic(c.variables for c in self._constraints)
        self._size = len(index)
        self._watchers: dict[str, list[int]] = {v: [] for v in type_domains}
        for i, constraint in enumerate(self._constraints):
            for variable in constraint.variables:
                self._watchers[variable].append(i)

    # --- public queries -------------------------------------------------------------

    def candidates(self, index: int, chosen: Sequence[Bits | None]) -> Bits:
        domains = self._propagate(self._initial_domains(chosen))
        if domains is None:
            return 0
        target = self._placement[self._params[index]]
        if isinstance(target, int):
            return 1 << target
        if self._acyclic:
            return domains[target]
        return sum(1 << v for v in members(domains[target]) if self._extends(domains, target, v))

    def has_instance(self, chosen: Sequence[Bits | None]) -> bool:
        return self.instance_count(chosen, limit=1) > 0

    def instance_count(self, chosen: Sequence[Bits | None], limit: int | None = None) -> int:
        """The number of distinct argument tuples; with ``limit``, at most ``limit``
        (counting stops as soon as it is reached)."""
        domains = self._propagate(self._initial_domains(chosen))
        count = 0 if domains is None else self._count(domains, limit)
        return count if limit is None else min(count, limit)

    # --- domains and propagation ----------------------------------------------------

    def _initial_domains(self, chosen: Sequence[Bits | None]) -> Domains | None:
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
            if isinstance(target, str):
                domains[target] &= allowed
            elif not allowed >> target & 1:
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
            for variable, values in revise(self._constraints[current], domains).items():
                if not values:
                    return None
                domains[variable] = values
                for i in self._watchers[variable]:
                    if i != current and i not in queued:
                        queue.append(i)
                        queued.add(i)
        return domains

    # --- counting -------------------------------------------------------------------

    def _count(self, domains: Domains, limit: int | None, scope: Set[str] | None = None) -> int:
        """Distinct parameter tuples over GAC-consistent ``domains``, restricted to the
        variables in ``scope`` (all if None): split into independent components and
        branch on a parameter variable in each."""
        param_variables = {t for t in self._placement.values() if isinstance(t, str)}
        total = 1
        for component in self._components(domains, scope):
            total *= self._count_component(component, domains, param_variables, limit)
            if total == 0 or (limit is not None and total >= limit):
                return total
        return total

    def _count_component(
        self,
        component: list[str],
        domains: Domains,
        param_variables: Set[str],
        limit: int | None,
    ) -> int:
        branching = [v for v in component if v in param_variables]
        if len(component) == 1:
            return domains[component[0]].bit_count() if branching else 1
        if not branching:
            return int(self._acyclic or self._solvable(component, domains))
        tree = self._tree_count(component, domains, param_variables)
        if tree is not None:
            return tree
        variable = min(branching, key=lambda v: domains[v].bit_count())
        count = 0
        for value in members(domains[variable]):
            reduced = self._propagate({**domains, variable: 1 << value})
            if reduced is not None:
                remaining = None if limit is None else limit - count
                count += self._count(reduced, remaining, set(component))
            if limit is not None and count >= limit:
                break
        return count

    def _tree_count(
        self, component: list[str], domains: Domains, param_variables: Set[str]
    ) -> int | None:
        """The distinct parameter tuples of a part whose linking constraints (those on
        two or more of its variables) form a tree, by messages from the leaves to a
        parameter at the root. A subtree without parameters only has to exist: its
        messages are capped at 1. None if the links close a cycle, or if a non-parameter
        variable has parameters below it or shares a constraint's children with them
        (then distinct tuples are no sum of products)."""
        scope = set(component)
        linking = [c for c in self._constraints if len(scope.intersection(c.variables)) > 1]
        if not berge_acyclic([v for v in c.variables if v in scope] for c in linking):
            return None
        bound = 1
        for variable in component:
            bound *= domains[variable].bit_count()
        dtype = np.int64 if bound < _INT64_BELOW else object

        def weights(variable: str, parent: Constraint | None) -> tuple[np.ndarray, bool] | None:
            """Per value of ``variable``, the count of its subtree, and whether that
            subtree holds a parameter."""
            result = np.zeros(self._size, dtype)
            result[ids_array(domains[variable])] = 1
            holds_parameter = False
            for constraint in linking:
                if constraint is parent or variable not in constraint.variables:
                    continue
                below: dict[str, np.ndarray] = {}
                flags: list[bool] = []
                for child in constraint.variables:
                    if child in scope and child != variable:
                        counted = weights(child, constraint)
                        if counted is None:
                            return None
                        below[child], flag = counted
                        flags.append(flag)
                incoming = message(constraint, variable, below, domains, self._size, dtype)
                if not any(flags):
                    incoming = np.minimum(incoming, 1)
                elif all(flags):
                    holds_parameter = True
                else:
                    return None
                result *= incoming
            if holds_parameter and variable not in param_variables:
                return None
            return result, holds_parameter or variable in param_variables

        root = next(v for v in component if v in param_variables)
        counted = weights(root, None)
        return None if counted is None else int(counted[0].sum())

    def _extends(self, domains: Domains, variable: str, value: int) -> bool:
        reduced = self._propagate({**domains, variable: 1 << value})
        return reduced is not None and self._count(reduced, limit=1) > 0

    def _solvable(self, component: list[str], domains: Domains) -> bool:
        """Whether the (non-parameter) variables of a component have some solution."""
        variable = min(component, key=lambda v: domains[v].bit_count())
        scope = set(component)
        for value in members(domains[variable]):
            reduced = self._propagate({**domains, variable: 1 << value})
            if reduced is not None and all(
                self._solvable(c, reduced) for c in self._components(reduced, scope) if len(c) > 1
            ):
                return True
        return False

    def _components(self, domains: Domains, scope: Set[str] | None = None) -> list[list[str]]:
        """The open variables (more than one value) of ``scope``, grouped by the
        constraints that link them."""
        open_variables = [
            v for v in domains if domains[v].bit_count() > 1 and (scope is None or v in scope)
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
