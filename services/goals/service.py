"""The goals service: the bus adapter of `SessionTable` (menu requests and kb states in,
menu views out).

Rules
    - GOALS_SESSION answers every request with the session's `MenuView`; an unknown
      session is NOT_FOUND, a choice not on the menu or a bad session id INVALID (naming
      the choice and the valid entries), a full table UNAVAILABLE.
    - Every change of a session (open, choose, back, rebase) is also published on
      `goals/menu/<session_id>`; closing publishes the last view marked `closed`.
    - The world is the kb's latest `WorldState` (KB_STATE). At start the service asks
      KB_QUERY once; until the kb answers or publishes, sessions use the problem's
      initial state. The start-up answer is used only if no published state came first
      (a published state is never older than an answer given before it).
    - A state of another domain or with other objects than the problem's is refused
      (logged): the sessions' references would name objects that do not exist.
    - An action with no goal-worthy effect is not offered; at start the log says why.
    - A client may hold a liveliness token `goals/owner/<session_id>` (GOALS_SESSION_OWNER)
      for its session, declared before it opens it. When the token disappears (the client
      ended or crashed without closing), the session is closed as by MenuClose. Zenoh
      drops the token of a dead client itself (at once on loopback, after its transport
      lease elsewhere), so nothing here keeps time; sessions without a token stay open
      until closed. An open of a session whose token has already gone is refused.
    - A complete goal is checked by the planner before it may be submitted
      (`services.goals.verified`): PLANNER_PLAN is asked in the background with the
      search budget `check_budget_s` (CPU seconds: the planner's bound, not a clock of
      this service), and the answer is taken as an input, so the menus answer meanwhile.
      MenuSubmit while the planner checks, or of no complete goal, is CONFLICT / INVALID;
      a choice of an entry marked impossible is INVALID, with the planner's reason.
    - What no other recorded message places is said on `inputs/goals` as it is taken
      (`schemas.taken`): its start, each planner and executor answer and each change of
      an owner token, so
      decision replay gives a replayed goals service the same inputs at the same places.
"""

from __future__ import annotations

import logging
from collections import OrderedDict

import msgspec

from schemas.errors import ErrorCode
from schemas.execution import EXECUTOR_GOAL, SubmitGoal
from schemas.goals import (
    GOALS_MENU,
    GOALS_SESSION,
    GOALS_SESSION_OWNER,
    MenuBack,
    MenuChoose,
    MenuClose,
    MenuOpen,
    MenuRequest,
    MenuSubmit,
    MenuView,
)
from schemas.plans import PLANNER_PLAN, PlanReply, PlanRequest
from schemas.taken import (
    TAKEN_INPUTS,
    ReplyTaken,
    Started,
    TakenChange,
    TakenInput,
    TokenSeen,
)
from schemas.world import KB_QUERY, KB_STATE, StateQuery, WorldState
from services.goals.sessions import (
    BadChoice,
    BadSessionId,
    SessionTable,
    TooManySessions,
    UnknownSession,
)
from services.goals.verified import (
    Changes,
    Check,
    ImpossibleChoice,
    NotSubmittable,
    StillChecking,
    VerifiedSessions,
)
from services.pddl.fast_downward import wall_deadline_s
from services.runtime.bus import Bus, RequestError, ServiceError
from services.runtime.inflight import request_in_background
from services.world.facts import state_of
from services.world.goal_effects import why_no_goal

log = logging.getLogger("refplan.goals")
SERVICE = "goals"
# Owners whose token went before their open arrived; a few suffice (ids are not reused).
_GONE_OWNERS_KEPT = 256
# CPU seconds of search for a complete goal's check. Not the planner's default plan limit
# on purpose: the planner caches by limit, and a check that had made the executor's plan
# would answer it at once, before the robot's clock moved on, which decision replay cannot
# place (the executor's goal is recorded only after it answered).
DEFAULT_CHECK_BUDGET_S = 10.0
# A check may wait behind a plan the planner is making (one at a time): its reply is
# awaited for that long beyond the check's own wall deadline.
PLANNER_QUEUE_S = 60.0
PLANNER_PATIENCE_S = 10.0  # a planner that is not up (yet) is asked again this long
CHECK_GOAL_ID = "menu-check"


