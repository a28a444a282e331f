"""`refplan gen`: the text goes where asked, and bad input is named."""

from __future__ import annotations

import pytest

from services.cli.main import main
from services.scenarios import household


def test_prints_the_generated_problem(capsys):
    assert main(["gen", "household", "--objects", "12", "--seed", "4"]) == 0
    assert capsys.readouterr().out == household.generate(12, 4).to_pddl()


def test_writes_the_problem_to_out(tmp_path, capsys):
    out = tmp_path / "h.pddl"
    assert main(["gen", "household", "--objects", "5", "--out", str(out)]) == 0
    assert out.read_text() == household.generate(5, 0).to_pddl()
    assert str(out) in capsys.readouterr().err


def test_an_unwritable_out_names_the_path(tmp_path, capsys):
    out = tmp_path / "missing" / "h.pddl"
    assert main(["gen", "household", "--objects", "5", "--out", str(out)]) == 2
    assert str(out) in capsys.readouterr().err


@pytest.mark.parametrize(
    ("argv", "complaint"),
    [
        (["gen", "household", "--objects", "-2"], "got -2"),
        (["gen", "household", "--objects", "many"], "got 'many'"),
        (["gen", "kitchen", "--objects", "3"], "'kitchen'"),
    ],
)
def test_bad_arguments_are_quoted(capsys, argv, complaint):
    with pytest.raises(SystemExit):
        main(argv)
    assert complaint in capsys.readouterr().err
