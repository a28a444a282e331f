"""Goals from the command line, shared by `refplan plan` and `refplan goal`.

A goal is either a PDDL condition (the positional argument) or an action goal:
`--action drop --arg cup1 --arg dining-table`. Rules for the `--arg` values:

- A value is an object or a comma-separated set of objects (`cup1,cup2`: any of these,
  the planner picks the cheapest).
- `--arg ?t=cup1` (or `t=cup1`) names the parameter.
- Unnamed values fill, in order, the parameters that have more than one candidate
  object of their type and were not named. A parameter with exactly one object of its
  type (the robot) is filled with it, as the menus do; it takes the next value only if
  that value is its object (`drop cup1 dining-table` in a world with one cup).
- A parameter given no value accepts every object of its type.
- Every object must exist and be of the parameter's type (subtypes included); an unknown
  name is answered with the closest known ones ("did you mean cup1?").
- A PDDL goal's names are checked before it is sent: a word after `(` must be a
  predicate, function or connective of the domain, any other word an object, a type or a
  variable (`?t`); what is wrong in its syntax the planner says.

The objects and their types are the kb's (`WorldState.objects`: problem objects and
domain constants), so the goal is checked against the world it will be planned in.
"""

from __future__ import annotations

import argparse
import re
from collections.abc import Mapping, Sequence

from schemas.goals import ActionGoal, ArgumentChoice, Goal, PddlGoal
from services.cli.names import unknown
from services.pddl import Action, Domain, PddlError, Problem, State
from services.world.goal_condition import compile_goal


class GoalArgumentError(ValueError):
    """The goal given on the command line does not fit the domain or the world."""


# Words of a PDDL condition that are neither a name of the domain nor of the world.
_CONNECTIVES = frozenset({"and", "or", "not", "imply", "exists", "forall", "when", "=", "-"})
_WORD = re.compile(r"(\()?\s*([^\s()]+)")


def add_goal_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "goal",
        nargs="?",
        default="",
        metavar="PDDL",
        help='a PDDL goal condition, e.g. "(= (position cup1) dining-table)"',
    )
    parser.add_argument(
        "--action",
        default="",
        help="an action goal instead: the action's effects for some binding of its parameters",
    )
    parser.add_argument(
        "--arg",
        action="append",
        default=[],
        metavar="VALUE",
        help="an object (or comma-separated objects: any of them) for the next action "
        "parameter with more than one candidate; ?param=VALUE names the parameter; "
        "parameters left out accept any object of their type; repeatable",
    )


def check_goal_arguments(args: argparse.Namespace) -> None:
    """Exactly one of a PDDL goal and --action; --arg only with --action."""
    if bool(args.goal.strip()) == bool(args.action):
        raise GoalArgumentError("give either a PDDL goal or --action (with --arg values)")
    if args.arg and not args.action:
        raise GoalArgumentError("--arg needs --action")


def goal_from_args(
    args: argparse.Namespace, domain: Domain | None, objects: Mapping[str, str]
) -> Goal:
    """The wire goal of the command line. `domain` and `objects` are needed for --action;
    given for a PDDL goal, its names are checked against them."""
    check_goal_arguments(args)
    if not args.action:
        if domain is not None:
            check_goal_names(args.goal, domain, objects)
        return PddlGoal(pddl=args.goal.strip())
    assert domain is not None, "an action goal needs the domain"
    return action_goal(domain, objects, args.action, args.arg)


def action_goal(
    domain: Domain, objects: Mapping[str, str], action_name: str, values: Sequence[str]
) -> ActionGoal:
    """The action goal of `--action action_name --arg values...` (rules: module doc)."""
    action = domain.actions.get(action_name)
    if action is None:
        raise GoalArgumentError(unknown("action", action_name, domain.actions))
    candidates = {p.name: _objects_of_type(domain, objects, p.type) for p in action.params}
    sets = _assign(action, candidates, objects, values)
    problem = _objects_only(domain, objects)
    try:
        pddl = compile_goal(problem, action, [sets[p.name] for p in action.params]).pddl
    except PddlError as error:
        raise GoalArgumentError(f"{action_name}: {error}") from None
    return ActionGoal(
        action=action.name,
        arguments=tuple(_choice(sets[p.name], candidates[p.name], p.type) for p in action.params),
        pddl=pddl,
    )


