"""Goals of the first wire form (one struct told apart by empty strings) still decode,
as the member of the tagged union they meant."""

from __future__ import annotations

import json

import pytest

from schemas.execution import SubmitGoal
from schemas.goals import ActionGoal, ArgumentChoice, PddlGoal
from services.runtime.codec import DecodeError, convert, decode


def submit(goal: dict[str, object]) -> bytes:
    return json.dumps({"type": "SubmitGoal", "goal_id": "g1", "goal": goal}).encode()


def test_an_old_raw_goal_is_a_pddl_goal() -> None:
    message = decode(submit({"action": "", "arguments": [], "pddl": "(arm-empty r)"}), SubmitGoal)
    assert message.goal == PddlGoal(pddl="(arm-empty r)")


def test_an_old_action_goal_is_an_action_goal_with_its_compiled_text() -> None:
    old = {"action": "grasp", "arguments": [{"objects": ["cup1"]}], "pddl": "(= (p cup1) r)"}
    message = decode(submit(old), SubmitGoal)
    assert message.goal == ActionGoal(
        action="grasp", arguments=(ArgumentChoice(objects=("cup1",)),), pddl="(= (p cup1) r)"
    )
    assert convert(json.loads(submit(old)), SubmitGoal) == message


def test_a_goal_of_an_unknown_kind_is_refused_with_the_reason() -> None:
    with pytest.raises(DecodeError, match="kind"):
        decode(submit({"kind": "wish", "pddl": "(arm-empty r)"}), SubmitGoal)


def test_an_action_goal_without_arguments_is_refused() -> None:
    with pytest.raises(DecodeError, match="arguments"):
        decode(submit({"kind": "action", "action": "grasp"}), SubmitGoal)
