"""Lifted mutex groups: sets of atoms of which at most one is ever true at a time.

An :class:`Invariant` has ``parameters`` and lifted atoms; in each atom every argument
is one of the parameters or *counted* (free). It claims: for every binding of the
parameters, at most one atom of the group (over all values of the counted arguments) is
true. In blocks, ``{clear(X), on(*, X), holding(X)}``: nothing is on a clear block, nor
on a held one, and at most one block is on any block.

Synthesis (the idea of Helmert's invariant synthesis): start from one-atom candidates
of each fluent predicate and prove a candidate by induction over actions. The claim
survives an action when

- *not too heavy*: no two of its adds can fall in one instance of the group, unless the
  precondition then holds two different atoms of one instance (impossible by the
  induction hypothesis), or two terms that must differ would be equal;
- *balanced*: each add in the group either was already true (it is in the
  precondition), or the action deletes an atom of the same instance that its
  precondition requires (so that instance loses one as it gains one), or the
  precondition is contradictory under the candidate.

A candidate that fails because an add is unbalanced is extended by each deleted
precondition atom that would balance it; one that is too heavy, by each precondition
atom that would make the heavy case contradictory; those are tried in turn (bounded
by ``max_candidates``). Conditional and universal effects are not reasoned about: a group
with a predicate they add is rejected. An object fluent's values form a group of their
own by definition (a function has one value). Every invariant is proven for the
actions; it holds in the states reached from a state where it holds, which
:func:`holds_in` checks.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass
from itertools import combinations, product

from services.pddl.model import Problem, State, Term, is_variable
from services.pddl.relaxation import changed_names
from services.pddl.schemas import FlatAtom, FlatSchema, Typing, flatten

COUNTED = -1
"""The role of an atom argument that is not a parameter of the group."""

DEFAULT_MAX_CANDIDATES = 2000


@dataclass(frozen=True, slots=True, order=True)
class GroupAtom:
    """A lifted atom of a group: per argument, a parameter index or :data:`COUNTED`."""

    predicate: str
    roles: tuple[int, ...]

    def __str__(self) -> str:
        args = ", ".join("*" if r == COUNTED else f"X{r}" for r in self.roles)
        return f"{self.predicate}({args})"


@dataclass(frozen=True, slots=True)
class Invariant:
    """At most one of ``atoms`` is true per binding of the ``parameters`` (module doc)."""

    parameters: int
    atoms: frozenset[GroupAtom]

    def atom_of(self, predicate: str) -> GroupAtom | None:
        for atom in self.atoms:
            if atom.predicate == predicate:
                return atom
        return None

    def instance(self, atom: GroupAtom, terms: Sequence[Term]) -> tuple[Term, ...]:
        """The parameter binding an atom over ``terms`` belongs to."""
        binding = [""] * self.parameters
        for term, role in zip(terms, atom.roles, strict=True):
            if role != COUNTED:
                binding[role] = term
        return tuple(binding)

    def with_atom(self, atom: GroupAtom) -> Invariant:
        return Invariant(self.parameters, self.atoms | {atom})

    def __str__(self) -> str:
        return "{" + ", ".join(str(a) for a in sorted(self.atoms)) + "}"


def synthesise(
    problem: Problem, max_candidates: int = DEFAULT_MAX_CANDIDATES
) -> tuple[Invariant, ...]:
    """The invariants of ``problem``'s domain that induction over its actions proves
    (module docstring); typing uses the problem's objects."""
    domain = problem.domain
    schemas = [flatten(action) for action in domain.actions.values()]
    typing = Typing(problem)
    fluent = changed_names(domain) - domain.derived_predicates()
    arity = {p.name: p.arity for p in domain.predicates.values()}
    arity |= {f.name: f.arity + 1 for f in domain.functions.values()}
    found = [_functional(name, arity[name]) for name in sorted(fluent) if name in domain.functions]
    queue: deque[Invariant] = deque(
        candidate
        for name in sorted(fluent)
        if name in arity
        for candidate in _initial(name, arity[name])
        if candidate not in found
    )
    seen: set[Invariant] = set(found)
    checked = 0
    while queue and checked < max_candidates:
        candidate = queue.popleft()
        if candidate in seen:
            continue
        seen.add(candidate)
        checked += 1
        proven, extensions = _check(candidate, schemas, typing, fluent)
        if proven:
            found.append(candidate)
        else:
            queue.extend(e for e in extensions if e not in seen)
    return tuple(found)


def holds_in(invariant: Invariant, state: State) -> bool:
    """Whether ``state`` has at most one atom of each instance of ``invariant``."""
    seen: dict[tuple[Term, ...], tuple[str, tuple[str, ...]]] = {}
    for atom in invariant.atoms:
        for fact in state.facts_of(atom.predicate):
            if len(fact.args) != len(atom.roles):
                return False
            key = invariant.instance(atom, fact.args)
            other = seen.setdefault(key, (fact.predicate, fact.args))
            if other != (fact.predicate, fact.args):
                return False
    return True


def _functional(name: str, arity: int) -> Invariant:
    return Invariant(arity - 1, frozenset({GroupAtom(name, (*range(arity - 1), COUNTED))}))


def _initial(name: str, arity: int) -> Iterator[Invariant]:
    yield Invariant(arity, frozenset({GroupAtom(name, tuple(range(arity)))}))
    for counted in range(arity):
        roles = [COUNTED] * arity
        others = [i for i in range(arity) if i != counted]
        for parameter, position in enumerate(others):
            roles[position] = parameter
        yield Invariant(arity - 1, frozenset({GroupAtom(name, tuple(roles))}))


