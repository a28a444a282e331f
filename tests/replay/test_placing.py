"""Where replay puts what the recording cannot put in place by file order: the samples a
restarted recorder fetched from the publishers' caches, and the inputs a service says it
took (`inputs/<service>`)."""

from __future__ import annotations

import msgspec

from schemas.clock import CLOCK, Clock
from schemas.goals import PddlGoal
from schemas.plans import PLANNER_PLAN, PlanRequest
from schemas.taken import TAKEN_INPUTS, ReplyTaken, TakenInput, TokenSeen
from services.recorder.recovery import RecordedChannel, RecordedMessage
from services.replay.answers import request_identity
from services.replay.run import in_publication_order
from services.replay.traffic import Mark, sort_traffic

NS = "refplan/default/"


def message(key: str, data: bytes, published_ns: int = 0, source: str = "") -> RecordedMessage:
    channel = RecordedChannel(id=1, topic=NS + key, message_encoding="json", source=source)
    log_time_ns = 1
    return RecordedMessage(channel, log_time_ns, published_ns or log_time_ns, 0, data)


def tick(stamp_ns: int, published_ns: int = 0) -> RecordedMessage:
    data = msgspec.json.encode(Clock(stamp_ns=stamp_ns, step=stamp_ns, dt_ns=1))
    return message("sim/clock", data, published_ns, "robot:1")


def test_samples_fetched_from_caches_go_back_to_where_they_were_published() -> None:
    # The restarted recorder got the clock's cached ticks after newer samples of others.
    live = message("kb/delta", b"{}", published_ns=1_000 + 50, source="kb:1")
    fetched = [tick(1, 1_000 + 10), tick(2, 1_000 + 40), tick(3, 1_000 + 60)]
    untimed = message("sim/camera/front/image", b"x")
    order = in_publication_order([live, untimed, *fetched])
    assert order == [fetched[0], fetched[1], live, untimed, fetched[2]]


def test_samples_in_order_keep_file_order() -> None:
    samples = [tick(n, 1_000 + n) for n in range(5)]
    assert in_publication_order(samples) == samples


def taken(stamp_ns: int, change: object, revision: int = -1) -> RecordedMessage:
    record = TakenInput(stamp_ns=stamp_ns, service="executor", input=change, revision=revision)  # type: ignore[arg-type]
    return message("inputs/executor", msgspec.json.encode(record), source="exec:1")


def test_a_taken_reply_is_released_after_what_its_asker_had_seen_and_before_the_rest() -> None:
    request = PlanRequest(
        stamp_ns=5, domain="d", revision=0, goal=PddlGoal(pddl="(p)"), goal_id="g"
    )
    key = NS + PLANNER_PLAN.path
    reply_taken = ReplyTaken(key=key, request=msgspec.to_builtins(request))
    # The executor took the plan at sim time 20; the tick of 30 was recorded before it said so.
    messages = (tick(10), tick(20), tick(30), taken(20, reply_taken))
    fed = {CLOCK.path: CLOCK}
    traffic = sort_traffic(
        messages, fed, {}, frozenset({TAKEN_INPUTS.path}), {PLANNER_PLAN.path: PLANNER_PLAN}
    )
    marks = [(i.mark, i.stamp_ns) for i in traffic.inputs]
    assert marks == [(Mark.INPUT, 10), (Mark.INPUT, 20), (Mark.RELEASE, 0), (Mark.INPUT, 30)]
    identity = request_identity(PLANNER_PLAN.path, msgspec.to_builtins(request), b"", PlanRequest)
    assert traffic.released == [identity]


def test_a_token_change_is_placed_and_the_token_is_there_at_the_start() -> None:
    robot = NS + "health/skills"
    messages = (tick(10), tick(20), taken(10, TokenSeen(key=robot, alive=False)), tick(30))
    traffic = sort_traffic(messages, {CLOCK.path: CLOCK}, {}, frozenset({TAKEN_INPUTS.path}))
    marks = [(i.mark, i.stamp_ns) for i in traffic.inputs]
    assert marks == [(Mark.INPUT, 10), (Mark.TOKEN, 0), (Mark.INPUT, 20), (Mark.INPUT, 30)]
    assert traffic.tokens == {robot: True}
