"""Goal menus over the bus and the goals they produce."""

from __future__ import annotations

import enum

import msgspec

from schemas.base import Kind, Message, Topic


class ArgumentChoice(msgspec.Struct, frozen=True, kw_only=True):
    """One action argument of a goal: the objects acceptable for it and how they read.

    An argument chosen by description as a set ("any cup with water") also carries the
    description as a PDDL condition on the free variable `?x` of the parameter's type:
    when the goal is replanned, the set is whatever satisfies it in the world then. An
    argument whose objects were singled out keeps exactly those objects."""

    objects: tuple[str, ...]
    formula: str = ""  # the referring expression as text, e.g. "cup(x) ∧ contains(x, water)"
    words: str = ""  # the same in words, e.g. "a cup with water"
    condition: str = ""  # e.g. "(and (exists (?v1 - cup) (= ?x ?v1)) (= (contains ?x) water))"


class ActionGoal(msgspec.Struct, frozen=True, kw_only=True, tag_field="kind", tag="action"):
    """The effects of `action` for some binding from the argument sets (one per parameter,
    in order); the planner picks the cheapest binding."""

    action: str
    arguments: tuple[ArgumentChoice, ...]
    pddl: str = ""  # the goal's condition as PDDL, as compiled by the writer (informative)


class PddlGoal(msgspec.Struct, frozen=True, kw_only=True, tag_field="kind", tag="pddl"):
    """A goal condition written in PDDL over the problem's objects."""

    pddl: str


# What the user wants: a tagged union on `kind`. Goals written before the union existed
# (no `kind`) still decode: see `upgrade_legacy_goal`.
Goal = ActionGoal | PddlGoal


def upgrade_legacy_goal(goal: dict[str, object]) -> dict[str, object]:
    """A goal of the first wire form (one struct, told apart by empty strings) in the
    tagged form: an action goal if it names an action, else a PDDL goal."""
    if "kind" in goal:
        return goal
    if goal.get("action"):
        return {"kind": "action", **goal}
    return {"kind": "pddl", "pddl": goal.get("pddl", "")}


class EntryKind(enum.StrEnum):
    """What taking a menu entry does. ``REFINE`` and ``OTHER`` narrow the argument being
    refined, ``ANY`` accepts all its candidates, ``BACK`` undoes the last choice,
    ``ACTION`` picks the goal's action. On the wire the value is the lower-case string;
    a value outside these five is refused when decoded."""

    REFINE = "refine"
    OTHER = "other"
    ANY = "any"
    BACK = "back"
    ACTION = "action"


CONTROL_KEY_PREFIX = ":"  # no PDDL name and no vocabulary word starts with it
CONTROL_KEYS: dict[EntryKind, str] = {
    EntryKind.BACK: ":back",
    EntryKind.ANY: ":any",
    EntryKind.OTHER: ":other",
}
"""The reserved `MenuEntry.key` of each control: `MenuChoose(entry=":back")` always
takes the control, whatever the world's objects are called."""


class MenuEntry(msgspec.Struct, frozen=True, kw_only=True):
    """One line of a menu. ``key`` is the string that chooses exactly this entry in a
    `MenuChoose`: for the controls ``back``, ``any`` and ``other`` a reserved key
    (``:back``, ``:any``, ``:other``; no object or label can start with ``:``), for the
    others the label, or the index when the label alone would not single it out. Views
    written before keys existed carry none (``""``): choose by index or label.

    ``impossible`` is set (to the planner's reason) on an entry that leads to a goal the
    planner proved impossible in this world: the entry is shown, but not taken."""

    label: str
    formula: str
    objects: tuple[str, ...]
    kind: EntryKind = EntryKind.REFINE
    key: str = ""
    impossible: str = ""


class VerdictStatus(enum.StrEnum):
    """The planner's check of a complete goal before it may be submitted.
    ``CHECKING``: asked, no answer yet (not submittable); ``ACHIEVABLE``: a plan exists
    (or the goal holds already); ``IMPOSSIBLE``: proved that no plan exists (never
    submittable); ``UNDECIDED``: not decided within the planner's search budget, or the
    planner could not be asked (submittable, said so, never as certain)."""

    CHECKING = "checking"
    ACHIEVABLE = "achievable"
    IMPOSSIBLE = "impossible"
    UNDECIDED = "undecided"


class GoalVerdict(msgspec.Struct, frozen=True, kw_only=True):
    """What the planner said of the goal `goal` (its words) in the world at `revision`;
    `outcome` is the planner's `PlanOutcome` value ("" while checking), `reason` its
    explanation for people."""

    status: VerdictStatus
    goal: str = ""
    revision: int = -1
    outcome: str = ""
    reason: str = ""


class MenuView(Message, frozen=True, kw_only=True):
    """A session's menu as the user sees it, pushed again when the world changes."""

    session_id: str
    revision: int  # KB revision the menu was built from
    title: str  # the current goal reference in words
    entries: tuple[MenuEntry, ...]
    complete: bool = False
    goal: Goal | None = None
    dropped: tuple[str, ...] = ()  # choices that became impossible after a world change
    closed: bool = False  # the session's last view: it takes no more requests
    # The planner's check of the complete goal; right after a goal was proved impossible
    # (the session then went back one step), that verdict. None: nothing was checked (an
    # incomplete menu, or menus without a planner).
    verdict: GoalVerdict | None = None


class MenuOpen(Message, frozen=True, kw_only=True, tag=True):
    session_id: str = ""  # empty: the service assigns one


class MenuChoose(Message, frozen=True, kw_only=True, tag=True):
    session_id: str
    entry: str  # the entry's key, index or label (see `MenuEntry.key`)


class MenuBack(Message, frozen=True, kw_only=True, tag=True):
    session_id: str


class MenuClose(Message, frozen=True, kw_only=True, tag=True):
    session_id: str


class MenuSubmit(Message, frozen=True, kw_only=True, tag=True):
    """Hand the session's complete goal to the executor under `goal_id`; refused while
    the planner checks it and for a goal proved impossible (`GoalVerdict`)."""

    session_id: str
    goal_id: str


MenuRequest = MenuOpen | MenuChoose | MenuBack | MenuClose | MenuSubmit

GOALS_SESSION: Topic[MenuRequest, MenuView] = Topic(
    "goals/session",
    MenuRequest,
    kind=Kind.QUERYABLE,
    reply=MenuView,
    doc="menu sessions: open, choose, back, close",
)
GOALS_MENU: Topic[MenuView, None] = Topic(
    "goals/menu/*", MenuView, doc="menu updates, one key per session"
)


class SessionOwner(Message, frozen=True, kw_only=True):
    """The token's key names a session (`goals/owner/<session_id>`); tokens carry no
    payload. A client that holds one for its session has the session closed when the
    token disappears (the client ended or crashed without closing it). Listed for the
    table."""

    session_id: str


GOALS_SESSION_OWNER: Topic[SessionOwner, None] = Topic(
    "goals/owner/*",
    SessionOwner,
    kind=Kind.LIVELINESS,
    doc="liveliness token of a session's client: the session closes when it disappears",
)
