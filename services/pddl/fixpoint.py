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
the steps work on its boxes without expanding them: a select intersects a box's sets
with the pattern's constants and types, a join pairs the boxes of its two sides whose sets
of every shared variable intersect and keeps the intersection, and a variable that only
one side binds stays a whole set. A static test cuts a box into the few boxes that avoid
the forbidden values (an inequality of two variables costs one box per common value).

Evaluation is semi-naive: in each round, a step combines what its inputs gained in the
previous round with everything they hold; the fixpoint is reached when a round adds
nothing.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence, Set
from dataclasses import dataclass

from services.pddl.factorised import Box, Factorised
from services.pddl.model import is_variable
from services.pddl.objectsets import Bits, ObjectIndex, members
from services.pddl.relations import Relations
from services.pddl.relaxation import Body, Pattern, Rule

Domains = Mapping[str, Bits | None]
"""Per variable, the objects its types allow; None if any object will do."""

Term = str | int
"""A variable name, or the id of an object."""

_PAIRS_BY_INDEX = 1024
"""Above this many box pairs, a join looks up the boxes of one side by a shared value."""


@dataclass(frozen=True, slots=True)
class _Distinct:
    """The values of two terms differ; at least one of them is a variable."""

    left: Term
    right: Term

    @property
    def variables(self) -> tuple[str, ...]:
        return tuple(t for t in (self.left, self.right) if isinstance(t, str))

    def cut(self, box: Box, names: Sequence[str]) -> list[Box]:
        """The tuples of ``box`` (over ``names``) with distinct values, as boxes."""
        if isinstance(self.right, int) or isinstance(self.left, int):
            variable, constant = (
                (self.left, self.right) if isinstance(self.right, int) else (self.right, self.left)
            )
            i = names.index(variable)
            kept = box[i] & ~(1 << constant)
            return [_with(box, {i: kept})] if kept else []
        i, j = names.index(self.left), names.index(self.right)
        common = box[i] & box[j]
        if not common:
            return [box]
        pieces = [_with(box, {i: box[i] ^ common}), _with(box, {i: common, j: box[j] ^ common})]
        pieces += [_with(box, {i: 1 << c, j: common ^ (1 << c)}) for c in members(common)]
        return [piece for piece in pieces if all(piece)]


@dataclass(frozen=True, slots=True)
class _Absent:
    """The values of ``variables`` form none of the tuples of the ``forbidden`` boxes (an
    atom of a static predicate, matched against its initial atoms)."""

    variables: tuple[str, ...]
    forbidden: tuple[Box, ...]

    def cut(self, box: Box, names: Sequence[str]) -> list[Box]:
        positions = [names.index(v) for v in self.variables]
        pieces = [box]
        for forbidden in self.forbidden:
            pieces = [rest for piece in pieces for rest in _subtract(piece, positions, forbidden)]
        return pieces


Test = _Distinct | _Absent


def _with(box: Box, changes: Mapping[int, Bits]) -> Box:
    return tuple(changes.get(i, objects) for i, objects in enumerate(box))


def _subtract(box: Box, positions: Sequence[int], forbidden: Box) -> list[Box]:
    """``box`` minus the tuples whose values at ``positions`` lie in ``forbidden``, as
    disjoint boxes: one per position, for the values outside it."""
    if any(not box[p] & objects for p, objects in zip(positions, forbidden, strict=True)):
        return [box]
    pieces = []
    current = list(box)
    for p, objects in zip(positions, forbidden, strict=True):
        outside = current[p] & ~objects
        if outside:
            pieces.append((*current[:p], outside, *current[p + 1 :]))
        current[p] &= objects
    return pieces


def _cut(boxes: Iterable[Box], names: Sequence[str], tests: Sequence[Test]) -> list[Box]:
    boxes = list(boxes)
    for test in tests:
        boxes = [piece for box in boxes for piece in test.cut(box, names)]
    return boxes


def match_boxes(
    boxes: Iterable[Box], terms: Sequence[Term], allowed: Mapping[str, Bits]
) -> list[Box]:
    """The boxes of an atom pattern's matches, over its distinct variables in order of
    first occurrence: a constant's set must hold it, a repeated variable takes the
    intersection of its sets, and a variable in ``allowed`` is cut down to those objects."""
    variables = list(dict.fromkeys(t for t in terms if isinstance(t, str)))
    at = [[i for i, t in enumerate(terms) if t == v] for v in variables]
    constants = [(i, t) for i, t in enumerate(terms) if isinstance(t, int)]
    cuts = [allowed.get(v) for v in variables]
    out = []
    for box in boxes:
        if any(not box[i] >> c & 1 for i, c in constants):
            continue
        dims = []
        for positions, cut in zip(at, cuts, strict=True):
            objects = box[positions[0]]
            for p in positions[1:]:
                objects &= box[p]
            if cut is not None:
                objects &= cut
            if not objects:
                break
            dims.append(objects)
        else:
            out.append(tuple(dims))
    return out


