"""A domain's vocabulary: how its types, symbols and objects read, and how menus score.

The file is TOML, read by the project's config loader
(:func:`services.runtime.config.load_toml`); every table and key is optional, unknown keys
are rejected with the file and the key path named. Layout::

    [menu]
    max_entries = 12      # a partition with more entries than this is never offered
    nesting = 2           # how deep object descriptions nest ("on the shelf in the pantry")

    [weights]             # a partition's score is weight * Shannon entropy (bits)
    identity = 10.0       # partitions listing individually named objects
    type = 1.0            # partitions by subtype
    relation = 1.0        # partitions by a predicate or fluent not listed below
    nested = 1.0          # factor on relation partitions grouped by the value's attributes
    [weights.symbols]     # per predicate or function
    in = 5.0

    [defaults]
    named = true          # objects are individual references unless their type says not

    [types.glass]
    noun = "glass"        # default: the name with '-' and '_' read as spaces
    plural = "glasses"    # default: the noun + "s" (or "es" after s, x, z, ch, sh)
    named = false         # objects of this type are referred to by their name

    [objects.omnirob]
    words = "the robot"   # an object with words is always an individual reference

    [symbols.position]    # a predicate or function; a fluent's value is its last argument
    phrases = ["on {1}", "with {0} on it"]   # one per argument position, for x there;
                                             # {i} is argument i in words
    adjective = false     # the position-0 phrase goes before the noun ("the red cup")
    now = "{0} is now on {1}"        # a fact that became true (a fluent's new value);
                                     # default: "{0} is now " + the position-0 phrase
    no_longer = "{0} is lost"        # one that became false (a fluent's old value with
                                     # no new one); default: "{0} is no longer " + phrase 0
    [symbols.position.values]        # a fluent's new value, by the value's constant or
    robot = "{0} is now in {1}'s hand"   # type (nearest first): its own sentence

    [actions]             # how a goal reads: see services/goals/sentences.py
    drop = "[have {0} ]put {1} on {2}"

With no file, :meth:`Vocabulary.default` gives the same defaults: names split into words,
every object an individual reference, all weights 1, generic phrases.

Words (nouns, plurals, object words, phrases) become menu labels, so none may start with
``:``: that starts the reserved keys of the menu's controls (``:back``, ``:any``,
``:other``), which must never read as a label.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Annotated, Any

import msgspec

from services.goals.errors import VocabularyError
from services.goals.sentences import ActionTemplate
from services.goals.vocabulary_checks import (
    action_template,
    check_sentences,
    check_words,
    checked_phrases,
    symbol_arity,
)
from services.pddl.model import Domain, type_members
from services.runtime.config import ConfigError, convert_config, load_toml

Positive = Annotated[float, msgspec.Meta(gt=0)]
AtLeastOne = Annotated[int, msgspec.Meta(ge=1)]


class _MenuTable(msgspec.Struct, frozen=True, forbid_unknown_fields=True):
    max_entries: AtLeastOne = 12
    nesting: AtLeastOne = 2


class _WeightsTable(msgspec.Struct, frozen=True, forbid_unknown_fields=True):
    identity: Positive = 1.0
    type: Positive = 1.0
    relation: Positive = 1.0
    nested: Positive = 1.0
    symbols: dict[str, Positive] = {}


class _DefaultsTable(msgspec.Struct, frozen=True, forbid_unknown_fields=True):
    named: bool = True


class _TypeTable(msgspec.Struct, frozen=True, forbid_unknown_fields=True):
    noun: str | None = None
    plural: str | None = None
    named: bool | None = None


class _ObjectTable(msgspec.Struct, frozen=True, forbid_unknown_fields=True):
    words: str


class _SymbolTable(msgspec.Struct, frozen=True, forbid_unknown_fields=True):
    phrases: list[str] | None = None
    adjective: bool = False
    now: str | None = None
    no_longer: str | None = None
    values: dict[str, str] = {}


class _VocabularyFile(msgspec.Struct, frozen=True, forbid_unknown_fields=True):
    menu: _MenuTable = msgspec.field(default_factory=_MenuTable)
    weights: _WeightsTable = msgspec.field(default_factory=_WeightsTable)
    defaults: _DefaultsTable = msgspec.field(default_factory=_DefaultsTable)
    types: dict[str, _TypeTable] = {}
    objects: dict[str, _ObjectTable] = {}
    symbols: dict[str, _SymbolTable] = {}
    actions: dict[str, str] = {}


def words_of(name: str) -> str:
    """A PDDL name read as words: ``red-wine`` and ``couch_table`` become ``red wine``,
    ``couch table``."""
    return " ".join(part for part in re.split(r"[-_]+", name) if part)


def plural_of(noun: str) -> str:
    if noun.endswith(("s", "x", "z", "ch", "sh")):
        return noun + "es"
    if noun.endswith("y") and len(noun) > 1 and noun[-2] not in "aeiou":
        return noun[:-1] + "ies"
    return noun + "s"


@dataclass(frozen=True, slots=True)
class Weights:
    """Multipliers on partition entropy; see the module docstring."""

    identity: float = 1.0
    type: float = 1.0
    relation: float = 1.0
    nested: float = 1.0
    symbols: Mapping[str, float] = field(default_factory=lambda: MappingProxyType({}))

    def of_symbol(self, symbol: str) -> float:
        return self.symbols.get(symbol, self.relation)


@dataclass(frozen=True, slots=True)
class TypeWords:
    noun: str | None = None
    plural: str | None = None
    named: bool | None = None


@dataclass(frozen=True, slots=True)
class SymbolWords:
    phrases: tuple[str, ...] | None = None
    adjective: bool = False
    now: str | None = None
    no_longer: str | None = None
    values: Mapping[str, str] = field(default_factory=lambda: MappingProxyType({}))


@dataclass(frozen=True, slots=True)
class Vocabulary:
    """How one domain reads (see the module docstring for the file layout)."""

    max_entries: int = 12
    nesting: int = 2
    weights: Weights = field(default_factory=Weights)
    named_by_default: bool = True
    types: Mapping[str, TypeWords] = field(default_factory=lambda: MappingProxyType({}))
    objects: Mapping[str, str] = field(default_factory=lambda: MappingProxyType({}))
    symbols: Mapping[str, SymbolWords] = field(default_factory=lambda: MappingProxyType({}))
    actions: Mapping[str, ActionTemplate] = field(default_factory=lambda: MappingProxyType({}))

    @classmethod
    def default(cls) -> Vocabulary:
        return cls()

    # --- reading -----------------------------------------------------------------------

    def noun(self, type_name: str) -> str:
        words = self.types.get(type_name)
        return words.noun if words and words.noun else words_of(type_name)

    def plural(self, type_name: str) -> str:
        words = self.types.get(type_name)
        return words.plural if words and words.plural else plural_of(self.noun(type_name))

    def object_words(self, name: str) -> str:
        return self.objects.get(name) or words_of(name)

    def is_named(self, name: str, domain: Domain, declared_type: str) -> bool:
        """Whether an object is an individual reference: it has words of its own, or the
        nearest type on its ancestor chain that says ``named`` decides (the declared type
        first, then parents breadth first), else the file's default."""
        return name in self.objects or self.type_is_named(domain, declared_type)

    def type_is_named(self, domain: Domain, declared_type: str) -> bool:
        """Whether objects of ``declared_type`` without words of their own are named (of an
        ``either`` type: as its members say, the first member that says first)."""
        frontier = sorted(type_members(declared_type))
        seen: set[str] = set()
        while frontier:
            for type_name in frontier:
                words = self.types.get(type_name)
                if words is not None and words.named is not None:
                    return words.named
            seen.update(frontier)
            frontier = sorted({p for t in frontier for p in domain.types[t].parents} - seen)
        return self.named_by_default

    def phrase(self, symbol: str, position: int, arity: int, is_function: bool) -> str:
        """The template for ``x`` at ``position`` of ``symbol``; ``{i}`` marks argument i."""
        words = self.symbols.get(symbol)
        if words is not None and words.phrases is not None and position < len(words.phrases):
            return words.phrases[position]
        return default_phrase(words_of(symbol), position, arity, is_function)

    def is_adjective(self, symbol: str, position: int) -> bool:
        words = self.symbols.get(symbol)
        return position == 0 and words is not None and words.adjective

    def change(self, symbol: str, arity: int, is_function: bool, *, now: bool) -> str:
        """The sentence template for a fact of ``symbol`` that became true (``now``) or
        false; ``{i}`` marks argument i (the subject is ``{0}``)."""
        words = self.symbols.get(symbol)
        own = None if words is None else words.now if now else words.no_longer
        if own is not None:
            return own
        said = "is now" if now else "is no longer"
        return f"{{0}} {said} {self.phrase(symbol, 0, arity, is_function)}"

    def value_change(self, symbol: str, value_kinds: Sequence[str]) -> str | None:
        """The sentence for a fluent's new value, by the first of ``value_kinds`` (the
        value's name, then its types, nearest first) that the symbol has one for."""
        words = self.symbols.get(symbol)
        if words is None:
            return None
        return next((words.values[k] for k in value_kinds if k in words.values), None)

    # --- loading -----------------------------------------------------------------------

    @classmethod
    def load(cls, path: str | Path, domain: Domain | None = None) -> Vocabulary:
        """Read and validate a vocabulary file; with ``domain``, every type, object-less
        symbol name and phrase arity is checked against it too."""
        path = Path(path)
        try:
            table = load_toml(path, _VocabularyFile)
        except ConfigError as error:
            raise _vocabulary_error(error) from None
        return cls._from_table(table, str(path), domain)

    @classmethod
    def from_mapping(
        cls, data: Mapping[str, Any], file: str = "<vocabulary>", domain: Domain | None = None
    ) -> Vocabulary:
        """The vocabulary of an already parsed TOML document (checked like ``load``)."""
        try:
            table = convert_config(dict(data), _VocabularyFile, file)
        except ConfigError as error:
            raise _vocabulary_error(error) from None
        return cls._from_table(table, file, domain)

    @classmethod
    def _from_table(cls, table: _VocabularyFile, file: str, domain: Domain | None) -> Vocabulary:
        """The vocabulary of a file's tables, after the checks its schema cannot state
        (:mod:`services.goals.vocabulary_checks`)."""
        types: dict[str, TypeWords] = {}
        for name, words in table.types.items():
            key = f"types.{name}"
            if domain is not None and name not in domain.types:
                raise VocabularyError(file, key, f"the domain has no type {name!r}")
            for words_key in ("noun", "plural"):
                check_words(getattr(words, words_key) or "", file, f"{key}.{words_key}")
            types[name] = TypeWords(words.noun, words.plural, words.named)

        objects: dict[str, str] = {}
        for name, object_table in table.objects.items():
            check_words(object_table.words, file, f"objects.{name}.words")
            objects[name] = object_table.words

        symbols: dict[str, SymbolWords] = {}
        for name, symbol in table.symbols.items():
            key = f"symbols.{name}"
            phrases = None
            if symbol.phrases is not None:
                phrases = checked_phrases(
                    symbol.phrases, file, f"{key}.phrases", symbol_arity(domain, name, file, key)
                )
            changes = {"now": symbol.now, "no_longer": symbol.no_longer}
            check_sentences(name, changes, symbol.values, domain, file, key)
            symbols[name] = SymbolWords(
                phrases,
                symbol.adjective,
                symbol.now,
                symbol.no_longer,
                MappingProxyType(dict(symbol.values)),
            )

        actions: dict[str, ActionTemplate] = {}
        for name, source in table.actions.items():
            actions[name] = action_template(name, source, domain, file)

        weights = table.weights
        return cls(
            max_entries=table.menu.max_entries,
            nesting=table.menu.nesting,
            weights=Weights(
                identity=weights.identity,
                type=weights.type,
                relation=weights.relation,
                nested=weights.nested,
                symbols=MappingProxyType(dict(weights.symbols)),
            ),
            named_by_default=table.defaults.named,
            types=MappingProxyType(types),
            objects=MappingProxyType(objects),
            symbols=MappingProxyType(symbols),
            actions=MappingProxyType(actions),
        )


def _vocabulary_error(error: ConfigError) -> VocabularyError:
    return VocabularyError(error.file, error.key.removeprefix("$.") or "(file)", error.detail)


def default_phrase(symbol_words: str, position: int, arity: int, is_function: bool) -> str:
    """Generic phrases: ``with colored {1}`` for a fluent's subject, ``that is the
    colored of {0}`` for its value, ``that is {p}`` for a unary predicate, and
    ``{p} {others}`` / ``that {others} {p}`` for other predicates."""
    others = [f"{{{i}}}" for i in range(arity) if i != position]
    if is_function and arity == 2:
        return (
            f"with {symbol_words} {{1}}"
            if position == 0
            else f"that is the {symbol_words} of {{0}}"
        )
    if arity == 1:
        return f"that is {symbol_words}"
    if position == 0:
        return f"{symbol_words} {' and '.join(others)}"
    return f"that {' and '.join(others)} {symbol_words}"
