"""References and objects in words: "the red cup on the left shelf", "a glass with water".

Object descriptions follow the incremental algorithm of Dale and Reiter: an individually
named object reads as its words; any other object starts from the noun of its declared
type and adds one attribute at a time (a functional fact with the object first, e.g. its
colour, content or position), in the order adjectives first, then by symbol name, keeping
an attribute only if it rules out some remaining object of the same type, and stopping as
soon as none remains. So a description is as specific as needed to tell the object apart
from every other object of its type in the world, and no more. Attribute values are
described the same way, ``nesting`` levels deep (the vocabulary's ``menu.nesting``); past
that depth an unnamed value reads as its name's words. An object that no attribute set
tells apart keeps all the attributes that helped and reads with "a" ("a red cup"); one
that no attribute helps at all reads as its name's words. A distinguishing description is then
pruned: an attribute the others make unnecessary is dropped (least preferred first), so none of
the remaining ones can be left out.

Descriptions are cached per world and vocabulary (a :class:`Describer` is built per world).
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from functools import cached_property

import numpy as np

from services.goals.references import (
    AbsentAtom,
    ActionAtom,
    AnyTerm,
    Atom,
    IdentityAtom,
    NestedTerm,
    NotAtom,
    ObjectTerm,
    Reference,
    RelationAtom,
    Term,
    TypeAtom,
)
from services.goals.vocabulary import Vocabulary, words_of
from services.goals.world import FeatureIndex, World

_PLACEHOLDER = re.compile(r"\{(\d+)\}")


def article(noun_phrase: str, unique: bool) -> str:
    if unique:
        return f"the {noun_phrase}"
    return f"{'an' if noun_phrase[:1].lower() in 'aeiou' else 'a'} {noun_phrase}"


class Describer:
    """Words for the objects and references of one world."""

    def __init__(self, world: World, vocabulary: Vocabulary, named: np.ndarray) -> None:
        self.world = world
        self.vocabulary = vocabulary
        self.named = named
        self._objects: dict[tuple[int, int], str] = {}
        self._unique: dict[int, Reference | None] = {}

    # --- objects -----------------------------------------------------------------------

    @cached_property
    def _attributes(self) -> tuple[FeatureIndex, ...]:
        """Functional binary features with the object first, adjectives first."""
        candidates = [
            index
            for feature, index in self.world.features.items()
            if feature.position == 0 and index.functional and index.arity == 2
        ]
        return tuple(
            sorted(
                candidates,
                key=lambda i: (
                    not self.vocabulary.is_adjective(i.feature.symbol, 0),
                    i.feature.symbol,
                ),
            )
        )

    def describe(self, name: str, depth: int | None = None) -> str:
        """A noun phrase telling ``name`` apart from the other objects of its type."""
        index = self.world.index[name]
        depth = self.vocabulary.nesting if depth is None else depth
        key = (index, depth)
        if key not in self._objects:
            self._objects[key] = self._describe(index, depth)
        return self._objects[key]

    def _describe(self, index: int, depth: int) -> str:
        world = self.world
        name = world.names[index]
        if self.named[index]:
            return self.vocabulary.object_words(name)
        if depth <= 0:
            return words_of(name)
        reference = self.object_reference(index)
        rest = [a for a in reference.atoms if not isinstance(a, TypeAtom)]
        unique = len(reference.denote(world)) == 1
        if not unique and not rest:
            return words_of(name)  # "the colour" would name nothing in particular
        return article(self._noun_phrase(reference.type_name, rest, depth - 1), unique)

    def object_reference(self, index: int) -> Reference:
        """A reference to one object: its identity if it is named, else its declared type
        plus the attributes that tell it apart (the incremental algorithm above)."""
        world = self.world
        name = world.names[index]
        if self.named[index]:
            return Reference((IdentityAtom(name),))
        type_name = world.declared_type[name]
        distractors = world.type_mask(type_name).copy()
        distractors[index] = False
        remaining = distractors.copy()
        chosen: list[tuple[FeatureIndex, int, np.ndarray]] = []
        for attribute in self._attributes:
            if not remaining.any():
                break
            code = int(attribute.single_value[index])
            if code < 0:
                continue
            having = attribute.having(code)
            if (remaining & ~having).any():
                remaining &= having
                chosen.append((attribute, code, having))
        if not remaining.any():
            chosen = _without_redundant(chosen, distractors)
        atoms: list[Atom] = [TypeAtom(type_name)]
        atoms.extend(
            RelationAtom(a.feature.symbol, 0, (ObjectTerm(a.values[code][0]),))
            for a, code, _ in chosen
        )
        return Reference(tuple(atoms))

    def presentable(self, atom: Atom) -> Atom:
        """The atom with every unnamed object argument replaced by a nested reference to
        it (``position(x, vase1)`` becomes ``position(x, y) ∧ vase(y) ∧ colored(y, red)``)
        when that reference singles the object out, so both denote the same objects in
        this world; an object no reference tells apart keeps its name."""
        if not isinstance(atom, RelationAtom):
            return atom
        args: list[Term] = []
        for term in atom.args:
            index = self.world.index.get(term.name) if isinstance(term, ObjectTerm) else None
            nested = self._unique_reference(index) if index is not None else None
            args.append(NestedTerm(nested) if nested is not None else term)
        return RelationAtom(atom.symbol, atom.position, tuple(args))

    def _unique_reference(self, index: int) -> Reference | None:
        """The object's own reference if it is unnamed and the reference singles it out."""
        if index not in self._unique:
            reference = None
            if not self.named[index]:
                candidate = self.object_reference(index)
                if len(candidate.denote(self.world)) == 1:
                    reference = candidate
            self._unique[index] = reference
        return self._unique[index]

    def common_reference(self, mask: np.ndarray) -> Reference:
        """The most specific reference of the menu's kinds true of every object in a
        non-empty set: one object's own reference, else the most specific common type
        plus every attribute all members share. It may fit objects outside the set."""
        members = np.flatnonzero(mask)
        if members.size == 1:
            return self.object_reference(int(members[0]))
        atoms: list[Atom] = [TypeAtom(self.world.most_specific_type(mask))]
        for attribute in self._attributes:
            codes = np.unique(attribute.single_value[members])
            if codes.size == 1 and codes[0] >= 0:
                atoms.append(
                    RelationAtom(
                        attribute.feature.symbol,
                        0,
                        (ObjectTerm(attribute.values[int(codes[0])][0]),),
                    )
                )
        return Reference(tuple(atoms))

    # --- references --------------------------------------------------------------------

    def reference(self, reference: Reference, count: int, objects: np.ndarray | None = None) -> str:
        """A noun phrase for a reference denoting ``count`` objects ("the red cup",
        "a glass with water"); a lone identity atom reads as the object's words. With
        ``objects`` (the mask it denotes), the noun is their most specific common type,
        which may be more specific than the reference's own type atom."""
        atoms = reference.atoms
        identities = [a for a in atoms if isinstance(a, IdentityAtom)]
        if identities:
            return self.describe(identities[0].name)
        type_name = reference.type_name
        if objects is not None and objects.any():
            type_name = self.world.most_specific_type(objects)
        rest = [a for a in atoms if not isinstance(a, TypeAtom)]
        return article(
            self._noun_phrase(type_name, rest, self.vocabulary.nesting), unique=count == 1
        )

    def _noun_phrase(self, type_name: str | None, atoms: Sequence[Atom], depth: int) -> str:
        noun = self.vocabulary.noun(type_name) if type_name else "thing"
        before: list[str] = []
        after: list[str] = []
        negations = [a for a in atoms if isinstance(a, NotAtom)]
        if len(negations) > 2:
            # An `other` entry negates every offered entry: name two, count the rest.
            first, second = (self.atom(a.atom, depth) for a in negations[:2])
            after.append(f"not {first}, {second} or {len(negations) - 2} more")
            atoms = [a for a in atoms if not isinstance(a, NotAtom)]
        for atom in atoms:
            text = self.atom(atom, depth)
            if isinstance(atom, RelationAtom) and self.vocabulary.is_adjective(
                atom.symbol, atom.position
            ):
                before.append(text)
            else:
                after.append(text)
        return " ".join([*before, noun, *after])

    # --- atoms -------------------------------------------------------------------------

    def atom(self, atom: Atom, depth: int | None = None) -> str:
        """The words an atom adds: ``cup``, ``red``, ``with water``, ``me``."""
        depth = self.vocabulary.nesting if depth is None else depth
        match atom:
            case IdentityAtom(name):
                return self.describe(name, depth)
            case TypeAtom(type_name):
                return self.vocabulary.noun(type_name)
            case RelationAtom(symbol, position, args):
                return self._relation(symbol, position, args, depth)
            case AbsentAtom(symbol, _):
                return f"without {words_of(symbol)}"
            case NotAtom(IdentityAtom(name)):
                return f"other than {self.describe(name, depth)}"
            case NotAtom(TypeAtom(type_name)):
                return f"that is not {article(self.vocabulary.noun(type_name), unique=False)}"
            case NotAtom(inner):
                return f"not {self.atom(inner, depth)}"
            case ActionAtom(action, position, args):
                others = [self._term(t, depth) for t in args]
                return f"for {words_of(action)} ({', '.join(others)}) as argument {position + 1}"
        raise TypeError(f"not an atom: {atom!r}")

    def _relation(self, symbol: str, position: int, args: tuple[Term, ...], depth: int) -> str:
        arity = len(args) + 1
        template = self.vocabulary.phrase(symbol, position, arity, self.world.is_function(symbol))
        slots: list[Term | None] = list(args)
        slots.insert(position, None)  # x itself: no phrase names its own position
        return _PLACEHOLDER.sub(
            lambda m: (
                self._term(slots[int(m.group(1))], depth)
                if int(m.group(1)) < len(slots)
                else m.group(0)
            ),
            template,
        )

    def _term(self, term: Term | None, depth: int) -> str:
        match term:
            case ObjectTerm(name) if name in self.world.index:
                return self.describe(name, max(depth, 0))
            case ObjectTerm(name):
                return words_of(name)
            case AnyTerm():
                return "something"
            case NestedTerm(inner):
                count = len(inner.denote(self.world))
                return self.reference(inner, count)
        return "it"

    def label(self, atom: Atom) -> str:
        """An entry's label: the words of the atom it adds."""
        return self.atom(atom)


def _without_redundant(
    chosen: list[tuple[FeatureIndex, int, np.ndarray]], distractors: np.ndarray
) -> list[tuple[FeatureIndex, int, np.ndarray]]:
    """Drop attributes the others make unnecessary, least preferred first, while the rest
    still rules out every distractor (so no attribute of the result can be left out)."""
    kept = list(chosen)
    for item in reversed(list(kept)):
        rest = [other for other in kept if other is not item]
        remaining = distractors.copy()
        for _, _, having in rest:
            remaining &= having
        if not remaining.any():
            kept = rest
    return kept
