"""The interfaces' model: kb deltas in the vocabulary's words, the menu's ordering rule,
and a goal's plans and step status from execution events."""

from __future__ import annotations

from pathlib import Path

import msgspec
import pytest

from schemas.execution import (
    ExecutionEvent,
    GoalReached,
    PlanStarted,
    Replanned,
    ReplanReason,
    StepFailed,
    StepStarted,
    StepSucceeded,
)
from schemas.goals import GoalVerdict, MenuEntry, MenuView, PddlGoal, VerdictStatus
from schemas.plans import PlanStep
from schemas.world import DeltaCause, Fact, WorldDelta
from services.goals.vocabulary import Vocabulary
from services.pddl import load_domain
from services.ui.model import LiveModel
from services.ui.words import WorldWords

REPO = Path(__file__).resolve().parents[2]
HOUSEHOLD = REPO / "domains" / "household"
OBJECTS = {"cup1": "cup", "glass1": "glass", "glass2": "glass", "omnirob": "robot",
           "shelf-left": "shelf", "shelf-right": "shelf", "me": "human",
           "pantry": "room"}  # fmt: skip


def words() -> WorldWords:
    domain = load_domain(HOUSEHOLD / "domain.pddl")
    vocabulary = Vocabulary.load(HOUSEHOLD / "vocabulary.toml", domain)
    return WorldWords(vocabulary, set(domain.functions), OBJECTS, domain)


def fact(predicate: str, *args: str) -> Fact:
    return Fact(predicate=predicate, args=args)


def test_deltas_read_as_sentences_of_the_vocabulary() -> None:
    moved = WorldDelta(
        revision=2,
        cause=DeltaCause.UPDATE,
        added=(fact("position", "cup1", "shelf-right"),),
        removed=(fact("position", "cup1", "shelf-left"),),
    )
    assert words().delta_lines(moved) == ["r2 update: the cup is now on the right shelf"]
    # Two glasses: each by its name; an empty delta says so.
    filled = WorldDelta(
        revision=5, cause=DeltaCause.SKILL, added=(fact("contains", "glass2", "red-wine"),)
    )
    assert words().delta(filled) == ["glass2 now holds red wine"]
    assert words().delta(WorldDelta(revision=6, cause=DeltaCause.UPDATE)) == ["nothing changed"]


@pytest.mark.parametrize(
    ("added", "removed", "sentences"),
    [
        # A value's own sentence, by its type (a robot) or its constant (nowhere).
        (
            [fact("position", "cup1", "omnirob")],
            [fact("position", "cup1", "shelf-left"), fact("arm-empty", "omnirob")],
            ["the cup is now in the robot's hand", "the robot's hand is no longer empty"],
        ),
        (
            [fact("at", "omnirob", "nowhere"), fact("in", "omnirob", "pantry")],
            [fact("at", "omnirob", "shelf-left")],
            ["the robot no longer stands at anything", "the robot is now in the pantry"],
        ),
        (
            [fact("position", "cup1", "nowhere")],
            [fact("position", "cup1", "shelf-right")],
            ["the cup is no longer anywhere known"],
        ),
        # A human is a base, not a robot: its own sentence, found through the type chain.
        (
            [fact("position", "cup1", "me"), fact("arm-empty", "omnirob")],
            [],
            ["the cup is now with me", "the robot's hand is empty"],
        ),
        (
            [fact("contains", "glass2", "empty"), fact("drank", "me", "red-wine", "glass2")],
            [],
            ["glass2 is now empty", "red wine from glass2 was drunk by me"],
        ),
    ],
)
def test_each_change_reads_as_its_symbol_s_sentence(
    added: list[Fact], removed: list[Fact], sentences: list[str]
) -> None:
    delta = WorldDelta(
        revision=3, cause=DeltaCause.SKILL, added=tuple(added), removed=tuple(removed)
    )
    assert words().delta(delta) == sentences


def test_without_sentences_a_change_reads_as_is_now_and_is_no_longer() -> None:
    plain = WorldWords(Vocabulary.default(), {"at"}, OBJECTS)
    delta = WorldDelta(
        revision=1,
        cause=DeltaCause.SKILL,
        added=(fact("at", "omnirob", "nowhere"),),
        removed=(fact("arm-empty", "omnirob"),),
    )
    assert plain.delta(delta) == [
        "the robot is now with at nowhere",
        "the robot is no longer that is arm empty",
    ]


def view(revision: int, title: str, dropped: tuple[str, ...] = ()) -> MenuView:
    return MenuView(session_id="s", revision=revision, title=title, entries=(), dropped=dropped)


