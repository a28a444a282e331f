"""Writing the model back as PDDL text.

The output is faithful: parsing it gives a model equal to the one written (types, their
order of declaration and every parent, constants, functions, action order and formula
structure are kept). Names are written as stored (lower case); layout is one declaration
or fact per line.
"""

from __future__ import annotations

from collections.abc import Iterable

from services.pddl.model import (
    ROOT_TYPE,
    TOTAL_COST,
    Action,
    Add,
    And,
    Assign,
    Atom,
    Axiom,
    Condition,
    Cost,
    Delete,
    Domain,
    Effect,
    Equals,
    Exists,
    Fact,
    FluentTerm,
    Forall,
    ForallEffect,
    Imply,
    Not,
    Or,
    Parameter,
    Problem,
    Term,
    When,
)

_INDENT = "  "


def write_parameters(params: Iterable[Parameter]) -> str:
    return " ".join(f"{p.name} - {p.type}" for p in params)


def write_term(term: Term | FluentTerm) -> str:
    if isinstance(term, FluentTerm):
        return f"({' '.join((term.function, *term.args))})"
    return term


def write_condition(condition: Condition) -> str:
    match condition:
        case Atom(predicate, args):
            return f"({' '.join((predicate, *args))})"
        case Equals(left, right):
            return f"(= {write_term(left)} {write_term(right)})"
        case Not(body):
            return f"(not {write_condition(body)})"
        case And(parts):
            return f"(and {' '.join(map(write_condition, parts))})" if parts else "(and)"
        case Or(parts):
            return f"(or {' '.join(map(write_condition, parts))})" if parts else "(or)"
        case Imply(antecedent, consequent):
            return f"(imply {write_condition(antecedent)} {write_condition(consequent)})"
        case Exists(params, body):
            return f"(exists ({write_parameters(params)}) {write_condition(body)})"
        case Forall(params, body):
            return f"(forall ({write_parameters(params)}) {write_condition(body)})"
    raise TypeError(f"not a condition: {condition!r}")


def write_effect(effect: Effect) -> str:
    match effect:
        case Add(atom):
            return write_condition(atom)
        case Delete(atom):
            return f"(not {write_condition(atom)})"
        case Assign(fluent, value):
            return f"(assign {write_term(fluent)} {value})"
        case When(condition, effects):
            return f"(when {write_condition(condition)} {write_effects(effects)})"
        case ForallEffect(params, effects):
            return f"(forall ({write_parameters(params)}) {write_effects(effects)})"
    raise TypeError(f"not an effect: {effect!r}")


def write_effects(effects: tuple[Effect, ...]) -> str:
    """One effect as it is, several (or none) as a conjunction."""
    if len(effects) == 1:
        return write_effect(effects[0])
    return f"(and {' '.join(map(write_effect, effects))})" if effects else "(and)"


def write_fact(fact: Fact, functions: Iterable[str] = ()) -> str:
    """A fact as an init entry: ``(= (f a) v)`` if its name is among ``functions``."""
    if fact.predicate in functions:
        *args, value = fact.args
        return f"(= ({' '.join((fact.predicate, *args))}) {value})"
    return str(fact)


def write_cost(cost: Cost) -> str:
    """The cost effect ``(increase (total-cost) AMOUNT)``."""
    amount = str(cost) if isinstance(cost, int) else write_term(cost)
    return f"(increase ({TOTAL_COST}) {amount})"


def _axiom(axiom: Axiom) -> str:
    head = f"({' '.join((axiom.predicate, write_parameters(axiom.params)))})".replace(" )", ")")
    return f"(:derived {head}\n{_INDENT * 2}{write_condition(axiom.body)})"


def _action(action: Action) -> str:
    lines = [f"(:action {action.name}", f":parameters ({write_parameters(action.params)})"]
    lines.append(f":precondition {write_condition(action.precondition)}")
    if action.cost is None:
        lines.append(f":effect {write_effects(action.effects)})")
    else:
        parts = (*map(write_effect, action.effects), write_cost(action.cost))
        lines.append(f":effect (and {' '.join(parts)}))")
    return f"\n{_INDENT * 2}".join(lines)


def write_domain(domain: Domain) -> str:
    sections = [f"(define (domain {domain.name})"]
    if domain.requirements:
        sections.append(f"(:requirements {' '.join(domain.requirements)})")
    types = [
        f"{t.name} - {parent}"
        for t in domain.types.values()
        if t.name != ROOT_TYPE
        for parent in t.parents
    ]
    if types:
        sections.append(_block(":types", types))
    if domain.constants:
        sections.append(_block(":constants", [f"{c} - {t}" for c, t in domain.constants.items()]))
    if domain.predicates:
        predicates = [
            f"({' '.join((p.name, write_parameters(p.params)))})".replace(" )", ")")
            for p in domain.predicates.values()
        ]
        sections.append(_block(":predicates", predicates))
    if domain.functions or domain.numeric_functions:
        functions = [
            f"({' '.join((f.name, write_parameters(f.params)))})".replace(" )", ")")
            + f" - {f.value_type}"
            for f in (*domain.functions.values(), *domain.numeric_functions.values())
        ]
        sections.append(_block(":functions", functions))
    sections += [_axiom(a) for a in domain.axioms]
    sections += [_action(a) for a in domain.actions.values()]
    return f"\n{_INDENT}".join(sections) + ")\n"


def write_problem(problem: Problem) -> str:
    functions = problem.domain.functions.keys()
    sections = [f"(define (problem {problem.name})", f"(:domain {problem.domain.name})"]
    if problem.objects:
        sections.append(_block(":objects", [f"{o} - {t}" for o, t in problem.objects.items()]))
    init = [write_fact(f, functions) for f in sorted(problem.init)]
    init += [f"(= {f} {value})" for f, value in sorted(problem.numbers.items())]
    sections.append(_block(":init", init))
    if problem.goal is not None:
        sections.append(f"(:goal {write_condition(problem.goal)})")
    if problem.metric is not None:
        sections.append(f"(:metric minimize {write_term(problem.metric)})")
    return f"\n{_INDENT}".join(sections) + ")\n"


def _block(keyword: str, lines: list[str]) -> str:
    body = f"\n{_INDENT * 2}".join(lines)
    return f"({keyword}\n{_INDENT * 2}{body})"
