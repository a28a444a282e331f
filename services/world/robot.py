"""A robot behind the skill interface, as its bus adapter (`robot_server`) sees it.

Two robots implement it: the symbolic one (services/skills: skills flip facts by the
action model) and the SAPIEN simulation (services/sim: skills move a physical robot).
Both own the clock - time is a step counter and every input takes effect at a step
boundary - and both hand out what happened as `Output`s, in order: a skill's lifecycle
(`SkillUpdate`, with the facts its success makes true or false) and a disturbance's
change of the world (`WorldChange`). The server delivers those facts to the kb before it
publishes what follows them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol

from schemas.disturb import Disturbance
from schemas.skills import SkillCall, SkillStatus
from services.pddl import Fact, Problem, State

if TYPE_CHECKING:
    from services.world.robot_journal import RobotMemory


class SkillRefused(Exception):
    """A call, cancel or disturbance the robot does not take; `detail` says why."""

    def __init__(self, detail: str, *, busy: bool = False) -> None:
        super().__init__(detail)
        self.detail, self.busy = detail, busy


@dataclass(frozen=True)
class SkillUpdate:
    """A skill event to publish, with the kb update that must land before it (if any)."""

    skill_id: str
    action: str
    args: tuple[str, ...]
    status: SkillStatus
    reason: str = ""
    add: frozenset[Fact] = frozenset()
    remove: frozenset[Fact] = frozenset()


@dataclass(frozen=True)
class WorldChange:
    """A disturbance's change of the world, for the kb."""

    disturbance_id: str
    add: frozenset[Fact]
    remove: frozenset[Fact] = frozenset()


Output = SkillUpdate | WorldChange


class Robot(Protocol):
    """What the server drives. Every method runs on the server's dispatcher, one at a
    time; `call`, `cancel` and `disturb` raise SkillRefused for what they refuse."""

    @property
    def problem(self) -> Problem: ...

    @property
    def step(self) -> int: ...

    def call(self, call: SkillCall) -> int:
        """Accept `call`; the step it starts at."""
        ...

    def started(self) -> list[Output]:
        """Outputs of the call just accepted: its STARTED update, triggered disturbances."""
        ...

    def cancel(self, skill_id: str) -> SkillUpdate:
        """Stop the running skill `skill_id` now (it ends FAILED, "cancelled")."""
        ...

    def disturb(self, disturbance: Disturbance) -> None:
        """Arm a disturbance (it takes effect at its trigger)."""
        ...

    def advance(self) -> list[Output]:
        """One step of the clock and what it brought."""
        ...

    def world_changed(self, state: State) -> None:
        """The kb's state, as the server mirrors it."""
        ...

    def resume(self, memory: RobotMemory) -> None:
        """Take up what a predecessor journalled (services/world/robot_journal.py)."""
        ...
