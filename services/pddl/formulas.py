"""Parsing conditions and effects from s-expressions, with every check located.

A formula is read in a scope: the :class:`Vocabulary` of the domain (and problem) plus
the variables bound around it (action parameters, quantifiers). Each rule of the grammar
is one function here; they return model objects and raise on the first fault.
"""

from __future__ import annotations

from collections.abc import Mapping

from services.pddl.errors import (
    Location,
    PddlSemanticError,
    PddlSyntaxError,
    UnsupportedFeatureError,
)
from services.pddl.model import (
    ROOT_TYPE,
    TOTAL_COST,
    Add,
    And,
    Assign,
    Atom,
    Condition,
    Cost,
    Delete,
    Effect,
    Equals,
    Exists,
    FluentTerm,
    Forall,
    ForallEffect,
    Imply,
    Not,
    Or,
    Parameter,
    Term,
    When,
    either_type,
)
from services.pddl.sexpr import Node, SList, Symbol
from services.pddl.vocabulary import Vocabulary

_NUMERIC_EFFECTS = frozenset({"decrease", "scale-up", "scale-down"})
_ARITHMETIC = frozenset({"+", "-", "*", "/"})
NUMERIC_COMPARISONS = frozenset({"<", "<=", ">", ">="})


# --- structural helpers -----------------------------------------------------------------


def expect_list(node: Node, what: str) -> SList:
    if not isinstance(node, SList):
        raise PddlSyntaxError(f"expected {what} in parentheses, found {node.text!r}", node.location)
    return node


def expect_symbol(node: Node, what: str) -> Symbol:
    if not isinstance(node, Symbol):
        raise PddlSyntaxError(f"expected {what}, found a list", node.location)
    return node


def expect_arity(node: SList, count: int, what: str) -> None:
    found = len(node.items) - 1
    if found != count:
        raise PddlSyntaxError(f"'{node.head()}' takes {count} {what}, found {found}", node.location)


def typed_list(
    items: tuple[Node, ...], what: str, *, either: bool = True
) -> list[tuple[Symbol, Symbol | None]]:
    """Read ``a b - t c`` as ``[(a, t), (b, t), (c, None)]``; None means untyped. A type
    ``(either t u)`` comes back as a symbol spelled :func:`either_type` at the list's
    location, unless ``either`` is False (the parents in ``:types``)."""
    result: list[tuple[Symbol, Symbol | None]] = []
    pending: list[Symbol] = []
    index = 0
    while index < len(items):
        symbol = expect_symbol(items[index], what)
        if symbol.text != "-":
            pending.append(symbol)
            index += 1
            continue
        if index + 1 >= len(items):
            raise PddlSyntaxError("'-' must be followed by a type", symbol.location)
        type_node = items[index + 1]
        if isinstance(type_node, SList):
            type_node = either_symbol(type_node, allowed=either)
        if not pending:
            raise PddlSyntaxError(
                f"type {type_node.text!r} has nothing to apply to", symbol.location
            )
        result.extend((name, type_node) for name in pending)
        pending = []
        index += 2
    result.extend((name, None) for name in pending)
    return result


def either_symbol(node: SList, *, allowed: bool = True) -> Symbol:
    """``(either t u ...)`` as one symbol naming the union type (see
    :func:`~services.pddl.model.either_type`)."""
    if node.head() != "either":
        raise PddlSyntaxError("expected a type name or '(either TYPE...)' after '-'", node.location)
    if not allowed:
        raise UnsupportedFeatureError(
            "'either' is not supported as the parent of a type", node.location
        )
    members = [expect_symbol(item, "a type name in 'either'") for item in node.items[1:]]
    if not members:
        raise PddlSyntaxError("'(either)' names no type", node.location)
    return Symbol(either_type(m.text for m in members), node.location)


def parameters(
    node: Node, vocabulary: Vocabulary, where: str, *, variables: bool = True, distinct: bool = True
) -> tuple[Parameter, ...]:
    """A parenthesised typed list of variables; types must be declared, and names unique
    if ``distinct`` (those of actions, quantifiers and axioms bind; a predicate's or a
    function's declaration may repeat a name)."""
    entries = typed_list(expect_list(node, "a parameter list").items, "a parameter")
    seen: set[str] = set()
    result = []
    for name, type_symbol in entries:
        if variables and not name.text.startswith("?"):
            raise PddlSyntaxError(
                f"expected a variable such as '?x', found {name.text!r}", name.location
            )
        if distinct and name.text in seen:
            raise PddlSemanticError(f"duplicate parameter {name.text!r} {where}", name.location)
        seen.add(name.text)
        type_name = type_symbol.text if type_symbol else ROOT_TYPE
        if type_symbol:
            vocabulary.check_type(type_name, where, type_symbol.location)
        result.append(Parameter(name.text, type_name))
    return tuple(result)


