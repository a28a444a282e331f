"""The names a formula may use, and the checks that every atom and term must pass.

One :class:`Vocabulary` serves both the parser (which passes the source location of each
token) and the validation of formulas built in code (which has none), so both report the
same faults with the same words.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import TypeAlias

from services.pddl.errors import Location, PddlSemanticError, UnsupportedFeatureError
from services.pddl.model import (
    And,
    Atom,
    Condition,
    Domain,
    Equals,
    Exists,
    FluentTerm,
    Forall,
    Imply,
    Not,
    Or,
    Parameter,
    Term,
    is_variable,
    type_members,
)

_SHOWN_NAMES = 8

_Locator: TypeAlias = Callable[[int], Location | None]
"""The location of a formula's head (0) or of its argument ``i`` (``i``), if known."""


def known(names: Iterable[str]) -> str:
    """``(known: a, b, ...)``: the first few names in sorted order, for error messages."""
    ordered = sorted(names)
    shown = ", ".join(ordered[:_SHOWN_NAMES])
    more = ", ..." if len(ordered) > _SHOWN_NAMES else ""
    return f"(known: {shown}{more})" if ordered else "(none declared)"


class Vocabulary:
    """A domain's predicates, functions and types plus the objects in scope.

    ``objects`` maps every usable object name to its type: the domain constants while
    parsing a domain, constants and problem objects while parsing a problem. Variables are
    checked against the bindings passed to each call. Only objects are type-checked
    against parameter types; a variable's declared type is the planner's business.
    """

    def __init__(self, domain: Domain, objects: Mapping[str, str]) -> None:
        self.domain = domain
        self.objects = objects

    def check_type(self, type_name: str, where: str, location: Location | None = None) -> None:
        """Every member of an ``either`` type, or the type itself, must be declared."""
        for member in type_members(type_name):
            if member not in self.domain.types:
                message = f"unknown type {member!r} {where} {known(self.domain.types)}"
                raise PddlSemanticError(message, location)

    def check_atom(
        self,
        predicate: str,
        args: Sequence[Term],
        variables: Mapping[str, str],
        where: str,
        locations: Sequence[Location | None] = (),
    ) -> None:
        """``locations`` (optional) holds the head's location then each argument's."""
        at = _locator(locations)
        declaration = self.domain.predicates.get(predicate)
        if declaration is None:
            if predicate in self.domain.functions:
                message = (
                    f"function {predicate!r} used as a predicate {where}; "
                    f"write (= ({predicate} ...) value)"
                )
            else:
                message = f"unknown predicate {predicate!r} {where} {known(self.domain.predicates)}"
            raise PddlSemanticError(message, at(0))
        self._check_args(predicate, declaration.params, args, variables, where, at)

    def check_fluent(
        self,
        function: str,
        args: Sequence[Term],
        variables: Mapping[str, str],
        where: str,
        locations: Sequence[Location | None] = (),
        *,
        numeric: bool = False,
    ) -> None:
        """An object-valued function term, or with ``numeric`` a numeric one."""
        at = _locator(locations)
        table = self.domain.numeric_functions if numeric else self.domain.functions
        declaration = table.get(function)
        if declaration is None and not numeric and function in self.domain.numeric_functions:
            message = f"numeric function {function!r} is only supported in action costs {where}"
            raise UnsupportedFeatureError(message, at(0))
        if declaration is None and numeric and function in self.domain.functions:
            message = f"object-valued function {function!r} where a number is expected {where}"
            raise PddlSemanticError(message, at(0))
        if declaration is None:
            message = f"unknown function {function!r} {where} {known(table)}"
            raise PddlSemanticError(message, at(0))
        self._check_args(function, declaration.params, args, variables, where, at)

    def check_term(
        self,
        term: Term,
        expected_type: str | None,
        variables: Mapping[str, str],
        where: str,
        location: Location | None = None,
    ) -> None:
        """A variable must be bound; an object must exist and, if ``expected_type`` is
        given, be of that type or a subtype."""
        if is_variable(term):
            if term not in variables:
                message = f"undeclared variable {term!r} {where}"
                if variables:
                    message += f" {known(variables)}"
                raise PddlSemanticError(message, location)
            return
        object_type = self.objects.get(term)
        if object_type is None:
            raise PddlSemanticError(f"unknown object {term!r} {where}", location)
        if expected_type is not None and not self.domain.is_subtype(object_type, expected_type):
            message = (
                f"object {term!r} of type {object_type!r} where {expected_type!r} "
                f"is expected {where}"
            )
            raise PddlSemanticError(message, location)

    def _check_args(
        self,
        name: str,
        params: Sequence[Parameter],
        args: Sequence[Term],
        variables: Mapping[str, str],
        where: str,
        at: _Locator,
    ) -> None:
        if len(args) != len(params):
            message = (
                f"{name!r} takes {len(params)} argument{'s' if len(params) != 1 else ''}, "
                f"got {len(args)} {where}"
            )
            raise PddlSemanticError(message, at(0))
        for index, (param, term) in enumerate(zip(params, args, strict=True), start=1):
            self.check_term(term, param.type, variables, where, at(index))


def _locator(locations: Sequence[Location | None]) -> _Locator:
    def at(index: int) -> Location | None:
        return locations[index] if index < len(locations) else None

    return at


def check_condition(
    condition: Condition, vocabulary: Vocabulary, variables: Mapping[str, str], where: str
) -> None:
    """Check a condition built in code: every name declared, every arity right, every
    variable bound (by ``variables`` or a quantifier), every object of the right type."""
    match condition:
        case Atom(predicate, args):
            vocabulary.check_atom(predicate, args, variables, where)
        case Equals(left, right):
            expected = None
            if isinstance(left, FluentTerm):
                vocabulary.check_fluent(left.function, left.args, variables, where)
                expected = vocabulary.domain.functions[left.function].value_type
            else:
                vocabulary.check_term(left, None, variables, where)
            if isinstance(right, FluentTerm):
                raise PddlSemanticError(f"a function term must be the left side of '=' {where}")
            vocabulary.check_term(right, expected, variables, where)
        case Not(body):
            check_condition(body, vocabulary, variables, where)
        case And(parts) | Or(parts):
            for part in parts:
                check_condition(part, vocabulary, variables, where)
        case Imply(antecedent, consequent):
            check_condition(antecedent, vocabulary, variables, where)
            check_condition(consequent, vocabulary, variables, where)
        case Exists(params, body) | Forall(params, body):
            for param in params:
                vocabulary.check_type(param.type, where)
            inner = {**variables, **{p.name: p.type for p in params}}
            check_condition(body, vocabulary, inner, where)
        case _:
            raise PddlSemanticError(f"not a condition: {condition!r} {where}")
