"""Which instances of one action are relaxed-applicable, without listing them.

An action's relaxed precondition is a constraint network: one variable per parameter
(after unification), each with a domain (a bitset of its type's objects, cut down to the
argument set the caller chose), and one constraint per reachable atom pattern, static
negative test and inequality. Queries run generalised arc consistency (GAC), which
deletes every value that no tuple of some constraint supports. A positive constraint is
a union of boxes (the factorised reachable atoms matched against its pattern), and a
tuple of a box lies within the domains iff each of the box's sets meets its variable's
domain, so one pass over the boxes gives every variable's supported values as unions of
intersections, without looking at a single tuple.

Exactness: when the network is Berge-acyclic (no cycle through variables and
constraints, as in every action of the household domain), GAC leaves exactly the values
that occur in some solution, so :meth:`candidates` is one GAC pass. Otherwise each value
left by GAC is confirmed by a search for a solution. Counting splits the open variables
into independent parts and multiplies their counts: a variable that no constraint ties
to another open one adds a factor of its domain size, a part that one reachable-atom
constraint ties together is counted from that constraint's boxes, and any other part
branches on one variable at a time.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from enum import Enum

from services.pddl.boxes import Absent, Distinct, Term, cut, match, terms_of
from services.pddl.factorised import Box, Factorised
from services.pddl.objectsets import Bits, ObjectIndex, members
from services.pddl.relations import Relations
from services.pddl.relaxation import Body, Pattern

Domains = dict[str, Bits]


class _Kind(Enum):
    REACHED = "some reachable atom matches"
    ABSENT = "no initial atom of a static predicate matches"
    DISTINCT = "the two terms differ"


@dataclass(frozen=True, slots=True)
class _Constraint:
    """A condition on ``variables``. For REACHED and ABSENT, ``boxes`` are the matching
    atoms over ``variables`` (disjoint, from a canonical relation); DISTINCT has the two
    ``terms`` (a variable, or an object id) and no boxes."""

    kind: _Kind
    variables: tuple[str, ...]
    terms: tuple[Term, ...]
    boxes: tuple[Box, ...]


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
            (_Kind.REACHED, body.atoms, reached),
            (_Kind.ABSENT, body.absent, initial),
        ):
            for pattern in patterns:
                terms = terms_of(pattern.terms, index)
                relation = relations.get(pattern.predicate)
                boxes = tuple(match(relation.boxes(), terms, {})) if relation else ()
                if pattern.variables():
                    constraints.append(_Constraint(kind, pattern.variables(), terms, boxes))
                elif bool(boxes) != (kind is _Kind.REACHED):
                    self._ground_holds = False
        for left, right in body.distinct:
            terms = terms_of((left, right), index)
            variables = Pattern("=", (left, right)).variables()
            constraints.append(_Constraint(_Kind.DISTINCT, variables, terms, ()))
        self._constraints = _merged(constraints)
        self._acyclic = _berge_acyclic(self._constraints)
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
            for variable, values in _revise(self._constraints[current], domains).items():
                if not values:
                    return None
                domains[variable] = values
                for i in self._watchers[variable]:
                    if i != current and i not in queued:
                        queue.append(i)
                        queued.add(i)
        return domains

    # --- counting -------------------------------------------------------------------

    def _count(self, domains: Domains, limit: int | None, scope=None) -> int:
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

    def _count_component(self, component, domains, param_variables, limit) -> int:
        branching = [v for v in component if v in param_variables]
        if len(component) == 1:
            return domains[component[0]].bit_count() if branching else 1
        if not branching:
            return int(self._acyclic or self._solvable(component, domains))
        direct = self._box_count(component, domains, param_variables)
        if direct is not None:
            return direct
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

    def _box_count(self, component, domains, param_variables) -> int | None:
        """The count of a component that a single reachable-atom constraint links: its
        boxes cut to the domains, projected on the parameters. Constraints on one open
        variable are already enforced by GAC. None if the component is not of that kind."""
        scope = set(component)
        linking = [c for c in self._constraints if len(scope.intersection(c.variables)) > 1]
        if len(linking) != 1 or linking[0].kind is not _Kind.REACHED:
            return None
        (constraint,) = linking
        keep = [
            k for k, v in enumerate(constraint.variables) if v in scope and v in param_variables
        ]
        boxes = []
        for box in constraint.boxes:
            cut = [
                objects & domains[v] for objects, v in zip(box, constraint.variables, strict=True)
            ]
            if all(cut):
                boxes.append(tuple(cut[k] for k in keep))
        if scope <= param_variables:
            # Dropping only single-valued variables keeps the boxes disjoint.
            total = 0
            for box in boxes:
                product = 1
                for objects in box:
                    product *= objects.bit_count()
                total += product
            return total
        return Factorised.from_boxes(len(keep), boxes).count()

    def _extends(self, domains: Domains, variable: str, value: int) -> bool:
        reduced = self._propagate({**domains, variable: 1 << value})
        return reduced is not None and self._count(reduced, limit=1) > 0

    def _solvable(self, component, domains) -> bool:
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

    def _components(self, domains: Domains, scope=None) -> list[list[str]]:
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


def _merged(constraints: list[_Constraint]) -> tuple[_Constraint, ...]:
    """The constraints with each static test whose variables all occur in some
    reachable-atom constraint applied to that constraint's boxes instead: their
    conjunction is then one constraint, and GAC on it is exact where GAC on the parts
    is not (the parts also close a cycle through their variables)."""
    reached = [c for c in constraints if c.kind is _Kind.REACHED]
    unmerged = []
    for test in (c for c in constraints if c.kind is not _Kind.REACHED):
        scope = set(test.variables)
        host = next((i for i, r in enumerate(reached) if scope <= set(r.variables)), None)
        if host is None:
            unmerged.append(test)
            continue
        if test.kind is _Kind.DISTINCT:
            cutter = Distinct(*test.terms)
        else:
            cutter = Absent(test.variables, Factorised.from_boxes(len(scope), test.boxes))
        boxes = cut(reached[host].boxes, reached[host].variables, [cutter])
        reached[host] = replace(reached[host], boxes=tuple(boxes))
    return (*reached, *unmerged)


def _revise(constraint: _Constraint, domains: Domains) -> dict[str, Bits]:
    """The shrunken domains of the constraint's variables (only those that shrank)."""
    match constraint.kind:
        case _Kind.REACHED:
            supported = _reached_support(constraint, domains)
        case _Kind.ABSENT:
            supported = _absent_support(constraint, domains)
        case _Kind.DISTINCT:
            supported = _distinct_support(constraint, domains)
    return {v: s for v, s in supported.items() if s != domains[v]}