class GoalsService:
    def __init__(
        self,
        bus: Bus,
        table: SessionTable,
        *,
        check_budget_s: float = DEFAULT_CHECK_BUDGET_S,
        hand_over: bool = True,
    ) -> None:
        """`hand_over`: submitted goals go to the executor (False only in decision replay,
        where the executor takes them from the recording, where it took them)."""
        self.bus = bus
        self.hand_over = hand_over
        self.table = table
        self.sessions = VerifiedSessions(table)
        self.check_budget_s = check_budget_s
        self.states_seen = 0
        problem = table.problem
        self._objects = dict(problem.all_objects())
        self._domain = problem.domain.name
        self._gone_owners: OrderedDict[str, None] = OrderedDict()

    def start(self) -> None:
        domain = self.table.problem.domain
        for action in domain.actions.values():
            reason = why_no_goal(domain, action)
            if reason is not None:
                log.info("not offered in the menus: %s", reason)
        self.bus.subscribe(KB_STATE, self.on_state)
        self.bus.watch_tokens(self.bus.key(GOALS_SESSION_OWNER), self.on_owner)
        self.bus.serve(GOALS_SESSION, self.on_request)

    def catch_up(self, timeout_s: float = 2.0) -> bool:
        """Ask the kb for its state (from outside the dispatcher); False if it is not up.
        Then this process starts taking inputs: said on `inputs/goals` (`Started`), so
        replay re-creates a restarted goals service where it restarted."""
        try:
            world = self.bus.request(KB_QUERY, StateQuery(), timeout_s=timeout_s)
        except RequestError as error:
            log.info(
                "kb did not answer (%s): starting from the problem's initial state",
                error.reply.detail,
            )
            self.bus.dispatcher.submit(lambda: self._took(Started()))
            return False
        self.bus.dispatcher.submit(lambda: self._first_state(world))
        return True

    # -- inputs ----------------------------------------------------------------------------
    def _first_state(self, world: WorldState) -> None:
        if self.states_seen == 0:
            self.on_state(world, "")
        self._took(Started())

    def on_state(self, world: WorldState, _key: str) -> None:
        problem = self.refusal(world)
        if problem:
            log.warning("kb state at revision %d refused: %s", world.revision, problem)
            return
        if self.states_seen and world.revision < self.table.revision:
            log.warning(
                "kb went back from revision %d to %d (restarted?): following it",
                self.table.revision,
                world.revision,
            )
        self.states_seen += 1
        changes = self.sessions.update(state_of(world), world.revision, world.stamp_ns)
        if changes.views:
            log.info("revision %d: %d session(s) rebased", world.revision, len(changes.views))
        self._carry_out(changes)

    def refusal(self, world: WorldState) -> str:
        """Why `world` cannot be the sessions' world ("" if it can)."""
        if world.domain != self._domain:
            return f"domain {world.domain!r}, this service serves {self._domain!r}"
        if world.objects != self._objects:
            extra = sorted(set(world.objects) - set(self._objects))
            missing = sorted(set(self._objects) - set(world.objects))
            retyped = sorted(
                o
                for o in set(world.objects) & set(self._objects)
                if world.objects[o] != self._objects[o]
            )
            return (
                f"objects differ from problem {self.table.problem.name!r}: "
                f"unknown {extra[:5]}, missing {missing[:5]}, other type {retyped[:5]}"
            )
        return ""

    def on_owner(self, key: str, alive: bool) -> None:
        """A session's client token came or went: gone closes the session."""
        session_id = key.rsplit("/", 1)[-1]
        self._took(TokenSeen(key=key, alive=alive))
        if alive:
            self._gone_owners.pop(session_id, None)
            return
        if session_id not in self.table.session_ids:
            self._gone_owners[session_id] = None
            while len(self._gone_owners) > _GONE_OWNERS_KEPT:
                self._gone_owners.popitem(last=False)
            return
        log.info("session %s closed: its client went away without closing it", session_id)
        self._push(self.sessions.close(session_id))

    def on_request(self, request: MenuRequest, _key: str) -> MenuView:
        changes = Changes()
        try:
            match request:
                case MenuOpen(session_id=session_id) if session_id in self._gone_owners:
                    raise ServiceError(
                        ErrorCode.INVALID, f"session {session_id!r}: its client is gone"
                    )
                case MenuOpen(session_id=session_id):
                    changes = self.sessions.open(session_id)
                case MenuChoose(session_id=session_id, entry=entry):
                    changes = self.sessions.choose(session_id, entry)
                case MenuBack(session_id=session_id):
                    changes = self.sessions.back(session_id)
                case MenuClose(session_id=session_id):
                    changes.views.append(self.sessions.close(session_id))
                case MenuSubmit(session_id=session_id, goal_id=goal_id):
                    return self._submit(self.sessions.submittable(session_id), goal_id)
                case _:
                    raise ServiceError(
                        ErrorCode.INVALID, f"unexpected request {type(request).__name__}"
                    )
        except UnknownSession as error:
            raise ServiceError(ErrorCode.NOT_FOUND, str(error)) from None
        except (BadChoice, BadSessionId, ImpossibleChoice) as error:
            raise ServiceError(ErrorCode.INVALID, str(error)) from None
        except StillChecking as error:
            raise ServiceError(ErrorCode.CONFLICT, str(error)) from None
        except NotSubmittable as error:
            raise ServiceError(ErrorCode.INVALID, str(error)) from None
        except TooManySessions as error:
            raise ServiceError(ErrorCode.UNAVAILABLE, str(error)) from None
        self._carry_out(changes)
        return changes.views[0]

    def _submit(self, view: MenuView, goal_id: str) -> MenuView:
        """The session's checked goal to the executor; its refusal comes back as is."""
        assert view.goal is not None  # `submittable` said so
        if not self.hand_over:
            log.info("session %s: goal %s let through (replay)", view.session_id, goal_id)
            return view
        submit = SubmitGoal(stamp_ns=view.stamp_ns, goal_id=goal_id, goal=view.goal)
        taken = ReplyTaken(key=self.bus.key(EXECUTOR_GOAL), request=msgspec.to_builtins(submit))
        try:
            self.bus.request(EXECUTOR_GOAL, submit, timeout_s=10.0)
        except RequestError as error:
            self._took(msgspec.structs.replace(taken, ok=False))
            raise ServiceError(error.code, f"executor: {error.reply.detail}") from None
        self._took(taken)
        log.info("session %s submitted as goal %s", view.session_id, goal_id)
        return view

    # -- the planner's checks --------------------------------------------------------------
    def _check(self, check: Check) -> None:
        """Ask the planner about `check` in the background; its answer is an input."""
        request = PlanRequest(
            stamp_ns=self.table.stamp_ns,
            domain=self._domain,
            revision=check.revision,
            goal=check.goal,
            goal_id=CHECK_GOAL_ID,
            time_limit_s=self.check_budget_s,
        )
        key = self.bus.key(PLANNER_PLAN)
        asked = msgspec.to_builtins(request)

        def on_reply(reply: PlanReply) -> None:
            self._took(ReplyTaken(key=key, request=asked))
            log.info("check of %s: %s %s", check.words, reply.outcome.value, reply.reason)
            self._carry_out(
                self.sessions.on_verdict(check, reply.outcome, reply.reason, reply.revision)
            )

        def on_error(error: RequestError) -> None:
            self._took(ReplyTaken(key=key, request=asked, ok=False))
            reason = f"the planner could not check it ({error.code.value}: {error.reply.detail})"
            log.warning("check of %s: %s", check.words, reason)
            self._carry_out(self.sessions.on_verdict(check, None, reason, check.revision))

        request_in_background(
            self.bus,
            PLANNER_PLAN,
            request,
            on_reply=on_reply,
            on_error=on_error,
            timeout_s=wall_deadline_s(self.check_budget_s) + PLANNER_QUEUE_S,
            patience_s=PLANNER_PATIENCE_S,
        )

    # -- outputs ---------------------------------------------------------------------------
    def _carry_out(self, changes: Changes) -> None:
        for view in changes.views:
            self._push(view)
        for check in changes.checks:
            self._check(check)

    def _push(self, view: MenuView) -> None:
        self.bus.publish(GOALS_MENU, view, view.session_id)

    def _took(self, change: TakenChange) -> None:
        """Say where this input was taken: after the sim time and revision seen so far."""
        taken = TakenInput(
            stamp_ns=self.table.stamp_ns,
            service=self.bus.service or SERVICE,
            input=change,
            revision=self.table.revision,
        )
        self.bus.publish(TAKEN_INPUTS, taken, self.bus.service or SERVICE)
