"""What a run of an experiment did, read from its recording alone (never from printed text).

From the run's MCAP (`services.recorder.runs.open_run`), for the goal `goal_id`:
- outcome, reason: how the goal ended (its GoalReached / GoalFailed / GoalCancelled; none
  if the recording holds no end);
- actions_scheduled, actions_succeeded, replans: its StepStarted, StepSucceeded and
  Replanned events;
- sim_s, wall_s: from the executor's answer to the goal's submission (its `rpc/executor`
  record: log time is sim time, publish time the executor's Zenoh clock, i.e. wall time)
  to the goal's end event;
- per disturbance the simulation applied: when (sim time), the new plan's first dispatched
  step after it (the first StepStarted after a Replanned at or after the disturbance),
  `replan_latency_sim_s` between the two in sim time, and `decision_latency_wall_s`
  from the first camera frame stamped at or after the disturbance (the first that shows
  it: a frame renders after the step's changes) to that dispatch, both by their publish
  times. The recording holds publish times, not the times a service received a sample;
  on loopback the two differ by well under a millisecond (NOTES: a round trip ~0.25 ms).
- perception_errors_mm: for every object perception reported, its distance to the
  object's `sim/truth` position at the same stamp.

When a disturbance was applied comes from the simulation's own record: each armed
disturbance (`sim/input`) fires at its step (`AtStep`), at the next boundary (no
trigger), or with the first skill event its trigger matches (`fired_on`, the rule the
simulation applies).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import msgspec

from schemas.clock import CLOCK, Clock
from schemas.disturb import AtStep, Disturbance, OnSkill
from schemas.execution import (
    EXECUTOR_EVENTS,
    ExecutionEvent,
    GoalCancelled,
    GoalFailed,
    GoalReached,
    Replanned,
    StepStarted,
    StepSucceeded,
)
from schemas.perception import PERCEPTION_OBJECTS, ObjectObservations
from schemas.rpc import Exchange
from schemas.sim import SIM_INPUT, SIM_TRUTH, SimInput, SimTruth
from schemas.skills import SIM_SKILL_EVENTS, SkillEvent
from services.recorder.recovery import RecordedMessage
from services.recorder.runs import RecordedRun
from services.world.disturbance_script import fired_on

NS = 1_000_000_000
EXECUTOR_RPC = "rpc/executor"


@dataclass(frozen=True)
class DisturbanceFigures:
    disturbance_id: str
    applied_sim_s: float
    dispatched_sim_s: float | None  # the new plan's first step (None: no new plan)
    replan_latency_sim_s: float | None
    decision_latency_wall_s: float | None


@dataclass(frozen=True)
class RunFigures:
    outcome: str  # reached, failed, cancelled or none
    reason: str
    actions_scheduled: int
    actions_succeeded: int
    replans: int
    sim_s: float | None
    wall_s: float | None
    disturbances: tuple[DisturbanceFigures, ...]
    perception_errors_mm: tuple[float, ...] = field(repr=False)


@dataclass
class Timeline:
    """The recording's messages this module reads, in log-time order."""

    events: list[tuple[RecordedMessage, ExecutionEvent]] = field(default_factory=list)
    submitted: RecordedMessage | None = None
    armed: list[SimInput] = field(default_factory=list)
    skill_events: list[SkillEvent] = field(default_factory=list)
    frames: list[RecordedMessage] = field(default_factory=list)
    truth: dict[int, SimTruth] = field(default_factory=dict)
    seen: list[ObjectObservations] = field(default_factory=list)
    dt_ns: int = 0


def _path(topic: str) -> str:
    """The key without `refplan/<namespace>/`."""
    return topic.split("/", 2)[2] if topic.count("/") >= 2 else topic


def _timeline(run: RecordedRun, goal_id: str) -> Timeline:
    line = Timeline()
    for message in run.messages:
        path = _path(message.channel.topic)
        data = message.data
        if path == EXECUTOR_EVENTS.path:
            event = msgspec.json.decode(data, type=ExecutionEvent)
            if event.goal_id == goal_id:
                line.events.append((message, event))
        elif path == EXECUTOR_RPC and line.submitted is None:
            exchange = msgspec.json.decode(data, type=Exchange)
            request = exchange.request
            if (
                exchange.ok
                and isinstance(request, dict)
                and request.get("type") == "SubmitGoal"
                and request.get("goal_id") == goal_id
            ):
                line.submitted = message
        elif path == SIM_INPUT.path:
            taken = msgspec.json.decode(data, type=SimInput)
            if taken.disturbance is not None:
                line.armed.append(taken)
        elif path == SIM_SKILL_EVENTS.path:
            line.skill_events.append(msgspec.json.decode(data, type=SkillEvent))
        elif path.startswith("sim/camera/") and path.endswith("/image"):
            line.frames.append(message)
        elif path == SIM_TRUTH.path:
            truth = msgspec.json.decode(data, type=SimTruth)
            line.truth[truth.stamp_ns] = truth
        elif path == PERCEPTION_OBJECTS.path:
            line.seen.append(msgspec.json.decode(data, type=ObjectObservations))
        elif path == CLOCK.path and not line.dt_ns:
            line.dt_ns = msgspec.json.decode(data, type=Clock).dt_ns
    return line


