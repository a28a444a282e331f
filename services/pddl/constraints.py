"""The constraints of an action's precondition network, over boxes of objects.

A :class:`Constraint` is one of three kinds: some reachable atom matches a pattern
(REACHED), no initial atom of a static predicate matches it (ABSENT), or two terms differ
(DISTINCT). Its atoms are disjoint boxes over its variables (from a canonical factorised
relation), so two questions are answered box by box, never tuple by tuple:

* :func:`revise`, for generalised arc consistency: which values of each variable some
  allowed tuple within the domains has. A box has a tuple within the domains iff each of
  its sets meets its variable's domain; a value is free of ABSENT atoms iff the other
  variables' domains have more combinations than the forbidden tuples with that value.
* :func:`message`, for counting solutions over a tree: per value of one variable, the
  weighted number of tuples with that value, where each other variable's values carry
  weights (a box contributes the product of its sets' weights).

:func:`merged` folds each static test into a REACHED constraint that binds all the
test's variables, by cutting that constraint's boxes (which stay disjoint).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, replace
from enum import Enum
from typing import TypeAlias, assert_never

import numpy as np

from services.pddl.boxes import Absent, Distinct, Term, Test, cut
from services.pddl.factorised import Box, Factorised
from services.pddl.objectsets import Bits, ids_array, members

Domains = dict[str, Bits]


class Kind(Enum):
    REACHED = "some reachable atom matches"
    ABSENT = "no initial atom of a static predicate matches"
    DISTINCT = "the two terms differ"


@dataclass(frozen=True, slots=True)
class Constraint:
    """A condition on ``variables``. For REACHED and ABSENT, ``boxes`` are the matching
    atoms over ``variables`` (disjoint); DISTINCT has the two ``terms`` (a variable, or an
    object id) and no boxes."""

    kind: Kind
    variables: tuple[str, ...]
    terms: tuple[Term, ...]
    boxes: tuple[Box, ...]


def merged(constraints: list[Constraint]) -> tuple[Constraint, ...]:
    """The constraints with each static test whose variables all occur in some
    reachable-atom constraint applied to that constraint's boxes instead: their
    conjunction is then one constraint, and GAC on it is exact where GAC on the parts
    is not (the parts also close a cycle through their variables)."""
    reached = [c for c in constraints if c.kind is Kind.REACHED]
    unmerged = []
    for test in (c for c in constraints if c.kind is not Kind.REACHED):
        scope = set(test.variables)
        host = next((i for i, r in enumerate(reached) if scope <= set(r.variables)), None)
        if host is None:
            unmerged.append(test)
            continue
        cutter: Test
        if test.kind is Kind.DISTINCT:
            cutter = Distinct(*test.terms)
        else:
            cutter = Absent(test.variables, Factorised.from_boxes(len(scope), test.boxes))
        boxes = cut(reached[host].boxes, reached[host].variables, [cutter])
        reached[host] = replace(reached[host], boxes=tuple(boxes))
    return (*reached, *unmerged)


def revise(constraint: Constraint, domains: Domains) -> dict[str, Bits]:
    """The shrunken domains of the constraint's variables (only those that shrank)."""
    match constraint.kind:
        case Kind.REACHED:
            supported = _reached_support(constraint, domains)
        case Kind.ABSENT:
            supported = _absent_support(constraint, domains)
        case Kind.DISTINCT:
            supported = _distinct_support(constraint, domains)
        case _:
            assert_never(constraint.kind)
    return {v: s for v, s in supported.items() if s != domains[v]}


def _reached_support(constraint: Constraint, domains: Domains) -> dict[str, Bits]:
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


def _absent_support(constraint: Constraint, domains: Domains) -> dict[str, Bits]:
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
        if not current[variable]:
            return {v: 0 for v in variables}
    return current


def _distinct_support(constraint: Constraint, domains: Domains) -> dict[str, Bits]:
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


def message(
    constraint: Constraint,
    towards: str,
    weights: Mapping[str, np.ndarray],
    domains: Domains,
    size: int,
    dtype: type,
) -> np.ndarray:
    """An array over object ids (``size`` of them): for each value of ``towards``, the sum
    over the constraint's tuples within the domains that give ``towards`` that value, of
    the product of the other variables' ``weights`` at their values (a variable without
    weights counts 1 per value)."""

    def total(variable: str, objects: Bits) -> int:
        if variable not in weights:
            return objects.bit_count()
        return int(weights[variable][ids_array(objects)].sum())

    def others(sets: Mapping[str, Bits]) -> int:
        result = 1
        for variable, objects in sets.items():
            if variable != towards:
                result *= total(variable, objects)
        return result

    out: np.ndarray = np.zeros(size, dtype)
    here = ids_array(domains[towards])
    match constraint.kind:
        case Kind.DISTINCT:
            (other,) = [t for t in constraint.terms if t != towards]
            if isinstance(other, int):
                out[here] = 1
                out[other] = 0
            else:
                out[here] = total(other, domains[other])
                same = ids_array(domains[towards] & domains[other])
                out[same] -= weights[other][same] if other in weights else 1
        case Kind.REACHED | Kind.ABSENT:
            if constraint.kind is Kind.ABSENT:
                out[here] = others({v: domains[v] for v in constraint.variables})
            sign = 1 if constraint.kind is Kind.REACHED else -1
            for box in constraint.boxes:
                sets = {v: b & domains[v] for v, b in zip(constraint.variables, box, strict=True)}
                if all(sets.values()):
                    out[ids_array(sets[towards])] += sign * others(sets)
        case _:
            assert_never(constraint.kind)
    return out


_GraphNode: TypeAlias = tuple[str, int | str]
"""A node of the constraint graph: ``("c", index)`` of a constraint, ``("v", name)`` of a
variable."""


def berge_acyclic(scopes: Iterable[Iterable[str]]) -> bool:
    """No cycle in the bipartite graph of variables and constraints (given by the
    variables each constraint binds)."""
    parent: dict[_GraphNode, _GraphNode] = {}

    def find(node: _GraphNode) -> _GraphNode:
        parent.setdefault(node, node)
        while parent[node] != node:
            node = parent[node]
        return node

    for i, scope in enumerate(scopes):
        for variable in scope:
            a, b = find(("c", i)), find(("v", variable))
            if a == b:
                return False
            parent[a] = b
    return True