def _check(
    candidate: Invariant, schemas: Iterable[FlatSchema], typing: Typing, fluent: frozenset[str]
) -> tuple[bool, list[Invariant]]:
    """Whether every action keeps ``candidate``; if an add is unbalanced, the candidates
    extended to balance it."""
    predicates = {a.predicate for a in candidate.atoms}
    for schema in schemas:
        if schema.nested & predicates:
            return False, []
        adds = [(a, g) for a in schema.adds if (g := candidate.atom_of(a[0])) is not None]
        for (first, group_first), (second, group_second) in combinations(adds, 2):
            pairs = list(
                zip(
                    candidate.instance(group_first, first[1]),
                    candidate.instance(group_second, second[1]),
                    strict=True,
                )
            )
            if not all(typing.may_equal(x, y, schema.types) for x, y in pairs):
                continue
            if group_first == group_second and _counted(group_first, first) == _counted(
                group_second, second
            ):
                continue  # then both adds are one atom
            if not contradicts(schema, candidate, pairs, typing):
                # A precondition atom of that instance would make the case contradictory.
                bindings = (
                    candidate.instance(group_first, first[1]),
                    candidate.instance(group_second, second[1]),
                )
                return False, list(_extensions(candidate, schema.pre, bindings, fluent))
        for atom, group in adds:
            if atom in schema.pre:
                continue
            binding = candidate.instance(group, atom[1])
            if any(_balances(candidate, d, binding, schema) for d in schema.deletes):
                continue
            if contradicts(schema, candidate, [], typing):
                continue
            balancing = [d for d in schema.deletes if d in schema.pre]
            return False, list(_extensions(candidate, balancing, (binding,), fluent))
    return True, []


def _counted(group: GroupAtom, atom: FlatAtom) -> tuple[Term, ...]:
    return tuple(t for t, r in zip(atom[1], group.roles, strict=True) if r == COUNTED)


def _balances(
    candidate: Invariant, delete: FlatAtom, binding: tuple[Term, ...], schema: FlatSchema
) -> bool:
    group = candidate.atom_of(delete[0])
    return (
        group is not None
        and delete in schema.pre
        and candidate.instance(group, delete[1]) == binding
    )


def _extensions(
    candidate: Invariant,
    atoms: Iterable[FlatAtom],
    bindings: Iterable[tuple[Term, ...]],
    fluent: frozenset[str],
) -> Iterator[Invariant]:
    """``candidate`` with one more atom, from ``atoms``, whose instance is one of
    ``bindings`` (each parameter at one argument, at most one argument counted)."""
    bindings = tuple(bindings)
    for predicate, terms in atoms:
        if predicate not in fluent or candidate.atom_of(predicate) is not None:
            continue
        for binding in bindings:
            options = [[i for i, t in enumerate(terms) if t == value] for value in binding]
            for positions in product(*options):
                if len(set(positions)) < len(positions) or len(terms) - len(positions) > 1:
                    continue
                roles = [COUNTED] * len(terms)
                for parameter, position in enumerate(positions):
                    roles[position] = parameter
                yield candidate.with_atom(GroupAtom(predicate, tuple(roles)))


class _Classes:
    """Terms merged by assumed equalities (union-find); constants are representatives."""

    def __init__(self) -> None:
        self._parent: dict[Term, Term] = {}

    def find(self, term: Term) -> Term:
        while (parent := self._parent.get(term, term)) != term:
            term = parent
        return term

    def merge(self, left: Term, right: Term) -> bool:
        """False when two different objects would be merged."""
        left, right = self.find(left), self.find(right)
        if left == right:
            return True
        if not is_variable(left) and not is_variable(right):
            return False
        if not is_variable(left):
            left, right = right, left
        self._parent[left] = right
        return True

    def members(self) -> dict[Term, list[Term]]:
        classes: dict[Term, list[Term]] = {}
        for term in list(self._parent):
            classes.setdefault(self.find(term), []).append(term)
        for root, terms in classes.items():
            terms.append(root)
        return classes


def contradicts(
    schema: FlatSchema,
    invariant: Invariant,
    equal: Sequence[tuple[Term, Term]],
    typing: Typing,
) -> bool:
    """Whether the precondition of ``schema`` cannot hold if the ``equal`` pairs are equal
    and ``invariant`` holds: two terms that must differ (or cannot be one object) would
    be one, or two different atoms of one instance of the group would be required."""
    classes = _Classes()
    for left, right in equal:
        if not classes.merge(left, right):
            return True
    for members in classes.members().values():
        if not all(typing.may_equal(a, b, schema.types) for a, b in combinations(members, 2)):
            return True
    for pair in schema.distinct:
        left, right = (*pair, *pair)[:2]
        if classes.find(left) == classes.find(right):
            return True
    required: dict[tuple[Term, ...], list[tuple[GroupAtom, tuple[Term, ...]]]] = {}
    for predicate, terms in schema.pre:
        group = invariant.atom_of(predicate)
        if group is None:
            continue
        resolved = tuple(classes.find(t) for t in terms)
        required.setdefault(invariant.instance(group, resolved), []).append((group, resolved))
    for atoms in required.values():
        for (group_a, terms_a), (group_b, terms_b) in combinations(atoms, 2):
            if group_a != group_b or any(
                not typing.may_equal(x, y, schema.types) or frozenset((x, y)) in schema.distinct
                for x, y in zip(terms_a, terms_b, strict=True)
            ):
                return True
    return False
