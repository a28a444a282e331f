"""The indexes menus read from one state, and the cache that shares them between sessions.

A :class:`StateIndex` holds what follows from a state alone (for one problem and one
vocabulary): the world index, the partitioner (its options cached per candidate set), the
describer (descriptions cached per object) and the decision trees of
:mod:`services.goals.trees`. Building one costs the world's feature tables; every session
in the same state can read the same one, since none of them changes apart from its
internal caches.

:class:`IndexCache` makes that sharing explicit: the caller owns the cache and hands it to
every session that should share indexes (the session table gives its one cache to all its
sessions, so a new revision's index is built once, however many sessions rebase onto it).
A session given no cache gets one of its own. Nothing is shared behind the caller's back.

Rules
    - A cache belongs to one problem and one vocabulary (objects, not values: they are
      what the indexes were built from); a session on another problem or vocabulary
      cannot use it (:class:`~services.goals.errors.SessionError`).
    - States are looked up by value. The ``capacity`` most recently used states are
      kept; the least recently used one is dropped first.
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass

from services.goals.errors import SessionError
from services.goals.partitions import Partitioner
from services.goals.trees import TreeMemo
from services.goals.vocabulary import Vocabulary
from services.goals.words import Describer
from services.goals.world import World
from services.pddl.model import Problem, State

DEFAULT_CAPACITY = 4


@dataclass(frozen=True, slots=True, eq=False)
class StateIndex:
    """Everything menus derive from one state (module docstring)."""

    state: State
    world: World
    partitioner: Partitioner
    describer: Describer
    trees: TreeMemo

    @classmethod
    def build(cls, problem: Problem, vocabulary: Vocabulary, state: State) -> StateIndex:
        world = World(problem.domain, problem.all_objects(), state)
        partitioner = Partitioner(world, vocabulary)
        describer = Describer(world, vocabulary, partitioner.named)
        return cls(state, world, partitioner, describer, TreeMemo(partitioner))


class IndexCache:
    """The :class:`StateIndex` of the last ``capacity`` states of one problem and
    vocabulary; ``built`` counts the indexes built so far."""

    def __init__(
        self,
        problem: Problem,
        vocabulary: Vocabulary | None = None,
        capacity: int = DEFAULT_CAPACITY,
    ) -> None:
        if capacity < 1:
            raise ValueError(f"an index cache keeps at least one state, not {capacity}")
        self.problem = problem
        self.vocabulary = vocabulary or Vocabulary.default()
        self.capacity = capacity
        self.built = 0
        self._indexes: OrderedDict[State, StateIndex] = OrderedDict()

    def index(self, state: State) -> StateIndex:
        """The state's index, built on first use."""
        index = self._indexes.get(state)
        if index is not None:
            self._indexes.move_to_end(state)
            return index
        index = StateIndex.build(self.problem, self.vocabulary, state)
        self.built += 1
        self._indexes[state] = index
        while len(self._indexes) > self.capacity:
            self._indexes.popitem(last=False)
        return index

    def check_serves(self, problem: Problem, vocabulary: Vocabulary | None) -> None:
        """Raise :class:`SessionError` unless a session on ``problem`` and ``vocabulary``
        (None: whatever the cache has) may use this cache."""
        if problem is not self.problem:
            raise SessionError(
                f"the index cache belongs to problem {self.problem.name!r}, "
                f"not to the session's problem {problem.name!r}"
            )
        if vocabulary is not None and vocabulary is not self.vocabulary:
            raise SessionError(
                "the index cache was built with another vocabulary than the session's"
            )
