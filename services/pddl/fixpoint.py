"""The semi-naive fixpoint of relaxed rules: every atom a relaxed plan can reach.

Each rule is first split into a chain of steps with at most two inputs (after the
rule-splitting of Helmert's "Concise finite-domain representations for PDDL planning
tasks", 2009): a *select* reads one body atom, checking its constants, repeated
variables and variable types; a *join* combines two intermediate relations on their
shared variables and keeps only the variables that a later step, a pending test or the
head still needs; the last step *emits* the head atom. The two inputs to join next are
chosen greedily (most shared variables, then fewest variables kept), so a variable that
does not reach the head is projected away as soon as its atoms are joined, and a rule
never materialises the product of all its parameters. Intermediate relations are stored
like atoms (under names starting with ``#``), so each intermediate tuple is derived once.

Evaluation is semi-naive: in each round, a step combines what its inputs gained in the
previous round with everything they hold; the fixpoint is reached when a round adds
nothing.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence, Set
from dataclasses import dataclass

from services.pddl.model import Term, is_variable
from services.pddl.relations import Args, Relations
from services.pddl.relaxation import Body, Pattern, Rule

Domains = Mapping[str, Set[str] | None]
"""Per variable, the objects its types allow; None if any object will do."""

Test = tuple[tuple[str, ...], Callable[[Mapping[str, str]], bool]]


@dataclass(frozen=True, slots=True)
class _Select:
    """``output(template) :- source(pattern)``, variables in ``guards`` type-checked."""

    output: str
    source: str
    pattern: tuple[Term, ...]
    guards: tuple[tuple[str, Set[str]], ...]
    template: tuple[Term, ...]
    tests: tuple[Test, ...]

    def inputs(self) -> tuple[str, ...]:
        return (self.source,)

    def run(self, relations: Relations, delta: Mapping[str, Set[Args]]) -> Iterable[Args]:
        atoms = delta.get(self.source)
        if not atoms:
            return ()
        return _select(atoms, self.pattern, self.guards, self.template, self.tests)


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

    def run(self, relations: Relations, delta: Mapping[str, Set[Args]]) -> Iterable[Args]:
        out: set[Args] = set()
        for new_side in ("left", "right"):
            new_name = self.left if new_side == "left" else self.right
            if delta.get(new_name):
                out |= self._combine(relations, delta[new_name], new_side)
        return out

    def _combine(self, relations: Relations, new: Set[Args], new_side: str) -> set[Args]:
        """Join the ``new`` atoms of one side with everything the other side holds."""
        if new_side == "left":
            mine, theirs, other = self.left_vars, self.right_vars, self.right
        else:
            mine, theirs, other = self.right_vars, self.left_vars, self.left
        shared = [v for v in mine if v in theirs]
        key_mine = [mine.index(v) for v in shared]
        index = relations.index(other, tuple(theirs.index(v) for v in shared))
        kept_mine = [v for v in self.keep if v in mine]
        kept_theirs = [v for v in self.keep if v not in mine]
        keep_mine = [mine.index(v) for v in kept_mine]
        keep_theirs = [theirs.index(v) for v in kept_theirs]
        concatenated = kept_mine + kept_theirs
        groups: dict[Args, set[Args]] = {}
        for args in new:
            key = tuple(args[i] for i in key_mine)
            groups.setdefault(key, set()).add(tuple(args[i] for i in keep_mine))
        out: set[Args] = set()
        for key, mine_parts in groups.items():
            bucket = index.get(key)
            if not bucket:
                continue
            their_parts = {tuple(args[i] for i in keep_theirs) for args in bucket}
            out.update(m + t for m in mine_parts for t in their_parts)
        if concatenated != list(self.keep):
            order = [concatenated.index(v) for v in self.keep]
            out = {tuple(args[i] for i in order) for args in out}
        if self.tests:
            out = {args for args in out if _passes(self.keep, args, self.tests)}
        return out


Step = _Select | _Join


def _select(atoms, pattern, guards, template, tests) -> set[Args]:
    first: dict[str, int] = {}
    constants: list[tuple[int, str]] = []
    repeats: list[tuple[int, int]] = []
    for position, term in enumerate(pattern):
        if not is_variable(term):
            constants.append((position, term))
        elif term in first:
            repeats.append((position, first[term]))
        else:
            first[term] = position
    guard_at = [(first[v], allowed) for v, allowed in guards]
    out_at = [(first[t], None) if is_variable(t) else (None, t) for t in template]
    for p, c in constants:
        atoms = [args for args in atoms if args[p] == c]
    for p, q in repeats:
        atoms = [args for args in atoms if args[p] == args[q]]
    for p, allowed in guard_at:
        atoms = [args for args in atoms if args[p] in allowed]
    if all(c is None for _, c in out_at):
        positions = [i for i, _ in out_at]
        result = {tuple(args[i] for i in positions) for args in atoms}
    else:
        result = {tuple(args[i] if i is not None else c for i, c in out_at) for args in atoms}
    if tests:
        names = tuple(t for t in template if is_variable(t))
        result = {args for args in result if _passes(names, args, tests)}
    return result


def _passes(variables: Sequence[str], args: Args, tests: Sequence[Test]) -> bool:
    binding = dict(zip(variables, args, strict=True))
    return all(check(binding) for _, check in tests)


def _tests(body: Body, initial: Relations) -> list[Test]:
    """The static tests of a body: inequalities and atoms absent from the start."""
    tests: list[Test] = []
    for left, right in body.distinct:
        names = tuple(t for t in (left, right) if is_variable(t))
        tests.append((names, lambda b, x=left, y=right: b.get(x, x) != b.get(y, y)))
    for pattern in body.absent:
        atoms = initial.atoms(pattern.predicate)
        terms = pattern.terms
        tests.append(
            (
                pattern.variables(),
                lambda b, t=terms, a=atoms: tuple(b.get(x, x) for x in t) not in a,
            )
        )
    return tests


def split(rule, name, domains, initial, domain_relation, typed, selects) -> list[Step]:
    """The steps that evaluate ``rule``; intermediate relations are named ``name.k``.

    ``domain_relation(variable, objects)`` names a unary relation holding a variable's
    type domain, for variables that occur in no body atom. ``typed(predicate, position,
    objects)`` tells whether every atom of the predicate already has an object of
    ``objects`` at ``position``, which makes that type check redundant. A body atom that
    needs no check and keeps all its variables is joined as it is, without a copy.
    """
    body = rule.body
    head_vars = set(rule.head.variables())
    tests = _tests(body, initial)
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
        for variables, _ in tests:
            names.update(variables)
        return names

    def take_tests(bound: Set[str]) -> tuple[Test, ...]:
        ready = tuple(t for t in tests if set(t[0]) <= bound)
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
        shape = (pattern.predicate, _shape(pattern.terms, guards, keep))
        output = None if ready else selects.get(shape)
        if output is None:
            output = f"{name}.{next(counter)}"
            steps.append(_Select(output, pattern.predicate, pattern.terms, guards, keep, ready))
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
    steps.append(_Select(rule.head.predicate, last, last_vars, (), rule.head.terms, ()))
    return steps


def _shape(terms, guards, keep) -> tuple:
    """A selection up to variable names: the same shape selects the same tuples."""
    number = {v: i for i, v in enumerate(dict.fromkeys(t for t in terms if is_variable(t)))}
    return (
        tuple(number.get(t, t) if is_variable(t) else ("=", t) for t in terms),
        tuple((number[v], allowed) for v, allowed in guards),
        tuple(number[v] for v in keep),
    )


def _tested(variable: str, tests: Sequence[Test]) -> bool:
    return any(variable in variables for variables, _ in tests)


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
    all_objects: Sequence[str],
    typed: Callable[[str, int, Set[str]], bool],
) -> Relations:
    """All atoms reachable from ``initial`` under ``rules`` (the least fixpoint); each
    rule comes with the type domains of its variables; ``typed`` is as for
    :func:`split`. The result also holds the intermediate relations (names starting
    with ``#``)."""
    reached = Relations()
    delta: dict[str, set[Args]] = {}
    for predicate in initial.predicates():
        delta[predicate] = reached.add(predicate, initial.atoms(predicate))
    domain_names: dict[frozenset[str] | None, str] = {}

    def domain_relation(variable: str | None, objects: Set[str] | None) -> str:
        """A unary relation of ``objects`` (all objects if None); the 0-ary relation
        holding the empty tuple if ``variable`` is None."""
        key = None if variable is None else frozenset(all_objects if objects is None else objects)
        if key not in domain_names:
            name = f"#domain{len(domain_names)}"
            domain_names[key] = name
            atoms = [()] if key is None else [(o,) for o in sorted(key)]
            delta[name] = reached.add(name, atoms)
        return domain_names[key]

    steps: list[Step] = []
    selects: dict[tuple, str] = {}
    for number, (rule, domains) in enumerate(rules):
        steps += split(rule, f"#rule{number}", domains, initial, domain_relation, typed, selects)
    while any(delta.values()):
        gained: dict[str, set[Args]] = {}
        for step in steps:
            if any(delta.get(name) for name in step.inputs()):
                gained.setdefault(step.output, set()).update(step.run(reached, delta))
        delta = {name: reached.add(name, atoms) for name, atoms in gained.items()}
    return reached
