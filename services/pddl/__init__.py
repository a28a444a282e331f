"""refplan's PDDL library: the language every service speaks.

Reading
    ``load_domain(path) -> Domain``, ``load_problem(path, domain) -> Problem``,
    ``parse_domain(text, filename="<string>")``, ``parse_problem(text, domain, filename=...)``.
    Errors are :class:`PddlError` (root) with subclasses :class:`PddlSyntaxError`,
    :class:`PddlSemanticError` and :class:`UnsupportedFeatureError`; each message starts
    with ``file:line:column:`` and quotes the offending name.

Model (``services.pddl.model``; immutable, compared by value)
    ``Domain(name, requirements, types, constants, predicates, functions, actions,
    numeric_functions={}, axioms=())`` (``Axiom(predicate, params, body)``: the derived
    predicates, stratified by ``services.pddl.axioms.stratify``) with ``ancestors(t)`` (reflexive, includes ``object``),
    ``is_subtype(t, parent)``, ``is_function(name)``, ``has_costs()``,
    ``derived_predicates()``. ``TypeDef(name, parents)``, ``Predicate(name, params)``,
    ``Function(name, params, value_type)`` (value type ``number`` for a numeric one),
    ``Action(name, params, precondition, effects, cost=None)`` (``cost``: the amount of
    its ``(increase (total-cost) ...)``, an int or a static numeric ``FluentTerm``),
    ``Parameter(name, type)``. A type may be a union, spelled
    ``(either a b)`` (``either_type(members)``, ``type_members(t)``): a variable of it
    ranges over both types' objects, an object declared so is of both types.
    ``Problem(name, domain, objects, init, goal, numbers={}, metric=None)`` (``numbers``:
    numeric fluents' values, ``Fact -> int``; ``metric``: ``(total-cost)`` to minimise,
    else every action costs 1) with ``all_objects()`` (objects and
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

Writing (``services.pddl.writer``)
    ``write_domain(domain)``, ``write_problem(problem)``, ``write_condition(c)``:
    faithful text, ``parse(write(x)) == x``.

Relaxed reachability (``services.pddl.reachability``)
    ``relaxed_reachability(problem, state=None) -> Reachability`` with ``holds(fact)``,
    ``args_of(name)``, ``facts()``, ``fact_count()``, and, for goal menus,
    ``candidates(action, index, chosen)``, ``has_instance(action, chosen)``,
    ``instance_count(action, chosen, limit=None)``; ``chosen`` has one entry per action
    parameter, a set of allowed objects or None. An over-approximation: every truly
    reachable fact and action instance is included. Relations are stored factorised
    (unions of products of object sets); ``store_size()`` tells how many tuples and boxes.

Ground semantics (``services.pddl.semantics``)
    ``holds(condition, state, problem, binding={})``, ``is_applicable(action, args, state,
    problem)``, ``effects(...) -> (adds, deletes)``, ``successor(...) -> State``,
    ``action_cost(action, args, problem)``, ``plan_cost(problem, steps)``; derived atoms
    hold by the axioms (``derived_state(state, problem)`` adds them).
    ``parse_condition(text, problem)`` (``services.pddl.parser``) reads a goal on its own.

Planning (``services.pddl.compile``, ``services.pddl.fast_downward``)
    ``compile_task(domain, problem, goal=None, extra_facts=(), extra_predicates=())
    -> CompiledTask`` (``domain_text``, ``problem_text``, ``decode(line) -> GroundStep``);
    ``run_fast_downward(task, search=DEFAULT_SEARCH, time_limit_s=60.0,
    memory_limit_mb=4096) -> PlanResult`` (``outcome: PlanOutcome``, the wire's
    ``schemas.plans.PlanOutcome``; ``steps: tuple[GroundStep(action, args), ...]``,
    ``cost`` as Fast Downward reports it, ``exit_code``, ``output_tail``, ``reason``); ``FastDownward().run(...)``
    the same with ``stop()`` for a service that must end its searches when it stops.
"""

from services.pddl.compile import CompiledTask, GroundStep, compile_task
from services.pddl.errors import (
    Location,
    PddlError,
    PddlSemanticError,
    PddlSyntaxError,
    PlannerSetupError,
    UnsupportedFeatureError,
)
from services.pddl.fast_downward import (
    DEFAULT_SEARCH,
    PlanOutcome,
    PlanResult,
    run_fast_downward,
)
from services.pddl.model import (
    ROOT_TYPE,
    TRUE,
    Action,
    Add,
    And,
    Assign,
    Atom,
    Axiom,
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
from services.pddl.reachability import Reachability, relaxed_reachability
from services.pddl.writer import write_condition, write_domain, write_problem

__all__ = [
    "DEFAULT_SEARCH",
    "ROOT_TYPE",
    "TRUE",
    "Action",
    "Add",
    "And",
    "Assign",
    "Atom",
    "Axiom",
    "CompiledTask",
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
    "GroundStep",
    "Imply",
    "Location",
    "Not",
    "Or",
    "Parameter",
    "PddlError",
    "PddlSemanticError",
    "PddlSyntaxError",
    "PlanOutcome",
    "PlanResult",
    "PlannerSetupError",
    "Predicate",
    "Problem",
    "Reachability",
    "State",
    "Term",
    "TypeDef",
    "UnsupportedFeatureError",
    "When",
    "compile_task",
    "is_variable",
    "load_domain",
    "load_problem",
    "parse_domain",
    "parse_problem",
    "relaxed_reachability",
    "run_fast_downward",
    "write_condition",
    "write_domain",
    "write_problem",
]
