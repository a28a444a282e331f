"""Facts and states: what holds in the world, under the closed-world assumption.

A :class:`State` is an immutable set of ground :class:`Fact`. The value of an object
fluent is a fact with the value appended as the last argument: ``(position cup1) =
shelf1`` is ``Fact("position", ("cup1", "shelf1"))``.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from typing import NamedTuple


class Fact(NamedTuple):
    """A ground atom, or an object-fluent value with the value as last argument."""

    predicate: str
    args: tuple[str, ...]

    def __str__(self) -> str:
        return f"({' '.join((self.predicate, *self.args))})"


class State:
    """An immutable world state under the closed-world assumption: the facts that hold.

    Object fluents are facts with the value appended (see the module docstring);
    :meth:`value` reads one back and :meth:`set_value` replaces it. A state does not know
    which names are functions, so it cannot stop :meth:`apply` from giving a fluent two
    values; :meth:`set_value` and the parser never do. Indexes by predicate are built on
    first use and shared by later queries.
    """

    __slots__ = ("_by_predicate", "_facts", "_values")

    def __init__(self, facts: Iterable[Fact] = ()) -> None:
        self._facts = frozenset(facts)
        self._by_predicate: dict[str, frozenset[Fact]] | None = None
        self._values: dict[str, dict[tuple[str, ...], str]] = {}

    @property
    def facts(self) -> frozenset[Fact]:
        return self._facts

    def holds(self, fact: Fact) -> bool:
        return fact in self._facts

    def facts_of(self, predicate: str) -> frozenset[Fact]:
        """All facts of one predicate or function (empty if there are none)."""
        if self._by_predicate is None:
            groups: dict[str, set[Fact]] = {}
            for fact in self._facts:
                groups.setdefault(fact.predicate, set()).add(fact)
            self._by_predicate = {name: frozenset(group) for name, group in groups.items()}
        return self._by_predicate.get(predicate, frozenset())

    def value(self, function: str, args: tuple[str, ...]) -> str | None:
        """The value of the fluent ``(function *args)``, or None if it is undefined."""
        values = self._values.get(function)
        if values is None:
            values = {fact.args[:-1]: fact.args[-1] for fact in self.facts_of(function)}
            self._values[function] = values
        return values.get(tuple(args))

    def apply(self, add: Iterable[Fact], delete: Iterable[Fact]) -> State:
        """The successor state: deletes first, then adds, so a fact in both stays true."""
        return State((self._facts - frozenset(delete)) | frozenset(add))

    def with_facts(self, facts: Iterable[Fact]) -> State:
        return State(self._facts | frozenset(facts))

    def without_facts(self, facts: Iterable[Fact]) -> State:
        return State(self._facts - frozenset(facts))

    def set_value(self, function: str, args: tuple[str, ...], value: str | None) -> State:
        """The state where ``(function *args)`` equals ``value`` (undefined if None)."""
        old = self.value(function, args)
        delete = () if old is None else (Fact(function, (*args, old)),)
        add = () if value is None else (Fact(function, (*args, value)),)
        return self.apply(add, delete)

    def __contains__(self, fact: object) -> bool:
        return fact in self._facts

    def __iter__(self) -> Iterator[Fact]:
        return iter(self._facts)

    def __len__(self) -> int:
        return len(self._facts)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, State) and self._facts == other._facts

    def __hash__(self) -> int:
        return hash(self._facts)

    def __repr__(self) -> str:
        return f"State({sorted(self._facts)!r})"
