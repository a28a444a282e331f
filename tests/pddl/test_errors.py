"""Golden error messages: each malformed file states its expected error in line 1."""

from pathlib import Path

import pytest

from services.pddl import (
    PddlError,
    PddlSemanticError,
    PddlSyntaxError,
    UnsupportedFeatureError,
    parse_domain,
    parse_problem,
)
from tests.pddl.conftest import DATA

ERRORS = sorted((DATA / "errors").glob("*.pddl"))
EXPECT = "; expect: "


def _parse(path: Path, domains) -> None:
    text = path.read_text()
    if path.name.startswith("problem-"):
        parse_problem(text, domains["fetch"], filename=path.name)
    else:
        parse_domain(text, filename=path.name)


@pytest.mark.parametrize("path", ERRORS, ids=[p.stem for p in ERRORS])
def test_golden_message(path, domains):
    first_line = path.read_text().splitlines()[0]
    assert first_line.startswith(EXPECT)
    with pytest.raises(PddlError) as caught:
        _parse(path, domains)
    assert str(caught.value) == first_line.removeprefix(EXPECT)


@pytest.mark.parametrize(
    ("name", "kind"),
    [
        ("unclosed", PddlSyntaxError),
        ("unknown-predicate", PddlSemanticError),
        ("either-parent", UnsupportedFeatureError),
    ],
)
def test_error_kinds(name, kind, domains):
    with pytest.raises(kind) as caught:
        _parse(DATA / "errors" / f"{name}.pddl", domains)
    assert caught.value.location is not None
    assert caught.value.location.file == f"{name}.pddl"


def test_empty_input():
    with pytest.raises(PddlSyntaxError, match=r"^<string>:1:1: empty input"):
        parse_domain("")
