"""KnowledgeBase: validation, functional fluents, revisions, expected changes."""

from __future__ import annotations

import pytest

from services.kb.knowledge import KbError, KnowledgeBase
from services.pddl import Fact

CUP_LEFT = Fact("position", ("cup1", "shelf-left"))
CUP_RIGHT = Fact("position", ("cup1", "shelf-right"))


@pytest.mark.parametrize(
    ("fact", "message"),
    [
        (Fact("positon", ("cup1", "shelf-right")), "unknown predicate or function 'positon'"),
        (Fact("position", ("cup1",)), "'position' takes 2 arguments, got 1"),
        (Fact("position", ("cup9", "shelf-right")), "unknown object 'cup9' (argument 1)"),
        (Fact("position", ("cup1", "red")), "argument 2 'red' is a color, not a base"),
        (Fact("arm-empty", ("me",)), "argument 1 'me' is a human, not a robot"),
    ],
)
def test_invalid_updates_are_rejected_and_change_nothing(
    kb: KnowledgeBase, fact: Fact, message: str
) -> None:
    before = kb.state
    with pytest.raises(KbError, match=message.replace("(", r"\(").replace(")", r"\)")):
        kb.apply(add=[CUP_RIGHT, fact])
    assert kb.state == before and kb.revision == 0


def test_adding_a_fluent_value_replaces_the_old_one(kb: KnowledgeBase) -> None:
    change = kb.apply(add=[CUP_RIGHT])
    assert change is not None
    assert change.revision == kb.revision == 1
    assert change.added == {CUP_RIGHT} and change.removed == {CUP_LEFT}
    assert kb.state.value("position", ("cup1",)) == "shelf-right"


def test_two_values_for_one_fluent_in_one_update_is_an_error(kb: KnowledgeBase) -> None:
    with pytest.raises(KbError, match="two values for one fluent"):
        kb.apply(add=[CUP_RIGHT, Fact("position", ("cup1", "dining-table"))])


def test_a_change_that_changes_nothing_makes_no_revision(kb: KnowledgeBase) -> None:
    assert kb.apply(add=[CUP_LEFT]) is None
    assert kb.apply(remove=[CUP_RIGHT]) is None
    assert kb.revision == 0


def test_stale_updates_are_refused(kb: KnowledgeBase) -> None:
    kb.apply(add=[CUP_RIGHT])
    with pytest.raises(KbError, match="stale update: based on revision 0"):
        kb.apply(add=[CUP_LEFT], base_revision=0)
    assert kb.apply(add=[CUP_LEFT], base_revision=1) is not None


def test_changes_predicted_by_the_running_skill_are_expected(kb: KnowledgeBase) -> None:
    kb.skill_started("s1", "approach", ("omnirob", "shelf-left", "pantry"))
    change = kb.apply(add=[Fact("at", ("omnirob", "shelf-left"))])
    assert change is not None and change.expected and change.skill_id == "s1"
    # A person moves the cup while the robot approaches: not the skill's doing.
    disturbance = kb.apply(add=[CUP_RIGHT])
    assert disturbance is not None and not disturbance.expected
    kb.skill_ended("s1")
    assert kb.running is None


def test_matching_filters_by_pattern(kb: KnowledgeBase) -> None:
    assert kb.matching("position", ("cup1",)) == [CUP_LEFT]
    assert kb.matching("in", ("", "pantry")) == [
        Fact("in", ("omnirob", "pantry")),
        Fact("in", ("shelf-left", "pantry")),
        Fact("in", ("shelf-right", "pantry")),
    ]
    with pytest.raises(KbError, match="unknown predicate or function 'nope'"):
        kb.matching("nope", ())
