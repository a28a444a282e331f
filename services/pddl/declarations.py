"""Reading a domain's declarations: types, predicates, functions and axioms.

Each reader takes its section (or entry) node and the :class:`Vocabulary` known so far
and returns model objects; every fault names ``file:line:column``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import TypeVar

from services.pddl.errors import PddlSemanticError, PddlSyntaxError
from services.pddl.formulas import (
    condition,
    either_symbol,
    expect_list,
    expect_symbol,
    parameters,
    typed_list,
)
from services.pddl.model import NUMBER, ROOT_TYPE, Axiom, Function, Predicate, TypeDef
from services.pddl.sexpr import SList, Symbol
from services.pddl.vocabulary import Vocabulary, known

_Declaration = TypeVar("_Declaration", Predicate, Function)
_ValueType = TypeVar("_ValueType", Symbol | None, None)


def axiom(node: SList, vocabulary: Vocabulary) -> Axiom:
    """``(:derived (PREDICATE ?x - t ...) CONDITION)`` of a declared predicate."""
    if len(node.items) != 3:
        raise PddlSyntaxError("expected '(:derived (PREDICATE PARAMS) CONDITION)'", node.location)
    head = expect_list(node.items[1], "'(PREDICATE PARAMS)'")
    name = expect_symbol(head.items[0], "a predicate name") if head.items else None
    if name is None:
        raise PddlSyntaxError("empty derived predicate '()'", head.location)
    where = f"in the axiom of {name.text!r}"
    declaration = vocabulary.domain.predicates.get(name.text)
    if declaration is None:
        message = (
            f"undeclared derived predicate {name.text!r} {known(vocabulary.domain.predicates)}"
        )
        raise PddlSemanticError(message, name.location)
    params = parameters(SList(head.items[1:], head.location), vocabulary, where)
    if len(params) != declaration.arity:
        raise PddlSemanticError(
            f"{name.text!r} takes {declaration.arity} arguments, got {len(params)} {where}",
            head.location,
        )
    body = condition(node.items[2], vocabulary, {p.name: p.type for p in params}, where)
    return Axiom(name.text, params, body)


def type_definitions(section: SList | None) -> dict[str, TypeDef]:
    """Collect every ``child - parent`` group; parents accumulate over groups in source
    order, and ``object`` is dropped as a parent when a type has a more specific one."""
    parents: dict[str, list[str]] = {}
    if section is None:
        return {}
    for child, parent in typed_list(section.items[1:], "a type name", either=False):
        if child.text == ROOT_TYPE:
            if parent is None or parent.text == ROOT_TYPE:
                continue  # "(:types robot object)" only repeats the root type
            raise PddlSemanticError("type 'object' cannot have a parent", child.location)
        entry = parents.setdefault(child.text, [])
        parent_name = parent.text if parent else ROOT_TYPE
        if parent_name not in entry:
            entry.append(parent_name)
        if parent_name != ROOT_TYPE:
            parents.setdefault(parent_name, [])
    result = {}
    for type_name, entry in parents.items():
        specific = [p for p in entry if p != ROOT_TYPE]
        result[type_name] = TypeDef(type_name, tuple(specific or [ROOT_TYPE]))
    return result


def _predicate(node: SList, vocabulary: Vocabulary, where: str) -> Predicate:
    name = expect_symbol(node.items[0], "a predicate name") if node.items else None
    if name is None:
        raise PddlSyntaxError("empty predicate declaration '()'", node.location)
    # A declaration's parameter names only count places: "(in ?obj ?obj)" is valid.
    params = parameters(SList(node.items[1:], node.location), vocabulary, where, distinct=False)
    return Predicate(name.text, params)


def _declarations(
    entries: Sequence[tuple[SList, _ValueType]],
    vocabulary: Vocabulary,
    declare: Callable[[SList, _ValueType, Vocabulary, str], _Declaration],
    kind: str,
) -> dict[str, _Declaration]:
    """Predicate or function declarations by name, each entry a declaration's node and
    its value type (functions only); a name may be declared once."""
    result: dict[str, _Declaration] = {}
    for node, value_type in entries:
        where = f"in the declaration of {kind} {node.head()!r}"
        declaration = declare(node, value_type, vocabulary, where)
        if declaration.name in result:
            raise PddlSemanticError(f"duplicate {kind} {declaration.name!r}", node.location)
        result[declaration.name] = declaration
    return result


def _predicate_entries(section: SList | None) -> list[tuple[SList, None]]:
    if section is None:
        return []
    return [(expect_list(node, "a predicate declaration"), None) for node in section.items[1:]]


def _declared_predicate(node: SList, _: None, vocabulary: Vocabulary, where: str) -> Predicate:
    return _predicate(node, vocabulary, where)


def _function_entries(section: SList | None) -> list[tuple[SList, Symbol | None]]:
    """Function heads, each with the type of the ``- type`` group it precedes (like a
    typed list; None after the last group)."""
    if section is None:
        return []
    items = section.items[1:]
    entries: list[tuple[SList, Symbol | None]] = []
    pending: list[SList] = []
    index = 0
    while index < len(items):
        node = items[index]
        if isinstance(node, Symbol) and node.text == "-":
            if index + 1 >= len(items) or not pending:
                raise PddlSyntaxError(
                    "'-' must follow function declarations and precede a type", node.location
                )
            value_type = items[index + 1]
            if isinstance(value_type, SList):
                value_type = either_symbol(value_type)
            entries.extend((p, value_type) for p in pending)
            pending = []
            index += 2
            continue
        pending.append(expect_list(node, "a function declaration"))
        index += 1
    entries.extend((p, None) for p in pending)
    return entries


def _function(
    node: SList, value_type: Symbol | None, vocabulary: Vocabulary, where: str
) -> Function:
    """An object-valued function, or a numeric one (``- number``, or no type at all, as
    in PDDL 3.1)."""
    predicate = _predicate(node, vocabulary, where)
    if value_type is None or value_type.text == NUMBER:
        return Function(predicate.name, predicate.params, NUMBER)
    vocabulary.check_type(value_type.text, where, value_type.location)
    return Function(predicate.name, predicate.params, value_type.text)


def predicate_declarations(section: SList | None, vocabulary: Vocabulary) -> dict[str, Predicate]:
    """The ``:predicates`` section by name."""
    entries = _predicate_entries(section)
    return _declarations(entries, vocabulary, _declared_predicate, "predicate")


def function_declarations(section: SList | None, vocabulary: Vocabulary) -> dict[str, Function]:
    """The ``:functions`` section by name, object-valued and numeric alike."""
    return _declarations(_function_entries(section), vocabulary, _function, "function")
