"""Decision replay: rebuild the registered decision services in-process from what the
recording says the run was decided from, feed them the recording's inputs, and check that
they decide what they decided in the recorded run.

Rules:
- What to rebuild and what to feed it is the services' own registrations (`registry`);
  the run's domain, problem, ... come from the recording's metadata (`inputs`), or from
  the caller to replay the run in another world.
- Inputs are fed in recorded order (`run`), each only once the rebuilt services can do
  nothing more without the next (`gate.settled`), over the in-memory bus; the planner runs
  Fast Downward again. Requests to services that are not rebuilt (the robot) get their
  recorded replies (`answers`); replies between rebuilt services are held to their recorded
  place (`gate`: the robot's clock ran while Fast Downward planned).
- The replay is the same when the executor starts the same plans, step for step, every fed
  request is answered as it was (accepted or refused), and no request went unanswered by
  the recording.
"""

from __future__ import annotations

import collections
import threading
import time
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from schemas.base import DEFAULT_NAMESPACE, Topic
from schemas.execution import EXECUTOR_EVENTS, ExecutionEvent
from services.pddl import Problem, parse_domain, parse_problem, write_domain, write_problem
from services.recorder.provenance import RUN_METADATA
from services.replay.errors import ReplayError
from services.replay.gate import GatedBus, ReplyGate, settled
from services.replay.inputs import recorded_names, require, run_files
from services.replay.registry import (
    Registration,
    answered_topics,
    discover,
    fed_topics,
    gated_topics,
    reported_topics,
)
from services.replay.run import read_run
from services.replay.traffic import Input, Mark, Plan, Traffic, plan_of, sort_traffic
from services.runtime.memory_bus import MemoryBus, MemoryNetwork

__all__ = ["Plan", "ReplayResult", "describe", "replay_decisions"]

SETTLE_TIMEOUT_S = 300.0  # one input's consequences, Fast Downward included
REQUEST_TIMEOUT_S = 120.0
FEEDER = "replay"
RECORDED = "recorded"  # the stand-in for services that are not rebuilt
SHOWN_DIVERGED = 3


@dataclass(frozen=True)
class ReplayResult:
    recorded: tuple[Plan, ...]
    replayed: tuple[Plan, ...]
    fed: Mapping[str, int]  # inputs fed, by topic path
    replies_differ: tuple[str, ...] = ()  # fed requests answered otherwise than recorded
    diverged: tuple[str, ...] = ()  # requests the recording has no reply for
    unread: Mapping[str, int] = field(default_factory=dict)  # not inputs, by reason
    services: tuple[str, ...] = ()  # rebuilt in-process

    @property
    def inputs(self) -> int:
        return sum(self.fed.values())

    @property
    def same(self) -> bool:
        return self.recorded == self.replayed and not self.replies_differ and not self.diverged


def replay_decisions(
    recording: Path,
    problem: Problem | None = None,
    *,
    files: Mapping[str, str] | None = None,
    file_names: Mapping[str, str] | None = None,
) -> ReplayResult:
    """Replay the run `recording` belongs to (every part). Its domain and problem come from
    the recording, unless `problem` (and its domain) or `files` (input name -> text, named
    in errors by `file_names`) replace them. Raises ReplayError with one line if the
    recording cannot be replayed, PddlError (file:line) if its domain or problem do not
    parse."""
    run = read_run(recording)
    if not run.metadata:
        raise ReplayError(f"{recording}: the recording has no metadata (not written by refplan?)")
    inputs = run_files(run.metadata, recording)
    inputs.update(files or {})
    if problem is not None:
        inputs["domain"] = write_domain(problem.domain)
        inputs["problem"] = write_problem(problem)
    registrations = discover()
    for registration in registrations:
        require(inputs, registration.needs, registration.service, recording)
    _check_planning_files(inputs, {**recorded_names(run.metadata), **(file_names or {})})
    namespace = run.metadata.get(RUN_METADATA, {}).get("namespace") or DEFAULT_NAMESPACE
    outputs = frozenset(t.path for r in registrations for t in r.produces)
    gated = gated_topics(registrations)
    restartable = frozenset(r.service for r in registrations if r.rebuild is not None)
    traffic = sort_traffic(
        run.messages,
        fed_topics(registrations),
        answered_topics(registrations),
        outputs,
        gated,
        restartable,
        reported_topics(registrations),
    )
    return _replay(registrations, inputs, traffic, namespace, gated)


def _check_planning_files(inputs: Mapping[str, str], names: Mapping[str, str]) -> None:
    """Parse the domain and problem once here, so that an error names their file."""
    if "domain" in inputs:
        domain = parse_domain(inputs["domain"], names.get("domain", "domain"))
        if "problem" in inputs:
            parse_problem(inputs["problem"], domain, names.get("problem", "problem"))