def _assign(
    action: Action,
    candidates: Mapping[str, tuple[str, ...]],
    objects: Mapping[str, str],
    values: Sequence[str],
) -> dict[str, tuple[str, ...]]:
    """Each parameter's accepted objects, from the values given (rules: module doc)."""
    by_name = {p.name.lstrip("?"): p.name for p in action.params}
    named: dict[str, tuple[str, ...]] = {}
    unnamed: list[tuple[str, ...]] = []
    for value in values:
        name, sep, listed = value.partition("=")
        if sep:
            parameter = by_name.get(name.strip().lstrip("?"))
            if parameter is None:
                raise GoalArgumentError(
                    f"--arg {value!r}: {action.name} has no parameter {name.strip()!r} "
                    f"(parameters: {_signature(action)})"
                )
            if parameter in named:
                raise GoalArgumentError(f"--arg {value!r}: {parameter} is given twice")
            named[parameter] = _split(value, listed)
        else:
            unnamed.append(_split(value, value))
    for value_set in (*named.values(), *unnamed):
        for obj in value_set:
            if obj not in objects:
                raise GoalArgumentError(f"--arg {obj!r}: {unknown('object', obj, objects)}")
    given = {**named, **_fill(action, candidates, named, unnamed)}
    sets: dict[str, tuple[str, ...]] = {}
    for param in action.params:
        allowed = candidates[param.name]
        if not allowed:
            raise GoalArgumentError(
                f"{param.name} of {action.name}: no object of type {param.type!r} in the world"
            )
        chosen = given.get(param.name)
        if chosen is None:
            sets[param.name] = allowed
            continue
        for obj in chosen:
            if obj not in allowed:
                raise GoalArgumentError(
                    f"{param.name} of {action.name} must be a {param.type}: {obj!r} is a "
                    f"{objects[obj]} (the {param.type}s: {', '.join(allowed)})"
                )
        sets[param.name] = tuple(sorted(chosen))
    return sets


def check_goal_names(text: str, domain: Domain, objects: Mapping[str, str]) -> None:
    """Raise GoalArgumentError for the first name in the PDDL condition `text` that is
    not the domain's or the world's, with the closest known names (rules: module doc)."""
    heads = {*domain.predicates, *domain.functions, *_CONNECTIVES}
    for match in _WORD.finditer(text):
        opens, word = match.group(1), match.group(2)
        if word.startswith("?") or _is_number(word):
            continue
        if opens:
            if word not in heads:
                known = {*domain.predicates, *domain.functions}
                raise GoalArgumentError(unknown("predicate or function", word, known))
        elif word not in objects and word not in domain.types and word not in _CONNECTIVES:
            raise GoalArgumentError(unknown("object", word, objects))


def _is_number(word: str) -> bool:
    try:
        float(word)
    except ValueError:
        return False
    return True


def _fill(
    action: Action,
    candidates: Mapping[str, tuple[str, ...]],
    named: Mapping[str, tuple[str, ...]],
    unnamed: Sequence[tuple[str, ...]],
) -> dict[str, tuple[str, ...]]:
    """Unnamed values in parameter order. A parameter with one candidate takes the next
    value only if it is that very object (so `drop cup1 table` works whether or not
    cup1 is the only cup); every other open parameter takes the next value."""
    pending = list(unnamed)
    filled: dict[str, tuple[str, ...]] = {}
    for param in action.params:
        if not pending or param.name in named:
            continue
        allowed = candidates[param.name]
        if len(allowed) == 1 and pending[0] != allowed:
            continue
        filled[param.name] = pending.pop(0)
    if pending:
        slots = [
            p.name for p in action.params if len(candidates[p.name]) > 1 and p.name not in named
        ]
        raise GoalArgumentError(
            f"{action.name} takes {len(slots)} unnamed --arg value(s) "
            f"({' '.join(slots) or 'none left'}), got {len(unnamed)}: "
            f"{', '.join(','.join(u) for u in unnamed)}"
        )
    return filled


def _split(value: str, objects: str) -> tuple[str, ...]:
    names = [o.strip() for o in objects.split(",")]
    if not all(names):
        raise GoalArgumentError(f"--arg {value!r}: an empty object name")
    return tuple(dict.fromkeys(names))


def _objects_of_type(domain: Domain, objects: Mapping[str, str], type_name: str) -> tuple[str, ...]:
    return tuple(sorted(o for o, t in objects.items() if domain.is_subtype(t, type_name)))


def _objects_only(domain: Domain, objects: Mapping[str, str]) -> Problem:
    """A problem with the world's objects and no facts: enough to compile a goal."""
    own = {o: t for o, t in objects.items() if o not in domain.constants}
    return Problem("command-line", domain, own, State(), None)


def _choice(chosen: tuple[str, ...], allowed: tuple[str, ...], type_name: str) -> ArgumentChoice:
    if len(chosen) == 1:
        return ArgumentChoice(objects=chosen, formula=chosen[0], words=chosen[0])
    if chosen == allowed:
        return ArgumentChoice(objects=chosen, formula=f"{type_name}(x)", words=f"any {type_name}")
    return ArgumentChoice(
        objects=chosen,
        formula=f"x ∈ {{{', '.join(chosen)}}}",
        words=" or ".join(chosen),
    )


def _signature(action: Action) -> str:
    return " ".join(f"{p.name} - {p.type}" for p in action.params)
