"""How a frame moves on: parameters are opened, settled and refined, in order.

Parameter ``i`` of the chosen action starts with the candidates
``reach.candidates(action, i, chosen)``, where ``chosen`` holds the sets already fixed for
earlier parameters (``open`` ones excepted), and with the most specific reference
matching all of them (the most specific common type; a lone candidate's own reference).
It is *settled* without asking when

- its action effects never mention it (``open``: the goal leaves it to the planner),
- it has one candidate (``auto``: filled automatically),
- no partition splits its candidates (``exhausted``: they are indistinguishable).

A refinement (an entry's reference and objects) settles it when one object is left
(``unique``) or nothing splits the rest (``exhausted``); ``any`` settles it with all its
candidates. After each choice the next parameters are opened until one needs the user.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

from services.goals.errors import SessionError
from services.goals.frames import Argument, Frame, Settled
from services.goals.goal import effect_parameters
from services.goals.indexes import StateIndex
from services.goals.reachability import Reachability
from services.goals.references import Reference, TypeAtom
from services.goals.world import ObjectSet
from services.pddl.model import Problem
from services.world.goal_effects import why_no_goal


class Refiner:
    """The rules above for one state: its index and its reachability."""

    def __init__(self, problem: Problem, index: StateIndex, reach: Reachability) -> None:
        self.problem = problem
        self.index = index
        self.reach = reach
        self._with_goal: tuple[str, ...] | None = None

    def actions(self) -> tuple[str, ...]:
        """The actions with a goal (see ``why_no_goal``) and a relaxed-reachable
        instance, sorted."""
        domain = self.problem.domain
        if self._with_goal is None:
            self._with_goal = tuple(
                name
                for name in sorted(domain.actions)
                if why_no_goal(domain, domain.actions[name]) is None
            )
        return tuple(
            name
            for name in self._with_goal
            if self.reach.has_instance(name, [None] * len(domain.actions[name].params))
        )

    def advance(self, frame: Frame) -> Frame:
        """Open parameters after the settled ones until one needs the user."""
        assert frame.action is not None
        action = self.problem.domain.actions[frame.action]
        arguments = list(frame.arguments)
        while len(arguments) < len(action.params) and (
            not arguments or arguments[-1].settled is not None
        ):
            arguments.append(self.open_argument(frame.action, len(arguments), arguments))
        return Frame(frame.action, tuple(arguments))

    def chosen(self, action: str, arguments: Sequence[Argument]) -> list[frozenset[str] | None]:
        """The sets fixed so far, one per parameter of ``action`` (None: not fixed)."""
        count = len(self.problem.domain.actions[action].params)
        chosen: list[frozenset[str] | None] = [None] * count
        for argument in arguments:
            if argument.settled is not None and argument.settled is not Settled.OPEN:
                chosen[argument.index] = frozenset(argument.candidates.names())
        return chosen

    def candidates(self, action: str, index: int, earlier: Sequence[Argument]) -> ObjectSet:
        """Parameter ``index``'s candidates given the ``earlier`` arguments."""
        return self.index.world.objects(
            self.reach.candidates(action, index, self.chosen(action, earlier))
        )

    def open_argument(self, action: str, index: int, earlier: Sequence[Argument]) -> Argument:
        return self.argument(action, index, self.candidates(action, index, earlier))

    def argument(
        self,
        action_name: str,
        index: int,
        candidates: ObjectSet,
        reference: Reference | None = None,
    ) -> Argument:
        """A parameter with its candidates and, unless given, its starting reference."""
        action = self.problem.domain.actions[action_name]
        param = action.params[index]
        if reference is None:
            reference = self._start_reference(candidates, param.type)
        settled: Settled | None = None
        if param.name not in effect_parameters(self.problem.domain, action):
            settled = Settled.OPEN
        elif len(candidates) == 1:
            settled = Settled.AUTO
        elif self.index.partitioner.best(candidates.mask) is None:
            settled = Settled.EXHAUSTED
        return Argument(index, param.name, param.type, reference, candidates, settled)

    def _start_reference(self, candidates: ObjectSet, type_name: str) -> Reference:
        if not candidates:
            return Reference((TypeAtom(type_name),))
        if len(candidates) == 1:
            return self.index.describer.object_reference(int(candidates.indices()[0]))
        return Reference((TypeAtom(self.index.world.most_specific_type(candidates.mask)),))

    def settle(self, frame: Frame, settled: Settled) -> Frame:
        """The frame with its current argument settled as it is."""
        current = frame.current
        if current is None:
            raise SessionError("no argument is being refined")
        arguments = tuple(
            replace(a, settled=settled, refined=True) if a is current else a
            for a in frame.arguments
        )
        return self.advance(Frame(frame.action, arguments))

    def refine(self, frame: Frame, reference: Reference, candidates: ObjectSet) -> Frame:
        """The frame with its current argument narrowed to ``candidates``."""
        current = frame.current
        assert current is not None and frame.action is not None
        settled: Settled | None = None
        if len(candidates) == 1:
            settled = Settled.UNIQUE
        elif self.index.partitioner.best(candidates.mask) is None:
            settled = Settled.EXHAUSTED
        refined = replace(
            current, reference=reference, candidates=candidates, settled=settled, refined=True
        )
        arguments = tuple(refined if a is current else a for a in frame.arguments)
        return self.advance(Frame(frame.action, arguments))
