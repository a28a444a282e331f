"""Goal-menu sessions: pick an action, then refine each argument by referring expressions.

A session is a stack of :class:`Frame` values; every choice pushes one and ``back`` pops
one, so going back restores exactly the previous menu.

Phases
    1. **Action menu** (the root): one entry per action with a relaxed-reachable instance,
       sorted by name.
    2. **Argument menus**: the action's parameters are refined in order. Parameter ``i``
       starts with the candidates ``reach.candidates(action, i, chosen)``, where
       ``chosen`` holds the sets already fixed for earlier parameters, and with the most
       specific reference matching all of them (the most specific common type; a lone
       candidate's own reference). It is *settled* without asking when

       - its action effects never mention it (``open``: the goal leaves it to the planner),
       - it has one candidate (``auto``: filled automatically),
       - no partition splits its candidates (``exhausted``: they are indistinguishable).

       Otherwise the menu offers the best partition (:mod:`partitions`) of the candidates:
       its entries, ``other`` (candidates in no entry, when there are any), ``any``
       (accept all candidates) and ``back``. An entry is the current reference with one
       more atom; its objects are the candidates it keeps, so every entry is a subset of
       the reachable candidates and empty entries never appear. Refining stops when the
       reference is unique (``unique``), nothing splits it further (``exhausted``) or the
       user takes ``any``.
    3. **Complete**: every parameter settled; :meth:`GoalMenu.goal` gives the
       :class:`ActionGoal`.

Rebasing (:meth:`GoalMenu.rebase`) moves a session onto a new state. Choices are kept by
what they mean, the objects chosen: each settled or current parameter keeps the objects
it had that are still candidates given the kept earlier choices; its reference is
regenerated in the new world (:meth:`Describer.common_reference`). A parameter left with
no object is reported :class:`ChoiceImpossible` and refined afresh, as are the ones after
it; an action without reachable instances sends the session back to the action menu.

Everything is deterministic: entries are in sorted order, ties are broken by name, and no
result depends on set iteration order or the clock.
"""

from __future__ import annotations

import itertools
import math
from collections import OrderedDict
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from enum import Enum

from services.goals.errors import ChoiceError, SessionError
from services.goals.goal import (
    ActionGoal,
    GoalArgument,
    compile_goal,
    effect_parameters,
)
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
from services.goals.references import (
    Atom,
    IdentityAtom,
    Reference,
    TypeAtom,
)
from services.goals.vocabulary import Vocabulary, words_of
from services.goals.words import OTHER_LABEL, Describer
from services.goals.world import Mask, ObjectSet, World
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
    "Menu",
    "RebaseOutcome",
    "RebaseReport",
    "Settled",
]

BACK_LABEL = "back"
ANY_LABEL = "any"
DEFAULT_BINDING_LIMIT = 100


class EntryKind(Enum):
    ACTION = "action"
    REFINE = "refine"
    OTHER = "other"
    ANY = "any"
    BACK = "back"


class Settled(Enum):
    """Why a parameter needs no more refinement."""

    OPEN = "open"
    AUTO = "auto"
    UNIQUE = "unique"
    EXHAUSTED = "exhausted"
    ANY = "any"


@dataclass(frozen=True, slots=True, eq=False)
class Entry:
    """One menu line. ``formula`` is the reference the entry leads to, ``words`` the same
    in words, ``objects`` the names it denotes among the candidates (sorted)."""

    index: int
    kind: EntryKind
    label: str
    formula: str
    words: str
    objects: tuple[str, ...]
    reference: Reference | None = None
    mask: Mask | None = None
    action: str | None = None


@dataclass(frozen=True, slots=True, eq=False)
class Argument:
    """A parameter's state in a frame: its reference, candidates, why it is settled
    (None while it is being refined) and whether the user has made a choice for it."""

    index: int
    parameter: str
    type_name: str
    reference: Reference
    candidates: ObjectSet
    settled: Settled | None
    refined: bool = False


@dataclass(frozen=True, slots=True, eq=False)
class Frame:
    action: str | None
    arguments: tuple[Argument, ...]

    @property
    def current(self) -> Argument | None:
        for argument in self.arguments:
            if argument.settled is None:
                return argument
        return None


