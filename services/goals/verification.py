"""The planner's verdicts on complete goals, per world: what is known, what was asked,
which menu entries lead to a goal proved impossible.

Rules
    - A world is the facts of a kb revision; every later revision with the same facts
      belongs to it (a restamp changes no verdict). New facts start a new world: its
      verdicts, questions and marks start empty, and the old world's answers that still
      arrive are stale (dropped).
    - A goal is asked once per world (:meth:`Verifications.ask`); a second answer to it,
      or one for a goal never asked, changes nothing (:meth:`Verifications.decide`).
    - What the planner's outcome means (:func:`verdict_of`): a plan, or a goal that holds
      already, is ACHIEVABLE; a proof that no plan exists (the translator's or an
      exhausted complete search) or a goal the planner refuses is IMPOSSIBLE; anything
      else (an incomplete search that gave up, the search budget or memory spent, a
      planner that failed or did not answer) is UNDECIDED: it proved nothing.
    - An entry is marked impossible where it led to a goal proved impossible; `place`
      names the menu it is on (:func:`place_of`), so every session of the world that
      shows that menu shows the mark.
    - Nothing here reads the clock: the time bound is the planner's search budget, and
      its answer arrives as a message.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import msgspec

from schemas.goals import Goal, GoalVerdict, MenuView, VerdictStatus
from schemas.plans import PlanOutcome

Place = tuple[str, ...]  # a menu, by what it shows (see `place_of`)


def goal_key(goal: Goal) -> str:
    """The identity of a goal: its wire form."""
    return msgspec.json.encode(goal).decode()


def place_of(view: MenuView) -> Place:
    """A menu by what it shows: the goal so far, then each entry's key and objects. In
    one world two menus that show the same are the same position, whichever session."""
    return (view.title, *(f"{e.key}\x1f{' '.join(e.objects)}" for e in view.entries))


def verdict_of(
    outcome: PlanOutcome | None, reason: str, *, goal: str, revision: int
) -> GoalVerdict:
    """The verdict a planner's outcome means (None: the planner gave no outcome)."""
    match outcome:
        case PlanOutcome.SOLVED | PlanOutcome.GOAL_HOLDS:
            status = VerdictStatus.ACHIEVABLE
        case PlanOutcome.UNSOLVABLE | PlanOutcome.INVALID_GOAL:
            status = VerdictStatus.IMPOSSIBLE
        case _:
            status = VerdictStatus.UNDECIDED
    return GoalVerdict(
        status=status,
        goal=goal,
        revision=revision,
        outcome="" if outcome is None else outcome.value,
        reason=reason,
    )


def checking(goal: str, revision: int) -> GoalVerdict:
    return GoalVerdict(status=VerdictStatus.CHECKING, goal=goal, revision=revision)


@dataclass
class _World:
    revisions: set[int]
    verdicts: dict[str, GoalVerdict] = field(default_factory=dict)
    asked: dict[str, int] = field(default_factory=dict)  # goal -> revision asked at
    led_from: dict[str, set[tuple[Place, str]]] = field(default_factory=dict)
    marks: dict[Place, dict[str, GoalVerdict]] = field(default_factory=dict)


class Verifications:
    """The verdicts of the current world (rules above)."""

    def __init__(self, revision: int) -> None:
        self._world = _World({revision})

    def move(self, revision: int, *, moved: bool) -> None:
        """The world is now at `revision`; `moved`: with other facts than before."""
        if moved:
            self._world = _World({revision})
        else:
            self._world.revisions.add(revision)

    def known(self, key: str) -> GoalVerdict | None:
        """The verdict on goal `key` in this world, if the planner gave one."""
        return self._world.verdicts.get(key)

    def asking(self, key: str) -> bool:
        return key in self._world.asked

    def ask(self, key: str, revision: int) -> bool:
        """Note that goal `key` is to be checked; True if it must be asked (it is neither
        known nor asked already in this world)."""
        world = self._world
        if key in world.verdicts or key in world.asked:
            return False
        world.asked[key] = revision
        return True

    def led(self, key: str, place: Place, entry_key: str) -> None:
        """Taking `entry_key` at `place` led to goal `key` (marked if it is impossible)."""
        self._world.led_from.setdefault(key, set()).add((place, entry_key))
        verdict = self.known(key)
        if verdict is not None and verdict.status is VerdictStatus.IMPOSSIBLE:
            self._world.marks.setdefault(place, {})[entry_key] = verdict

    def decide(self, key: str, revision: int, verdict: GoalVerdict) -> bool:
        """The planner's verdict on goal `key`, asked at `revision`; False (nothing
        changes) if it is stale (another world), a second answer, or never asked."""
        world = self._world
        if revision not in world.revisions or world.asked.get(key) != revision:
            return False
        del world.asked[key]
        world.verdicts[key] = verdict
        if verdict.status is VerdictStatus.IMPOSSIBLE:
            for place, entry_key in sorted(world.led_from.get(key, ())):
                world.marks.setdefault(place, {})[entry_key] = verdict
        return True

    def marks(self, place: Place) -> dict[str, GoalVerdict]:
        """The entries (by key) of the menu at `place` that lead to impossible goals."""
        return self._world.marks.get(place, {})
