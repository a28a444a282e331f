"""The semi-naive fixpoint of relaxed rules over factorised relations.

Each rule is first split into a chain of steps with at most two inputs (after the
rule-splitting of Helmert's "Concise finite-domain representations for PDDL planning
tasks", 2009): a *select* reads one body atom, checking its constants, repeated
variables and variable types; a *join* combines two intermediate relations on their
shared variables and keeps only the variables that a later step, a pending test or the
head still needs; the last step *emits* the head atom. The two inputs to join next are
chosen greedily (most shared variables, then fewest variables kept), so a variable that
does not reach the head is projected away as soon as its atoms are joined. Intermediate
relations are stored like atoms (under names starting with ``#``).

Every relation is a :class:`~services.pddl.factorised.Factorised` union of products, and
the steps work on its boxes with the operations of :mod:`services.pddl.boxes`, never on
single tuples: 2,000 flowers that may stand in any of 1,500 vases are derived as one box.

Evaluation is semi-naive: in each round, a step combines what its inputs gained in the
previous round with everything they hold; the fixpoint is reached when a round adds
nothing.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence, Set
from dataclasses import dataclass
from typing import TypeAlias

from services.pddl.boxes import Absent, Distinct, Term, Test, cut, join, match, place, terms_of
from services.pddl.factorised import Box, Factorised
from services.pddl.objectsets import Bits, ObjectIndex
from services.pddl.relations import Relations
from services.pddl.relaxation import Body, Pattern, Rule

Domains: TypeAlias = Mapping[str, Bits | None]
"""Per variable, the objects its types allow; None if any object will do."""

Typed: TypeAlias = Callable[[str, int, Bits], bool]
"""``typed(predicate, position, objects)``: whether every atom of ``predicate`` has an
object of ``objects`` at ``position``."""

DomainRelation: TypeAlias = Callable[[str | None, Bits | None], str]
"""``domain_relation(variable, objects)``: the name of a unary relation of ``objects``
(all objects if None), or of the 0-ary relation holding ``()`` if ``variable`` is None."""

_Shape: TypeAlias = tuple[
    tuple[int | tuple[str, int], ...], tuple[tuple[int, Bits], ...], tuple[int, ...]
]
"""A selection up to variable names: its terms (variables numbered by first occurrence,
constants as ``("=", id)``), its guards and its kept variables, by number."""

_SelectKey: TypeAlias = tuple[str, _Shape]
"""A selection's source relation and shape: one select step serves all equal keys."""


@dataclass(frozen=True, slots=True)
class _Select:
    """``output(template) :- source(pattern)``, variables in ``guards`` type-checked."""

    output: str
    source: str
    pattern: tuple[Term, ...]
    guards: tuple[tuple[str, Bits], ...]
    template: tuple[Term, ...]
    tests: tuple[Test, ...]

    def inputs(self) -> tuple[str, ...]:
        return (self.source,)

    def run(self, relations: Relations, delta: Mapping[str, Factorised]) -> list[Box]:
        new = delta.get(self.source)
        if not new:
            return []
        names = list(dict.fromkeys(t for t in self.pattern if isinstance(t, str)))
        boxes = cut(match(new.boxes(), self.pattern, dict(self.guards)), names, self.tests)
        if list(self.template) == names:
            return boxes
        return place(boxes, names, self.template)


@dataclass(frozen=True, slots=True)
class _Join:
    """``output(keep) :- left(left_vars), right(right_vars)``, both over distinct
    variables; ``keep`` lists the kept left variables first, then the right ones."""

    output: str
    left: str
    left_vars: tuple[str, ...]
    right: str
    right_vars: tuple[str, ...]
    keep: tuple[str, ...]
    tests: tuple[Test, ...]

    def inputs(self) -> tuple[str, ...]:
        return (self.left, self.right)

    def run(self, relations: Relations, delta: Mapping[str, Factorised]) -> list[Box]:
        """What the new left atoms make with all right ones, and all left with new right."""
        out: list[Box] = []
        left, right = relations.get(self.left), relations.get(self.right)
        new_left, new_right = delta.get(self.left), delta.get(self.right)
        for a, b in ((new_left, right), (left, new_right)):
            if a and b:
                out += join(
                    a.boxes(), self.left_vars, b.boxes(), self.right_vars, self.keep, self.tests
                )
        return out


