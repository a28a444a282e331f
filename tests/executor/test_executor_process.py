"""The executor process under real Zenoh, beside a real kb, with a slow planner (a test
double that answers only when the test lets it): the executor's handler never waits for
the planner, and a planner too busy to answer in time is asked again, not taken for a
malformed one."""

from __future__ import annotations

import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from schemas.execution import EXECUTOR_GOAL, CancelGoal, GoalCancelled, PlanStarted
from schemas.goals import PddlGoal
from schemas.plans import PLANNER_PLAN, PlanReply, PlanRequest
from services.planner.planning import Planner
from services.runtime.zenoh_bus import ZenohBus
from tests.executor.loop import FETCH, REPO
from tests.support.closed_loop import GoalWatcher
from tests.support.net import client_bus
from tests.support.waiting import wait_for

pytestmark = pytest.mark.integration

HOUSEHOLD = REPO / "domains" / "household"
CUP_ON_TABLE = PddlGoal(pddl="(= (position cup1) dining-table)")


def spawn(module: str, env: dict[str, str], *args: str) -> subprocess.Popen[bytes]:
    return subprocess.Popen(
        [
            sys.executable,
            "-m",
            module,
            "--domain",
            str(HOUSEHOLD / "domain.pddl"),
            "--problem",
            str(HOUSEHOLD / "problems" / "fetch-cup.pddl"),
            *args,
        ],
        env=env,
        stderr=subprocess.DEVNULL,
    )


@pytest.fixture
def kb_and_executor(
    router: ZenohBus, service_env: dict[str, str], tmp_path: Path
) -> Iterator[None]:
    kb = spawn("services.kb", service_env)
    executor = spawn(
        "services.executor", service_env, "--run-dir", str(tmp_path), "--plan-timeout-s", "1"
    )
    try:
        for name in ("kb", "executor"):
            wait_for(
                lambda name=name: router.alive_tokens(f"refplan/default/health/{name}"),  # type: ignore[misc]
                30,
                f"{name} to be ready",
            )
        yield
    finally:
        for process in (executor, kb):
            process.terminate()
        for process in (executor, kb):
            try:
                process.wait(10)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()


class SlowPlanner:
    """Serves `planner/plan`; holds each request until `release` is set (or `hold_s`
    passed), then answers with a real plan of the fetch task from its initial state."""

    def __init__(self, bus: ZenohBus, hold_s: float) -> None:
        self.release = threading.Event()
        self.hold_s = hold_s
        self.requests = 0
        self.planner = Planner(FETCH)
        bus.serve(PLANNER_PLAN, self.on_plan)

    def on_plan(self, request: PlanRequest, _key: str) -> PlanReply:
        self.requests += 1
        if self.requests == 1:
            self.release.wait(self.hold_s)
        planned, _ = self.planner.plan(FETCH.init, request.goal)
        return PlanReply(
            outcome=planned.outcome,
            revision=request.revision,
            steps=planned.steps,
            plan_id=f"slow{self.requests}",
            goal_id=request.goal_id,
        )


@pytest.mark.usefixtures("kb_and_executor")
def test_a_cancel_sent_while_the_planner_works_is_answered_at_once(router: ZenohBus) -> None:
    with client_bus(router.endpoint) as client, client_bus(router.endpoint, "planner") as host:
        planner = SlowPlanner(host, hold_s=5.0)
        watcher = GoalWatcher(client)
        watcher.submit("g", CUP_ON_TABLE)
        wait_for(lambda: planner.requests >= 1, 10, "the plan request")
        sent = time.monotonic()
        accepted = client.request(EXECUTOR_GOAL, CancelGoal(goal_id="g"), timeout_s=2.0)
        answered_s = time.monotonic() - sent
        assert accepted.goal_id == "g"
        assert answered_s < 1.0, f"the cancel waited {answered_s:.2f} s for the planner"
        assert isinstance(wait_for(lambda: watcher.ended("g"), 5, "the cancel"), GoalCancelled)
        planner.release.set()


@pytest.mark.usefixtures("kb_and_executor")
def test_a_planner_busy_past_the_reply_timeout_is_asked_again_not_called_malformed(
    router: ZenohBus,
) -> None:
    # The first request is held 2.5 s; the executor waits 1 s per reply (--plan-timeout-s).
    with client_bus(router.endpoint) as client, client_bus(router.endpoint, "planner") as host:
        planner = SlowPlanner(host, hold_s=2.5)
        watcher = GoalWatcher(client)
        watcher.submit("g", CUP_ON_TABLE)
        started = wait_for(
            lambda: (
                next((e for e in watcher.of("g") if isinstance(e, PlanStarted)), None)
                or watcher.ended("g")
            ),
            20,
            "a plan or the end of the goal",
        )
        assert isinstance(started, PlanStarted), watcher.kinds("g")
        assert started.plan_id != "slow1", "the reply to the first (timed out) request"
        assert planner.requests >= 2
        client.request(EXECUTOR_GOAL, CancelGoal(goal_id="g"), timeout_s=2.0)
