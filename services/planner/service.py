"""The planner service: plans requests against the kb's states, by revision.

Plans are made one at a time, on the bus's dispatcher, and that is deliberate:
- the planner is a decision service, a function of its inputs in order; a kb state that
  arrives while Fast Downward runs is kept after the plan, and cannot change it (a
  request names the revision it plans from);
- health is the liveliness token, held by the Zenoh session, not by the dispatcher: the
  planner stays ready while it plans;
- a search takes a whole core and up to the memory cap; searches side by side would
  take those from the other services of a small machine (two cores here), and a queue
  of them makes every answer later than one at a time does;
- a request that waits behind a running plan is answered after it, within a bound: the
  running plan ends at its wall deadline at the latest (`services.pddl.fast_downward`).
Stopping the service stops the running search (`Planner.stop`) before the bus closes.
"""

from __future__ import annotations

import collections
import logging

from schemas.errors import ErrorCode
from schemas.plans import PLANNER_PLAN, PlanOutcome, PlanReply, PlanRequest
from schemas.world import KB_QUERY, KB_STATE, StateQuery, WorldState
from services.pddl import State
from services.planner.planning import InvalidLimit, Planner, requested_time_limit
from services.runtime.bus import Bus, RequestError, ServiceError
from services.world.facts import state_of

log = logging.getLogger("refplan.planner")
KEPT_STATES = 64


class PlannerService:
    def __init__(self, bus: Bus, planner: Planner) -> None:
        self.bus = bus
        self.planner = planner
        self.states: collections.OrderedDict[int, State] = collections.OrderedDict()

    def start(self) -> None:
        self.bus.subscribe(KB_STATE, self.on_state)
        self.bus.serve(PLANNER_PLAN, self.on_request)

    def on_state(self, world: WorldState, _key: str) -> None:
        self._keep(world)

    def _keep(self, world: WorldState) -> None:
        self.states[world.revision] = state_of(world)
        self.states.move_to_end(world.revision)
        while len(self.states) > KEPT_STATES:
            self.states.popitem(last=False)

    def state_at(self, revision: int) -> State:
        state = self.states.get(revision)
        if state is not None:
            return state
        try:  # published before this planner subscribed: ask the kb
            world = self.bus.request(KB_QUERY, StateQuery(), timeout_s=5.0)
        except RequestError as error:
            raise ServiceError(
                ErrorCode.UNAVAILABLE,
                f"state revision {revision} unknown and the kb did not answer: "
                f"{error.reply.detail}",
            ) from None
        self._keep(world)
        if world.revision != revision:
            raise ServiceError(
                ErrorCode.NOT_FOUND,
                f"state revision {revision} is not kept (kb is at revision "
                f"{world.revision}; kept: {sorted(self.states)[:3]}...)",
            )
        return self.states[revision]

    def on_request(self, request: PlanRequest, _key: str) -> PlanReply:
        domain = self.planner.problem.domain.name
        if request.domain != domain:
            raise ServiceError(
                ErrorCode.INVALID, f"this planner serves domain {domain!r}, not {request.domain!r}"
            )
        try:
            limit = requested_time_limit(request.time_limit_s, self.planner.config)
        except InvalidLimit as error:
            raise ServiceError(ErrorCode.INVALID, str(error)) from None
        state = self.state_at(request.revision)
        planned, cached = self.planner.plan(state, request.goal, limit)
        plan_id = f"{request.goal_id or 'plan'}@{request.revision}"
        log.info(
            "%s at revision %d: %s, %d steps%s",
            request.goal_id or "goal",
            request.revision,
            planned.outcome.value,
            len(planned.steps),
            " (cached)" if cached else "",
        )
        if planned.diagnostic and planned.outcome is PlanOutcome.ERROR:
            log.warning("Fast Downward's last output:\n%s", planned.diagnostic)
        return PlanReply(
            stamp_ns=request.stamp_ns,
            outcome=planned.outcome,
            revision=request.revision,
            steps=planned.steps,
            cost=planned.cost,
            reason=planned.reason,
            plan_id=plan_id,
            goal_id=request.goal_id,
            cached=cached,
        )
