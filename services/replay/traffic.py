"""A recording's messages sorted for replay: the inputs fed to the rebuilt services, the
recorded replies that stand in for the others, and the executor's recorded plans.

Requests are recorded as the exchanges their server mirrored on `rpc/<service>`; each is fed
as the bytes it was sent (a malformed request too: replay must reject it again). Published
inputs are fed as recorded. Anything on a key the catalogue does not know, or an exchange that
does not decode, is not an input; it is counted in `unread` with the reason.

A server mirrors an exchange after answering, so what it published while answering comes
before it. For a request a rebuilt service asks a stand-in, those publications are the
published inputs recorded right before the stand-in's exchange, back to the previous
exchange or output of a rebuilt service (clock ticks and logs in between do not count): the
stand-in publishes them as it answers, not the feeder before the request is even asked (a
skill's "failed: cancelled" must follow the executor's cancel, as it did).
"""

from __future__ import annotations

import collections
from dataclasses import dataclass, field
from typing import Any

import msgspec

from schemas.base import Kind, Topic
from schemas.catalogue import split_key, topic_for_key
from schemas.execution import EXECUTOR_EVENTS, PlanStarted
from schemas.rpc import RPC_EXCHANGE, Exchange
from services.recorder.recovery import RecordedMessage
from services.replay.answers import Published, RecordedAnswers, request_identity
from services.runtime.codec import DecodeError, decode


@dataclass(frozen=True)
class Plan:
    goal_id: str
    revision: int
    steps: tuple[tuple[str, tuple[str, ...]], ...]

    def __str__(self) -> str:
        steps = ", ".join(f"({a} {' '.join(args)})" for a, args in self.steps)
        return f"{self.goal_id}@{self.revision}: {steps}"


def plan_of(event: object) -> Plan | None:
    """The plan an execution event starts, if it starts one."""
    change = getattr(event, "event", None)
    if not isinstance(change, PlanStarted):
        return None
    steps = tuple((s.action, tuple(s.args)) for s in change.steps)
    return Plan(str(getattr(event, "goal_id", "")), change.revision, steps)


@dataclass(frozen=True)
class Input:
    """One recorded input: published on `key`, or (`request`) asked of the server of `key`,
    which replied `ok` in the recording."""

    topic: Topic[Any, Any]
    key: str
    payload: bytes
    request: bool = False
    recorded_ok: bool = True
    release: str = ""  # not an input: a rebuilt service's reply may go (`gate`)


@dataclass
class Traffic:
    inputs: list[Input] = field(default_factory=list)
    answers: RecordedAnswers = field(default_factory=RecordedAnswers)
    plans: list[Plan] = field(default_factory=list)
    unread: collections.Counter[str] = field(default_factory=collections.Counter)
    released: list[str] = field(default_factory=list)  # identities of the `release` inputs


def sort_traffic(
    messages: tuple[RecordedMessage, ...],
    fed: dict[str, Topic[Any, Any]],
    answered: dict[str, Topic[Any, Any]],
    outputs: frozenset[str],
    gated: dict[str, Topic[Any, Any]] | None = None,
) -> Traffic:
    """Sort `messages` (in replay order) into inputs of the `fed` topics, replies of the
    `answered` queryables (with what their server published while answering) and recorded
    plans. Topics are keyed by path; `outputs` are those the rebuilt services publish;
    exchanges of `gated` ones (asked and served by rebuilt services) become `release`
    markers."""
    traffic = Traffic(answers=RecordedAnswers({p: t.type for p, t in answered.items()}))
    since_boundary = 0  # inputs published since the last exchange or rebuilt service output
    for message in messages:
        key = message.channel.topic
        topic = topic_for_key(key)
        if topic is None:
            traffic.unread["key outside the catalogue"] += 1
            continue
        if topic.path == RPC_EXCHANGE.path:
            _exchange(traffic, message, fed, answered, gated or {}, since_boundary)
            since_boundary = 0
        elif topic.path in fed and topic.kind is Kind.PUB:
            traffic.inputs.append(Input(topic, key, message.data))
            since_boundary += 1
        elif topic.path in outputs:
            since_boundary = 0
        if topic.path == EXECUTOR_EVENTS.path:
            try:
                plan = plan_of(decode(message.data, EXECUTOR_EVENTS.type))
            except DecodeError:
                traffic.unread[f"undecodable {topic.path}"] += 1
                continue
            if plan is not None:
                traffic.plans.append(plan)
    return traffic


def _exchange(
    traffic: Traffic,
    message: RecordedMessage,
    fed: dict[str, Topic[Any, Any]],
    answered: dict[str, Topic[Any, Any]],
    gated: dict[str, Topic[Any, Any]],
    published_before: int,
) -> None:
    try:
        exchange = decode(message.data, Exchange)
    except DecodeError:
        traffic.unread["undecodable exchange"] += 1
        return
    topic = topic_for_key(exchange.key)
    split = split_key(exchange.key)
    if topic is None or split is None:
        traffic.unread["exchange on a key outside the catalogue"] += 1
    elif topic.path in fed:
        payload = (
            exchange.request_bytes
            if exchange.request is None
            else msgspec.json.encode(exchange.request)
        )
        traffic.inputs.append(Input(topic, exchange.key, payload, True, exchange.ok))
    elif topic.path in gated:
        identity = request_identity(
            topic.path, exchange.request, exchange.request_bytes, topic.type
        )
        traffic.inputs.append(Input(topic, exchange.key, b"", release=identity))
        traffic.released.append(identity)
    elif topic.path in answered:
        published = traffic.inputs[len(traffic.inputs) - published_before :]
        del traffic.inputs[len(traffic.inputs) - published_before :]
        traffic.answers.add(
            topic.path,
            exchange,
            tuple(Published(i.topic.path, i.key, i.payload) for i in published),
        )
