"""The world's messages in the vocabulary's words: kb deltas ("the cup is now on the right
shelf", "the cup is now in the robot's hand") and plan steps ("grasp: the robot, the cup,
the left shelf").

Rules
    - An object reads as its vocabulary words ("the left shelf"); one without words as
      "the <noun of its type>" when it is the only object of that type in the world
      ("the cup"), else by its name in words ("glass3").
    - A fact that became true reads as the symbol's sentence for it: a fluent's own
      sentence for its new value when the vocabulary has one for that constant or for the
      value's type, nearest type first (position(cup1, omnirob): "the cup is now in the
      robot's hand"; position(cup1, nowhere): "the cup is no longer anywhere known"),
      else the symbol's `now` sentence, by default "<subject> is now <phrase>" with the
      phrase for its first argument ("on {1}": "the cup is now on the right shelf").
    - A fact that became false reads as the `no_longer` sentence ("<subject> is no
      longer <phrase>"), unless it is a fluent's old value and the new one says it.
    - A delta that changed nothing says so.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Mapping, Set

from schemas.plans import PlanStep
from schemas.world import Fact, WorldDelta
from services.goals.vocabulary import Vocabulary, words_of
from services.pddl.model import Domain, type_members


class WorldWords:
    """How the facts and steps of one world read (its objects' types from `kb/state`,
    with the domain the types' parents, for the sentences keyed by a value's type)."""

    def __init__(
        self,
        vocabulary: Vocabulary,
        functions: Set[str] = frozenset(),
        objects: Mapping[str, str] | None = None,
        domain: Domain | None = None,
    ) -> None:
        self.vocabulary = vocabulary
        self.functions = frozenset(functions)
        self.objects = dict(objects or {})
        self.domain = domain
        self._type_counts = Counter(self.objects.values())

    def object(self, name: str) -> str:
        if name in self.vocabulary.objects:
            return self.vocabulary.objects[name]
        type_name = self.objects.get(name)
        if type_name is not None and self._type_counts[type_name] == 1:
            return f"the {self.vocabulary.noun(type_name)}"
        return words_of(name)

    def kinds(self, name: str) -> list[str]:
        """The object's name, then its declared type and their parents, nearest first (of
        a constant without a type in `kb/state`, the domain's declaration)."""
        declared = self.objects.get(name)
        if declared is None and self.domain is not None:
            declared = self.domain.constants.get(name)
        kinds = [name]
        frontier = [] if declared is None else sorted(type_members(declared))
        while frontier:
            kinds.extend(t for t in frontier if t not in kinds)
            if self.domain is None:
                break
            types = self.domain.types
            frontier = sorted({p for t in frontier if t in types for p in types[t].parents})
            frontier = [t for t in frontier if t not in kinds]
        return kinds

    def step(self, step: PlanStep) -> str:
        """`grasp: the robot, the cup, the left shelf`."""
        return f"{words_of(step.action)}: " + ", ".join(self.object(a) for a in step.args)

    def fact(self, fact: Fact) -> str:
        """The fact's phrase about its subject, without the subject ("on the right shelf")."""
        template = self.vocabulary.phrase(
            fact.predicate, 0, len(fact.args), fact.predicate in self.functions
        )
        return self._fill(template, fact)

    def change(self, fact: Fact, now: bool) -> str:
        """The sentence of a fact that became true (`now`) or false (see the rules)."""
        is_function = fact.predicate in self.functions
        template = None
        if now and is_function and fact.args:
            template = self.vocabulary.value_change(fact.predicate, self.kinds(fact.args[-1]))
        if template is None:
            template = self.vocabulary.change(fact.predicate, len(fact.args), is_function, now=now)
        if not fact.args:
            template = template.replace("{0}", "the world")
        return self._fill(template, fact)

    def delta(self, delta: WorldDelta) -> list[str]:
        """One sentence per subject and symbol that changed (see the module's rules)."""
        added = {self._slot(f): f for f in delta.added}
        sentences = [self.change(fact, now=True) for fact in delta.added]
        for fact in delta.removed:
            if fact.predicate in self.functions and self._slot(fact) in added:
                continue  # the new value says it
            sentences.append(self.change(fact, now=False))
        return sentences or ["nothing changed"]

    def _fill(self, template: str, fact: Fact) -> str:
        words = [self.object(a) for a in fact.args]
        try:
            return template.format(*words)
        except (KeyError, IndexError, ValueError):  # a phrase of another arity: say it plainly
            return f"{words_of(fact.predicate)} {' '.join(words)}".strip()

    def delta_lines(self, delta: WorldDelta) -> list[str]:
        """`r4 update: the cup is now on the right shelf` (the revision, the cause), one
        line per sentence."""
        return [f"r{delta.revision} {delta.cause.value}: {s}" for s in self.delta(delta)]

    def _slot(self, fact: Fact) -> tuple[str, tuple[str, ...]]:
        """What a fluent's fact assigns: the symbol and the arguments before the value."""
        if fact.predicate in self.functions:
            return fact.predicate, fact.args[:-1]
        return fact.predicate, fact.args
