"""Vocabulary files: validation errors name the file and key; defaults without a file."""

from __future__ import annotations

from pathlib import Path

import pytest

from services.goals import Vocabulary, VocabularyError
from services.goals.vocabulary import default_phrase, plural_of, words_of
from services.pddl import Domain, load_domain

HOUSEHOLD = Path(__file__).parents[2] / "domains" / "household"


def load_text(tmp_path: Path, text: str, domain: Domain | None = None) -> Vocabulary:
    path = tmp_path / "vocabulary.toml"
    path.write_text(text, encoding="utf-8")
    return Vocabulary.load(path, domain)


@pytest.mark.parametrize(
    ("text", "key", "message"),
    [
        ("[colours]\nred = 1\n", "colours", "unknown field `colours`"),
        ("[menu]\nmax_entry = 3\n", "menu.max_entry", "unknown field `max_entry`"),
        ("[menu]\nmax_entries = '12'\n", "menu.max_entries", "Expected `int`, got `str`"),
        ("[menu]\nnesting = 0\n", "menu.nesting", "Expected `int` >= 1"),
        ("[weights]\nidentity = true\n", "weights.identity", "Expected `float`, got `bool`"),
        ("[weights]\ntype = -1.0\n", "weights.type", "Expected `float` > 0.0"),
        ("[weights.symbols]\nin = 'high'\n", "weights.symbols.in", "Expected `float`, got `str`"),
        (
            "[types.cup]\nnoun = 'cup'\ncolour = 'red'\n",
            "types.cup.colour",
            "unknown field `colour`",
        ),
        ("[types.teapot]\nnoun = 'teapot'\n", "types.teapot", "no type 'teapot'"),
        ("[objects.me]\nname = 'me'\n", "objects.me.name", "unknown field `name`"),
        ("[objects.me]\n", "objects.me", "missing required field `words`"),
        ("[symbols.smell]\nphrases = ['x', 'y']\n", "symbols.smell", "no predicate or function"),
        (
            "[symbols.position]\nphrases = ['on {1}']\n",
            "symbols.position.phrases",
            "one phrase per argument position (2)",
        ),
        (
            "[symbols.position]\nphrases = ['on {0}', 'x']\n",
            "symbols.position.phrases[0]",
            "not another argument position",
        ),
        (
            "[symbols.colored]\nadjective = 'yes'\n",
            "symbols.colored.adjective",
            "Expected `bool`, got `str`",
        ),
        ("[symbols.position]\nnow = '{0} on {2}'\n", "symbols.position.now", "{2}"),
        ("[symbols.arm-empty]\nno_longer = 7\n", "symbols.arm-empty.no_longer", "got `int`"),
        (
            "[symbols.position.values]\nteapot = '{0} is in a teapot'\n",
            "symbols.position.values.teapot",
            "no type or constant 'teapot'",
        ),
        (
            "[symbols.arm-empty.values]\nrobot = '{0} is free'\n",
            "symbols.arm-empty.values",
            "only a fluent has values",
        ),
        ("[actions]\nfly = 'fly {1}'\n", "actions.fly", "no action 'fly'"),
        ("[actions]\ndrop = 'put {1} on {3}'\n", "actions.drop", "{0} to {2}"),
        ("[actions]\ndrop = '[have {0} put {1} on {2}'\n", "actions.drop", "unmatched"),
        ("[actions]\ndrop = '[[{0}]] put {1} on {2}'\n", "actions.drop", "do not nest"),
        ("[actions]\ndrop = '[please ]put {1} on {2}'\n", "actions.drop", "names no argument"),
        # The goal depends on the robot (its hand) and the furniture: both must read.
        ("[actions]\ndrop = 'put {1}'\n", "actions.drop", "leaves out {0} (?r), {2} (?b)"),
        ("[actions]\ndrop = ':back {1} {2} {0}'\n", "actions.drop", "reserved"),
    ],
)
def test_errors_name_file_and_key(
    tmp_path: Path, domain: Domain, text: str, key: str, message: str
) -> None:
    with pytest.raises(VocabularyError) as error:
        load_text(tmp_path, text, domain)
    assert error.value.key == key
    assert message in error.value.message
    assert str(error.value).startswith(f"{tmp_path / 'vocabulary.toml'}: {key}: ")


def test_malformed_toml_is_reported_for_the_file(tmp_path: Path) -> None:
    with pytest.raises(VocabularyError, match=r"\(file\): not valid TOML"):
        load_text(tmp_path, "[menu\n")


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(VocabularyError, match="no such file"):
        Vocabulary.load(tmp_path / "nope.toml")


def test_household_vocabulary_loads_against_its_domain() -> None:
    domain = load_domain(HOUSEHOLD / "domain.pddl")
    vocabulary = Vocabulary.load(HOUSEHOLD / "vocabulary.toml", domain)
    assert vocabulary.weights.identity == 10.0
    assert vocabulary.weights.of_symbol("in") == 5.0
    assert vocabulary.weights.of_symbol("position") == 1.0
    assert vocabulary.is_named("water", domain, "drink")  # via drink's parent content
    assert not vocabulary.is_named("cup1", domain, "cup")
    assert vocabulary.noun("flowerbed") == "flower bed"


def test_defaults_without_a_file(domain: Domain) -> None:
    vocabulary = Vocabulary.default()
    assert words_of("red-wine") == "red wine" and words_of("couch_table") == "couch table"
    assert vocabulary.noun("beer-mug") == "beer mug"
    assert vocabulary.plural("glass") == "glasses" and plural_of("cup") == "cups"
    assert plural_of("party") == "parties"
    assert vocabulary.is_named("cup1", domain, "cup")  # plain PDDL: names are all we have
    assert vocabulary.phrase("position", 0, 2, True) == "with position {1}"
    assert vocabulary.phrase("position", 1, 2, True) == "that is the position of {0}"
    assert default_phrase("arm empty", 0, 1, False) == "that is arm empty"
    assert default_phrase("connected", 1, 2, False) == "that {0} connected"


def test_an_object_of_an_either_type_is_named_as_its_member_types_say() -> None:
    from services.pddl import parse_domain

    domain = parse_domain(
        "(define (domain d) (:types cup vase)"
        " (:constants thing - (either cup vase)) (:predicates (p ?x - cup)))"
    )
    vocabulary = Vocabulary.from_mapping({"types": {"vase": {"named": False}}}, "<v>", domain)
    assert not vocabulary.type_is_named(domain, "(either cup vase)")
    assert Vocabulary.default().type_is_named(domain, "(either cup vase)")
