"""The semi-naive fixpoint of relaxed rules: every atom a relaxed plan can reach.

Round by round, each rule is evaluated with one body atom restricted to the atoms that
were new in the previous round and the others ranging over all atoms so far; this finds
every derivation exactly once per new atom and never re-joins old atoms with old atoms.
A rule body is evaluated as a sequence of hash joins that keep only the variables still
needed (by the head, a later atom or a pending test), so variables that do not reach the
head are projected away as soon as their atoms are joined and a rule never materialises
the product of all its parameters.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence, Set

from services.pddl.model import Term, is_variable
from services.pddl.relations import Args, Relations
from services.pddl.relaxation import Body, Pattern, Rule

Domains = Mapping[str, Set[str] | None]
"""Per variable, the objects its types allow; None if any object will do."""


class _Table:
    """Rows of values for ``variables``, a set so duplicates collapse on projection."""

    __slots__ = ("rows", "variables")

    def __init__(self, variables: tuple[str, ...], rows: set[tuple[str, ...]]) -> None:
        self.variables = variables
        self.rows = rows


def _scanner(pattern: Pattern, bound: Set[str], keep: Iterable[str], domains: Domains):
    """A function from a bucket of atoms to the projected values of ``keep`` for the
    atoms that match ``pattern``: constants, repeated variables, and the type domains of
    the variables not in ``bound`` (bound ones were checked when they were bound)."""
    first: dict[str, int] = {}
    checks: list[tuple[int, int]] = []
    for position, term in enumerate(pattern.terms):
        if is_variable(term):
            if term in first:
                checks.append((position, first[term]))
            else:
                first[term] = position
    guards = [
        (first[v], domains[v]) for v in first if v not in bound and domains.get(v) is not None
    ]
    out = tuple(first[v] for v in keep)

    def scan(atoms: Iterable[Args]) -> set[tuple[str, ...]]:
        if not checks and not guards:
            return {tuple(a[p] for p in out) for a in atoms}
        return {
            tuple(a[p] for p in out)
            for a in atoms
            if all(a[p] == a[q] for p, q in checks) and all(a[p] in d for p, d in guards)
        }

    return scan


def _constants(pattern: Pattern) -> tuple[tuple[int, ...], tuple[str, ...]]:
    pairs = [(i, t) for i, t in enumerate(pattern.terms) if not is_variable(t)]
    return tuple(i for i, _ in pairs), tuple(t for _, t in pairs)


def _join(table: _Table, pattern: Pattern, relations: Relations, needed: Set[str], domains):
    variables = pattern.variables()
    shared = [v for v in variables if v in table.variables]
    keep_old = tuple(v for v in table.variables if v in needed)
    keep_new = tuple(v for v in variables if v not in table.variables and v in needed)
    const_positions, const_values = _constants(pattern)
    positions = tuple(pattern.terms.index(v) for v in shared) + const_positions
    index = relations.index(pattern.predicate, positions)
    scan = _scanner(pattern, set(table.variables), keep_new, domains)
    old_at = [table.variables.index(v) for v in keep_old]
    key_at = [table.variables.index(v) for v in shared]
    groups: dict[tuple[str, ...], set[tuple[str, ...]]] = {}
    for row in table.rows:
        key = tuple(row[i] for i in key_at)
        groups.setdefault(key, set()).add(tuple(row[i] for i in old_at))
    rows: set[tuple[str, ...]] = set()
    for key, olds in groups.items():
        bucket = index.get(key + const_values)
        if not bucket:
            continue
        news = scan(bucket)
        if len(news) == 1:
            (new,) = news
            rows.update(old + new for old in olds)
        else:
            rows.update(old + new for old in olds for new in news)
    return _Table(keep_old + keep_new, rows)


def _product(table: _Table, variable: str, objects: Iterable[str]) -> _Table:
    values = tuple(objects)
    return _Table((*table.variables, variable), {r + (o,) for r in table.rows for o in values})


def _tests(body: Body, initial: Relations):
    """The static tests of a body as (variables, predicate-on-a-binding) pairs."""
    tests = []
    for left, right in body.distinct:
        names = tuple(t for t in (left, right) if is_variable(t))
        tests.append(
            (names, lambda b, left=left, right=right: b.get(left, left) != b.get(right, right))
        )
    for pattern in body.absent:
        atoms = initial.atoms(pattern.predicate)
        tests.append(
            (
                pattern.variables(),
                lambda b, p=pattern, atoms=atoms: tuple(b.get(t, t) for t in p.terms) not in atoms,
            )
        )
    return tests


def evaluate(
    rule: Rule,
    start: int | None,
    start_atoms: Iterable[Args],
    relations: Relations,
    initial: Relations,
    domains: Domains,
    all_objects: Iterable[str],
) -> set[Args]:
    """The head atoms of ``rule`` derivable with body atom ``start`` taken from
    ``start_atoms`` (all others from ``relations``); ``start=None`` for a body without
    atoms. Variables in no atom range over their type domain."""
    body = rule.body
    head_variables = set(rule.head.variables())
    remaining = [i for i in range(len(body.atoms)) if i != start]
    tests = _tests(body, initial)

    def needed() -> set[str]:
        names = set(head_variables)
        for i in remaining:
            names.update(body.atoms[i].variables())
        for variables, _ in tests:
            names.update(variables)
        return names

    table = _Table((), {()})
    if start is not None:
        pattern = body.atoms[start]
        const_positions, const_values = _constants(pattern)
        matching = (a for a in start_atoms if tuple(a[p] for p in const_positions) == const_values)
        keep = tuple(v for v in pattern.variables() if v in needed())
        table = _Table(keep, _scanner(pattern, set(), keep, domains)(matching))
    while table.rows and remaining:
        bound = set(table.variables)
        remaining.sort(
            key=lambda i: (
                not bound.intersection(body.atoms[i].variables()),
                len(relations.atoms(body.atoms[i].predicate)),
            )
        )
        table = _join(table, body.atoms[remaining.pop(0)], relations, needed(), domains)
        table = _filter(table, tests)
    for variable in needed():
        if variable not in table.variables:
            domain = domains.get(variable)
            table = _product(table, variable, all_objects if domain is None else domain)
    table = _filter(table, tests)
    return _project(table, rule.head.terms)


def _filter(table: _Table, tests: list) -> _Table:
    """Apply (and drop from ``tests``) every test whose variables are all bound."""
    ready = [t for t in tests if set(t[0]) <= set(table.variables)]
    if not ready:
        return table
    for test in ready:
        tests.remove(test)
    names = table.variables
    rows = {
        row
        for row in table.rows
        if all(check(dict(zip(names, row, strict=True))) for _, check in ready)
    }
    return _Table(names, rows)


def _project(table: _Table, terms: tuple[Term, ...]) -> set[Args]:
    at = {v: i for i, v in enumerate(table.variables)}
    template = [(at[t], None) if is_variable(t) else (None, t) for t in terms]
    return {tuple(row[i] if i is not None else c for i, c in template) for row in table.rows}


def saturate(
    rules: Sequence[tuple[Rule, Domains]], initial: Relations, all_objects: Sequence[str]
) -> Relations:
    """All atoms reachable from ``initial`` under ``rules`` (the least fixpoint); each
    rule comes with the type domains of its variables."""
    reached = Relations()
    delta: dict[str, set[Args]] = {}
    for predicate in initial.predicates():
        delta[predicate] = reached.add(predicate, initial.atoms(predicate))
    pending: dict[str, set[Args]] = {}

    def derive(rule: Rule, domains: Domains, start: int | None, atoms: Iterable[Args]) -> None:
        heads = evaluate(rule, start, atoms, reached, initial, domains, all_objects)
        known = reached.atoms(rule.head.predicate)
        pending.setdefault(rule.head.predicate, set()).update(h for h in heads if h not in known)

    for rule, domains in rules:
        if not rule.body.atoms:
            derive(rule, domains, None, ())
    while True:
        for rule, domains in rules:
            for position, pattern in enumerate(rule.body.atoms):
                if delta.get(pattern.predicate):
                    derive(rule, domains, position, delta[pattern.predicate])
        delta = {p: reached.add(p, atoms) for p, atoms in pending.items()}
        pending = {}
        if not any(delta.values()):
            return reached
