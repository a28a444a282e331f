"""How recorded messages become replay inputs: what a stand-in's server published while
answering a request is published again when the rebuilt service asks it, not before."""

from __future__ import annotations

import json

from schemas.execution import (
    EXECUTOR_EVENTS,
    EXECUTOR_GOAL,
    CancelGoal,
    ExecutionEvent,
    GoalCancelled,
)
from schemas.log import LOG, LogLevel, LogRecord
from schemas.rpc import RPC_EXCHANGE, Exchange
from schemas.skills import SIM_SKILL_CANCEL, SIM_SKILL_EVENTS, SkillCancel, SkillEvent, SkillStatus
from services.recorder.recovery import RecordedChannel, RecordedMessage
from services.replay.registry import (
    answered_topics,
    discover,
    fed_topics,
    gated_topics,
    reported_topics,
)
from services.replay.traffic import sort_traffic
from services.runtime.codec import encode

NS = "default"


def recorded(messages: list[tuple[str, object]]) -> tuple[RecordedMessage, ...]:
    return tuple(
        RecordedMessage(RecordedChannel(i, key, "json"), i, i, 0, encode(message))
        for i, (key, message) in enumerate(messages)
    )


def exchange(service: str, key: str, request: object, reply: object) -> tuple[str, Exchange]:
    return RPC_EXCHANGE.key(NS, service), Exchange(
        service=service,
        key=key,
        ok=True,
        request=json.loads(encode(request)),
        reply=json.loads(encode(reply)),
    )


def test_a_skill_end_published_while_cancelling_follows_the_cancel() -> None:
    """Recorded order (a server mirrors an exchange after answering): the skill's end, the
    skill server's cancel exchange, the executor's GoalCancelled, the executor's cancel
    exchange. Fed in that order, the executor would see the skill fail before it is told to
    cancel, and replan."""
    failed = SkillEvent(skill_id="a/2", status=SkillStatus.FAILED, step=8, reason="cancelled")
    note = LogRecord(service="skills", level=LogLevel.INFO, message="cancelled a/2")
    messages = recorded(
        [
            (SIM_SKILL_EVENTS.key(NS), failed),
            (LOG.key(NS, "skills"), note),  # not an input, not a boundary
            exchange("skills", SIM_SKILL_CANCEL.key(NS), SkillCancel(skill_id="a/2"), {"step": 8}),
            (EXECUTOR_EVENTS.key(NS), ExecutionEvent(goal_id="a", event=GoalCancelled())),
            exchange("executor", EXECUTOR_GOAL.key(NS), CancelGoal(goal_id="a"), {"goal_id": "a"}),
        ]
    )
    registrations = discover()
    outputs = frozenset(t.path for r in registrations for t in r.produces)
    traffic = sort_traffic(
        messages,
        fed_topics(registrations),
        answered_topics(registrations),
        outputs,
        gated_topics(registrations),
        reported=reported_topics(registrations),
    )
    assert [(i.topic.path, i.request) for i in traffic.inputs] == [("executor/goal", True)]
    published: list[tuple[str, bytes]] = []
    ok, _reply = traffic.answers.answer(
        SIM_SKILL_CANCEL.path,
        SIM_SKILL_CANCEL.key(NS),
        encode(SkillCancel(skill_id="a/2")),
        lambda key, payload: published.append((key, payload)),
    )
    assert ok and published == [(SIM_SKILL_EVENTS.key(NS), encode(failed))]


def test_an_event_after_an_output_of_a_rebuilt_service_stays_an_input() -> None:
    """The skill's end recorded before the executor's own event is not the skill server's
    answer to a later request: it is fed in its place."""
    succeeded = SkillEvent(skill_id="a/1", status=SkillStatus.SUCCEEDED, step=5)
    messages = recorded(
        [
            (SIM_SKILL_EVENTS.key(NS), succeeded),
            (EXECUTOR_EVENTS.key(NS), ExecutionEvent(goal_id="a", event=GoalCancelled())),
            exchange("skills", SIM_SKILL_CANCEL.key(NS), SkillCancel(skill_id="a/2"), {"step": 8}),
        ]
    )
    registrations = discover()
    outputs = frozenset(t.path for r in registrations for t in r.produces)
    traffic = sort_traffic(
        messages,
        fed_topics(registrations),
        answered_topics(registrations),
        outputs,
        gated_topics(registrations),
        reported=reported_topics(registrations),
    )
    assert [i.topic.path for i in traffic.inputs] == ["sim/skill/events"]
