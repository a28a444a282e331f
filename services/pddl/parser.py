"""Parsing PDDL domain and problem files into the typed model.

Supported: ``:strips``, ``:typing`` (a type may be used before its declaration, may have
several parents, and a parent that is never declared itself is a child of ``object``;
``object`` may be listed among the types),
``:negative-preconditions``, ``:disjunctive-preconditions``, ``:equality``, quantified
conditions, ``:conditional-effects`` and ``:object-fluents`` (``assign`` effects, ``=``
tests, ``(= (f a) v)`` in ``:init``), ``:constants``, ``either`` types and
``:action-costs`` (numeric functions, a top-level ``(increase (total-cost) N)`` or
``(increase (total-cost) (f ?x))`` effect, numeric values in ``:init``,
``(:metric minimize (total-cost))``) and ``:derived-predicates`` (stratified axioms of
declared predicates, which no action changes and no ``:init`` lists). Everything else
raises
:class:`UnsupportedFeatureError`. Every error names ``file:line:column``.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from services.pddl.axioms import changed_predicates, stratify
from services.pddl.declarations import (
    axiom,
    function_declarations,
    predicate_declarations,
    type_definitions,
)
from services.pddl.errors import (
    PddlSemanticError,
    PddlSyntaxError,
    UnsupportedFeatureError,
)
from services.pddl.formulas import (
    action_effects,
    atom,
    condition,
    equality,
    expect_arity,
    expect_list,
    expect_symbol,
    fluent_term,
    number,
    parameters,
    typed_list,
)
from services.pddl.model import (
    NUMBER,
    ROOT_TYPE,
    TOTAL_COST,
    TRUE,
    Action,
    Condition,
    Cost,
    Domain,
    Effect,
    Equals,
    Fact,
    FluentTerm,
    Problem,
    State,
)
from services.pddl.sexpr import Node, SList, Symbol, read
from services.pddl.vocabulary import Vocabulary, known

SUPPORTED_REQUIREMENTS = frozenset(
    {
        ":strips",
        ":typing",
        ":negative-preconditions",
        ":disjunctive-preconditions",
        ":equality",
        ":existential-preconditions",
        ":universal-preconditions",
        ":quantified-preconditions",
        ":conditional-effects",
        ":object-fluents",
        ":action-costs",
        ":derived-predicates",
        ":adl",
    }
)
_DOMAIN_SECTIONS = (":requirements", ":types", ":constants", ":predicates", ":functions")
_PROBLEM_SECTIONS = (":domain", ":requirements", ":objects", ":init", ":goal", ":metric")
_UNSUPPORTED_SECTIONS = frozenset(
    {
        ":durative-action",
        ":process",
        ":event",
        ":constraints",
        ":length",
    }
)
"""Sections of PDDL 1.2-3.1 (and PDDL+) that are valid but not handled: refused by name."""

_DIRECTIONS = frozenset({"minimize", "maximize"})


def load_domain(path: str | Path) -> Domain:
    path = Path(path)
    return parse_domain(path.read_text(encoding="utf-8"), filename=str(path))


def load_problem(path: str | Path, domain: Domain) -> Problem:
    path = Path(path)
    return parse_problem(path.read_text(encoding="utf-8"), domain, filename=str(path))


# --- shared -----------------------------------------------------------------------------


def _definition(text: str, filename: str, kind: str) -> tuple[Symbol, list[SList]]:
    """Check ``(define (KIND NAME) SECTION...)`` and return the name and sections."""
    root = read(text, filename)
    if root.head() != "define":
        raise PddlSyntaxError("expected '(define ...)'", root.location)
    if len(root.items) < 2:
        raise PddlSyntaxError(f"expected '({kind} NAME)' after 'define'", root.location)
    header = expect_list(root.items[1], f"'({kind} NAME)'")
    if header.head() != kind or len(header.items) != 2:
        raise PddlSyntaxError(f"expected '({kind} NAME)'", header.location)
    name = expect_symbol(header.items[1], f"a {kind} name")
    sections = [expect_list(node, "a section such as '(:init ...)'") for node in root.items[2:]]
    for section in sections:
        keyword = section.head()
        if keyword is None or not keyword.startswith(":"):
            raise PddlSyntaxError("expected a section keyword such as ':init'", section.location)
    return name, sections


def _single_sections(
    sections: list[SList], allowed: tuple[str, ...], repeatable: tuple[str, ...] = ()
) -> tuple[dict[str, SList], list[SList]]:
    """Split sections into the once-only ones (by keyword) and the repeatable ones."""
    single: dict[str, SList] = {}
    repeated: list[SList] = []
    for section in sections:
        keyword = section.head()
        if keyword in repeatable:
            repeated.append(section)
        elif keyword in _UNSUPPORTED_SECTIONS:
            raise UnsupportedFeatureError(f"section {keyword!r} is not supported", section.location)
        elif keyword not in allowed:
            expected = ", ".join((*allowed, *repeatable))
            raise PddlSyntaxError(
                f"unknown section {keyword!r} (expected one of {expected})", section.location
            )
        elif keyword in single:
            raise PddlSyntaxError(f"duplicate section {keyword!r}", section.location)
        else:
            single[keyword] = section
    return single, repeated


def _requirements(section: SList | None) -> tuple[str, ...]:
    if section is None:
        return ()
    result = []
    for node in section.items[1:]:
        symbol = expect_symbol(node, "a requirement")
        if symbol.text not in SUPPORTED_REQUIREMENTS:
            raise UnsupportedFeatureError(
                f"requirement {symbol.text!r} is not supported {known(SUPPORTED_REQUIREMENTS)}",
                symbol.location,
            )
        result.append(symbol.text)
    return tuple(result)


def _typed_objects(
    section: SList | None, vocabulary: Vocabulary, where: str, taken: dict[str, str]
) -> dict[str, str]:
    """Objects or constants: ``a b - t``; a name already in ``taken`` may only recur with
    the same type (problems often repeat the domain's constants)."""
    if section is None:
        return {}
    result: dict[str, str] = {}
    for name, type_symbol in typed_list(section.items[1:], "an object name"):
        if name.text.startswith("?"):
            raise PddlSyntaxError(
                f"expected an object name, found variable {name.text!r}", name.location
            )
        type_name = type_symbol.text if type_symbol else ROOT_TYPE
        if type_symbol:
            vocabulary.check_type(type_name, where, type_symbol.location)
        previous = result.get(name.text, taken.get(name.text))
        if name.text in result or (previous is not None and previous != type_name):
            raise PddlSemanticError(
                f"{name.text!r} is declared twice {where} (as {previous!r} and {type_name!r})",
                name.location,
            )
        result[name.text] = type_name
    return result


# --- domain -----------------------------------------------------------------------------


def parse_domain(text: str, filename: str = "<string>") -> Domain:
    name, sections = _definition(text, filename, "domain")
    single, repeated = _single_sections(sections, _DOMAIN_SECTIONS, (":action", ":derived"))
    action_nodes = [node for node in repeated if node.head() == ":action"]
    requirements = _requirements(single.get(":requirements"))
    types = type_definitions(single.get(":types"))
    try:
        bare = Domain(name.text, requirements, types, {}, {}, {}, {})
    except PddlSemanticError as error:
        raise PddlSemanticError(error.message, single[":types"].location) from None
    constants = _typed_objects(single.get(":constants"), Vocabulary(bare, {}), "in :constants", {})
    vocabulary = Vocabulary(bare, constants)
    predicates = predicate_declarations(single.get(":predicates"), vocabulary)
    every_function = function_declarations(single.get(":functions"), vocabulary)
    functions = {n: f for n, f in every_function.items() if f.value_type != NUMBER}
    numeric = {n: f for n, f in every_function.items() if f.value_type == NUMBER}
    for clash in predicates.keys() & every_function.keys():
        raise PddlSemanticError(
            f"{clash!r} is declared both as a predicate and as a function",
            single[":functions"].location,
        )
    signature = Domain(
        name.text, requirements, types, constants, predicates, functions, {}, numeric
    )
    vocabulary = Vocabulary(signature, constants)
    axiom_nodes = [node for node in repeated if node.head() == ":derived"]
    axioms = tuple(axiom(node, vocabulary) for node in axiom_nodes)
    if axiom_nodes:
        try:
            stratify(axioms)
        except PddlSemanticError as error:
            raise PddlSemanticError(error.message, axiom_nodes[0].location) from None
    derived = {axiom.predicate for axiom in axioms}
    actions: dict[str, Action] = {}
    for node in action_nodes:
        action = _action(node, vocabulary)
        if action.name in actions:
            raise PddlSemanticError(f"duplicate action {action.name!r}", node.items[1].location)
        for changed in changed_predicates(action.effects) & derived:
            raise PddlSemanticError(
                f"action {action.name!r} changes the derived predicate {changed!r}",
                node.items[1].location,
            )
        actions[action.name] = action
    return Domain(
        name.text, requirements, types, constants, predicates, functions, actions, numeric, axioms
    )


def _action(node: SList, vocabulary: Vocabulary) -> Action:
    if len(node.items) < 2:
        raise PddlSyntaxError("expected an action name after ':action'", node.location)
    name = expect_symbol(node.items[1], "an action name")
    where = f"in action {name.text!r}"
    fields: dict[str, Node] = {}
    rest = node.items[2:]
    if len(rest) % 2:
        raise PddlSyntaxError(f"expected ':keyword value' pairs {where}", rest[-1].location)
    for key_node, value in zip(rest[::2], rest[1::2], strict=True):
        key = expect_symbol(key_node, "':parameters', ':precondition' or ':effect'")
        if key.text not in (":parameters", ":precondition", ":effect"):
            raise PddlSyntaxError(f"unknown action field {key.text!r} {where}", key.location)
        if key.text in fields:
            raise PddlSyntaxError(f"duplicate field {key.text!r} {where}", key.location)
        fields[key.text] = value
    params = parameters(fields[":parameters"], vocabulary, where) if ":parameters" in fields else ()
    scope = {p.name: p.type for p in params}
    precondition = TRUE
    if ":precondition" in fields:
        precondition = condition(fields[":precondition"], vocabulary, scope, where)
    changes: tuple[Effect, ...] = ()
    cost: Cost | None = None
    if ":effect" in fields:
        changes, cost = action_effects(fields[":effect"], vocabulary, scope, where)
    return Action(name.text, params, precondition, changes, cost)


# --- problem ----------------------------------------------------------------------------


def parse_problem(text: str, domain: Domain, filename: str = "<string>") -> Problem:
    """Parse a problem over ``domain``; a problem without ``:goal`` gets goal None.

    ``:requirements`` in a problem is checked but not kept (the domain's count).
    """
    name, sections = _definition(text, filename, "problem")
    single, _ = _single_sections(sections, _PROBLEM_SECTIONS)
    _requirements(single.get(":requirements"))
    domain_section = single.get(":domain")
    if domain_section is None:
        raise PddlSyntaxError("missing '(:domain NAME)'", name.location)
    expect_arity(domain_section, 1, "argument")
    domain_name = expect_symbol(domain_section.items[1], "a domain name")
    if domain_name.text != domain.name:
        raise PddlSemanticError(
            f"problem is for domain {domain_name.text!r}, not {domain.name!r}", domain_name.location
        )
    objects = _typed_objects(
        single.get(":objects"), Vocabulary(domain, {}), "in :objects", dict(domain.constants)
    )
    vocabulary = Vocabulary(domain, {**domain.constants, **objects})
    init, numbers = _init(single.get(":init"), vocabulary)
    for fact in init:
        if fact.predicate in domain.derived_predicates():
            raise PddlSemanticError(
                f"derived atom {fact} in :init (axioms decide it)", single[":init"].location
            )
    goal = None
    if ":goal" in single:
        expect_arity(single[":goal"], 1, "argument")
        goal = condition(single[":goal"].items[1], vocabulary, {}, "in the goal")
    metric = _metric(single[":metric"], vocabulary) if ":metric" in single else None
    return Problem(name.text, domain, objects, init, goal, numbers, metric)


def _metric(section: SList, vocabulary: Vocabulary) -> FluentTerm:
    """``(:metric minimize (total-cost))``, the only metric Fast Downward optimises."""
    items = section.items[1:]
    if not items or not isinstance(items[0], Symbol) or items[0].text not in _DIRECTIONS:
        raise PddlSyntaxError("expected '(:metric minimize EXPRESSION)'", section.location)
    if len(items) != 2:
        raise PddlSyntaxError("':metric' takes a direction and an expression", section.location)
    expression = items[1]
    if (
        items[0].text != "minimize"
        or not isinstance(expression, SList)
        or expression.head() != TOTAL_COST
        or len(expression.items) != 1
    ):
        raise UnsupportedFeatureError(
            "only the metric '(:metric minimize (total-cost))' is supported", section.location
        )
    return fluent_term(expression, vocabulary, {}, "in :metric", numeric=True)


def _init(section: SList | None, vocabulary: Vocabulary) -> tuple[State, dict[Fact, int]]:
    """Ground atoms and ``(= (f a...) v)``, and the values of numeric fluents
    ``(= (f a...) N)``; a fluent may be given one value only."""
    if section is None:
        return State(), {}
    facts: list[Fact] = []
    values: dict[tuple[str, tuple[str, ...]], str] = {}
    numbers: dict[Fact, int] = {}
    for node in section.items[1:]:
        node = expect_list(node, "an initial fact")
        if _is_numeric_value(node, vocabulary):
            fluent = fluent_term(
                expect_list(node.items[1], "a function term"), vocabulary, {}, "in :init",
                numeric=True,
            )  # fmt: skip
            numeric = Fact(fluent.function, fluent.args)
            amount = number(expect_symbol(node.items[2], "a number"), "in :init")
            if numbers.get(numeric, amount) != amount:
                raise PddlSemanticError(
                    f"fluent {numeric} is given two values in :init "
                    f"({numbers[numeric]} and {amount})",
                    node.location,
                )
            numbers[numeric] = amount
        elif node.head() == "=":
            match equality(node, vocabulary, {}, "in :init"):
                case Equals(FluentTerm() as fluent, str() as value):
                    pass
                case _:
                    raise PddlSemanticError(
                        "expected '(= (FUNCTION ARGS) VALUE)' in :init", node.location
                    )
            key = (fluent.function, fluent.args)
            if values.get(key, value) != value:
                raise PddlSemanticError(
                    f"fluent ({' '.join(key[:1] + key[1])}) is given two values in :init "
                    f"({values[key]!r} and {value!r})",
                    node.location,
                )
            values[key] = value
            facts.append(Fact(fluent.function, (*fluent.args, value)))
        elif node.head() in ("not", "and", "or", "forall", "exists", "imply", None):
            raise PddlSyntaxError("expected a ground atom or '(= (f a) v)' in :init", node.location)
        else:
            initial = atom(node, vocabulary, {}, "in :init")
            facts.append(Fact(initial.predicate, initial.args))
    return State(facts), numbers


def _is_numeric_value(node: SList, vocabulary: Vocabulary) -> bool:
    """Whether ``node`` is ``(= (f ...) N)`` for a numeric function ``f``."""
    if node.head() != "=" or len(node.items) != 3 or not isinstance(node.items[1], SList):
        return False
    return node.items[1].head() in vocabulary.domain.numeric_functions


# --- a condition on its own -------------------------------------------------------------


def parse_condition(
    text: str, problem: Problem, filename: str = "<goal>", variables: Mapping[str, str] = {}
) -> Condition:
    """Parse one condition (a goal typed by a person or a tool) over ``problem``'s
    objects and its domain's vocabulary; ``variables`` (name -> type) may occur free.
    Errors are located in ``filename``."""
    vocabulary = Vocabulary(problem.domain, problem.all_objects())
    return condition(read(text, filename), vocabulary, variables, "in the goal")