def _reached_support(constraint: _Constraint, domains: Domains) -> dict[str, Bits]:
    """Per variable, the union over the boxes that meet every domain of the box's set
    cut to the domain."""
    variables = constraint.variables
    current = [domains[v] for v in variables]
    supported = [0] * len(variables)
    for box in constraint.boxes:
        cut = [objects & domain for objects, domain in zip(box, current, strict=True)]
        if all(cut):
            supported = [s | c for s, c in zip(supported, cut, strict=True)]
            if supported == current:
                break
    return dict(zip(variables, supported, strict=True))


def _absent_support(constraint: _Constraint, domains: Domains) -> dict[str, Bits]:
    """A value is supported if some assignment of the other variables avoids the
    forbidden atoms: there are more assignments than forbidden ones with that value
    (the boxes are disjoint, so their products add up)."""
    variables = constraint.variables
    current = {v: domains[v] for v in variables}
    for k, variable in enumerate(variables):
        total = 1
        for other in variables:
            if other != variable:
                total *= current[other].bit_count()
        forbidden: list[tuple[Bits, int]] = []
        for box in constraint.boxes:
            cut = [objects & current[v] for objects, v in zip(box, variables, strict=True)]
            if all(cut):
                weight = 1
                for j, objects in enumerate(cut):
                    if j != k:
                        weight *= objects.bit_count()
                forbidden.append((cut[k], weight))
        if sum(weight for _, weight in forbidden) < total:
            continue
        counts: dict[int, int] = {}
        for objects, weight in forbidden:
            for value in members(objects):
                counts[value] = counts.get(value, 0) + weight
        current[variable] &= ~sum(1 << v for v, n in counts.items() if n >= total)
    return current


def _distinct_support(constraint: _Constraint, domains: Domains) -> dict[str, Bits]:
    """A value is supported unless the other term can only be that same value."""
    left, right = constraint.terms
    left_values = domains[left] if isinstance(left, str) else 1 << left
    right_values = domains[right] if isinstance(right, str) else 1 << right
    supported = {}
    if isinstance(left, str):
        supported[left] = (
            left_values & ~right_values if right_values.bit_count() == 1 else left_values
        )
    if isinstance(right, str):
        supported[right] = (
            right_values & ~left_values if left_values.bit_count() == 1 else right_values
        )
    return supported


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
