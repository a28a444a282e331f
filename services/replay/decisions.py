"""Decision replay: run kb, planner and executor in-process on a recording's inputs and
check that they decide what they decided in the recorded run.

The inputs are what the decision services received from outside themselves:
- goal submissions (the executor's recorded `rpc/executor` exchanges),
- skill events (`sim/skill/events`) and the kb updates the robot side sent (the kb's
  recorded `rpc/kb` exchanges for `kb/update`),
- the robot's answers to skill calls (the skill server's recorded exchanges).
They are fed in recorded order, each only once everything the previous one caused has
been handled (`MemoryNetwork.settle`), to fresh in-process services over the in-memory
bus; the planner runs Fast Downward again. The plans the replayed executor starts are
compared with the recorded ones, step for step.
"""

from __future__ import annotations

import threading
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path

import msgspec

from schemas.catalogue import split_key
from schemas.errors import ErrorCode
from schemas.execution import (
    EXECUTOR_EVENTS,
    EXECUTOR_GOAL,
    ExecutionEvent,
    PlanStarted,
    SubmitGoal,
)
from schemas.rpc import Exchange
from schemas.skills import SIM_SKILL, SIM_SKILL_EVENTS, SkillAccepted, SkillCall, SkillEvent
from schemas.world import KB_UPDATE, StateUpdate
from services.executor.service import ExecutorService
from services.kb.knowledge import KnowledgeBase
from services.kb.service import KbService
from services.pddl import Problem
from services.planner.planning import Planner
from services.planner.service import PlannerService
from services.recorder.recovery import RecordingScan
from services.runtime.bus import ServiceError
from services.runtime.codec import convert
from services.runtime.memory_bus import MemoryBus, MemoryNetwork


@dataclass(frozen=True)
class Plan:
    goal_id: str
    revision: int
    steps: tuple[tuple[str, tuple[str, ...]], ...]

    def __str__(self) -> str:
        steps = ", ".join(f"({a} {' '.join(args)})" for a, args in self.steps)
        return f"{self.goal_id}@{self.revision}: {steps}"


@dataclass(frozen=True)
class ReplayResult:
    recorded: tuple[Plan, ...]
    replayed: tuple[Plan, ...]
    inputs: int

    @property
    def same(self) -> bool:
        return self.recorded == self.replayed


@dataclass(frozen=True)
class _Input:
    kind: str  # "goal" | "update" | "event"
    payload: object


def _plan_of(event: ExecutionEvent) -> Plan | None:
    if not isinstance(event.event, PlanStarted):
        return None
    steps = tuple((s.action, tuple(s.args)) for s in event.event.steps)
    return Plan(event.goal_id, event.event.revision, steps)


class _Recording:
    """The parts of a recording that replay needs, in recorded order."""

    def __init__(self, path: Path) -> None:
        self.inputs: list[_Input] = []
        self.skill_replies: dict[str, Exchange] = {}
        self.plans: list[Plan] = []
        for topic, data in _messages(path):
            match topic:
                case "executor/events":
                    plan = _plan_of(msgspec.json.decode(data, type=ExecutionEvent))
                    if plan is not None:
                        self.plans.append(plan)
                case "sim/skill/events":
                    self.inputs.append(_Input("event", msgspec.json.decode(data, type=SkillEvent)))
                case _ if topic.startswith("rpc/"):
                    self._exchange(msgspec.json.decode(data, type=Exchange))

    def _exchange(self, exchange: Exchange) -> None:
        split = split_key(exchange.key)
        path = split[1] if split else ""
        if path == "executor/goal" and exchange.ok:
            request = convert(exchange.request, SubmitGoal | _Other)
            if isinstance(request, SubmitGoal):
                self.inputs.append(_Input("goal", request))
        elif path == "kb/update" and exchange.request is not None:
            self.inputs.append(_Input("update", msgspec.convert(exchange.request, StateUpdate)))
        elif path == "sim/skill" and isinstance(exchange.request, dict):
            self.skill_replies[str(exchange.request.get("skill_id", ""))] = exchange


class _Other(msgspec.Struct, tag=True, tag_field="type"):
    """Any other executor request (a cancel): not replayed."""


def _messages(path: Path) -> Iterator[tuple[str, bytes]]:
    scan = RecordingScan(path)
    ordered = sorted(enumerate(scan.messages()), key=lambda m: (m[1].log_time_ns, m[0]))
    for _, message in ordered:
        split = split_key(message.channel.topic)
        if split is not None and message.channel.message_encoding == "json":
            yield split[1], message.data


def replay_decisions(recording: Path, problem: Problem) -> ReplayResult:
    """Replay `recording`'s inputs into fresh kb, planner and executor for `problem`."""
    recorded = _Recording(recording)
    network = MemoryNetwork()
    buses = {
        name: MemoryBus(network, service=name)
        for name in ("kb", "planner", "executor", "skills", "replay")
    }
    replayed: list[Plan] = []
    lock = threading.Lock()

    def on_event(event: ExecutionEvent, _key: str) -> None:
        plan = _plan_of(event)
        if plan is not None:
            with lock:
                replayed.append(plan)

    def on_skill_call(call: SkillCall, _key: str) -> SkillAccepted:
        exchange = recorded.skill_replies.get(call.skill_id)
        if exchange is None:
            raise ServiceError(
                ErrorCode.INVALID,
                f"replay diverged: skill {call.skill_id!r} was never called in the recording",
            )
        if not exchange.ok:
            raise ServiceError(ErrorCode(exchange.reply["code"]), exchange.reply["detail"])
        return msgspec.convert(exchange.reply, SkillAccepted)

    try:
        KbService(buses["kb"], KnowledgeBase(problem.domain, problem)).start()
        PlannerService(buses["planner"], Planner(problem)).start()
        executor = ExecutorService(buses["executor"], problem)
        executor.start()
        buses["skills"].serve(SIM_SKILL, on_skill_call)
        feeder = buses["replay"]
        feeder.subscribe(EXECUTOR_EVENTS, on_event)
        network.settle()
        for item in recorded.inputs:
            _feed(feeder, item)
            network.settle(timeout_s=120)
    finally:
        for bus in buses.values():
            bus.close()
    return ReplayResult(tuple(recorded.plans), tuple(replayed), len(recorded.inputs))


def _feed(feeder: MemoryBus, item: _Input) -> None:
    match item.payload:
        case SubmitGoal() as request:
            feeder.request(EXECUTOR_GOAL, request, timeout_s=60)
        case StateUpdate() as update:
            feeder.request(KB_UPDATE, update, timeout_s=60)
        case SkillEvent() as event:
            feeder.publish(SIM_SKILL_EVENTS, event)


def describe(result: ReplayResult) -> Iterable[str]:
    yield (
        f"{result.inputs} inputs replayed; {len(result.recorded)} plans recorded, "
        f"{len(result.replayed)} replayed: {'same' if result.same else 'DIFFERENT'}"
    )
    for index in range(max(len(result.recorded), len(result.replayed))):
        old = result.recorded[index] if index < len(result.recorded) else None
        new = result.replayed[index] if index < len(result.replayed) else None
        mark = "=" if old == new else "≠"
        yield f"  {mark} recorded {old}"
        if old != new:
            yield f"    replayed {new}"