def _place(boxes: Iterable[Box], names: Sequence[str], template: Sequence[Term]) -> list[Box]:
    """Boxes over ``template``: a variable's set, a constant's singleton; a variable that
    occurs twice takes one value at a time (the diagonal is no product)."""
    where = [names.index(t) if isinstance(t, str) else None for t in template]
    repeated = [
        [k for k, t in enumerate(template) if t == v]
        for v in dict.fromkeys(t for t in template if isinstance(t, str))
        if template.count(v) > 1
    ]
    out = []
    for box in boxes:
        placed = [box[w] if w is not None else 1 << t for w, t in zip(where, template, strict=True)]
        pending = [placed]
        for positions in repeated:
            pending = [
                [1 << c if k in positions else objects for k, objects in enumerate(p)]
                for p in pending
                for c in members(p[positions[0]])
            ]
        out += map(tuple, pending)
    return out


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
        boxes = _cut(match_boxes(new.boxes(), self.pattern, dict(self.guards)), names, self.tests)
        if list(self.template) == names:
            return boxes
        return _place(boxes, names, self.template)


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
        out: list[Box] = []
        new_left, new_right = delta.get(self.left), delta.get(self.right)
        if new_left:
            right = relations.get(self.right)
            if right:
                out += self._combine(new_left.boxes(), right.boxes())
        if new_right:
            left = relations.get(self.left)
            if left:
                out += self._combine(left.boxes(), new_right.boxes())
        return out

    def _combine(self, left: Sequence[Box], right: Sequence[Box]) -> list[Box]:
        """Pairs of boxes whose sets of each shared variable intersect, over ``keep``."""
        shared = [v for v in self.left_vars if v in self.right_vars]
        left_cols = [self.left_vars.index(v) for v in shared]
        left_cols += [self.left_vars.index(v) for v in self.keep if v in self.left_vars]
        left_cols = list(dict.fromkeys(left_cols))
        right_cols = [self.right_vars.index(v) for v in shared]
        right_cols += [self.right_vars.index(v) for v in self.keep if v not in self.left_vars]
        # Project first: boxes that differ only in dropped variables pair up once.
        left = list(dict.fromkeys(tuple(box[c] for c in left_cols) for box in left))
        right = list(dict.fromkeys(tuple(box[c] for c in right_cols) for box in right))
        width = len(shared)
        out = []
        for a, b in _pairs(left, right, width):
            common = tuple(x & y for x, y in zip(a[:width], b[:width], strict=True))
            if all(common):
                out.append((*common, *a[width:], *b[width:]))
        names = [*shared, *(self.left_vars[c] for c in left_cols[width:])]
        names += [self.right_vars[c] for c in right_cols[width:]]
        boxes = _cut(out, names, self.tests)
        if names == list(self.keep):
            return boxes
        order = [names.index(v) for v in self.keep]
        return [tuple(box[i] for i in order) for box in boxes]


def _pairs(left: Sequence[Box], right: Sequence[Box], width: int) -> Iterable[tuple[Box, Box]]:
    """Candidate pairs of boxes: all of them, or, for large sides joined on a variable,
    the pairs whose first shared sets could intersect (looked up by value for the boxes
    whose set there is a single object)."""
    if width == 0 or len(left) * len(right) <= _PAIRS_BY_INDEX:
        return ((a, b) for a in left for b in right)
    probes, indexed, swapped = (
        (left, right, False) if len(left) <= len(right) else (right, left, True)
    )
    single: dict[int, list[Box]] = {}
    wide: list[Box] = []
    for box in indexed:
        if box[0].bit_count() == 1:
            single.setdefault(box[0].bit_length() - 1, []).append(box)
        else:
            wide.append(box)
    pairs = []
    for probe in probes:
        objects = probe[0]
        if objects.bit_count() <= len(single):
            found = [b for c in members(objects) for b in single.get(c, ())]
        else:
            found = [b for c, bs in single.items() if objects >> c & 1 for b in bs]
        found += [b for b in wide if objects & b[0]]
        pairs += [(b, probe) if swapped else (probe, b) for b in found]
    return pairs


Step = _Select | _Join


