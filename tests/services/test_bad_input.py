"""Bad input on every key of planner, executor and skill server (over the in-memory bus):
malformed payloads, wrong types, unknown objects. Each gets a clear error where a reply is
expected, nothing changes, and the service keeps serving."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from schemas.disturb import SIM_DISTURB, Disturbance, MoveObject, RemoveObject
from schemas.errors import ErrorCode
from schemas.execution import EXECUTOR_EVENTS, EXECUTOR_GOAL, CancelGoal, SubmitGoal
from schemas.goals import ActionGoal, ArgumentChoice, PddlGoal
from schemas.plans import PLANNER_PLAN, PlanOutcome, PlanRequest
from schemas.skills import SIM_SKILL, SIM_SKILL_CANCEL, SIM_SKILL_EVENTS, SkillCall, SkillCancel
from schemas.world import KB_DELTA, KB_QUERY, KB_STATE, StateQuery
from services.executor.service import ExecutorService
from services.kb.knowledge import KnowledgeBase
from services.kb.service import KbService
from services.planner.planning import Planner
from services.planner.service import PlannerService
from services.runtime.bus import RequestError
from services.runtime.memory_bus import MemoryBus, MemoryNetwork
from services.skills.symbolic import SymbolicRobot
from services.world.robot_server import RobotServer
from tests.executor.loop import FETCH
from tests.support.garbage import garbage_payloads

GOAL = PddlGoal(pddl="(= (position cup1) dining-table)")


class System:
    def __init__(self) -> None:
        self.network = MemoryNetwork()
        self.buses = {
            n: MemoryBus(self.network, service=n)
            for n in ("kb", "planner", "executor", "skills", "client")
        }
        KbService(self.buses["kb"], KnowledgeBase(FETCH.domain, FETCH)).start()
        self.planner = PlannerService(self.buses["planner"], Planner(FETCH))
        self.planner.start()
        self.executor = ExecutorService(self.buses["executor"], FETCH)
        self.executor.start()
        self.skills = RobotServer(self.buses["skills"], SymbolicRobot(FETCH, {"*": 2}), dt_ns=1)
        self.skills.start()
        self.client = self.buses["client"]

    def flood(self, *topics: object) -> int:
        """Send 1,000 garbage payloads to each key; return how many requests were refused."""
        refused = 0
        for topic in topics:
            key = self.client.key(topic)  # type: ignore[arg-type]
            for payload in garbage_payloads(1_000, seed=len(key)):
                if topic in (KB_STATE, KB_DELTA, SIM_SKILL_EVENTS):
                    self.client.put_raw(key, payload)
                else:
                    answer = self.client.request_raw(key, payload, 5.0)
                    assert answer is not None, f"no reply on {key}"
                    refused += not answer[0]
        self.network.settle()
        return refused

    def close(self) -> None:
        for bus in self.buses.values():
            bus.close()


@pytest.fixture
def system() -> Iterator[System]:
    running = System()
    yield running
    running.close()


def error_of(system: System, topic: object, request: object) -> RequestError:
    with pytest.raises(RequestError) as error:
        system.client.request(topic, request, timeout_s=30)  # type: ignore[arg-type]
    return error.value


def test_planner_survives_garbage_and_names_bad_goals(system: System) -> None:
    assert system.flood(PLANNER_PLAN, KB_STATE) >= 990
    plan = system.client.request(
        PLANNER_PLAN, PlanRequest(domain="household", revision=0, goal=GOAL), timeout_s=30
    )
    assert plan.outcome is PlanOutcome.SOLVED and len(plan.steps) == 5
    bad = system.client.request(
        PLANNER_PLAN,
        PlanRequest(
            domain="household", revision=0, goal=PddlGoal(pddl="(= (position cup9) dining-table)")
        ),
    )
    assert bad.outcome is PlanOutcome.INVALID_GOAL and "unknown object 'cup9'" in bad.reason
    wrong = error_of(system, PLANNER_PLAN, PlanRequest(domain="kitchen", revision=0, goal=GOAL))
    assert wrong.code is ErrorCode.INVALID and "not 'kitchen'" in wrong.reply.detail
    missing = error_of(
        system, PLANNER_PLAN, PlanRequest(domain="household", revision=99, goal=GOAL)
    )
    assert missing.code is ErrorCode.NOT_FOUND and "revision 99" in missing.reply.detail


def test_executor_survives_garbage_and_refuses_bad_goals(system: System) -> None:
    assert system.flood(EXECUTOR_GOAL, KB_DELTA, SIM_SKILL_EVENTS) >= 990
    assert system.executor.execution is None, "garbage started nothing"
    unknown = error_of(
        system,
        EXECUTOR_GOAL,
        SubmitGoal(
            goal_id="g",
            goal=ActionGoal(
                action="drop",
                arguments=(
                    ArgumentChoice(objects=("omnirob",)),
                    ArgumentChoice(objects=("cup9",)),
                    ArgumentChoice(objects=("dining-table",)),
                ),
            ),
        ),
    )
    assert unknown.code is ErrorCode.INVALID and "'cup9' is unknown" in unknown.reply.detail
    typed = error_of(
        system,
        EXECUTOR_GOAL,
        SubmitGoal(
            goal_id="g",
            goal=ActionGoal(
                action="drop",
                arguments=(
                    ArgumentChoice(objects=("omnirob",)),
                    ArgumentChoice(objects=("cup1",)),
                    ArgumentChoice(objects=("me",)),
                ),
            ),
        ),
    )
    assert "must be a furniture: 'me' is a human" in typed.reply.detail
    assert error_of(system, EXECUTOR_GOAL, CancelGoal(goal_id="nope")).code is ErrorCode.NOT_FOUND
    assert error_of(system, EXECUTOR_GOAL, SubmitGoal(goal=GOAL)).code is ErrorCode.INVALID
    assert system.executor.execution is None


def test_skill_server_survives_garbage_and_refuses_impossible_skills(system: System) -> None:
    assert system.flood(SIM_SKILL, SIM_DISTURB, KB_DELTA) >= 1_980
    before = system.client.request(KB_QUERY, StateQuery())
    grasp = error_of(
        system,
        SIM_SKILL,
        SkillCall(skill_id="k", action="grasp", args=("omnirob", "cup1", "shelf-left")),
    )
    assert grasp.code is ErrorCode.INVALID and "precondition does not hold" in grasp.reply.detail
    fly = error_of(system, SIM_SKILL, SkillCall(skill_id="k", action="fly", args=()))
    assert "no skill for action 'fly'" in fly.reply.detail
    typed = error_of(
        system,
        SIM_SKILL,
        SkillCall(skill_id="k", action="approach", args=("me", "shelf-left", "pantry")),
    )
    assert "'me' of type 'human' cannot be ?r - robot" in typed.reply.detail
    gone = error_of(
        system,
        SIM_DISTURB,
        Disturbance(disturbance_id="d", change=MoveObject(object="cup9", to="shelf-right")),
    )
    assert "unknown object 'cup9'" in gone.reply.detail
    removal = error_of(
        system, SIM_DISTURB, Disturbance(disturbance_id="d", change=RemoveObject(object="cup1"))
    )
    assert "can only move an object" in removal.reply.detail
    assert system.client.request(KB_QUERY, StateQuery()) == before
    accepted = system.client.request(
        SIM_SKILL,
        SkillCall(skill_id="k", action="approach", args=("omnirob", "shelf-left", "pantry")),
    )
    assert accepted.skill_id == "k"


def test_executor_plans_a_description_against_the_world_as_it_is(system: System) -> None:
    """A goal whose description no object fits any more fails with that reason."""
    events: list = []
    system.client.subscribe(EXECUTOR_EVENTS, lambda event, key: events.append(event.event))
    on_the_right_shelf = ArgumentChoice(
        objects=("cup1",),
        words="a cup on the right shelf",
        condition="(and (exists (?v - cup) (= ?x ?v)) (= (position ?x) shelf-right))",
    )
    system.client.request(
        EXECUTOR_GOAL,
        SubmitGoal(
            goal_id="g",
            goal=ActionGoal(
                action="drop",
                arguments=(
                    ArgumentChoice(objects=("omnirob",)),
                    on_the_right_shelf,
                    ArgumentChoice(objects=("dining-table",)),
                ),
            ),
        ),
    )
    system.network.settle()
    (failed,) = events
    assert failed.outcome is PlanOutcome.INVALID_GOAL
    assert "nothing is a cup on the right shelf any more" in failed.reason


def test_cancelling_a_goal_stops_the_robots_skill(system: System) -> None:
    skill_events: list = []
    system.client.subscribe(SIM_SKILL_EVENTS, lambda event, key: skill_events.append(event))
    system.client.request(EXECUTOR_GOAL, SubmitGoal(goal_id="g", goal=GOAL))
    system.network.settle()
    assert [e.status.value for e in skill_events] == ["started"], "the approach runs"
    system.client.request(EXECUTOR_GOAL, CancelGoal(goal_id="g"))
    system.network.settle()
    stopped = skill_events[-1]
    assert stopped.status.value == "failed" and stopped.reason == "cancelled"
    assert system.client.request(KB_QUERY, StateQuery()).revision == 0
    again = error_of(system, SIM_SKILL_CANCEL, SkillCancel(skill_id=stopped.skill_id))
    assert again.code is ErrorCode.NOT_FOUND


def test_a_second_goal_is_refused_while_the_first_runs(system: System) -> None:
    system.client.request(EXECUTOR_GOAL, SubmitGoal(goal_id="first", goal=GOAL))
    busy = error_of(system, EXECUTOR_GOAL, SubmitGoal(goal_id="second", goal=GOAL))
    assert busy.code is ErrorCode.CONFLICT and "busy with goal 'first'" in busy.reply.detail
    system.network.settle()
    assert system.executor.execution is not None
    assert system.executor.execution.goal_id == "first"