@dataclass(frozen=True, slots=True)
class Menu:
    """What the user sees: the goal so far on top, then numbered entries."""

    title: str
    formula: str
    entries: tuple[Entry, ...]
    complete: bool

    def labels(self) -> tuple[str, ...]:
        return tuple(e.label for e in self.entries)


# --- indexes shared between sessions ----------------------------------------------------

_SHARED_INDEXES = 4
_indexes_cache: OrderedDict[
    tuple[int, int, State], tuple[Problem, Vocabulary, World, Partitioner, Describer]
] = OrderedDict()


def _indexes(
    problem: Problem, state: State, vocabulary: Vocabulary
) -> tuple[World, Partitioner, Describer]:
    """The world index, partitioner and describer of a state, shared by every session on
    the same problem, state and vocabulary (objects, not values, are compared: a cache
    entry keeps its problem and vocabulary alive, so their ids stay theirs). The last
    few states are kept; all three are immutable apart from their internal caches."""
    key = (id(problem), id(vocabulary), state)
    cached = _indexes_cache.get(key)
    if cached is not None and cached[0] is problem and cached[1] is vocabulary:
        _indexes_cache.move_to_end(key)
        return cached[2], cached[3], cached[4]
    world = World(problem.domain, problem.all_objects(), state)
    partitioner = Partitioner(world, vocabulary)
    describer = Describer(world, vocabulary, partitioner.named)
    _indexes_cache[key] = (problem, vocabulary, world, partitioner, describer)
    while len(_indexes_cache) > _SHARED_INDEXES:
        _indexes_cache.popitem(last=False)
    return world, partitioner, describer


# --- the session --------------------------------------------------------------------------


