"""Text of the wire messages the CLI prints: facts in PDDL syntax, plans, execution events
and kb deltas, one line per event.

A fact of an object fluent prints as `(= (position cup1) shelf-left)` (its value is the
last argument on the wire); that needs the names of the domain's functions, and without
them every fact prints as a plain atom.
"""

from __future__ import annotations

from collections.abc import Set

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
from schemas.plans import PlanReply, PlanStep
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


def event_text(message: ExecutionEvent) -> str:
    """`<goal id> <event>: <what happened>`, one line."""
    match message.event:
        case PlanStarted(plan_id=plan_id, steps=steps, revision=revision):
            what = f"plan {plan_id} at revision {revision}: " + (
                " ".join(step_text(s) for s in steps) or "no steps"
            )
        case StepStarted(index=index, skill_id=skill_id, step=step):
            what = f"step {index + 1} {step_text(step)} (skill {skill_id})"
        case StepSucceeded(index=index, skill_id=skill_id):
            what = f"step {index + 1} done (skill {skill_id})"
        case StepFailed(index=index, skill_id=skill_id, reason=reason):
            what = f"step {index + 1} failed (skill {skill_id}): {reason}"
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