def bind(variables: Mapping[str, str], params: tuple[Parameter, ...]) -> dict[str, str]:
    """The scope inside a quantifier: inner bindings shadow outer ones."""
    return {**variables, **{p.name: p.type for p in params}}


# --- terms and atoms --------------------------------------------------------------------


def term(node: Node, vocabulary: Vocabulary, variables: Mapping[str, str], where: str) -> Term:
    if isinstance(node, SList):
        raise UnsupportedFeatureError(
            f"a function term is only allowed on a side of '=' {where}", node.location
        )
    vocabulary.check_term(node.text, None, variables, where, node.location)
    return node.text


def _arguments(node: SList, where: str) -> tuple[tuple[str, ...], list[Location]]:
    """The argument names of ``(head arg ...)`` and the locations: head first, then args."""
    symbols = []
    for item in node.items[1:]:
        if isinstance(item, SList):
            raise UnsupportedFeatureError(
                f"a function term is only allowed on a side of '=' {where}", item.location
            )
        symbols.append(item)
    return tuple(s.text for s in symbols), [node.location, *(s.location for s in symbols)]


def atom(node: Node, vocabulary: Vocabulary, variables: Mapping[str, str], where: str) -> Atom:
    node = expect_list(node, "an atom")
    head = expect_symbol(node.items[0], "a predicate name") if node.items else None
    if head is None:
        raise PddlSyntaxError("empty atom '()'", node.location)
    args, locations = _arguments(node, where)
    vocabulary.check_atom(head.text, args, variables, where, locations)
    return Atom(head.text, args)


def fluent_term(
    node: SList,
    vocabulary: Vocabulary,
    variables: Mapping[str, str],
    where: str,
    *,
    numeric: bool = False,
) -> FluentTerm:
    """``(f a ...)`` of an object-valued function, or with ``numeric`` of a numeric one."""
    if not node.items:
        raise PddlSyntaxError("empty function term '()'", node.location)
    head = expect_symbol(node.items[0], "a function name")
    args, locations = _arguments(node, where)
    vocabulary.check_fluent(head.text, args, variables, where, locations, numeric=numeric)
    return FluentTerm(head.text, args)


def number(symbol: Symbol, where: str) -> int:
    """A non-negative integer such as ``5`` or ``5.0`` (Fast Downward's costs are
    integers; a fraction or a negative number is refused)."""
    try:
        value = float(symbol.text)
    except ValueError:
        message = f"expected a number, found {symbol.text!r} {where}"
        raise PddlSyntaxError(message, symbol.location) from None
    if not value.is_integer():
        raise UnsupportedFeatureError(
            f"fractional number {symbol.text!r} is not supported {where} (costs are integers)",
            symbol.location,
        )
    if value < 0:
        raise PddlSemanticError(
            f"negative number {symbol.text!r} {where} (costs are non-negative)", symbol.location
        )
    return int(value)


def equality(
    node: SList, vocabulary: Vocabulary, variables: Mapping[str, str], where: str
) -> Equals:
    """``(= a b)``. A fluent side is always moved to the left, so consumers only look
    there; comparing two fluents is not supported."""
    expect_arity(node, 2, "arguments")
    left_node, right_node = node.items[1:]
    if isinstance(right_node, SList):
        left_node, right_node = right_node, left_node
    if isinstance(right_node, SList):
        raise UnsupportedFeatureError(
            "comparing two function terms is not supported", node.location
        )
    right = right_node.text
    if isinstance(left_node, Symbol):
        return Equals(
            term(left_node, vocabulary, variables, where),
            term(right_node, vocabulary, variables, where),
        )
    left = fluent_term(left_node, vocabulary, variables, where)
    value_type = vocabulary.domain.functions[left.function].value_type
    vocabulary.check_term(right, value_type, variables, where, right_node.location)
    return Equals(left, right)


# --- conditions -------------------------------------------------------------------------


