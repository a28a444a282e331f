"""Reading text into located s-expressions, the first stage of parsing.

PDDL is case-insensitive, so every symbol is folded to lower case here; comments run from
``;`` to the end of the line; a ``?`` starts a new token (``(at?x)`` is ``at ?x``, as
Fast Downward reads it). Each node remembers where it starts, so later stages can
report ``file:line:column`` for any token.
"""

from __future__ import annotations

import bisect
import re
from dataclasses import dataclass

from services.pddl.errors import Location, PddlSyntaxError

# A '?' starts a new token, as in Fast Downward's lexer: "(aircraft?a)" is "aircraft ?a".
_TOKEN = re.compile(r"\s+|;[^\n]*|\(|\)|\?[^\s();?]*|[^\s();?]+")


@dataclass(frozen=True, slots=True)
class Symbol:
    """A bare word: a name, a variable, a keyword such as ``:action`` or ``-``."""

    text: str
    location: Location


@dataclass(frozen=True, slots=True)
class SList:
    """A parenthesised list; ``location`` is that of its opening parenthesis."""

    items: tuple[Node, ...]
    location: Location

    def head(self) -> str | None:
        """The lower-case first symbol, or None if the list is empty or starts with a list."""
        if self.items and isinstance(self.items[0], Symbol):
            return self.items[0].text
        return None


Node = Symbol | SList


def read(text: str, filename: str) -> SList:
    """Read exactly one top-level list from ``text``.

    Raises PddlSyntaxError on an unbalanced parenthesis, on a bare top-level symbol, on
    empty input and on anything after the first complete list.
    """
    line_starts = [0] + [m.end() for m in re.finditer("\n", text)]

    def locate(offset: int) -> Location:
        line = bisect.bisect_right(line_starts, offset)
        return Location(filename, line, offset - line_starts[line - 1] + 1)

    stack: list[tuple[Location, list[Node]]] = []
    result: SList | None = None
    for match in _TOKEN.finditer(text):
        token = match.group()
        if token[0].isspace() or token[0] == ";":
            continue
        location = locate(match.start())
        if result is not None:
            raise PddlSyntaxError(f"unexpected {token!r} after the end of the definition", location)
        if token == "(":
            stack.append((location, []))
        elif token == ")":
            if not stack:
                raise PddlSyntaxError("unexpected ')' without a matching '('", location)
            start, items = stack.pop()
            node = SList(tuple(items), start)
            if stack:
                stack[-1][1].append(node)
            else:
                result = node
        elif stack:
            stack[-1][1].append(Symbol(token.lower(), location))
        else:
            raise PddlSyntaxError(f"expected '(' but found {token!r}", location)
    if stack:
        raise PddlSyntaxError("'(' is never closed", stack[-1][0])
    if result is None:
        raise PddlSyntaxError("empty input: expected '(define ...)'", locate(len(text)))
    return result