Step = _Select | _Join


def _tests(body: Body, initial: Relations, index: ObjectIndex) -> list[Test]:
    """The static tests of a body: inequalities and atoms absent from the start."""
    tests: list[Test] = []
    for left, right in body.distinct:
        tests.append(Distinct(*terms_of((left, right), index)))
    for pattern in body.absent:
        atoms = initial.get(pattern.predicate)
        terms = terms_of(pattern.terms, index)
        variables = pattern.variables()
        forbidden = match(atoms.boxes(), terms, {}) if atoms else []
        tests.append(Absent(variables, Factorised.from_boxes(len(variables), forbidden)))
    return tests


def split(
    rule: Rule,
    name: str,
    domains: Domains,
    initial: Relations,
    index: ObjectIndex,
    domain_relation: DomainRelation,
    typed: Typed,
    selects: dict[_SelectKey, str],
) -> list[Step]:
    """The steps that evaluate ``rule``; intermediate relations are named ``name.k``.

    ``domain_relation(variable, objects)`` names a unary relation holding a variable's
    type domain, for variables that occur in no body atom; ``index`` gives the ids of
    the rule's constants. ``typed(predicate, position,
    objects)`` tells whether every atom of the predicate already has an object of
    ``objects`` at ``position``, which makes that type check redundant. A body atom that
    needs no check and keeps all its variables is joined as it is, without a copy.
    """
    body = rule.body
    head_vars = {v for head in rule.heads for v in head.variables()}
    tests = _tests(body, initial, index)
    steps: list[Step] = []
    patterns = list(body.atoms)
    in_atoms = {v for p in patterns for v in p.variables()}
    for variable in body.variables():
        if variable not in in_atoms and (variable in head_vars or _tested(variable, tests)):
            patterns.append(Pattern(domain_relation(variable, domains.get(variable)), (variable,)))
    if not patterns:
        patterns.append(Pattern(domain_relation(None, None), ()))

    relations: list[tuple[str, tuple[str, ...]]] = []
    counter = iter(range(1_000_000))

    def needed(excluding: Sequence[int]) -> set[str]:
        names = fixed()
        for i, (_, variables) in enumerate(relations):
            if i not in excluding:
                names.update(variables)
        return names

    def fixed() -> set[str]:
        """The variables needed whatever is joined next: the heads' and pending tests'."""
        return head_vars.union(*(test.variables for test in tests))

    def take_tests(bound: Set[str]) -> tuple[Test, ...]:
        ready = tuple(t for t in tests if set(t.variables) <= bound)
        for test in ready:
            tests.remove(test)
        return ready

    selected: list[tuple[Pattern, tuple[str, ...], tuple[tuple[str, Bits], ...]]] = []
    for pattern in patterns:
        variables = pattern.variables()
        guards = tuple(
            (v, allowed)
            for v in variables
            if (allowed := domains.get(v)) is not None
            and not typed(pattern.predicate, pattern.terms.index(v), allowed)
        )
        selected.append((pattern, variables, guards))
    for position, (pattern, variables, guards) in enumerate(selected):
        others = {v for j, (p, vs, _) in enumerate(selected) if j != position for v in vs}
        keep = tuple(v for v in variables if v in head_vars or v in others or _tested(v, tests))
        ready = take_tests(set(variables))
        if not guards and not ready and keep == pattern.terms:
            relations.append((pattern.predicate, keep))
            continue
        terms = terms_of(pattern.terms, index)
        shape = (pattern.predicate, _shape(terms, guards, keep))
        output = None if ready else selects.get(shape)
        if output is None:
            output = f"{name}.{next(counter)}"
            steps.append(_Select(output, pattern.predicate, terms, guards, keep, ready))
            if not ready:
                selects[shape] = output
        relations.append((output, keep))

    while len(relations) > 1:
        i, j = _best_pair(relations, fixed())
        (left, left_vars), (right, right_vars) = relations[i], relations[j]
        still = needed((i, j))
        keep = tuple(v for v in left_vars if v in still)
        keep += tuple(v for v in right_vars if v in still and v not in left_vars)
        output = f"{name}.{next(counter)}"
        ready = take_tests(set(left_vars) | set(right_vars))
        steps.append(_Join(output, left, left_vars, right, right_vars, keep, ready))
        relations = [r for k, r in enumerate(relations) if k not in (i, j)]
        relations.append((output, keep))
    ((last, last_vars),) = relations
    for head in rule.heads:
        terms = terms_of(head.terms, index)
        steps.append(_Select(head.predicate, last, last_vars, (), terms, ()))
    return steps


