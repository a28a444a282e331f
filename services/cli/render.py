"""Text of the wire messages the CLI prints: facts in PDDL syntax, plans, execution events
and kb deltas, one line per event; goals as sentences; goal menus (`refplan menu` and
`refplan session` both show a menu as `menu_text` writes it).

A fact of an object fluent prints as `(= (position cup1) shelf-left)` (its value is the
last argument on the wire); that needs the names of the domain's functions, and without
them every fact prints as a plain atom.
"""

from __future__ import annotations

from collections.abc import Set
from enum import Enum

from schemas.execution import (
    ExecutionEvent,
    GoalCancelled,
    GoalFailed,
    GoalReached,
    PlanStarted,
    Replanned,
    StepFailed,
    StepStarted,
    StepSucceeded,
)
from schemas.goals import (
    CONTROL_KEYS,
    ActionGoal,
    ArgumentChoice,
    Goal,
    GoalVerdict,
    MenuEntry,
    MenuView,
    PddlGoal,
    VerdictStatus,
)
from schemas.plans import PlanOutcome, PlanReply, PlanStep
from schemas.plantree import PlanTree
from schemas.world import Fact, WorldDelta


def fact_text(fact: Fact, functions: Set[str] = frozenset()) -> str:
    if fact.predicate in functions and fact.args:
        *args, value = fact.args
        return f"(= ({' '.join((fact.predicate, *args))}) {value})"
    return f"({' '.join((fact.predicate, *fact.args))})"


def step_text(step: PlanStep) -> str:
    return f"({' '.join((step.action, *step.args))})"


def plan_text(reply: PlanReply) -> str:
    """The outcome line, then one numbered line per step."""
    head = f"{reply.outcome.value} at revision {reply.revision}"
    if reply.steps:
        head += f": {len(reply.steps)} steps, cost {reply.cost:g}"
    if reply.cached:
        head += " (cached)"
    lines = [head]
    if reply.reason:
        lines.append(f"  {reply.reason}")
    width = len(str(len(reply.steps)))
    lines += [f"  {i:>{width}}. {step_text(s)}" for i, s in enumerate(reply.steps, 1)]
    return "\n".join(lines)


def step_number(index: int, number: int) -> int:
    """The number the executor gave the step (it counts on across replans), or, from an
    executor older than that field (0), the step's place in its plan."""
    return number or index + 1


def event_text(message: ExecutionEvent) -> str:
    """`<goal id> <event>: <what happened>`, one line."""
    match message.event:
        case PlanStarted(plan_id=plan_id, steps=steps, revision=revision):
            what = f"plan {plan_id} at revision {revision}: " + (
                " ".join(step_text(s) for s in steps) or "no steps"
            )
        case StepStarted(index=index, number=number, skill_id=skill_id, step=step):
            what = f"step {step_number(index, number)} {step_text(step)} (skill {skill_id})"
        case StepSucceeded(index=index, number=number, skill_id=skill_id):
            what = f"step {step_number(index, number)} done (skill {skill_id})"
        case StepFailed(index=index, number=number, skill_id=skill_id, reason=reason):
            what = f"step {step_number(index, number)} failed (skill {skill_id}): {reason}"
        case Replanned(old_plan_id=old, reason=reason, detail=detail, revision=revision):
            what = f"replanning {old} at revision {revision}: {reason.value}: {detail}"
        case GoalReached(revision=revision, by_world=by_world):
            what = f"reached at revision {revision}" + (" (the world made it true)" * by_world)
        case GoalFailed(outcome=outcome, reason=reason):
            what = f"failed: {outcome.value}: {reason}"
        case GoalCancelled():
            what = "cancelled"
    return f"{message.goal_id} {what}"


def delta_text(delta: WorldDelta, functions: Set[str] = frozenset()) -> str:
    """`kb r<revision> <cause>[, expected]: +fact -fact ...`, one line."""
    cause = delta.cause.value + (", expected" if delta.expected else "")
    changes = [f"-{fact_text(f, functions)}" for f in delta.removed]
    changes += [f"+{fact_text(f, functions)}" for f in delta.added]
    return f"kb r{delta.revision} {cause}: {' '.join(changes) or 'no change'}"


TERMINAL_EVENTS = (GoalReached, GoalFailed, GoalCancelled)


# --- goals and menus ----------------------------------------------------------------------

