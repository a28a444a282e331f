"""The planner service over the in-memory bus: bad limits get a typed INVALID reply."""

from __future__ import annotations

import math
from collections.abc import Iterator

import pytest

from schemas.errors import ErrorCode
from schemas.goals import PddlGoal
from schemas.plans import PLANNER_PLAN, PlanOutcome, PlanRequest
from services.kb.knowledge import KnowledgeBase
from services.kb.service import KbService
from services.planner.planning import Planner
from services.planner.service import PlannerService
from services.runtime.bus import RequestError
from services.runtime.memory_bus import MemoryBus, MemoryNetwork
from tests.executor.loop import FETCH

pytestmark = pytest.mark.integration

GOAL = PddlGoal(pddl="(= (position cup1) dining-table)")


@pytest.fixture
def client() -> Iterator[MemoryBus]:
    network = MemoryNetwork()
    buses = [MemoryBus(network, service=name) for name in ("kb", "planner", "client")]
    KbService(buses[0], KnowledgeBase(FETCH.domain, FETCH)).start()
    PlannerService(buses[1], Planner(FETCH)).start()
    yield buses[2]
    for bus in buses:
        bus.close()


@pytest.mark.parametrize("time_limit_s", [1e300, -1.0, 300.5])
def test_a_time_limit_out_of_range_is_refused_with_the_range(
    client: MemoryBus, time_limit_s: float
) -> None:
    request = PlanRequest(domain="household", revision=0, goal=GOAL, time_limit_s=time_limit_s)
    with pytest.raises(RequestError) as refused:
        client.request(PLANNER_PLAN, request, timeout_s=30)
    assert refused.value.code is ErrorCode.INVALID
    detail = refused.value.reply.detail
    assert f"time_limit_s={time_limit_s!r} is out of range" in detail
    assert "(0, 300]" in detail
    fine = client.request(PLANNER_PLAN, PlanRequest(domain="household", revision=0, goal=GOAL))
    assert fine.outcome is PlanOutcome.SOLVED, "still serving"


@pytest.mark.parametrize("time_limit_s", [math.inf, math.nan])
def test_a_time_limit_json_cannot_carry_is_refused_as_malformed(
    client: MemoryBus, time_limit_s: float
) -> None:
    """JSON has no NaN or infinity (they are written as null): a typed MALFORMED reply
    names the field; the planner's own check refuses them too (test_planning)."""
    request = PlanRequest(domain="household", revision=0, goal=GOAL, time_limit_s=time_limit_s)
    with pytest.raises(RequestError) as refused:
        client.request(PLANNER_PLAN, request, timeout_s=30)
    assert refused.value.code is ErrorCode.MALFORMED
    assert "$.time_limit_s" in refused.value.reply.detail
