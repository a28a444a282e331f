"""The menus' reachability without the action instances mutex groups rule out.

:mod:`services.pddl.mutex` turns the invariants that hold in a state into, per action,
*impossible* (no instance can ever happen) or *separations*: pairs of parameters (or a
parameter and a constant) that must differ, as in ``stack ?x ?y`` (``?x != ?y``) or
``pour ?from ?to`` (``?from != ?to``). :class:`MutexReachability` answers the menu's
questions (:class:`services.goals.reachability.Reachability`) of another reachability
under those inequalities:

- an argument whose chosen set is one object, or a constant, removes that object from
  the other side's set before the inner reachability is asked (exact);
- ``candidates`` of a parameter whose other side has a chosen set of at most
  :data:`EXACT_SET_LIMIT` objects keeps a value only if some instance takes it with an
  object of that set other than itself (one inner query per such value: exact);
- against a larger or unchosen set nothing more is removed: an object is then almost
  always paired with another, and asking per value would cost a query for each of
  thousands of candidates.

``instance_count`` is exact when a side of each separation is one object; with sets of
several objects on both sides it still counts the instances that repeat an object
there (an upper bound, as a goal over those sets leaves the binding to the planner,
which will not pick them).

The inequalities stay out of the relaxed exploration itself: a product of two object
sets minus its diagonal is no product, and the household menus at 10,000 objects would
pay for it (a separation on ``pour`` made exploration five times slower).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence, Set
from typing import TYPE_CHECKING

from services.pddl.model import Problem, Term, is_variable
from services.pddl.mutex import ActionMutexes

if TYPE_CHECKING:  # services.goals.reachability builds this class
    from services.goals.reachability import Reachability

Chosen = Sequence[Set[str] | None]

EXACT_SET_LIMIT = 32

_Side = int | str  # a parameter index, or a constant


class MutexReachability:
    """``inner`` restricted by ``mutexes`` (module docstring)."""

    def __init__(
        self, inner: Reachability, problem: Problem, mutexes: Mapping[str, ActionMutexes]
    ) -> None:
        self._inner = inner
        self._problem = problem
        self._impossible = frozenset(name for name, m in mutexes.items() if m.impossible)
        self._pairs: dict[str, tuple[tuple[_Side, _Side], ...]] = {}
        for name, found in mutexes.items():
            positions = {p.name: i for i, p in enumerate(problem.domain.actions[name].params)}
            pairs = tuple(
                (_side(left, positions), _side(right, positions))
                for left, right in found.separations
            )
            if pairs:
                self._pairs[name] = pairs

    def has_instance(self, action: str, chosen: Chosen) -> bool:
        narrowed = self._narrowed(action, chosen)
        return narrowed is not None and self._inner.has_instance(action, narrowed)

    def instance_count(self, action: str, chosen: Chosen, limit: int | None = None) -> int:
        narrowed = self._narrowed(action, chosen)
        if narrowed is None:
            return 0
        return self._inner.instance_count(action, narrowed, limit)

    def candidates(self, action: str, index: int, chosen: Chosen) -> frozenset[str]:
        narrowed = self._narrowed(action, chosen)
        if narrowed is None:
            return frozenset()
        found = self._inner.candidates(action, index, narrowed)
        for left, right in self._pairs.get(action, ()):
            other = right if left == index else left if right == index else None
            if not isinstance(other, int):
                continue
            others = narrowed[other]
            if others is None or len(others) > EXACT_SET_LIMIT:
                continue
            for value in found & others:
                trial = list(narrowed)
                trial[index] = frozenset({value})
                if not self.has_instance(action, trial):
                    found = found - {value}
        return found

    def _narrowed(self, action: str, chosen: Chosen) -> list[Set[str] | None] | None:
        """``chosen`` with the objects the separations exclude removed; None when an
        argument is left with none (or the action is impossible)."""
        if action in self._impossible:
            return None
        narrowed: list[Set[str] | None] = list(chosen)
        pairs = self._pairs.get(action, ())
        params = self._problem.domain.actions[action].params
        changed = bool(pairs)
        while changed:
            changed = False
            for left, right in pairs:
                for one, other in ((left, right), (right, left)):
                    fixed = _fixed(one, narrowed)
                    if fixed is None or not isinstance(other, int):
                        continue
                    current = narrowed[other]
                    if current is None:
                        current = self._problem.objects_of_type(params[other].type)
                    if fixed in current:
                        current = frozenset(current) - {fixed}
                        narrowed[other] = current
                        changed = True
                    if not current:
                        return None
        return narrowed


def _side(term: Term, positions: Mapping[str, int]) -> _Side:
    return positions[term] if is_variable(term) else term


def _fixed(side: _Side, chosen: Sequence[Set[str] | None]) -> str | None:
    """The one object ``side`` stands for, if it is a constant or a one-object set."""
    if isinstance(side, str):
        return side
    allowed = chosen[side] if side < len(chosen) else None
    if allowed is not None and len(allowed) == 1:
        return next(iter(allowed))
    return None
