"""The interfaces' model: kb deltas in the vocabulary's words, the menu's ordering rule,
and a goal's plans and step status from execution events."""

from __future__ import annotations

from pathlib import Path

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
from schemas.goals import MenuView
from schemas.plans import PlanStep
from schemas.world import DeltaCause, Fact, WorldDelta
from services.goals.vocabulary import Vocabulary
from services.ui.model import LiveModel
from services.ui.words import WorldWords

REPO = Path(__file__).resolve().parents[2]
OBJECTS = {"cup1": "cup", "glass1": "glass", "glass2": "glass", "omnirob": "robot",
           "shelf-left": "furniture", "shelf-right": "furniture"}  # fmt: skip


def words() -> WorldWords:
    vocabulary = Vocabulary.load(REPO / "domains" / "household" / "vocabulary.toml")
    return WorldWords(vocabulary, {"position", "at", "in", "contains"}, OBJECTS)


def test_deltas_read_as_sentences_of_the_vocabulary() -> None:
    moved = WorldDelta(
        revision=2,
        cause=DeltaCause.UPDATE,
        added=(Fact(predicate="position", args=("cup1", "shelf-right")),),
        removed=(Fact(predicate="position", args=("cup1", "shelf-left")),),
    )
    assert words().delta_lines(moved) == ["r2 update: the cup is now on the right shelf"]
    grasped = WorldDelta(
        revision=4,
        cause=DeltaCause.SKILL,
        removed=(Fact(predicate="arm-empty", args=("omnirob",)),),
    )
    assert words().delta(grasped) == ["the robot is no longer with an empty hand"]
    # Two glasses: each by its name; an empty delta says so.
    filled = WorldDelta(
        revision=5, cause=DeltaCause.SKILL,
        added=(Fact(predicate="contains", args=("glass2", "red-wine")),),
    )  # fmt: skip
    assert words().delta(filled) == ["glass2 is now with red wine"]
    assert words().delta(WorldDelta(revision=6, cause=DeltaCause.UPDATE)) == ["nothing changed"]


def view(revision: int, title: str, dropped: tuple[str, ...] = ()) -> MenuView:
    return MenuView(session_id="s", revision=revision, title=title, entries=(), dropped=dropped)


def test_a_pushed_menu_replaces_the_shown_one_only_when_newer() -> None:
    model = LiveModel(words())
    model.replied(view(3, "drop: the robot; the cup; a furniture"))
    model.pushed(view(2, "older"))  # a push that arrived after the newer reply
    assert model.menu is not None and model.menu.title.startswith("drop")
    model.pushed(view(4, "what should the robot do?", dropped=("action drop",)))
    assert model.menu.title == "what should the robot do?" and model.menu_seq == 2
    assert [n.text for n in model.notices] == ["no longer possible: action drop"]
    model.pushed(MenuView(session_id="other", revision=9, title="x", entries=()))
    assert model.menu.session_id == "s"


def test_a_goal_s_plans_and_steps_follow_its_events() -> None:
    model = LiveModel(words())
    model.submitted("g1", "drop: the robot; the cup; the dining table")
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
    assert run is not None and run.sentence.startswith("drop: the robot")
    assert [(s.number, s.status) for s in run.plans[0].steps] == [(1, "done"), (2, "failed")]
    assert run.plans[0].steps[1].text == "grasp: the robot, the cup, the left shelf"
    assert run.plans[0].replaced == "step failed: no cup"
    assert [s.status for s in run.plans[1].steps] == ["pending"] and not run.finished
    model.event(ExecutionEvent(goal_id="g1", event=GoalReached(revision=5)))
    assert run.status == "reached"
    model.event(ExecutionEvent(goal_id="g2", event=PlanStarted(plan_id="q", steps=(), revision=6)))
    assert model.run is not None and model.run.goal_id == "g2"  # another goal: shown instead