OBJECTS_SHOWN = 4  # a set of more objects is shown as its count
BACK_KEY, ANY_KEY = "b", "a"
_COUNTED = frozenset({"refine", "other", "any"})
_DETAILED = frozenset({"refine", "other"})


def goal_text(goal: Goal) -> str:
    """A goal as the user can read it: an action goal as `drop: the robot [omnirob]; ...`
    from its arguments' words (the compiled PDDL would show helper predicates such as
    `choice-drop-f`); a PDDL goal as given."""
    match goal:
        case ActionGoal(action=action, arguments=arguments):
            return f"{action}: " + "; ".join(argument_text(a) for a in arguments)
        case PddlGoal(pddl=pddl):
            return pddl


def argument_text(argument: ArgumentChoice) -> str:
    """Its words, then the objects they stand for where the words do not name them."""
    objects = argument.objects
    words = argument.words or ", ".join(objects[:OBJECTS_SHOWN])
    if all(o in words.replace(",", " ").split() for o in objects):
        return words
    if len(objects) > OBJECTS_SHOWN:
        return f"{words} [{len(objects)} objects]"
    return f"{words} [{', '.join(objects)}]"


def entry_kind(entry: MenuEntry) -> str:
    """The entry's kind as its wire text (`refine`, `other`, `any`, `back`, `action`)."""
    kind: object = entry.kind
    return str(kind.value) if isinstance(kind, Enum) else str(kind)


def entry_key(index: int, entry: MenuEntry, view: MenuView | None = None) -> str:
    """What to type for the entry: `b` for back, `a` for any (the reserved key, `:back`,
    when an entry of the menu is labelled `b` or `a`), else its index."""
    short = {"back": BACK_KEY, "any": ANY_KEY}.get(entry_kind(entry))
    if short is None:
        return str(index)
    taken = view is not None and any(
        e.label.lower() == short for e in view.entries if e.kind not in CONTROL_KEYS
    )
    return CONTROL_KEYS[entry.kind] if taken else short


def menu_text(view: MenuView) -> str:
    """The menu: the goal so far on top (with the session and the kb revision it was
    built from, if any), what a world change dropped, then one line per entry."""
    where = f"[{view.session_id} @ revision {view.revision}] " if view.session_id else ""
    lines = [f"{where}{view.title}"]
    lines += [f"  no longer possible: {d}" for d in view.dropped]
    if view.complete and view.goal is not None:
        lines.append(f"  goal: {goal_text(view.goal)}")
    if view.verdict is not None:
        lines.append(f"  {verdict_text(view.verdict)}")
    lines.append("")
    for index, entry in enumerate(view.entries):
        kind = entry_kind(entry)
        count = f"  ({len(entry.objects)})" if kind in _COUNTED else ""
        detail = f"   {entry.formula}" if kind in _DETAILED and entry.formula else ""
        mark = "   [impossible]" if entry.impossible else ""
        lines.append(f"  {entry_key(index, entry, view):>3}  {entry.label}{count}{detail}{mark}")
    return "\n".join(lines)


def verdict_text(verdict: GoalVerdict) -> str:
    """The planner's check of a complete goal, in one line."""
    match verdict.status:
        case VerdictStatus.CHECKING:
            return "the planner is checking this goal ..."
        case VerdictStatus.ACHIEVABLE if verdict.outcome == PlanOutcome.GOAL_HOLDS.value:
            return "checked: the goal holds already"
        case VerdictStatus.ACHIEVABLE:
            return "checked: the planner found a plan"
        case VerdictStatus.UNDECIDED:
            return f"not decided: {verdict.reason} (it may be impossible)"
        case _:
            return (
                f"impossible: {verdict.goal} ({verdict.reason}); back one step, "
                "the entries marked [impossible] lead to it"
            )


def tree_text(tree: PlanTree) -> str:
    """HPN's plan tree as an outline, one level deeper per layer, the current step of
    each layer marked with '>'; steps are marked abstract (preconditions postponed) or
    deferred (the rest of the layer, planned when reached)."""
    lines: list[str] = []
    for layer in tree.layers:
        indent = "  " * layer.level
        lines.append(f"{indent}level {layer.level}: {' & '.join(layer.goal) or '(nothing)'}")
        for index, step in enumerate(layer.steps):
            mark = ">" if index == layer.current else " "
            kind = " (deferred)" if step.deferred else "" if step.concrete else " (abstract)"
            lines.append(f"{indent} {mark} {step.operator}{kind}")
    return "\n".join(lines) or "(empty plan tree)"
