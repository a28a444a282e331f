"""Ground semantics on the household domain: conditions, effects, successors."""

from __future__ import annotations

from pathlib import Path

import pytest

from services.pddl import (
    And,
    Atom,
    Equals,
    Exists,
    Fact,
    FluentTerm,
    Forall,
    Imply,
    Not,
    Or,
    Parameter,
    PddlSemanticError,
    load_domain,
    load_problem,
)
from services.pddl.semantics import effects, holds, is_applicable, successor

REPO = Path(__file__).resolve().parents[2]
DOMAIN = load_domain(REPO / "domains" / "household" / "domain.pddl")
PROBLEM = load_problem(REPO / "domains" / "household" / "problems" / "fetch-cup.pddl", DOMAIN)
ACTIONS = DOMAIN.actions
ON_LEFT = Equals(FluentTerm("position", ("?c",)), "shelf-left")


@pytest.mark.parametrize(
    ("condition", "expected"),
    [
        (Atom("arm-empty", ("omnirob",)), True),
        (Not(Atom("arm-empty", ("omnirob",))), False),
        (Equals(FluentTerm("position", ("cup1",)), "shelf-left"), True),
        (Equals(FluentTerm("position", ("cup1",)), "shelf-right"), False),
        (Equals("cup1", "cup1"), True),
        (Exists((Parameter("?c", "cup"),), ON_LEFT), True),
        (Forall((Parameter("?c", "cup"),), ON_LEFT), True),
        (
            Exists((Parameter("?s", "shelf"),), Equals(FluentTerm("position", ("cup1",)), "?s")),
            True,
        ),
        (
            Forall((Parameter("?s", "shelf"),), Equals(FluentTerm("position", ("cup1",)), "?s")),
            False,
        ),
        (
            Or(
                (
                    Atom("connected", ("kitchen", "kitchen")),
                    Atom("connected", ("kitchen", "pantry")),
                )
            ),
            True,
        ),
        (Imply(Atom("connected", ("kitchen", "kitchen")), Atom("arm-empty", ("me",))), True),
        (And(()), True),
        (Or(()), False),
        # An undefined fluent equals nothing, not even another undefined fluent.
        (Equals(FluentTerm("position", ("omnirob",)), FluentTerm("position", ("me",))), False),
    ],
)
def test_holds(condition: object, expected: bool) -> None:
    assert holds(condition, PROBLEM.init, PROBLEM) is expected  # type: ignore[arg-type]


def test_the_fetch_plan_moves_the_cup_to_the_table() -> None:
    plan = [
        ("approach", ("omnirob", "shelf-left", "pantry")),
        ("grasp", ("omnirob", "cup1", "shelf-left")),
        ("move", ("omnirob", "kitchen", "pantry")),
        ("approach", ("omnirob", "dining-table", "kitchen")),
        ("drop", ("omnirob", "cup1", "dining-table")),
    ]
    state = PROBLEM.init
    for name, args in plan:
        state = successor(ACTIONS[name], args, state, PROBLEM)
    assert state.value("position", ("cup1",)) == "dining-table"
    assert Fact("arm-empty", ("omnirob",)) in state
    assert PROBLEM.goal is not None and holds(PROBLEM.goal, state, PROBLEM)


def test_assign_replaces_the_old_value_and_reports_it_deleted() -> None:
    adds, deletes = effects(
        ACTIONS["approach"], ("omnirob", "shelf-left", "pantry"), PROBLEM.init, PROBLEM
    )
    assert adds == {Fact("at", ("omnirob", "shelf-left"))}
    assert deletes == {Fact("at", ("omnirob", "nowhere"))}


def test_inapplicable_and_ill_typed_actions_are_refused_with_reasons() -> None:
    grasp = ACTIONS["grasp"]
    assert not is_applicable(grasp, ("omnirob", "cup1", "shelf-left"), PROBLEM.init, PROBLEM)
    with pytest.raises(PddlSemanticError, match="is not applicable"):
        successor(grasp, ("omnirob", "cup1", "shelf-left"), PROBLEM.init, PROBLEM)
    with pytest.raises(PddlSemanticError, match="'me' of type 'human' cannot be \\?r - robot"):
        effects(grasp, ("me", "cup1", "shelf-left"), PROBLEM.init, PROBLEM)
    with pytest.raises(PddlSemanticError, match="takes 3 arguments, got 2"):
        effects(grasp, ("omnirob", "cup1"), PROBLEM.init, PROBLEM)
    with pytest.raises(PddlSemanticError, match="unknown object 'cup9'"):
        effects(grasp, ("omnirob", "cup9", "shelf-left"), PROBLEM.init, PROBLEM)
