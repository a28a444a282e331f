"""Menu controls never collide with objects: a world whose objects are called like the
controls (furniture ``back`` and ``any``, a flower ``other``, a cup reading "any").

Objects are chosen by label, controls by their reserved keys (``:back``, ``:any``,
``:other``), and every entry's ``key`` chooses exactly that entry."""

from __future__ import annotations

from dataclasses import replace

import pytest

from services.goals import ChoiceError, EntryKind, GoalMenu, Settled, Vocabulary, VocabularyError
from services.goals.choices import resolve
from services.goals.entries import entry_key
from services.pddl import Domain, Problem, parse_problem
from tests.goals.conftest import MINI_PROBLEM

RENAMED = {"table": "back", "shelf": "any", "rose": "other"}


@pytest.fixture(scope="module")
def clashing(domain: Domain) -> Problem:
    text = MINI_PROBLEM.read_text()
    for old, new in RENAMED.items():
        text = text.replace(old, new)
    problem = parse_problem(text, domain, "<clashing>")
    assert set(RENAMED.values()) <= set(problem.all_objects())
    return problem


@pytest.fixture(scope="module")
def clashing_words(domain: Domain) -> Vocabulary:
    """Flowers and cups unnamed but for ``other`` and cup1 ("any"): the grasp menu lists
    those two and puts the rest under the ``other`` control."""
    return Vocabulary.from_mapping(
        {
            "defaults": {"named": False},
            "weights": {"identity": 10.0},
            "types": {"furniture": {"named": True}, "robot": {"named": True}},
            "objects": {"other": {"words": "other"}, "cup1": {"words": "any"}},
        },
        "<clashing words>",
        domain,
    )


def rows(menu: GoalMenu) -> list[tuple[str, str, str]]:
    return [(e.kind.value, e.label, e.key) for e in menu.entries]


def test_furniture_called_back_and_any_is_chosen_by_label(clashing: Problem) -> None:
    session = GoalMenu(clashing)
    session.choose("approach")
    assert rows(session) == [
        ("refine", "any", "any"),
        ("refine", "back", "back"),
        ("any", "any", ":any"),
        ("back", "back", ":back"),
    ]
    session.choose("back")
    furniture = session.arguments[1]
    assert furniture.candidates.names() == ("back",) and furniture.settled is Settled.UNIQUE
    session.back()
    session.choose("any")
    assert session.arguments[1].candidates.names() == ("any",)


def test_the_controls_are_chosen_by_their_reserved_keys(clashing: Problem) -> None:
    session = GoalMenu(clashing)
    session.choose("approach")
    session.choose(":any")
    assert session.arguments[1].settled is Settled.ANY
    assert session.arguments[1].candidates.names() == ("any", "back")
    session.choose(":back")
    session.choose("b")  # the short form: no object is labelled "b"
    assert session.depth == 0


def test_objects_called_other_and_any_next_to_the_other_control(
    clashing: Problem, clashing_words: Vocabulary
) -> None:
    session = GoalMenu(clashing, vocabulary=clashing_words)
    session.choose("grasp")
    assert rows(session) == [
        ("refine", "any", "any"),
        ("refine", "other", "other"),
        ("other", "other", ":other"),
        ("any", "any", ":any"),
        ("back", "back", ":back"),
    ]
    session.choose("other")
    assert session.arguments[1].candidates.names() == ("other",)
    session.back()
    session.choose(":other")
    assert session.arguments[1].candidates.names() == ("bottle1", "cup2", "cup3")
    session.back()
    session.choose("any")
    assert session.arguments[1].candidates.names() == ("cup1",)


def test_every_key_chooses_its_own_entry(clashing: Problem, clashing_words: Vocabulary) -> None:
    for vocabulary, action in ((None, "approach"), (clashing_words, "grasp")):
        session = GoalMenu(clashing, vocabulary=vocabulary)
        session.choose(action)
        entries = session.entries
        assert len({e.key for e in entries}) == len(entries)
        for entry in entries:
            assert resolve(entries, entry.key) is entry


def test_short_forms_and_labels_of_controls_still_work_without_a_clash(
    session: GoalMenu,
) -> None:
    session.choose("grasp")
    session.choose("a")
    assert session.arguments[1].settled is Settled.ANY
    session.choose("b")
    session.choose("back")
    assert session.depth == 0


def test_a_control_key_that_is_not_on_the_menu_is_refused(session: GoalMenu) -> None:
    with pytest.raises(ChoiceError, match=r"no control with this key \(here: none\)"):
        session.choose(":back")
    session.choose("grasp")
    with pytest.raises(ChoiceError, match=r"':bakc'.*valid entries: 0:with juice"):
        session.choose(":bakc")
    assert session.entries[-1].kind is EntryKind.BACK


def test_two_entries_with_one_label_are_keyed_by_index(session: GoalMenu) -> None:
    session.choose("grasp")
    first = session.entries[0]
    twin = replace(first, index=len(session.entries))
    entries = (*session.entries, twin)
    assert (entry_key(first, entries), entry_key(twin, entries)) == ("0", str(twin.index))
    with pytest.raises(ChoiceError, match="ambiguous"):
        resolve(entries, first.label)


@pytest.mark.parametrize(
    ("table", "key"),
    [
        ({"objects": {"cup1": {"words": ":back"}}}, "objects.cup1.words"),
        ({"types": {"cup": {"noun": " :any"}}}, "types.cup.noun"),
        ({"types": {"cup": {"plural": ":cups"}}}, "types.cup.plural"),
        ({"symbols": {"contains": {"phrases": [":with {1}", "in {0}"]}}}, r"phrases\[0\]"),
    ],
)
def test_vocabulary_words_may_not_look_like_control_keys(
    domain: Domain, table: dict[str, object], key: str
) -> None:
    with pytest.raises(VocabularyError, match=rf"{key}: .* reserved for the menu's control"):
        Vocabulary.from_mapping(table, "<words>", domain)