def _replay(
    registrations: tuple[Registration, ...],
    inputs: Mapping[str, str],
    traffic: Traffic,
    namespace: str,
    gated: dict[str, Topic[Any, Any]],
) -> ReplayResult:
    network = MemoryNetwork()
    gate = ReplyGate(traffic.released)
    buses: list[MemoryBus] = []
    request_types = {path: topic.type for path, topic in gated.items()}

    def bus(service: str, rebuilt: bool = False) -> MemoryBus:
        if rebuilt:
            buses.append(
                GatedBus(
                    network,
                    gate,
                    request_types,
                    traffic.answers,
                    namespace=namespace,
                    service=service,
                )
            )
        else:
            buses.append(MemoryBus(network, namespace=namespace, service=service))
        return buses[-1]

    def settle(after: str) -> None:
        _settle(buses, gate, after)

    replayed: list[Plan] = []
    lock = threading.Lock()

    def on_event(event: ExecutionEvent, _key: str) -> None:
        plan = plan_of(event)
        if plan is not None:
            with lock:
                replayed.append(plan)

    fed: collections.Counter[str] = collections.Counter()
    differ: list[str] = []
    by_name = {r.service: r for r in registrations}
    running: dict[str, MemoryBus] = {}
    try:
        feeder = bus(FEEDER)
        feeder.subscribe(EXECUTOR_EVENTS, on_event)
        recorded = bus(RECORDED)
        _stand_in(recorded, answered_topics(registrations), traffic)
        tokens = {k: recorded.declare_token(k) for k, there in traffic.tokens.items() if there}
        for registration in registrations:
            running[registration.service] = bus(registration.service, rebuilt=True)
            registration.build(running[registration.service], inputs)
            settle(f"building the {registration.service}")
        for number, item in enumerate(traffic.inputs, 1):
            match item.mark:
                case Mark.RELEASE:
                    gate.reach(item.release)
                case Mark.TOKEN if item.alive and item.key not in tokens:
                    tokens[item.key] = recorded.declare_token(item.key)
                case Mark.TOKEN if not item.alive and item.key in tokens:
                    tokens.pop(item.key).undeclare()
                case Mark.STOP if item.service in running:
                    _stop(running.pop(item.service), buses, gate)
                case Mark.RESTART:
                    if item.service in running:  # its end was not recorded: it ends here
                        _stop(running.pop(item.service), buses, gate)
                    running[item.service] = bus(item.service, rebuilt=True)
                    rebuild = by_name[item.service].rebuild
                    assert rebuild is not None  # only restartable services get RESTART
                    rebuild(running[item.service], inputs, item.resumed)
                case Mark.INPUT:
                    if not _feed(feeder, item):
                        differ.append(f"input {number} ({item.topic.path}): {_verdict(item)}")
                    fed[item.topic.path] += 1
            settle(f"input {number} ({item.topic.path or item.mark.value})")
        gate.open_all()
        settle("the last input")
    finally:
        for each in reversed(buses):
            each.close()
    return ReplayResult(
        recorded=tuple(traffic.plans),
        replayed=tuple(replayed),
        fed=dict(fed + traffic.answers.published),
        replies_differ=tuple(differ),
        diverged=tuple(traffic.answers.diverged),
        unread=dict(traffic.unread),
        services=tuple(r.service for r in registrations),
    )


def _stop(bus: MemoryBus, buses: list[MemoryBus], gate: ReplyGate) -> None:
    """End a rebuilt service's process: no more inputs; requests it asked that never got
    through in the recording die with it."""
    buses.remove(bus)
    gate.stopped(bus)
    bus.close()


def _stand_in(bus: MemoryBus, answered: dict[str, Topic[Any, Any]], traffic: Traffic) -> None:
    for path, topic in answered.items():
        bus.serve_raw(bus.key(topic), _answerer(path, traffic, bus))


def _answerer(
    path: str, traffic: Traffic, bus: MemoryBus
) -> Callable[[str, bytes], tuple[bool, bytes]]:
    def answer(key: str, payload: bytes) -> tuple[bool, bytes]:
        return traffic.answers.answer(path, key, payload, bus.put_raw)

    return answer


def _feed(feeder: MemoryBus, item: Input) -> bool:
    """Feed one input; False if a request was answered otherwise than recorded."""
    if not item.request:
        feeder.put_raw(item.key, item.payload)
        return True
    answer = feeder.request_raw(item.key, item.payload, REQUEST_TIMEOUT_S)
    ok = answer is not None and answer[0]
    return ok == item.recorded_ok


def _verdict(item: Input) -> str:
    recorded = "accepted" if item.recorded_ok else "refused"
    replayed = "refused" if item.recorded_ok else "accepted"
    return f"{recorded} in the recording, {replayed} in replay"


def _settle(buses: list[MemoryBus], gate: ReplyGate, after: str) -> None:
    """Wait until the rebuilt services can do nothing more before the next input (twice
    in a row: work handed from one bus to another between two looks is seen the second)."""
    deadline = time.monotonic() + SETTLE_TIMEOUT_S
    calm = 0
    while calm < 2:
        calm = calm + 1 if settled(buses, gate) else 0
        if calm == 0:
            if time.monotonic() > deadline:
                busy = ", ".join(b.service for b in buses if b.dispatcher.busy)
                raise ReplayError(
                    f"replay stalled after {after}: still busy after {SETTLE_TIMEOUT_S:g} s: {busy}"
                )
            time.sleep(0.001)


def describe(result: ReplayResult) -> Iterable[str]:
    fed = ", ".join(f"{path} {count}" for path, count in sorted(result.fed.items()))
    yield (
        f"{result.inputs} inputs replayed ({fed or 'none'}) into "
        f"{', '.join(result.services)}; {len(result.recorded)} plans recorded, "
        f"{len(result.replayed)} replayed: {'same' if result.same else 'DIFFERENT'}"
    )
    for index in range(max(len(result.recorded), len(result.replayed))):
        old = result.recorded[index] if index < len(result.recorded) else None
        new = result.replayed[index] if index < len(result.replayed) else None
        mark = "=" if old == new else "≠"
        yield f"  {mark} recorded {old}"
        if old != new:
            yield f"    replayed {new}"
    for line in result.replies_differ:
        yield f"  ≠ {line}"
    for identity in result.diverged[:SHOWN_DIVERGED]:
        yield f"  ≠ asked, but never asked in the recording: {identity}"
    if len(result.diverged) > SHOWN_DIVERGED:
        yield f"  ≠ ... and {len(result.diverged) - SHOWN_DIVERGED} more requests"
    for reason, count in sorted(result.unread.items()):
        yield f"  (not an input: {count} x {reason})"
