"""Goal-menu sessions: pick an action, then refine each argument by referring expressions.

A :class:`GoalMenu` is a stack of frames (:mod:`services.goals.frames`) over one state:
every choice pushes one, ``back`` pops one, so going back restores exactly the previous
menu. The rest is in modules of their own:

- :mod:`services.goals.refiner`: how parameters are opened, settled and refined;
- :mod:`services.goals.menu_builder`: the menu a frame shows (action menu, argument
  menus with ``other``, ``any`` and ``back``);
- :mod:`services.goals.choices`: which entry a choice (index, key, label) means;
- :mod:`services.goals.rebase`: carrying the choices onto a new state;
- :func:`services.goals.goal.formulate`: the :class:`ActionGoal` of a complete session;
- :mod:`services.goals.indexes`: the per-state indexes, shared between sessions only
  through an :class:`IndexCache` the caller passes in.

Everything is deterministic: entries are in sorted order, ties are broken by name, and no
result depends on set iteration order or the clock.
"""

from __future__ import annotations

from collections.abc import Callable

from services.goals.choices import resolve
from services.goals.entries import ANY_KEY, BACK_LABEL, Entry, EntryKind, Menu
from services.goals.errors import ChoiceError, SessionError
from services.goals.frames import ROOT, Argument, Frame, Settled
from services.goals.goal import ActionGoal, formulate
from services.goals.indexes import IndexCache, StateIndex
from services.goals.menu_builder import MenuBuilder
from services.goals.outcomes import (
    ActionImpossible,
    ChoiceImpossible,
    ChoiceKept,
    ChoiceNarrowed,
    RebaseOutcome,
    RebaseReport,
)
from services.goals.partitions import Partition, Partitioner
from services.goals.reachability import Reachability, relaxed
from services.goals.rebase import rebase_stack
from services.goals.refiner import Refiner
from services.goals.vocabulary import Vocabulary
from services.goals.words import Describer
from services.goals.world import World
from services.pddl.model import Problem, State

__all__ = [  # the rebase outcomes are re-exported: they are part of a session's answers
    "ActionImpossible",
    "Argument",
    "ChoiceImpossible",
    "ChoiceKept",
    "ChoiceNarrowed",
    "Entry",
    "EntryKind",
    "Frame",
    "GoalMenu",
    "IndexCache",
    "Menu",
    "RebaseOutcome",
    "RebaseReport",
    "Settled",
]

DEFAULT_BINDING_LIMIT = 100

ReachabilityFactory = Callable[[Problem, State], Reachability]


