"""The world's messages in the vocabulary's words: kb deltas ("the cup is now on the right
shelf") and plan steps ("grasp: the robot, the cup, the left shelf").

Rules
    - An object reads as its vocabulary words ("the left shelf"); one without words as
      "the <noun of its type>" when it is the only object of that type in the world
      ("the cup"), else by its name in words ("glass3").
    - A fact reads as its first argument (the subject) and the vocabulary's phrase for
      that argument's place, the other arguments in words: position(cup1, shelf-right)
      with the phrase "on {1}" is "the cup ... on the right shelf".
    - A fluent's new value says "is now ..."; a fluent that lost its value without a new
      one, and a predicate made false, say "is no longer ..."; a predicate made true
      "is now ...". A delta that changed nothing says so.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Mapping, Set

from schemas.plans import PlanStep
from schemas.world import Fact, WorldDelta
from services.goals.vocabulary import Vocabulary, words_of


class WorldWords:
    """How the facts and steps of one world read (its objects' types from `kb/state`)."""

    def __init__(
        self,
        vocabulary: Vocabulary,
        functions: Set[str] = frozenset(),
        objects: Mapping[str, str] | None = None,
    ) -> None:
        self.vocabulary = vocabulary
        self.functions = frozenset(functions)
        self.objects = dict(objects or {})
        self._type_counts = Counter(self.objects.values())

    def object(self, name: str) -> str:
        if name in self.vocabulary.objects:
            return self.vocabulary.objects[name]
        type_name = self.objects.get(name)
        if type_name is not None and self._type_counts[type_name] == 1:
            return f"the {self.vocabulary.noun(type_name)}"
        return words_of(name)

    def step(self, step: PlanStep) -> str:
        """`grasp: the robot, the cup, the left shelf`."""
        return f"{words_of(step.action)}: " + ", ".join(self.object(a) for a in step.args)

    def fact(self, fact: Fact) -> str:
        """The fact's phrase about its subject, without the subject ("on the right shelf")."""
        arity = len(fact.args)
        template = self.vocabulary.phrase(
            fact.predicate, 0, arity, fact.predicate in self.functions
        )
        words = [self.object(a) for a in fact.args]
        try:
            return template.format(*words)
        except (KeyError, IndexError, ValueError):  # a phrase of another arity: say it plainly
            return f"{words_of(fact.predicate)} {' '.join(words)}".strip()

    def delta(self, delta: WorldDelta) -> list[str]:
        """One sentence per subject and symbol that changed (see the module's rules)."""
        added = {self._slot(f): f for f in delta.added}
        sentences = []
        for fact in delta.added:
            sentences.append(f"{self._subject(fact)} is now {self.fact(fact)}")
        for fact in delta.removed:
            if fact.predicate in self.functions and self._slot(fact) in added:
                continue  # the new value says it
            sentences.append(f"{self._subject(fact)} is no longer {self.fact(fact)}")
        return sentences or ["nothing changed"]

    def delta_lines(self, delta: WorldDelta) -> list[str]:
        """`r4 update: the cup is now on the right shelf` (the revision, the cause), one
        line per sentence."""
        return [f"r{delta.revision} {delta.cause.value}: {s}" for s in self.delta(delta)]

    def _slot(self, fact: Fact) -> tuple[str, tuple[str, ...]]:
        """What a fluent's fact assigns: the symbol and the arguments before the value."""
        if fact.predicate in self.functions:
            return fact.predicate, fact.args[:-1]
        return fact.predicate, fact.args

    def _subject(self, fact: Fact) -> str:
        return self.object(fact.args[0]) if fact.args else "the world"