def condition(
    node: Node, vocabulary: Vocabulary, variables: Mapping[str, str], where: str
) -> Condition:
    node = expect_list(node, "a condition")
    head = node.head()
    rest = node.items[1:]
    match head:
        case "and":
            return And(tuple(condition(n, vocabulary, variables, where) for n in rest))
        case "or":
            return Or(tuple(condition(n, vocabulary, variables, where) for n in rest))
        case "not":
            expect_arity(node, 1, "argument")
            return Not(condition(rest[0], vocabulary, variables, where))
        case "imply":
            expect_arity(node, 2, "arguments")
            return Imply(
                condition(rest[0], vocabulary, variables, where),
                condition(rest[1], vocabulary, variables, where),
            )
        case "exists" | "forall":
            expect_arity(node, 2, "arguments (variables and a body)")
            params = parameters(rest[0], vocabulary, where)
            body = condition(rest[1], vocabulary, bind(variables, params), where)
            return Exists(params, body) if head == "exists" else Forall(params, body)
        case "=":
            return equality(node, vocabulary, variables, where)
        case name if name in NUMERIC_COMPARISONS:
            raise UnsupportedFeatureError(
                f"numeric comparison {name!r} is not supported {where}", node.location
            )
        case None:
            raise PddlSyntaxError("expected a condition", node.location)
        case _:
            return atom(node, vocabulary, variables, where)


# --- effects ----------------------------------------------------------------------------


def action_effects(
    node: Node, vocabulary: Vocabulary, variables: Mapping[str, str], where: str
) -> tuple[tuple[Effect, ...], Cost | None]:
    """An action's effect: its conjuncts, and the amount of its one top-level
    ``(increase (total-cost) AMOUNT)`` (None if it has none)."""
    node = expect_list(node, "an effect")
    parts = node.items[1:] if node.head() == "and" else (node,)
    result: list[Effect] = []
    cost: Cost | None = None
    for part in parts:
        if isinstance(part, SList) and part.head() == "increase":
            if cost is not None:
                raise PddlSemanticError(f"a second cost effect {where}", part.location)
            cost = cost_effect(part, vocabulary, variables, where)
        else:
            result.extend(effects(part, vocabulary, variables, where))
    return tuple(result), cost


def cost_effect(
    node: SList, vocabulary: Vocabulary, variables: Mapping[str, str], where: str
) -> Cost:
    """``(increase (total-cost) AMOUNT)``: AMOUNT a non-negative integer or a numeric
    fluent term (static: nothing but ``total-cost`` ever changes)."""
    expect_arity(node, 2, "arguments")
    target, amount = node.items[1:]
    if not (isinstance(target, SList) and target.head() == TOTAL_COST and len(target.items) == 1):
        raise UnsupportedFeatureError(
            f"numeric effects are only supported as '(increase (total-cost) ...)' {where}",
            target.location,
        )
    fluent_term(target, vocabulary, variables, where, numeric=True)
    if isinstance(amount, Symbol):
        return number(amount, where)
    if amount.head() in _ARITHMETIC:
        raise UnsupportedFeatureError(
            f"arithmetic ({amount.head()!r}) in an action cost is not supported {where}",
            amount.location,
        )
    term = fluent_term(amount, vocabulary, variables, where, numeric=True)
    if term.function == TOTAL_COST:
        raise UnsupportedFeatureError(
            f"an action cost cannot depend on 'total-cost' {where}", amount.location
        )
    return term


def effects(
    node: Node, vocabulary: Vocabulary, variables: Mapping[str, str], where: str
) -> tuple[Effect, ...]:
    """An effect as the flat tuple of its conjuncts (nested ``and`` is flattened)."""
    node = expect_list(node, "an effect")
    head = node.head()
    rest = node.items[1:]
    match head:
        case "and":
            return tuple(e for n in rest for e in effects(n, vocabulary, variables, where))
        case "not":
            expect_arity(node, 1, "argument")
            return (Delete(atom(rest[0], vocabulary, variables, where)),)
        case "assign":
            expect_arity(node, 2, "arguments")
            target = fluent_term(
                expect_list(rest[0], "a function term"), vocabulary, variables, where
            )
            value = expect_symbol(rest[1], "a value")
            value_type = vocabulary.domain.functions[target.function].value_type
            vocabulary.check_term(value.text, value_type, variables, where, value.location)
            return (Assign(target, value.text),)
        case "when":
            expect_arity(node, 2, "arguments (a condition and an effect)")
            guard = condition(rest[0], vocabulary, variables, where)
            return (When(guard, effects(rest[1], vocabulary, variables, where)),)
        case "forall":
            expect_arity(node, 2, "arguments (variables and an effect)")
            params = parameters(rest[0], vocabulary, where)
            return (
                ForallEffect(params, effects(rest[1], vocabulary, bind(variables, params), where)),
            )
        case "increase":
            raise UnsupportedFeatureError(
                f"a cost effect is only supported at the top level of an action's effect {where}",
                node.location,
            )
        case name if name in _NUMERIC_EFFECTS:
            raise UnsupportedFeatureError(
                f"numeric effect {name!r} is not supported {where}", node.location
            )
        case None:
            raise PddlSyntaxError("expected an effect", node.location)
        case _:
            return (Add(atom(node, vocabulary, variables, where)),)
