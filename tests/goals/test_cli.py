"""`refplan menu`: scripted JSON lines, bad choices, and the interactive loop."""

from __future__ import annotations

import io
import json
from pathlib import Path

import pytest

from services.cli import menu as menu_command
from services.cli.main import main

from .conftest import MINI_DOMAIN, MINI_PROBLEM, MINI_VOCABULARY

BASE = [
    "menu",
    "--domain",
    str(MINI_DOMAIN),
    "--problem",
    str(MINI_PROBLEM),
    "--vocabulary",
    str(MINI_VOCABULARY),
]


def run_json(capsys: pytest.CaptureFixture[str], *choices: str) -> tuple[int, list[dict], str]:
    argv = [*BASE, *[arg for c in choices for arg in ("--choose", c)], "--json"]
    code = main(argv)
    captured = capsys.readouterr()
    return code, [json.loads(line) for line in captured.out.splitlines()], captured.err


def test_one_json_line_per_menu_state(capsys: pytest.CaptureFixture[str]) -> None:
    code, records, _ = run_json(capsys, "grasp", "with water", "on the table")
    assert code == 0
    assert [r["chosen"] for r in records] == [None, "grasp", "with water", "on the table"]
    assert [e["label"] for e in records[0]["entries"]] == ["approach", "drop", "grasp", "move"]
    water = records[1]["entries"][1]
    assert water == {
        "index": 1,
        "kind": "refine",
        "label": "with water",
        "formula": "transportable(x) ∧ contains(x, water)",
        "words": "a cup with water",
        "objects": ["cup1", "cup3"],
    }
    assert "goal" not in records[2]
    goal = records[3]["goal"]
    assert records[3]["complete"]
    assert goal["pddl"] == "(= (position cup1) robby)"
    assert all(b[:2] == ["robby", "cup1"] for b in goal["bindings"])


def test_choices_by_index(capsys: pytest.CaptureFixture[str]) -> None:
    code, records, _ = run_json(capsys, "2", "a")
    assert code == 0
    assert records[-1]["goal"]["pddl"] == "(exists (?t - transportable) (= (position ?t) robby))"


def test_bad_choice_exits_2_naming_the_choice_and_entries(
    capsys: pytest.CaptureFixture[str],
) -> None:
    code, records, err = run_json(capsys, "grasp", "teleport")
    assert code == 2
    assert len(records) == 2  # the states before the bad choice
    assert "'teleport'" in err and "1:with water" in err and "4:back" in err


def test_default_vocabulary_for_a_domain_without_one(capsys: pytest.CaptureFixture[str]) -> None:
    code = main(
        [
            "menu",
            "--domain",
            str(MINI_DOMAIN),
            "--problem",
            str(MINI_PROBLEM),
            "--choose",
            "grasp",
            "--json",
        ]
    )
    records = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    assert code == 0
    # Every object is named by its PDDL name, so the few candidates are simply listed.
    assert [e["label"] for e in records[1]["entries"]] == [
        "bottle1",
        "cup1",
        "cup2",
        "cup3",
        "rose",
        "any",
        "back",
    ]


def test_interactive_session_reaches_a_goal() -> None:
    session = menu_command.open_session(MINI_DOMAIN, MINI_PROBLEM, MINI_VOCABULARY)
    out = io.StringIO()
    code = menu_command.run_interactive(session, io.StringIO("grasp\nnope\nb\n2\nother\n"), out)
    text = out.getvalue()
    assert code == 0
    assert "no such entry: 'nope'" in text
    assert "grasp: the robot; a transportable; some furniture" in text
    # The goal in words, with the objects they stand for (no PDDL helper predicates).
    goal = "goal: grasp: the robot [robby]; the flower without contains [rose]; a furniture"
    assert f"{goal} [shelf, table]" in text
    assert "candidate bindings: 2" in text


@pytest.mark.parametrize("typed", ["q\n", "", "grasp\nquit\n", "grasp\n"])
def test_interactive_quit_or_end_of_input(typed: str) -> None:
    session = menu_command.open_session(MINI_DOMAIN, MINI_PROBLEM, MINI_VOCABULARY)
    out = io.StringIO()
    assert menu_command.run_interactive(session, io.StringIO(typed), out) == 0
    assert "what should the robot do?" in out.getvalue()
    assert "candidate bindings" not in out.getvalue()


def test_interactive_misspelling_gets_the_closest_label() -> None:
    session = menu_command.open_session(MINI_DOMAIN, MINI_PROBLEM, MINI_VOCABULARY)
    out = io.StringIO()
    menu_command.run_interactive(session, io.StringIO("grap\n?\nb\n"), out)
    text = out.getvalue()
    assert "no such entry: 'grap'" in text and "did you mean grasp?" in text
    assert "a (any) accepts every candidate left" in text  # what ? shows
    assert "nothing to go back to" in text


def test_scripted_misspelling_gets_the_closest_label(capsys: pytest.CaptureFixture[str]) -> None:
    code, _, err = run_json(capsys, "grasp", "with watter")
    assert code == 2 and "did you mean with water?" in err


def test_missing_file_is_reported(capsys: pytest.CaptureFixture[str]) -> None:
    code = main(["menu", "--domain", "nope.pddl", "--problem", str(MINI_PROBLEM), "--json"])
    assert code == 2, "a file that cannot be read is a bad argument (README: exit 2)"
    assert "cannot read nope.pddl" in capsys.readouterr().err


def test_a_file_that_is_not_pddl_exits_2(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    broken = tmp_path / "broken.pddl"
    broken.write_text("(define (problem p) (:domain mini) (:objects", encoding="utf-8")
    code = main(["menu", "--domain", str(MINI_DOMAIN), "--problem", str(broken), "--json"])
    assert code == 2 and "broken.pddl" in capsys.readouterr().err


GOLDEN = MINI_DOMAIN.parent / "golden"


@pytest.mark.parametrize(
    ("golden", "choices"),
    [("drop-juice-bottle.jsonl", ["drop", "with juice", "bottle", "0"])],
)
def test_scripted_session_matches_golden(
    capsys: pytest.CaptureFixture[str], golden: str, choices: list[str]
) -> None:
    """Golden JSON lines, checked by hand: drop's robot is filled in, the things split by
    content (juice, water, other), the juice pair by type, the furniture by name; the goal
    is drop's effects for bottle1 on the shelf. Regenerate with the same command line."""
    code, records, _ = run_json(capsys, *choices)
    assert code == 0
    expected = [
        json.loads(line) for line in (GOLDEN / golden).read_text(encoding="utf-8").splitlines()
    ]
    assert records == expected