def test_a_pushed_menu_replaces_the_shown_one_only_when_newer() -> None:
    model = LiveModel(words())
    model.replied(view(3, "put the cup on a furniture"))
    model.pushed(view(2, "older"))  # a push that arrived after the newer reply
    assert model.menu is not None and model.menu.title.startswith("put")
    model.pushed(view(4, "what should the robot do?", dropped=("action drop",)))
    assert model.menu.title == "what should the robot do?" and model.menu_seq == 2
    assert [n.text for n in model.notices] == ["no longer possible: action drop"]
    model.pushed(MenuView(session_id="other", revision=9, title="x", entries=()))
    assert model.menu.session_id == "s"


def test_the_planner_s_verdict_settles_the_goal_shown_while_it_is_checked() -> None:
    model = LiveModel(words())
    title = "drop: the robot; the cup; the cup"
    goal = PddlGoal(pddl="(position cup1 cup1)")
    checking = GoalVerdict(status=VerdictStatus.CHECKING, goal=title, revision=3)
    shown = MenuView(
        session_id="s", revision=3, title=title, entries=(), complete=True, goal=goal,
        verdict=checking,
    )  # fmt: skip
    model.replied(shown)
    assert model.snapshot()["menu"]["submittable"] is False
    model.pushed(shown)  # the push of the same view changes nothing
    assert model.menu_seq == 1
    # The verdict on another goal (a late one) does not replace it.
    other = GoalVerdict(status=VerdictStatus.ACHIEVABLE, goal="grasp: the cup", revision=3)
    model.pushed(msgspec.structs.replace(shown, title="grasp: the cup", verdict=other))
    assert model.menu is not None and model.menu.title == title
    reason = "Fast Downward: the search proved the goal unreachable"
    impossible = GoalVerdict(
        status=VerdictStatus.IMPOSSIBLE, goal=title, revision=3, outcome="unsolvable",
        reason=reason,
    )  # fmt: skip
    marked = MenuEntry(label="the cup", formula="cup(x)", objects=("cup1",), impossible=reason)
    back = MenuView(
        session_id="s", revision=3, title="drop: the robot; the cup; a furniture",
        entries=(marked,), verdict=impossible,
    )  # fmt: skip
    model.pushed(back)
    menu = model.snapshot()["menu"]
    assert menu["title"] == back.title and menu["submittable"] is False
    assert menu["verdict"]["status"] == "impossible" and reason in menu["verdict"]["text"]
    assert menu["entries"][0]["impossible"] == reason
    assert any("impossible: " + title in n.text for n in model.notices)


def test_a_goal_s_plans_and_steps_follow_its_events() -> None:
    model = LiveModel(words())
    model.submitted("g1", "put the cup on the dining table")
    approach = PlanStep(action="approach", args=("omnirob", "shelf-left"))
    grasp = PlanStep(action="grasp", args=("omnirob", "cup1", "shelf-left"))
    for event in [
        PlanStarted(plan_id="p0", steps=(approach, grasp), revision=0),
        StepStarted(plan_id="p0", index=0, skill_id="k1", step=approach, number=1),
        StepSucceeded(plan_id="p0", index=0, skill_id="k1", number=1),
        StepStarted(plan_id="p0", index=1, skill_id="k2", step=grasp, number=2),
        StepFailed(plan_id="p0", index=1, skill_id="k2", reason="no cup", number=2),
        Replanned(old_plan_id="p0", reason=ReplanReason.STEP_FAILED, detail="no cup", revision=2),
        PlanStarted(plan_id="p2", steps=(grasp,), revision=2),
    ]:
        model.event(ExecutionEvent(goal_id="g1", event=event))
    run = model.run
    assert run is not None and run.sentence == "put the cup on the dining table"
    assert [(s.number, s.status) for s in run.plans[0].steps] == [(1, "done"), (2, "failed")]
    assert run.plans[0].steps[1].text == "grasp: the robot, the cup, the left shelf"
    assert run.plans[0].replaced == "step failed: no cup"
    assert [s.status for s in run.plans[1].steps] == ["pending"] and not run.finished
    model.event(ExecutionEvent(goal_id="g1", event=GoalReached(revision=5)))
    assert run.status == "reached"
    model.event(ExecutionEvent(goal_id="g2", event=PlanStarted(plan_id="q", steps=(), revision=6)))
    assert model.run is not None and model.run.goal_id == "g2"  # another goal: shown instead
