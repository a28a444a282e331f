"""The menu a frame shows: the goal so far on top, then its entries.

- **Action menu** (the root frame): one entry per action with a relaxed-reachable
  instance, sorted by name.
- **Argument menu** (an argument is being refined): the best partition
  (:mod:`services.goals.partitions`) of its candidates: one ``refine`` entry per part
  (the current reference with one more atom; its objects the candidates the part keeps,
  so every entry is a subset of the reachable candidates and empty entries never
  appear), then ``other`` (the candidates in no part, when there are any), then ``any``
  (all candidates). No partition: only ``any``.
- **Complete** (every parameter settled): no entries but ``back``.

``back`` ends every menu but the root's. Entries are in a fixed order and each gets its
key (:func:`services.goals.entries.entry_key`); nothing depends on set order.
"""

from __future__ import annotations

from dataclasses import replace

from services.goals.entries import (
    ANY_LABEL,
    BACK_LABEL,
    OTHER_LABEL,
    Entry,
    EntryKind,
    Menu,
    entry_key,
)
from services.goals.frames import Argument, Frame, Settled
from services.goals.indexes import StateIndex
from services.goals.partitions import Partition
from services.goals.references import Atom, IdentityAtom, Reference, TypeAtom
from services.goals.refiner import Refiner
from services.goals.vocabulary import Vocabulary, words_of
from services.goals.words import article
from services.goals.world import Mask
from services.pddl.model import Problem

ROOT_TITLE = "what should the robot do?"


class MenuBuilder:
    """Menus of one state's frames (module docstring)."""

    def __init__(self, vocabulary: Vocabulary, refiner: Refiner) -> None:
        self.problem: Problem = refiner.problem
        self.vocabulary = vocabulary
        self.index: StateIndex = refiner.index
        self.refiner = refiner

    def build(self, frame: Frame, can_go_back: bool) -> tuple[Menu, Partition | None]:
        """The frame's menu and the partition its entries come from (None if none)."""
        title, formula = self.title(frame)
        entries: list[Entry] = []
        partition: Partition | None = None
        if frame.action is None:
            entries = [self._action_entry(i, name) for i, name in enumerate(self.refiner.actions())]
        elif (current := frame.current) is not None:
            partition = self.partition_of(current)
            if partition is not None:
                entries += self._partition_entries(current, partition)
            entries.append(
                self._entry(
                    len(entries),
                    EntryKind.ANY,
                    ANY_LABEL,
                    current.reference,
                    current.candidates.mask,
                )
            )
        if can_go_back:
            entries.append(Entry(len(entries), EntryKind.BACK, BACK_LABEL, "", "", ()))
        shown = tuple(entries)
        keyed = tuple(replace(e, key=entry_key(e, shown)) for e in shown)
        return Menu(title, formula, keyed, frame.complete), partition

    def partition_of(self, argument: Argument) -> Partition | None:
        """The partition an argument's menu offers: the best one of its candidates."""
        partitioner = self.index.partitioner
        option = partitioner.best(argument.candidates.mask)
        if option is None:
            return None
        return partitioner.materialize(option, argument.candidates.mask)

    def _action_entry(self, index: int, name: str) -> Entry:
        params = self.problem.domain.actions[name].params
        text = f"{name}({', '.join(p.name.lstrip('?') for p in params)})"
        return Entry(index, EntryKind.ACTION, words_of(name), text, words_of(name), (), action=name)

    def _partition_entries(self, current: Argument, partition: Partition) -> list[Entry]:
        describer = self.index.describer
        entries: list[Entry] = []
        for part in partition.parts:
            atom = describer.presentable(part.atom)
            reference = _refined(current.reference, atom)
            entries.append(
                self._entry(
                    len(entries), EntryKind.REFINE, describer.label(atom), reference, part.mask
                )
            )
        if partition.has_other:
            reference = current.reference
            for atom in partition.other_atoms:
                reference = reference.and_(atom)
            entries.append(
                self._entry(len(entries), EntryKind.OTHER, OTHER_LABEL, reference, partition.other)
            )
        return entries

    def _entry(
        self, index: int, kind: EntryKind, label: str, reference: Reference, mask: Mask
    ) -> Entry:
        objects = self.index.world.wrap(mask)
        return Entry(
            index,
            kind,
            label,
            reference.formula(),
            self.index.describer.reference(reference, len(objects), objects.mask),
            objects.names(),
            reference,
            objects.mask,
        )

    def title(self, frame: Frame) -> tuple[str, str]:
        """The goal so far, in words and as a formula: ``drop(omnirob, cup(y), ...)``.
        With the action's template, a sentence ("put the cup on a furniture"; an
        argument not opened yet reads as its type, "a furniture"); without one, the
        action and each argument's words ("drop: the robot; the cup; some furniture")."""
        if frame.action is None:
            return ROOT_TITLE, ""
        action = self.problem.domain.actions[frame.action]
        template = self.vocabulary.actions.get(frame.action)
        words: list[str] = []
        formulas: list[str] = []
        quiet: set[int] = set()  # arguments nothing was chosen for: optional parts drop
        by_index = {a.index: a for a in frame.arguments}
        for i, param in enumerate(action.params):
            argument = by_index.get(i)
            if argument is None:
                noun = self.vocabulary.noun(param.type)
                words.append(f"some {noun}" if template is None else article(noun, False))
                formulas.append(f"{param.type}(x)")
            else:
                words.append(
                    self.index.describer.reference(
                        argument.reference, len(argument.candidates), argument.candidates.mask
                    )
                )
                formulas.append(argument.reference.formula())
                if argument.settled in (Settled.AUTO, Settled.OPEN):
                    quiet.add(i)
        formula = f"{frame.action}({', '.join(formulas)})"
        if template is not None:
            return template.say(words, quiet), formula
        return f"{words_of(frame.action)}: {'; '.join(words)}", formula


def _refined(reference: Reference, atom: Atom) -> Reference:
    """The reference with one more atom: a type replaces the type, an identity the whole."""
    match atom:
        case TypeAtom(type_name):
            return reference.with_type(type_name)
        case IdentityAtom():
            return Reference((atom,))
    return reference.and_(atom)