def _shape(
    terms: tuple[Term, ...], guards: tuple[tuple[str, Bits], ...], keep: tuple[str, ...]
) -> _Shape:
    """A selection up to variable names: the same shape selects the same tuples."""
    number = {v: i for i, v in enumerate(dict.fromkeys(t for t in terms if isinstance(t, str)))}
    return (
        tuple(number[t] if isinstance(t, str) else ("=", t) for t in terms),
        tuple((number[v], allowed) for v, allowed in guards),
        tuple(number[v] for v in keep),
    )


def _tested(variable: str, tests: Sequence[Test]) -> bool:
    return any(variable in test.variables for test in tests)


def _best_pair(
    relations: Sequence[tuple[str, tuple[str, ...]]], fixed: Set[str]
) -> tuple[int, int]:
    """Most shared variables first, then fewest variables kept (those in ``fixed`` or in
    a third relation), then source order. Shared counts come from the relations holding
    each variable, so only the pairs that share the most are scored further (rules of
    organic synthesis join some thirty atoms)."""
    holders: dict[str, list[int]] = {}
    for k, (_, variables) in enumerate(relations):
        for variable in variables:
            holders.setdefault(variable, []).append(k)
    shared: dict[tuple[int, int], int] = {}
    for ks in holders.values():
        for x, i in enumerate(ks):
            for j in ks[x + 1 :]:
                shared[i, j] = shared.get((i, j), 0) + 1
    if shared:
        most = max(shared.values())
        pairs = [pair for pair, n in shared.items() if n == most]
    else:
        pairs = [(i, j) for i in range(len(relations)) for j in range(i + 1, len(relations))]

    def kept(pair: tuple[int, int]) -> int:
        variables = set(relations[pair[0]][1]).union(relations[pair[1]][1])
        return sum(1 for v in variables if v in fixed or any(k not in pair for k in holders[v]))

    return min(pairs, key=lambda pair: (kept(pair), pair))


def saturate(
    rules: Sequence[tuple[Rule, Domains]],
    initial: Relations,
    index: ObjectIndex,
    all_objects: Bits,
    typed: Typed,
) -> Relations:
    """All atoms reachable from ``initial`` under ``rules`` (the least fixpoint); each
    rule comes with the type domains of its variables (None: ``all_objects``); ``index``
    gives the ids of the rules' constants; ``typed`` is as for :func:`split`. The result
    also holds the intermediate relations (names starting with ``#``)."""
    reached = Relations()
    delta: dict[str, Factorised] = {}
    for name, relation in initial.items():
        delta[name] = reached.add(name, relation)
    domain_names: dict[Bits | None, str] = {}

    def domain_relation(variable: str | None, objects: Bits | None) -> str:
        """A unary relation of ``objects`` (all objects if None); the 0-ary relation
        holding the empty tuple if ``variable`` is None."""
        key = None if variable is None else all_objects if objects is None else objects
        if key not in domain_names:
            name = f"#domain{len(domain_names)}"
            domain_names[key] = name
            boxes = [()] if key is None else [(key,)]
            delta[name] = reached.add(name, Factorised.from_boxes(len(boxes[0]), boxes))
        return domain_names[key]

    steps: list[Step] = []
    selects: dict[_SelectKey, str] = {}
    for number, (rule, domains) in enumerate(rules):
        steps += split(
            rule, f"#rule{number}", domains, initial, index, domain_relation, typed, selects
        )
    arity = {step.output: len(_width(step)) for step in steps}
    while any(delta.values()):
        gained: dict[str, list[Box]] = {}
        for step in steps:
            if any(delta.get(name) for name in step.inputs()):
                gained.setdefault(step.output, []).extend(step.run(reached, delta))
        delta = {
            name: reached.add(name, Factorised.from_boxes(arity[name], boxes))
            for name, boxes in gained.items()
        }
    return reached


def _width(step: Step) -> tuple[Term, ...]:
    return step.template if isinstance(step, _Select) else step.keep
