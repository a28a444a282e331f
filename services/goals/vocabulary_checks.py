"""The checks of a vocabulary file that its schema cannot state: names against the
domain, placeholders within arities, action templates that name what the goal depends on,
and words that would read as a menu control's reserved key. Each error names the file,
the key path and the bad value (:class:`services.goals.errors.VocabularyError`)."""

from __future__ import annotations

import re
from collections.abc import Mapping

from schemas.goals import CONTROL_KEY_PREFIX, CONTROL_KEYS
from services.goals.errors import VocabularyError
from services.goals.sentences import ActionTemplate, TemplateError
from services.pddl.model import Domain
from services.world.goal_condition import effect_parameters

_PLACEHOLDER = re.compile(r"\{(\d+)\}")


def symbol_arity(domain: Domain | None, symbol: str, file: str, key: str) -> int | None:
    if domain is None:
        return None
    if symbol in domain.predicates:
        return domain.predicates[symbol].arity
    if symbol in domain.functions:
        return domain.functions[symbol].arity + 1
    raise VocabularyError(file, key, f"the domain has no predicate or function {symbol!r}")


def checked_phrases(value: list[str], file: str, key: str, arity: int | None) -> tuple[str, ...]:
    if arity is not None and len(value) != arity:
        raise VocabularyError(
            file, key, f"needs one phrase per argument position ({arity}), got {len(value)}"
        )
    for position, phrase in enumerate(value):
        check_words(phrase, file, f"{key}[{position}]")
        for match in _PLACEHOLDER.finditer(phrase):
            index = int(match.group(1))
            if index == position or (arity is not None and index >= arity):
                raise VocabularyError(
                    file,
                    f"{key}[{position}]",
                    f"placeholder {{{index}}} in {phrase!r} is not another argument position",
                )
    return tuple(value)


def check_sentences(
    symbol: str,
    sentences: Mapping[str, str | None],
    values: Mapping[str, str],
    domain: Domain | None,
    file: str,
    key: str,
) -> None:
    """A symbol's change sentences (``now``, ``no_longer``, ``values.<v>``): placeholders
    within its arity; values keyed by a type or constant of the domain, of a fluent only."""
    arity = symbol_arity(domain, symbol, file, key)
    every = {**sentences, **{f"values.{k}": v for k, v in values.items()}}
    for sentence_key, sentence in every.items():
        if sentence is not None:
            _check_placeholders(sentence, arity, file, f"{key}.{sentence_key}")
    if domain is None or not values:
        return
    if symbol not in domain.functions:
        raise VocabularyError(
            file, f"{key}.values", f"{symbol!r} is a predicate: only a fluent has values"
        )
    for value in values:
        if value not in domain.types and value not in domain.constants:
            raise VocabularyError(
                file, f"{key}.values.{value}", f"the domain has no type or constant {value!r}"
            )


def _check_placeholders(sentence: str, arity: int | None, file: str, key: str) -> None:
    for match in _PLACEHOLDER.finditer(sentence):
        if arity is not None and int(match.group(1)) >= arity:
            raise VocabularyError(
                file, key, f"placeholder {match.group(0)} in {sentence!r} is not an argument"
            )


def action_template(name: str, source: str, domain: Domain | None, file: str) -> ActionTemplate:
    """An action's template, checked against the action when the domain is known: its
    placeholders are arguments, and it names every parameter the effects mention."""
    key = f"actions.{name}"
    check_words(source, file, key)
    action = None
    if domain is not None:
        action = domain.actions.get(name)
        if action is None:
            raise VocabularyError(file, key, f"the domain has no action {name!r}")
    try:
        template = ActionTemplate.parse(source, None if action is None else len(action.params))
    except TemplateError as error:
        raise VocabularyError(file, key, str(error)) from None
    if action is not None and domain is not None:
        named = template.arguments
        effects = effect_parameters(domain, action)
        missing = [
            f"{{{i}}} ({p.name})"
            for i, p in enumerate(action.params)
            if p.name in effects and i not in named
        ]
        if missing:
            raise VocabularyError(
                file,
                key,
                f"{source!r} leaves out {', '.join(missing)}, which the action's effects "
                "mention, so the goal depends on them: name each (in [...] if it may be "
                "left out when there is nothing to choose)",
            )
    return template


def check_words(words: str, file: str, key: str) -> None:
    """Words become menu labels, which must never read as a control's reserved key."""
    if words.lstrip().startswith(CONTROL_KEY_PREFIX):
        reserved = ", ".join(CONTROL_KEYS.values())
        raise VocabularyError(
            file,
            key,
            f"{words!r} starts with {CONTROL_KEY_PREFIX!r}, "
            f"which is reserved for the menu's control keys ({reserved})",
        )
