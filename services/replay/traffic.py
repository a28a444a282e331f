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

What a rebuilt service took in that nothing else records (`schemas.taken`, on
`inputs/<service>`) becomes a marker placed where it took it: before the inputs it had not
seen yet (stamped after its sim time, or making a kb revision after its own) that the
recording has before the record, after all the rest. A reply it took releases the gate
there (instead of at its server's exchange, which can be recorded a clock tick before or
after the asker took the reply); a watched token goes or comes back there; a `Started`
record of a service that ran before in the run restarts it there, the previous process
having ended after the last message it published.
"""

from __future__ import annotations

import collections
import enum
from dataclasses import dataclass, field
from typing import Any

import msgspec

from schemas.base import Kind, Topic
from schemas.catalogue import split_key, topic_for_key
from schemas.execution import EXECUTOR_EVENTS, PlanStarted
from schemas.rpc import RPC_EXCHANGE, Exchange
from schemas.taken import TAKEN_INPUTS, ReplyTaken, Started, TakenInput, TokenSeen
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


class Mark(enum.Enum):
    INPUT = "input"  # a recorded input, fed as recorded
    RELEASE = "release"  # a rebuilt service's reply may go (`gate`)
    TOKEN = "token"  # a watched liveliness token goes or comes back
    STOP = "stop"  # the process of a rebuilt service ended
    RESTART = "restart"  # ... and a new one starts, taking up `resumed`


@dataclass(frozen=True)
class Input:
    """One recorded input: published on `key`, or (`request`) asked of the server of `key`,
    which replied `ok` in the recording; or a marker (`mark`)."""

    topic: Topic[Any, Any]
    key: str
    payload: bytes
    request: bool = False
    recorded_ok: bool = True
    release: str = ""  # RELEASE: the identity of the request whose reply may go
    mark: Mark = Mark.INPUT
    service: str = ""  # STOP, RESTART: whose process
    alive: bool = False  # TOKEN: the token at `key` is there from now on
    resumed: object = None  # RESTART: what the new process takes up
    stamp_ns: int = 0  # INPUT: the sim time it carries
    revision: int = -1  # INPUT: the kb revision its recorded reply names (-1: none)


@dataclass
class Traffic:
    inputs: list[Input] = field(default_factory=list)
    answers: RecordedAnswers = field(default_factory=RecordedAnswers)
    plans: list[Plan] = field(default_factory=list)
    unread: collections.Counter[str] = field(default_factory=collections.Counter)
    released: list[str] = field(default_factory=list)  # identities of the `release` inputs
    tokens: dict[str, bool] = field(default_factory=dict)  # watched token key -> there at start


def sort_traffic(
    messages: tuple[RecordedMessage, ...],
    fed: dict[str, Topic[Any, Any]],
    answered: dict[str, Topic[Any, Any]],
    outputs: frozenset[str],
    gated: dict[str, Topic[Any, Any]] | None = None,
    restartable: frozenset[str] = frozenset(),
    reported: frozenset[str] = frozenset(),
) -> Traffic:
    """Sort `messages` (in replay order) into inputs of the `fed` topics, replies of the
    `answered` queryables (with what their server published while answering) and recorded
    plans. Topics are keyed by path; `outputs` are those the rebuilt services publish;
    exchanges of `gated` ones (asked and served by rebuilt services) become `release`
    markers, placed where the asker took the reply if it said so; `restartable` services
    (rebuilt, with `rebuild`) are restarted where their recorded processes restarted;
    exchanges of `reported` gated ones that no rebuilt asker took are fed (a client outside
    the replay asked them)."""
    traffic = Traffic(answers=RecordedAnswers({p: t.type for p, t in answered.items()}))
    gated = gated or {}
    taken = _taken_records(messages, restartable)
    since_boundary = 0  # inputs published since the last exchange or rebuilt service output
    for index, message in enumerate(messages):
        key = message.channel.topic
        topic = topic_for_key(key)
        if topic is None:
            traffic.unread["key outside the catalogue"] += 1
            continue
        if topic.path == RPC_EXCHANGE.path:
            _exchange(
                traffic, message, fed, answered, gated, since_boundary, taken.replies, reported
            )
            since_boundary = 0
        elif topic.path == TAKEN_INPUTS.path:
            _taken(traffic, message, gated, taken)
        elif topic.path in fed and topic.kind is Kind.PUB:
            stamp_ns = _stamp(message.data)
            traffic.inputs.append(Input(topic, key, message.data, stamp_ns=stamp_ns))
            since_boundary += 1
        if topic.path in outputs:
            since_boundary = 0
        for service in taken.ends.get(index, ()):
            traffic.inputs.append(Input(TAKEN_INPUTS, "", b"", mark=Mark.STOP, service=service))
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
    taken_replies: collections.Counter[str],
    reported: frozenset[str] = frozenset(),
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
        return
    identity = ""
    if topic.path in gated:
        identity = request_identity(
            topic.path, exchange.request, exchange.request_bytes, topic.type
        )
        if taken_replies[identity] > 0:  # its asker says where it took the reply
            taken_replies[identity] -= 1
            return
    if topic.path in fed or topic.path in reported:
        payload = (
            exchange.request_bytes
            if exchange.request is None
            else msgspec.json.encode(exchange.request)
        )
        stamp_ns = exchange.request.get("stamp_ns", 0) if isinstance(exchange.request, dict) else 0
        revision = exchange.reply.get("revision", -1) if isinstance(exchange.reply, dict) else -1
        traffic.inputs.append(
            Input(
                topic,
                exchange.key,
                payload,
                True,
                exchange.ok,
                stamp_ns=stamp_ns if isinstance(stamp_ns, int) else 0,
                revision=revision if isinstance(revision, int) else -1,
            )
        )
    elif topic.path in gated:
        traffic.inputs.append(Input(topic, exchange.key, b"", release=identity, mark=Mark.RELEASE))
        traffic.released.append(identity)
    elif topic.path in answered:
        published = traffic.inputs[len(traffic.inputs) - published_before :]
        del traffic.inputs[len(traffic.inputs) - published_before :]
        traffic.answers.add(
            topic.path,
            exchange,
            tuple(Published(i.topic.path, i.key, i.payload) for i in published),
        )


@dataclass
class _Taken:
    """What a first look at the `inputs/<service>` records says."""

    replies: collections.Counter[str] = field(default_factory=collections.Counter)
    starts: collections.Counter[str] = field(default_factory=collections.Counter)  # so far
    ends: dict[int, list[str]] = field(default_factory=dict)  # message index -> stopped there


def _taken_records(messages: tuple[RecordedMessage, ...], restartable: frozenset[str]) -> _Taken:
    """The identities of the replies taken (by `request_identity`, typed later), and where
    each restartable service's processes but the last spoke for the last time (by the
    Zenoh session of its `Started` record: a process is one session)."""
    taken = _Taken()
    sessions: dict[str, list[str]] = collections.defaultdict(list)  # service -> sessions
    last_said: dict[str, int] = {}  # session -> index of its last message
    for index, message in enumerate(messages):
        session = message.channel.source.split(":", 1)[0]
        if session:
            last_said[session] = index
        topic = topic_for_key(message.channel.topic)
        if topic is None or topic.path != TAKEN_INPUTS.path:
            continue
        record = _decode_taken(message)
        if record is None:
            continue
        match record.input:
            case ReplyTaken(key=key, request=request):
                topic = topic_for_key(key)
                if topic is not None:
                    taken.replies[request_identity(topic.path, request, b"", topic.type)] += 1
            case Started() if record.service in restartable and session:
                sessions[record.service].append(session)
    for service, started in sessions.items():
        for session in started[:-1]:
            taken.ends.setdefault(last_said[session], []).append(service)
    return taken


_TAKEN = msgspec.json.Decoder(TakenInput)


def _decode_taken(message: RecordedMessage) -> TakenInput | None:
    try:
        return _TAKEN.decode(message.data)
    except msgspec.DecodeError:
        return None


def _taken(
    traffic: Traffic, message: RecordedMessage, gated: dict[str, Topic[Any, Any]], taken: _Taken
) -> None:
    record = _decode_taken(message)
    if record is None:
        traffic.unread[f"undecodable {TAKEN_INPUTS.path}"] += 1
        return
    place = _place(traffic.inputs, record.stamp_ns, record.revision)
    match record.input:
        case ReplyTaken(key=key, request=request):
            topic = topic_for_key(key)
            if topic is None or topic.path not in gated:
                return  # answered by a stand-in, or asked of no rebuilt service
            identity = request_identity(topic.path, request, b"", topic.type)
            marker = Input(topic, key, b"", release=identity, mark=Mark.RELEASE)
            traffic.inputs.insert(place, marker)
            traffic.released.append(identity)
        case TokenSeen(key=key, alive=alive):
            traffic.tokens.setdefault(key, not alive)
            marker = Input(TAKEN_INPUTS, key, b"", mark=Mark.TOKEN, alive=alive)
            traffic.inputs.insert(place, marker)
        case Started(resumed=resumed):
            taken.starts[record.service] += 1
            if taken.starts[record.service] == 1 or not message.channel.source:
                return  # the first process: the one built before the feed
            marker = Input(
                TAKEN_INPUTS, "", b"", mark=Mark.RESTART, service=record.service, resumed=resumed
            )
            traffic.inputs.insert(place, marker)


def _place(inputs: list[Input], stamp_ns: int, revision: int) -> int:
    """Where a service whose sim time was `stamp_ns` and kb revision `revision` took an
    input: before the recorded inputs at the end that it cannot have seen (stamped later,
    or making a later revision), after everything else (markers included)."""
    place = len(inputs)
    while place > 0:
        item = inputs[place - 1]
        if item.mark is not Mark.INPUT or (item.stamp_ns <= stamp_ns and item.revision <= revision):
            break
        place -= 1
    return place


class _Stamp(msgspec.Struct):
    stamp_ns: int = 0


_STAMP = msgspec.json.Decoder(_Stamp)


def _stamp(payload: bytes) -> int:
    """The sim stamp a published input carries (0 if it carries none)."""
    try:
        return _STAMP.decode(payload).stamp_ns
    except msgspec.DecodeError:
        return 0
