"""Action templates: how a goal reads as a sentence ("put the red cup on the dining table").

A vocabulary's ``[actions]`` table gives an action a template, e.g.
``drop = "[have {0} ]put {1} on {2}"``:

- ``{i}`` is argument i in words (its reference so far, "the cup", "a furniture").
- ``[...]`` is an optional part, left out when every argument it names had nothing to
  choose: one candidate filled in without asking (the only robot), or left to the planner.
  With two robots the same template reads "have the left robot put the cup on ...".
- An argument the template never names is not said. A template must name every parameter
  the action's effects mention (the goal depends on them, so the user's choice for them
  must read), which the loader checks against the domain.

Optional parts do not nest, and each names at least one argument. The text outside
placeholders is said as written.
"""

from __future__ import annotations

import re
from collections.abc import Collection, Sequence
from dataclasses import dataclass

_PLACEHOLDER = re.compile(r"\{(\d+)\}")
_PART = re.compile(r"\[([^\[\]]*)\]")


class TemplateError(ValueError):
    """A template that cannot be read; the message says what and where."""


@dataclass(frozen=True, slots=True)
class Part:
    text: str
    optional: bool

    @property
    def arguments(self) -> tuple[int, ...]:
        return tuple(int(m.group(1)) for m in _PLACEHOLDER.finditer(self.text))


@dataclass(frozen=True, slots=True)
class ActionTemplate:
    """A parsed template: its parts in order (see the module docstring)."""

    source: str
    parts: tuple[Part, ...]

    @classmethod
    def parse(cls, source: str, arity: int | None = None) -> ActionTemplate:
        """The template of ``source``; with ``arity``, every placeholder must be an
        argument of the action (0 to arity - 1)."""
        parts: list[Part] = []
        at = 0
        for match in _PART.finditer(source):
            parts.append(Part(source[at : match.start()], optional=False))
            parts.append(Part(match.group(1), optional=True))
            at = match.end()
        parts.append(Part(source[at:], optional=False))
        template = cls(source, tuple(p for p in parts if p.text))
        for part in template.parts:
            stray = next((c for c in "[]" if c in part.text), None)
            if stray is not None:
                raise TemplateError(
                    f"{source!r} has an unmatched or nested {stray!r}: "
                    "optional parts are [...] and do not nest"
                )
            if part.optional and not part.arguments:
                raise TemplateError(
                    f"the optional part [{part.text}] of {source!r} names no argument, "
                    "so nothing says when to leave it out"
                )
            for index in part.arguments:
                if arity is not None and index >= arity:
                    raise TemplateError(
                        f"placeholder {{{index}}} in {source!r}: the action has "
                        f"{arity} argument(s), {{0}} to {{{arity - 1}}}"
                    )
        return template

    @property
    def arguments(self) -> frozenset[int]:
        """Every argument the template names, optional or not."""
        return frozenset(i for part in self.parts for i in part.arguments)

    def say(self, words: Sequence[str], quiet: Collection[int]) -> str:
        """The sentence for the arguments' ``words`` (by index); an optional part is left
        out when every argument it names is in ``quiet`` (nothing was chosen for it)."""

        def word(match: re.Match[str]) -> str:
            # A template loaded without its domain may name an argument the action lacks.
            index = int(match.group(1))
            return words[index] if index < len(words) else match.group(0)

        said = [
            _PLACEHOLDER.sub(word, part.text)
            for part in self.parts
            if not (part.optional and all(i in quiet for i in part.arguments))
        ]
        return " ".join("".join(said).split())
