"""Which action arguments can still lead to a reachable goal: the menu's view of it.

A menu asks three questions of an action under the delete relaxation, always with the
choices made so far as one set per parameter (``None``: not chosen yet):

- ``has_instance(action, chosen)``: some relaxed-applicable instance respects ``chosen``;
- ``candidates(action, index, chosen)``: the objects parameter ``index`` takes in such
  instances;
- ``instance_count(action, chosen, limit)``: how many instances (capped at ``limit``).

:class:`Reachability` is that protocol; :func:`relaxed` builds it from ``services.pddl``'s
lifted relaxed exploration of a state. :class:`TypedReachability` answers it from types
alone (every object of the parameter's type, preconditions ignored); it is the exact
answer for a domain whose actions have no preconditions, an over-approximation otherwise,
and what tests use to look at menus without exploration.

:func:`relaxed` prunes further by mutual exclusion: the domain's invariants that hold
in the state rule out action instances whose precondition, or whose goal (the atoms
that hold after it), has two facts that cannot hold together (``stack a a``: holding
``a`` while ``a`` is clear; ``pour b0 b0``: one vessel empty and full at once), as
inequalities on the actions' parameters (:mod:`services.pddl.mutex`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence, Set
from typing import Protocol

from services.pddl.model import Problem, State
from services.pddl.mutex import state_mutexes
from services.pddl.reachability import relaxed_reachability

Chosen = Sequence[Set[str] | None]


class Reachability(Protocol):
    def has_instance(self, action: str, chosen: Chosen) -> bool: ...

    def candidates(self, action: str, index: int, chosen: Chosen) -> frozenset[str]: ...

    def instance_count(self, action: str, chosen: Chosen, limit: int | None = None) -> int: ...


class TypedReachability:
    """Every object of a parameter's type (and of its chosen set) is a candidate."""

    def __init__(self, problem: Problem) -> None:
        self._problem = problem

    def _domains(self, action: str, chosen: Chosen) -> list[frozenset[str]]:
        params = self._problem.domain.actions[action].params
        domains = []
        for i, param in enumerate(params):
            objects = self._problem.objects_of_type(param.type)
            limit = chosen[i] if i < len(chosen) else None
            domains.append(objects if limit is None else objects & frozenset(limit))
        return domains

    def has_instance(self, action: str, chosen: Chosen) -> bool:
        return all(self._domains(action, chosen))

    def candidates(self, action: str, index: int, chosen: Chosen) -> frozenset[str]:
        domains = self._domains(action, chosen)
        return domains[index] if all(domains) else frozenset()

    def instance_count(self, action: str, chosen: Chosen, limit: int | None = None) -> int:
        count = math.prod(len(d) for d in self._domains(action, chosen))
        return count if limit is None else min(count, limit)


def relaxed(problem: Problem, state: State) -> Reachability:
    """Lifted relaxed reachability of ``state`` (from ``services.pddl``), without the
    action instances the invariants that hold in ``state`` rule out."""
    from services.goals.mutexes import MutexReachability  # it builds on this module

    inner = relaxed_reachability(problem, state)
    return MutexReachability(inner, problem, state_mutexes(problem, state))
