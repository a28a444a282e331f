"""The verification of complete goals before submission, as a state machine: checks asked
once per goal and world, verdicts taken as inputs (double, stale, late ones included), a
goal proved impossible stepped back from and its entry marked for every session."""

from __future__ import annotations

from pathlib import Path

import pytest

from schemas.goals import VerdictStatus
from schemas.plans import PlanOutcome
from services.goals.sessions import SessionTable
from services.goals.verified import (
    Changes,
    ImpossibleChoice,
    NotSubmittable,
    StillChecking,
    VerifiedSessions,
)
from services.pddl import Fact, Problem, load_domain, load_problem

DATA = Path(__file__).parent / "data"
UNPROVEN = "the search proved the goal unreachable"
THREE_LAMPS = ("photograph", "red", "green", "blue")  # two batteries: never all three lit


@pytest.fixture(scope="module")
def lamps() -> Problem:
    domain = load_domain(DATA / "lamps-domain.pddl")
    return load_problem(DATA / "lamps-problem.pddl", domain)


@pytest.fixture
def sessions(lamps: Problem) -> VerifiedSessions:
    sessions = VerifiedSessions(SessionTable(lamps))
    sessions.update(lamps.init, 1)
    return sessions


def walk(sessions: VerifiedSessions, session_id: str, *choices: str) -> Changes:
    changes = sessions.open(session_id)
    for choice in choices:
        changes = sessions.choose(session_id, choice)
    return changes


def test_a_complete_goal_is_checked_once_and_submittable_only_after_its_verdict(
    sessions: VerifiedSessions,
) -> None:
    changes = walk(sessions, "s1", "photograph", "red", "green", "red")
    (view,) = changes.views
    assert view.complete and view.verdict is not None
    assert view.verdict.status is VerdictStatus.CHECKING
    (check,) = changes.checks
    assert check.revision == 1 and check.words == view.title
    with pytest.raises(StillChecking, match="still checking"):
        sessions.submittable("s1")
    answered = sessions.on_verdict(check, PlanOutcome.SOLVED, "", 1)
    (pushed,) = answered.views
    assert pushed.verdict is not None and pushed.verdict.status is VerdictStatus.ACHIEVABLE
    assert sessions.submittable("s1") == pushed
    # The same goal in another session is known at once: no second check.
    again = walk(sessions, "s2", "photograph", "red", "green", "red")
    assert not again.checks and again.views[0].verdict == pushed.verdict


def test_an_impossible_goal_steps_back_and_its_entry_is_marked_for_every_session(
    sessions: VerifiedSessions,
) -> None:
    walk(sessions, "other", "photograph", "red", "green")  # at the same menu, waiting
    (check,) = walk(sessions, "s1", *THREE_LAMPS).checks
    changes = sessions.on_verdict(check, PlanOutcome.UNSOLVABLE, UNPROVEN, 1)
    (view,) = changes.views
    assert not view.complete and view.title == "photograph: red; green; a lamp"
    assert view.verdict is not None and view.verdict.status is VerdictStatus.IMPOSSIBLE
    assert view.verdict.reason == UNPROVEN and view.verdict.outcome == "unsolvable"
    assert view.verdict.goal == "photograph: red; green; blue"
    marked = {e.label: e.impossible for e in view.entries if e.impossible}
    assert marked == {"blue": UNPROVEN}
    assert sessions.view("other").entries == view.entries, "the other session sees the mark"
    with pytest.raises(ImpossibleChoice, match=r"'blue' leads to a goal .*proved impossible"):
        sessions.choose("other", "blue")
    with pytest.raises(ImpossibleChoice):
        sessions.choose("s1", "0")  # by index too
    with pytest.raises(NotSubmittable, match="no complete goal"):
        sessions.submittable("s1")
    # The next choice replaces the verdict; the mark stays for the rest of the world.
    after = sessions.choose("s1", "red").views[0]
    assert after.complete and after.verdict is not None
    assert after.verdict.status is VerdictStatus.CHECKING
    assert sessions.back("s1").views[0].entries == view.entries