class GoalMenu:
    """A goal-formulation session over one problem.

    ``state`` defaults to the problem's initial state. ``reachability``: the state's
    :class:`Reachability`, or a factory ``(problem, state) -> Reachability`` called for
    every state the session moves to; default: services.pddl's lifted relaxed
    reachability. :class:`TypedReachability` ignores preconditions. ``indexes``: the
    cache of per-state indexes to share with other sessions on the same problem and
    vocabulary (default: a cache of the session's own).
    """

    def __init__(
        self,
        problem: Problem,
        state: State | None = None,
        vocabulary: Vocabulary | None = None,
        reachability: Reachability | ReachabilityFactory | None = None,
        binding_limit: int = DEFAULT_BINDING_LIMIT,
        indexes: IndexCache | None = None,
    ) -> None:
        if indexes is None:
            indexes = IndexCache(problem, vocabulary)
        indexes.check_serves(problem, vocabulary)
        self.problem = problem
        self.vocabulary = indexes.vocabulary
        self.indexes = indexes
        self.binding_limit = binding_limit
        self._configured = reachability
        self._stack: list[Frame] = [ROOT]
        first = None if reachability is None or callable(reachability) else reachability
        self._load(problem.init if state is None else state, first)

    def _load(self, state: State, reachability: Reachability | None) -> None:
        """Move onto ``state`` with its index and ``reachability`` (None: the configured
        factory's, or explored afresh; a fixed reachability belongs to the first state)."""
        self.state = state
        self.index: StateIndex = self.indexes.index(state)
        if reachability is not None:
            self.reach = reachability
        elif self._configured is not None and callable(self._configured):
            self.reach = self._configured(self.problem, state)
        else:
            self.reach = relaxed(self.problem, state)
        self._refiner = Refiner(self.problem, self.index, self.reach)
        self._builder = MenuBuilder(self.vocabulary, self._refiner)
        self._menus: dict[int, tuple[Frame, Menu, Partition | None]] = {}

    # --- the state's indexes -------------------------------------------------------------

    @property
    def world(self) -> World:
        return self.index.world

    @property
    def partitioner(self) -> Partitioner:
        return self.index.partitioner

    @property
    def describer(self) -> Describer:
        return self.index.describer

    # --- where the session is ------------------------------------------------------------

    @property
    def frame(self) -> Frame:
        return self._stack[-1]

    @property
    def depth(self) -> int:
        """Number of choices on the stack (0 at the action menu)."""
        return len(self._stack) - 1

    @property
    def is_complete(self) -> bool:
        return self.frame.complete

    @property
    def action(self) -> str | None:
        return self.frame.action

    @property
    def arguments(self) -> tuple[Argument, ...]:
        return self.frame.arguments

    def actions(self) -> tuple[str, ...]:
        """The actions with a relaxed-reachable instance, sorted."""
        return self._refiner.actions()

    def _chosen(
        self, action: str, arguments: tuple[Argument, ...] | list[Argument]
    ) -> list[frozenset[str] | None]:
        """The sets fixed by ``arguments``, one per parameter (see Refiner.chosen)."""
        return self._refiner.chosen(action, arguments)

    # --- the menu ------------------------------------------------------------------------

    @property
    def menu(self) -> Menu:
        return self._built()[1]

    @property
    def entries(self) -> tuple[Entry, ...]:
        return self.menu.entries

    def partition(self) -> Partition | None:
        """The partition the current argument menu offers (None elsewhere)."""
        return self._built()[2]

    def _built(self) -> tuple[Frame, Menu, Partition | None]:
        """The top frame's menu, built once per frame and state."""
        frame, depth = self.frame, self.depth
        built = self._menus.get(depth)
        if built is None or built[0] is not frame:
            built = (frame, *self._builder.build(frame, can_go_back=depth > 0))
            self._menus[depth] = built
        return built

    # --- choosing ------------------------------------------------------------------------

    def choose(self, choice: int | str | Entry) -> Menu:
        """Take an entry by index, key, label or the entry itself (see
        :mod:`services.goals.choices`); returns the new menu. Raises
        :class:`ChoiceError` naming the valid entries."""
        entry = resolve(self.menu.entries, choice)
        frame = self.frame
        match entry.kind:
            case EntryKind.BACK:
                return self.back()
            case EntryKind.ACTION:
                assert entry.action is not None
                self._stack.append(self._refiner.advance(Frame(entry.action, ())))
            case EntryKind.ANY:
                self._stack.append(self._refiner.settle(frame, Settled.ANY))
            case EntryKind.REFINE | EntryKind.OTHER:
                assert entry.reference is not None and entry.mask is not None
                objects = self.world.wrap(entry.mask)
                self._stack.append(self._refiner.refine(frame, entry.reference, objects))
        return self.menu

    def back(self) -> Menu:
        """Undo the last choice; at the action menu there is nothing to undo."""
        if len(self._stack) == 1:
            raise ChoiceError(BACK_LABEL, self.menu.labels(), "nothing to go back to")
        self._stack.pop()
        return self.menu

    def any(self) -> Menu:
        """Accept every remaining candidate of the current argument."""
        return self.choose(ANY_KEY)

    # --- the goal ------------------------------------------------------------------------

    def goal(self) -> ActionGoal:
        """The formulated goal; raises :class:`SessionError` before it is complete."""
        if not self.is_complete:
            raise SessionError("the goal is not complete yet: refine the remaining arguments")
        return formulate(self.problem, self.frame, self.reach, self.describer, self.binding_limit)

    # --- rebasing ------------------------------------------------------------------------

    def rebase(self, state: State, reachability: Reachability | None = None) -> RebaseReport:
        """Move the session onto ``state``, keeping its choices by the objects chosen
        (rules: :mod:`services.goals.rebase`).

        ``reachability`` is the new state's; without it the session's factory is asked,
        or, if the session was given a fixed reachability object (which belongs to the
        first state), the state is explored afresh.
        """
        old = self.frame
        self._load(state, reachability)
        self._stack, report = rebase_stack(old, self._refiner)
        return report