def applied_disturbances(line: Timeline) -> list[tuple[str, int]]:
    """(disturbance id, sim ns it took effect) of every armed disturbance that fired."""
    applied: list[tuple[str, int]] = []
    pending: list[Disturbance] = []
    armed_at: dict[str, int] = {}
    for taken in line.armed:
        assert taken.disturbance is not None
        disturbance = taken.disturbance
        match disturbance.when:
            case None:
                applied.append((disturbance.disturbance_id, taken.step * line.dt_ns))
            case AtStep(step=step):
                applied.append((disturbance.disturbance_id, max(step, taken.step) * line.dt_ns))
            case OnSkill():
                pending.append(disturbance)
                armed_at[disturbance.disturbance_id] = taken.stamp_ns
    for event in line.skill_events:
        ready = [d for d in pending if armed_at[d.disturbance_id] <= event.stamp_ns]
        for fired in fired_on(ready, event.action, tuple(event.args), event.status):
            pending.remove(fired)
            applied.append((fired.disturbance_id, event.stamp_ns))
    return sorted(applied, key=lambda entry: entry[1])


def _disturbance_figures(line: Timeline, disturbance_id: str, at_ns: int) -> DisturbanceFigures:
    dispatched: RecordedMessage | None = None
    replanned = False
    for message, event in line.events:
        if message.log_time_ns < at_ns:
            continue
        if isinstance(event.event, Replanned):
            replanned = True
        elif replanned and isinstance(event.event, StepStarted):
            dispatched = message
            break
    frame = next((f for f in line.frames if f.log_time_ns >= at_ns), None)
    decision = None
    if dispatched is not None and frame is not None:
        decision = (dispatched.publish_time_ns - frame.publish_time_ns) / NS
    return DisturbanceFigures(
        disturbance_id=disturbance_id,
        applied_sim_s=at_ns / NS,
        dispatched_sim_s=None if dispatched is None else dispatched.log_time_ns / NS,
        replan_latency_sim_s=None if dispatched is None else (dispatched.log_time_ns - at_ns) / NS,
        decision_latency_wall_s=decision,
    )


def _perception_errors_mm(line: Timeline) -> list[float]:
    errors = []
    for frame in line.seen:
        truth = line.truth.get(frame.stamp_ns)
        if truth is None:
            continue
        true = {o.name: o.pose.position for o in truth.objects}
        for seen in frame.objects:
            if seen.object in true:
                errors.append(math.dist(seen.pose.position, true[seen.object]) * 1e3)
    return errors


def run_figures(run: RecordedRun, goal_id: str) -> RunFigures:
    line = _timeline(run, goal_id)
    changes = [event.event for _message, event in line.events]
    end = next(
        (
            (message, event.event)
            for message, event in line.events
            if isinstance(event.event, GoalReached | GoalFailed | GoalCancelled)
        ),
        None,
    )
    outcome, reason = "none", "the recording holds no end of the goal"
    sim_s = wall_s = None
    if end is not None:
        message, ended = end
        outcome = {GoalReached: "reached", GoalFailed: "failed"}.get(type(ended), "cancelled")
        reason = ended.reason if isinstance(ended, GoalFailed) else ""
        if line.submitted is not None:
            sim_s = (message.log_time_ns - line.submitted.log_time_ns) / NS
            wall_s = (message.publish_time_ns - line.submitted.publish_time_ns) / NS
    return RunFigures(
        outcome=outcome,
        reason=reason,
        actions_scheduled=sum(isinstance(c, StepStarted) for c in changes),
        actions_succeeded=sum(isinstance(c, StepSucceeded) for c in changes),
        replans=sum(isinstance(c, Replanned) for c in changes),
        sim_s=sim_s,
        wall_s=wall_s,
        disturbances=tuple(
            _disturbance_figures(line, name, at_ns) for name, at_ns in applied_disturbances(line)
        ),
        perception_errors_mm=tuple(_perception_errors_mm(line)),
    )