def _tests(body: Body, initial: Relations, index: ObjectIndex) -> list[Test]:
    """The static tests of a body: inequalities and atoms absent from the start."""
    tests: list[Test] = []
    for left, right in body.distinct:
        tests.append(_Distinct(*_terms((left, right), index)))
    for pattern in body.absent:
        atoms = initial.get(pattern.predicate)
        terms = _terms(pattern.terms, index)
        forbidden = match_boxes(atoms.boxes(), terms, {}) if atoms else []
        tests.append(_Absent(pattern.variables(), tuple(forbidden)))
    return tests


def _terms(terms: Iterable[str], index: ObjectIndex) -> tuple[Term, ...]:
    return tuple(t if is_variable(t) else index.id(t) for t in terms)


def split(rule, name, domains, initial, index, domain_relation, typed, selects) -> list[Step]:
    """The steps that evaluate ``rule``; intermediate relations are named ``name.k``.

    ``domain_relation(variable, objects)`` names a unary relation holding a variable's
    type domain, for variables that occur in no body atom; ``index`` gives the ids of
    the rule's constants. ``typed(predicate, position,
    objects)`` tells whether every atom of the predicate already has an object of
    ``objects`` at ``position``, which makes that type check redundant. A body atom that
    needs no check and keeps all its variables is joined as it is, without a copy.
    """
    body = rule.body
    head_vars = set(rule.head.variables())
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
        names = set(head_vars)
        for i, (_, variables) in enumerate(relations):
            if i not in excluding:
                names.update(variables)
        for test in tests:
            names.update(test.variables)
        return names

    def take_tests(bound: Set[str]) -> tuple[Test, ...]:
        ready = tuple(t for t in tests if set(t.variables) <= bound)
        for test in ready:
            tests.remove(test)
        return ready

    selected = []
    for pattern in patterns:
        variables = pattern.variables()
        guards = tuple(
            (v, domains[v])
            for v in variables
            if domains.get(v) is not None
            and not typed(pattern.predicate, pattern.terms.index(v), domains[v])
        )
        selected.append((pattern, variables, guards))
    for position, (pattern, variables, guards) in enumerate(selected):
        others = {v for j, (p, vs, _) in enumerate(selected) if j != position for v in vs}
        keep = tuple(v for v in variables if v in head_vars or v in others or _tested(v, tests))
        ready = take_tests(set(variables))
        if not guards and not ready and keep == pattern.terms:
            relations.append((pattern.predicate, keep))
            continue
        terms = _terms(pattern.terms, index)
        shape = (pattern.predicate, _shape(terms, guards, keep))
        output = None if ready else selects.get(shape)
        if output is None:
            output = f"{name}.{next(counter)}"
            steps.append(_Select(output, pattern.predicate, terms, guards, keep, ready))
            if not ready:
                selects[shape] = output
        relations.append((output, keep))

    while len(relations) > 1:
        i, j = _best_pair(relations, needed)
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
    head = _terms(rule.head.terms, index)
    steps.append(_Select(rule.head.predicate, last, last_vars, (), head, ()))
    return steps


def _shape(terms, guards, keep) -> tuple:
    """A selection up to variable names: the same shape selects the same tuples."""
    number = {v: i for i, v in enumerate(dict.fromkeys(t for t in terms if isinstance(t, str)))}
    return (
        tuple(number.get(t, t) if isinstance(t, str) else ("=", t) for t in terms),
        tuple((number[v], allowed) for v, allowed in guards),
        tuple(number[v] for v in keep),
    )


def _tested(variable: str, tests: Sequence[Test]) -> bool:
    return any(variable in test.variables for test in tests)


def _best_pair(relations, needed) -> tuple[int, int]:
    """Most shared variables first, then fewest variables kept, then source order."""
    best = None
    for i in range(len(relations)):
        for j in range(i + 1, len(relations)):
            a, b = set(relations[i][1]), set(relations[j][1])
            kept = len((a | b) & needed((i, j)))
            score = (-len(a & b), kept, i, j)
            if best is None or score < best:
                best = score
    return best[2], best[3]


def saturate(
    rules: Sequence[tuple[Rule, Domains]],
    initial: Relations,
    index: ObjectIndex,
    all_objects: Bits,
    typed: Callable[[str, int, Bits], bool],
) -> Relations:
    """All atoms reachable from ``initial`` under ``rules`` (the least fixpoint); each
    rule comes with the type domains of its variables (None: ``all_objects``); ``index``
    gives the ids of the rules' constants; ``typed`` is as for :func:`split`. The result
    also holds the intermediate relations (names starting with ``#``)."""
    reached = Relations()
    delta: dict[str, Factorised] = {}
    for name in initial.names():
        delta[name] = reached.add(name, initial.get(name))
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
    selects: dict[tuple, str] = {}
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