def test_a_second_verdict_and_one_never_asked_change_nothing(sessions: VerifiedSessions) -> None:
    (check,) = walk(sessions, "s1", *THREE_LAMPS).checks
    assert sessions.on_verdict(check, PlanOutcome.UNSOLVABLE, UNPROVEN, 1).views
    assert sessions.on_verdict(check, PlanOutcome.UNSOLVABLE, UNPROVEN, 1) == Changes()
    assert sessions.on_verdict(check, PlanOutcome.SOLVED, "", 1) == Changes()
    view = sessions.view("s1")
    assert view.verdict is not None and view.verdict.status is VerdictStatus.IMPOSSIBLE


def test_a_verdict_on_a_world_that_changed_is_stale_and_the_goal_is_asked_again(
    sessions: VerifiedSessions, lamps: Problem
) -> None:
    (old,) = walk(sessions, "s1", *THREE_LAMPS).checks
    # A restamp (same facts) keeps the question: no new check.
    restamped = sessions.update(lamps.init, 2)
    assert not restamped.checks and restamped.views[0].verdict is not None
    # A lamp lit: a new world, asked again at its revision.
    third = lamps.init.apply([Fact("lit", ("blue",))], [])
    moved = sessions.update(third, 3)
    (new,) = moved.checks
    assert new.revision == 3 and new.key == old.key
    assert sessions.on_verdict(old, PlanOutcome.UNSOLVABLE, UNPROVEN, 1) == Changes(), "stale"
    assert sessions.view("s1").verdict is not None
    assert sessions.view("s1").verdict.status is VerdictStatus.CHECKING  # type: ignore[union-attr]
    solved = sessions.on_verdict(new, PlanOutcome.SOLVED, "", 3).views[0]
    assert solved.complete and solved.verdict is not None
    assert solved.verdict.status is VerdictStatus.ACHIEVABLE and solved.verdict.revision == 3


def test_a_verdict_after_the_person_went_back_moves_no_one_but_marks_the_entry(
    sessions: VerifiedSessions,
) -> None:
    (check,) = walk(sessions, "s1", *THREE_LAMPS).checks
    back = sessions.back("s1").views[0]
    assert back.verdict is None and not back.complete
    changes = sessions.on_verdict(check, PlanOutcome.UNSOLVABLE, UNPROVEN, 1)
    assert changes == Changes(), "no session was at that goal any more"
    view = sessions.view("s1")
    assert view.title == back.title and view.verdict is None
    assert [e.label for e in view.entries if e.impossible] == ["blue"]


def test_an_undecided_goal_is_offered_saying_so(sessions: VerifiedSessions) -> None:
    (check,) = walk(sessions, "s1", *THREE_LAMPS).checks
    reason = "Fast Downward: out of time (caps: 1 CPU seconds, 4096 MiB)"
    (view,) = sessions.on_verdict(check, PlanOutcome.TIMEOUT, reason, 1).views
    assert view.complete and view.verdict is not None
    assert view.verdict.status is VerdictStatus.UNDECIDED and view.verdict.reason == reason
    assert sessions.submittable("s1") == view
    # A planner that could not be asked proves nothing either.
    (other,) = walk(sessions, "s2", "photograph", "blue", "green", "red").checks
    (asked,) = sessions.on_verdict(other, None, "the planner could not check it", 1).views
    assert asked.verdict is not None and asked.verdict.status is VerdictStatus.UNDECIDED


def test_sessions_waiting_on_one_goal_share_its_check_and_a_known_impossible_one_is_refused(
    sessions: VerifiedSessions,
) -> None:
    first = walk(sessions, "s1", *THREE_LAMPS)
    second = walk(sessions, "s2", *THREE_LAMPS)
    assert len(first.checks) == 1 and not second.checks
    changes = sessions.on_verdict(first.checks[0], PlanOutcome.UNSOLVABLE, UNPROVEN, 1)
    assert [v.session_id for v in changes.views] == ["s1", "s2"]
    assert all(not v.complete for v in changes.views)
    # A session opened later finds the entry marked.
    walk(sessions, "s3", "photograph", "red", "green")
    with pytest.raises(ImpossibleChoice):
        sessions.choose("s3", "blue")
