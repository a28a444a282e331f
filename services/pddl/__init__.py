"""refplan's PDDL library: the language every service speaks.

Reading
    ``load_domain(path) -> Domain``, ``load_problem(path, domain) -> Problem``,
    ``parse_domain(text, filename="<string>")``, ``parse_problem(text, domain, filename=...)``.
    Errors are :class:`PddlError` (root) with subclasses :class:`PddlSyntaxError`,
    :class:`PddlSemanticError` and :class:`UnsupportedFeatureError`; each message starts
    with ``file:line:column:`` and quotes the offending name.

Model (``services.pddl.model``; immutable, compared by value)
    ``Domain(name, requirements, types, constants, predicates, functions, actions)`` with
    ``ancestors(t)`` (reflexive, includes ``object``), ``is_subtype(t, parent)``,
    ``is_function(name)``. ``TypeDef(name, parents)``, ``Predicate(name, params)``,
    ``Function(name, params, value_type)``, ``Action(name, params, precondition,
    effects)``, ``Parameter(name, type)``.
    ``Problem(name, domain, objects, init, goal)`` with ``all_objects()`` (objects and
    constants, name -> type), ``objects_of_type(t)`` (subtypes included), ``type_of(o)``,
    ``with_init(state)``, ``with_goal(goal)``.

    Terms are strings: ``?x`` is a variable (:func:`is_variable`), anything else an object.
    Conditions: ``Atom(predicate, args)``, ``Equals(left, right)`` (a
    ``FluentTerm(function, args)`` side is always ``left``), ``Not(body)``,
    ``And(parts)``, ``Or(parts)``, ``Imply(antecedent, consequent)``,
    ``Exists(params, body)``, ``Forall(params, body)``; ``TRUE`` is ``And(())``.
    Effects: ``Add(atom)``, ``Delete(atom)``, ``Assign(fluent, value)``,
    ``When(condition, effects)``, ``ForallEffect(params, effects)``.

States
    ``State(facts)``: an immutable set of ground ``Fact(predicate, args)``. The value of an
    object fluent is a fact with the value appended: ``(position cup1) = shelf1`` is
    ``Fact("position", ("cup1", "shelf1"))``. Helpers: ``holds(fact)``,
    ``facts_of(name)``, ``value(function, args)``, ``set_value(function, args, v)``,
    ``apply(add, delete)`` (a fact in both ends up true), ``with_facts``,
    ``without_facts``, iteration, ``len``, ``in``.
"""

from services.pddl.errors import (
    Location,
    PddlError,
    PddlSemanticError,
    PddlSyntaxError,
    PlannerSetupError,
    UnsupportedFeatureError,
)
from services.pddl.model import (
    ROOT_TYPE,
    TRUE,
    Action,
    Add,
    And,
    Assign,
    Atom,
    Condition,
    Delete,
    Domain,
    Effect,
    Equals,
    Exists,
    Fact,
    FluentTerm,
    Forall,
    ForallEffect,
    Function,
    Imply,
    Not,
    Or,
    Parameter,
    Predicate,
    Problem,
    State,
    Term,
    TypeDef,
    When,
    is_variable,
)
from services.pddl.parser import load_domain, load_problem, parse_domain, parse_problem

__all__ = [
    "ROOT_TYPE",
    "TRUE",
    "Action",
    "Add",
    "And",
    "Assign",
    "Atom",
    "Condition",
    "Delete",
    "Domain",
    "Effect",
    "Equals",
    "Exists",
    "Fact",
    "FluentTerm",
    "Forall",
    "ForallEffect",
    "Function",
    "Imply",
    "Location",
    "Not",
    "Or",
    "Parameter",
    "PddlError",
    "PddlSemanticError",
    "PddlSyntaxError",
    "PlannerSetupError",
    "Predicate",
    "Problem",
    "State",
    "Term",
    "TypeDef",
    "UnsupportedFeatureError",
    "When",
    "is_variable",
    "load_domain",
    "load_problem",
    "parse_domain",
    "parse_problem",
]