class GoalMenu:
    """A goal-formulation session over one problem.

    ``state`` defaults to the problem's initial state. ``reachability``: the state's
    :class:`Reachability`, or a factory ``(problem, state) -> Reachability`` called for
    every state the session moves to; default: services.pddl's lifted relaxed
    reachability. :class:`TypedReachability` ignores preconditions.
    """

    def __init__(
        self,
        problem: Problem,
        state: State | None = None,
        vocabulary: Vocabulary | None = None,
        reachability: Reachability | Callable[[Problem, State], Reachability] | None = None,
        binding_limit: int = DEFAULT_BINDING_LIMIT,
    ) -> None:
        self.problem = problem
        self.vocabulary = vocabulary or Vocabulary.default()
        self.binding_limit = binding_limit
        self._fixed_reachability = reachability
        self._load(problem.init if state is None else state)
        self._stack: list[Frame] = [Frame(None, ())]

    def _load(self, state: State, reachability: Reachability | None = None) -> None:
        self.state = state
        self.world, self.partitioner, self.describer = _indexes(
            self.problem, state, self.vocabulary
        )
        configured = self._fixed_reachability
        if reachability is not None:
            self.reach = reachability
        elif callable(configured):
            self.reach = configured(self.problem, state)
        elif configured is not None and not hasattr(self, "reach"):
            self.reach = configured  # given for the first state only
        else:
            self.reach = relaxed(self.problem, state)
        self._menus: dict[int, tuple[Frame, Menu, Partition | None]] = {}

    # --- state ---------------------------------------------------------------------------

    @property
    def frame(self) -> Frame:
        return self._stack[-1]

    @property
    def depth(self) -> int:
        """Number of choices on the stack (0 at the action menu)."""
        return len(self._stack) - 1

    @property
    def is_complete(self) -> bool:
        frame = self.frame
        return frame.action is not None and frame.current is None

    @property
    def action(self) -> str | None:
        return self.frame.action

    @property
    def arguments(self) -> tuple[Argument, ...]:
        return self.frame.arguments

    def actions(self) -> tuple[str, ...]:
        """The actions with a relaxed-reachable instance, sorted."""
        domain = self.problem.domain
        return tuple(
            name
            for name in sorted(domain.actions)
            if self.reach.has_instance(name, [None] * len(domain.actions[name].params))
        )

    # --- the menu ------------------------------------------------------------------------

    @property
    def menu(self) -> Menu:
        return self._cached()[1]

    def _cached(self) -> tuple[Frame, Menu, Partition | None]:
        frame = self.frame
        cached = self._menus.get(id(frame))
        if cached is None or cached[0] is not frame:
            cached = (frame, *self._build_menu(frame))
            self._menus[id(frame)] = cached
        return cached

    @property
    def entries(self) -> tuple[Entry, ...]:
        return self.menu.entries

    def partition(self) -> Partition | None:
        """The partition the current argument menu offers (None elsewhere)."""
        return self._cached()[2]

    def _build_menu(self, frame: Frame) -> tuple[Menu, Partition | None]:
        title, formula = self._title(frame)
        entries: list[Entry] = []
        partition: Partition | None = None
        if frame.action is None:
            for name in self.actions():
                params = self.problem.domain.actions[name].params
                text = f"{name}({', '.join(p.name.lstrip('?') for p in params)})"
                entries.append(
                    Entry(
                        len(entries),
                        EntryKind.ACTION,
                        words_of(name),
                        text,
                        words_of(name),
                        (),
                        action=name,
                    )
                )
        elif (current := frame.current) is not None:
            partition = self._partition_of(current)
            if partition is not None:
                for part in partition.parts:
                    atom = self.describer.presentable(part.atom)
                    reference = self._refined(current.reference, atom)
                    entries.append(
                        self._entry(
                            len(entries),
                            EntryKind.REFINE,
                            self.describer.label(atom),
                            reference,
                            part.mask,
                        )
                    )
                if partition.has_other:
                    reference = current.reference
                    for atom in partition.other_atoms:
                        reference = reference.and_(atom)
                    entries.append(
                        self._entry(
                            len(entries), EntryKind.OTHER, OTHER_LABEL, reference, partition.other
                        )
                    )
            entries.append(
                self._entry(
                    len(entries),
                    EntryKind.ANY,
                    ANY_LABEL,
                    current.reference,
                    current.candidates.mask,
                )
            )
        if len(self._stack) > 1:
            entries.append(Entry(len(entries), EntryKind.BACK, BACK_LABEL, "", "", ()))
        complete = frame.action is not None and frame.current is None
        return Menu(title, formula, tuple(entries), complete), partition

    def _entry(
        self, index: int, kind: EntryKind, label: str, reference: Reference, mask: Mask
    ) -> Entry:
        objects = self.world.wrap(mask)
        return Entry(
            index,
            kind,
            label,
            reference.formula(),
            self.describer.reference(reference, len(objects), objects.mask),
            objects.names(),
            reference,
            objects.mask,
        )

    def _partition_of(self, argument: Argument) -> Partition | None:
        option = self.partitioner.best(argument.candidates.mask)
        if option is None:
            return None
        return self.partitioner.materialize(option, argument.candidates.mask)

    @staticmethod
    def _refined(reference: Reference, atom: Atom) -> Reference:
        match atom:
            case TypeAtom(type_name):
                return reference.with_type(type_name)
            case IdentityAtom():
                return Reference((atom,))
        return reference.and_(atom)

    def _title(self, frame: Frame) -> tuple[str, str]:
        """The goal so far, in words and as a formula: ``drop(omnirob, cup(y), ...)``."""
        if frame.action is None:
            return "what should the robot do?", ""
        action = self.problem.domain.actions[frame.action]
        words: list[str] = []
        formulas: list[str] = []
        by_index = {a.index: a for a in frame.arguments}
        for i, param in enumerate(action.params):
            argument = by_index.get(i)
            if argument is None:
                words.append(f"some {self.vocabulary.noun(param.type)}")
                formulas.append(f"{param.type}(x)")
            else:
                words.append(
                    self.describer.reference(
                        argument.reference, len(argument.candidates), argument.candidates.mask
                    )
                )
                formulas.append(argument.reference.formula())
        return (
            f"{words_of(frame.action)}: {'; '.join(words)}",
            f"{frame.action}({', '.join(formulas)})",
        )

    # --- choosing ------------------------------------------------------------------------

    def choose(self, choice: int | str | Entry) -> Menu:
        """Take an entry by index, label, or the entry itself; returns the new menu.

        Labels match exactly first, then case-insensitively; ``b`` and ``a`` stand for
        ``back`` and ``any``. Raises :class:`ChoiceError` naming the valid entries.
        """
        entry = self._resolve(choice)
        match entry.kind:
            case EntryKind.BACK:
                return self.back()
            case EntryKind.ACTION:
                assert entry.action is not None
                self._push(self._advance(Frame(entry.action, ())))
            case EntryKind.ANY:
                self._push(self._settle_current(Settled.ANY))
            case EntryKind.REFINE | EntryKind.OTHER:
                assert entry.reference is not None and entry.mask is not None
                self._push(self._refine_current(entry.reference, self.world.wrap(entry.mask)))
        return self.menu

    def back(self) -> Menu:
        """Undo the last choice; at the action menu there is nothing to undo."""
        if len(self._stack) == 1:
            raise ChoiceError(BACK_LABEL, self.menu.labels(), "nothing to go back to")
        self._stack.pop()
        return self.menu

    def any(self) -> Menu:
        """Accept every remaining candidate of the current argument."""
        return self.choose(ANY_LABEL)

    def _resolve(self, choice: int | str | Entry) -> Entry:
        entries = self.menu.entries
        valid = [f"{e.index}:{e.label}" for e in entries]
        if isinstance(choice, Entry):
            if choice in entries:
                return choice
            raise ChoiceError(choice.label, valid, "entry is not on the current menu")
        if isinstance(choice, int) or (isinstance(choice, str) and choice.strip().isdigit()):
            index = int(choice)
            if 0 <= index < len(entries):
                return entries[index]
            raise ChoiceError(str(choice), valid, "no entry with this index")
        text = choice.strip()
        aliases = {"b": BACK_LABEL, "a": ANY_LABEL}
        for candidate in (text, text.lower(), aliases.get(text.lower(), "")):
            matches = [e for e in entries if e.label == candidate]
            if len(matches) == 1:
                return matches[0]
            if len(matches) > 1:
                raise ChoiceError(text, valid, "label is ambiguous, choose by index")
        matches = [
            e
            for e in entries
            if e.label.lower() == text.lower() or e.label.replace(" ", "-") == text
        ]
        if len(matches) == 1:
            return matches[0]
        raise ChoiceError(text, valid)

    def _push(self, frame: Frame) -> None:
        self._stack.append(frame)

    # --- frames --------------------------------------------------------------------------

    def _advance(self, frame: Frame) -> Frame:
        """Open parameters after the settled ones until one needs the user."""
        assert frame.action is not None
        action = self.problem.domain.actions[frame.action]
        arguments = list(frame.arguments)
        while len(arguments) < len(action.params) and (
            not arguments or arguments[-1].settled is not None
        ):
            arguments.append(self._open_argument(frame.action, len(arguments), arguments))
        return Frame(frame.action, tuple(arguments))

    def _chosen(self, action: str, arguments: Sequence[Argument]) -> list[frozenset[str] | None]:
        count = len(self.problem.domain.actions[action].params)
        chosen: list[frozenset[str] | None] = [None] * count
        for argument in arguments:
            if argument.settled is not None and argument.settled is not Settled.OPEN:
                chosen[argument.index] = frozenset(argument.candidates.names())
        return chosen

    def _open_argument(self, action_name: str, index: int, earlier: Sequence[Argument]) -> Argument:
        candidates = self.world.objects(
            self.reach.candidates(action_name, index, self._chosen(action_name, earlier))
        )
        return self._argument(action_name, index, candidates)

    def _argument(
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
        if param.name not in effect_parameters(action):
            settled = Settled.OPEN
        elif len(candidates) == 1:
            settled = Settled.AUTO
        elif self.partitioner.best(candidates.mask) is None:
            settled = Settled.EXHAUSTED
        return Argument(index, param.name, param.type, reference, candidates, settled)

    def _start_reference(self, candidates: ObjectSet, type_name: str) -> Reference:
        if not candidates:
            return Reference((TypeAtom(type_name),))
        if len(candidates) == 1:
            return self.describer.object_reference(int(candidates.indices()[0]))
        return Reference((TypeAtom(self.world.most_specific_type(candidates.mask)),))

    def _settle_current(self, settled: Settled) -> Frame:
        frame = self.frame
        current = frame.current
        if current is None:
            raise SessionError("no argument is being refined")
        arguments = tuple(
            replace(a, settled=settled, refined=True) if a is current else a
            for a in frame.arguments
        )
        return self._advance(Frame(frame.action, arguments))

    def _refine_current(self, reference: Reference, candidates: ObjectSet) -> Frame:
        frame = self.frame
        current = frame.current
        assert current is not None and frame.action is not None
        settled: Settled | None = None
        if len(candidates) == 1:
            settled = Settled.UNIQUE
        elif self.partitioner.best(candidates.mask) is None:
            settled = Settled.EXHAUSTED
        refined = replace(
            current, reference=reference, candidates=candidates, settled=settled, refined=True
        )
        arguments = tuple(refined if a is current else a for a in frame.arguments)
        return self._advance(Frame(frame.action, arguments))

    # --- the goal ------------------------------------------------------------------------

    def goal(self) -> ActionGoal:
        """The formulated goal; raises :class:`SessionError` before it is complete."""
        if not self.is_complete:
            raise SessionError("the goal is not complete yet: refine the remaining arguments")
        frame = self.frame
        assert frame.action is not None
        action = self.problem.domain.actions[frame.action]
        sets = [a.candidates.names() for a in frame.arguments]
        arguments = tuple(
            GoalArgument(
                a.parameter,
                a.type_name,
                a.candidates.names(),
                a.reference.formula(),
                self.describer.reference(a.reference, len(a.candidates), a.candidates.mask),
                a.settled is Settled.OPEN,
            )
            for a in frame.arguments
        )
        compiled = compile_goal(self.problem, action, sets)
        chosen = [frozenset(s) for s in sets]
        count = self.reach.instance_count(frame.action, chosen, None)
        product = math.prod(len(s) for s in sets)
        bindings: tuple[tuple[str, ...], ...] | None = None
        if count <= self.binding_limit and product <= self.binding_limit:
            # Every tuple of the product is an instance when the counts agree; otherwise
            # each tuple is checked (at most binding_limit queries).
            bindings = tuple(
                b
                for b in itertools.product(*sets)
                if count == product
                or self.reach.has_instance(frame.action, [frozenset({o}) for o in b])
            )
        return ActionGoal(frame.action, arguments, compiled, count, bindings)

    # --- rebasing ------------------------------------------------------------------------

    def rebase(self, state: State, reachability: Reachability | None = None) -> RebaseReport:
        """Move the session onto ``state`` (see the module docstring for the rules).

        ``reachability`` is the new state's; without it the session's factory is asked,
        or, if the session was given a fixed reachability object (which belongs to the
        first state), the state is explored afresh.

        The new stack is the action menu, then for every kept choice the menu it was made
        in, then the menu after the last kept choice; ``back`` walks it as usual.
        Parameters the system settled (``open``, ``auto``) are recomputed, not kept.
        """
        old = self.frame
        self._load(state, reachability)
        self._stack = [Frame(None, ())]
        if old.action is None:
            return RebaseReport(())
        action = old.action
        if action not in self.actions():
            return RebaseReport((ActionImpossible(action),))
        params = self.problem.domain.actions[action].params
        previous = {a.index: a for a in old.arguments if a.refined}
        outcomes: list[RebaseOutcome] = []
        arguments: list[Argument] = []
        for index, param in enumerate(params):
            fresh = self.world.objects(
                self.reach.candidates(action, index, self._chosen(action, arguments))
            )
            argument = self._argument(action, index, fresh)
            before = previous.get(index)
            if before is not None:
                wanted = before.candidates.names()
                keep = fresh & self.world.objects(wanted)
                lost = tuple(n for n in wanted if n not in keep)
                if not keep:
                    outcomes.append(ChoiceImpossible(param.name, lost))
                else:
                    outcomes.append(
                        ChoiceNarrowed(param.name, keep.names(), lost)
                        if lost
                        else ChoiceKept(param.name, keep.names())
                    )
                    if argument.settled is None:
                        self._stack.append(Frame(action, (*arguments, argument)))
                    argument = self._argument(
                        action, index, keep, self.describer.common_reference(keep.mask)
                    )
                    settled = before.settled if before.settled is not None else argument.settled
                    if settled is Settled.AUTO:
                        settled = Settled.UNIQUE  # the user's choice, now down to one object
                    argument = replace(argument, settled=settled, refined=True)
            arguments.append(argument)
            if argument.settled is None:
                break
        self._stack.append(Frame(action, tuple(arguments)))
        return RebaseReport(tuple(outcomes))
