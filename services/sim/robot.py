"""The SAPIEN simulation as a robot behind the skill interface (services/world/robot.py).

It turns the engine's outputs, which say what the physics shows, into facts for the kb:
- a skill that succeeded physically makes its action's effects true (computed by the
  domain's action model in the kb's state at that moment, as the symbolic robot does);
  a failed (or cancelled) skill makes true only what the gripper feels: if it no longer
  holds an object the kb has in it (a drop that let go, then failed), the arm is empty
  and the object where it rests; if it holds one the kb does not (a grasp that closed on
  it, then failed), the object is in the gripper - so the kb never keeps the robot
  holding what it does not, and no action is retried that cannot succeed;
- a disturbance sets the moved object's `position` to the furniture whose region now
  holds it, or to the domain's constant `nowhere` (lost to the robot) when it rests in no
  region or was removed - a fluent always has a value, so the kb refuses to drop it; a
  person taking it out of the gripper also empties the arm.
So no fact goes to the kb that the world does not show.

Who tells the kb what a disturbance did (`seen_by`):
- `report` (the default, for stacks without a camera): the facts above, at once;
- `camera`: nobody but the cameras - perception places the moved object through the
  kb's region map. The robot reports only what it feels itself: an object taken out of
  its gripper empties the arm, and the object is `nowhere` until a camera places it
  (the kb never lets perception place a held object).

A restarted simulation resumes by re-simulation: it rebuilds the world and re-applies
its predecessor's journalled inputs at their steps (PhysX is deterministic from step 0,
a snapshot is not), runs on to the step the predecessor's clock may have reached, and
stops the skill that was running then (the executor learns of the restart from the
health token and no longer waits on it).
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Literal

from schemas.disturb import Disturbance
from schemas.sim import SimInput
from schemas.skills import SkillCall, SkillStatus
from services.pddl import Fact, PddlError, Problem, State
from services.pddl.semantics import effects
from services.sim.engine import Simulation
from services.sim.engine import SkillUpdate as PhysicalUpdate
from services.sim.engine import WorldChange as PhysicalChange
from services.world.robot import Output, SkillRefused, SkillUpdate, WorldChange
from services.world.robot_journal import RobotMemory

log = logging.getLogger("refplan.sim")

PLACE_FUNCTION = "position"
ARM_EMPTY = "arm-empty"
NOWHERE = "nowhere"  # the household domain's constant base of things lost to the robot
SeenBy = Literal["camera", "report"]  # who tells the kb what a disturbance did


@dataclass
class SimRobot:
    """`on_input` is told every input the engine took, as it takes it (to journal and
    publish it before the reply leaves)."""

    sim: Simulation
    on_input: Callable[[SimInput], None] | None = None
    seen_by: SeenBy = "report"
    state: State = field(init=False)
    handed_out: int = 0  # inputs of `sim.inputs` given to on_input so far

    def __post_init__(self) -> None:
        self.state = self.problem.init

    @property
    def problem(self) -> Problem:
        return self.sim.world.scene.problem

    @property
    def step(self) -> int:
        return self.sim.step

    @property
    def robot_name(self) -> str:
        return self.sim.world.scene.spec.robot.name

    def call(self, call: SkillCall) -> int:
        step = self.sim.call(call)
        self._hand_out()
        return step

    def started(self) -> list[Output]:
        return self._facts(self.sim.started())

    def cancel(self, skill_id: str) -> SkillUpdate:
        stopped = self.sim.cancel(skill_id)
        self._hand_out()
        add, remove = self._gripper_facts()
        return SkillUpdate(
            stopped.skill_id,
            stopped.action,
            stopped.args,
            stopped.status,
            "cancelled",
            add=add,
            remove=remove,
        )

    def disturb(self, disturbance: Disturbance) -> None:
        self.sim.disturb(disturbance)
        self._hand_out()

    def advance(self) -> list[Output]:
        return self._facts(self.sim.advance())

    def world_changed(self, state: State) -> None:
        self.state = state

    def resume(self, memory: RobotMemory) -> None:
        """Re-simulate the predecessor's inputs up to its leased step (outputs dropped:
        the kb had what was delivered), then stop the skill still running."""
        inputs = sorted(memory.inputs, key=lambda i: i.seq)
        if not inputs and memory.step <= self.step:
            return
        log.info("re-simulating %d inputs up to step %d", len(inputs), memory.step)
        for recorded in inputs:
            while self.sim.step < recorded.step:
                self.sim.advance()
            try:
                self.sim.take(recorded)
            except SkillRefused as refused:  # the journal is not this world's
                log.error("journalled input %d not taken again: %s", recorded.seq, refused.detail)
        while self.sim.step < memory.step:
            self.sim.advance()
        self.handed_out = len(self.sim.inputs)  # the journal and the recording have them
        running = self.sim.running
        if running is not None:
            self.sim.cancel(running.call.skill_id)  # handed out with the next input

    def hand_out(self) -> None:
        """Give `on_input` the inputs taken since the last time."""
        self._hand_out()

    def _hand_out(self) -> None:
        if self.on_input is None:
            return  # kept until there is someone to tell (the service's start)
        for taken in self.sim.inputs[self.handed_out :]:
            self.on_input(taken)
            self.handed_out += 1

    # -- facts ---------------------------------------------------------------------------
    def _facts(self, outputs: list[PhysicalUpdate | PhysicalChange]) -> list[Output]:
        return [
            self._skill_facts(o) if isinstance(o, PhysicalUpdate) else self._change_facts(o)
            for o in outputs
        ]

    def _skill_facts(self, update: PhysicalUpdate) -> SkillUpdate:
        if update.status is not SkillStatus.SUCCEEDED:
            add, remove = (
                self._gripper_facts()
                if update.status is SkillStatus.FAILED
                else (frozenset(), frozenset())
            )
            return SkillUpdate(
                update.skill_id,
                update.action,
                update.args,
                update.status,
                update.reason,
                add=add,
                remove=remove,
            )
        action = self.problem.domain.actions[update.action]
        try:
            add, remove = effects(action, update.args, self.state, self.problem)
        except PddlError as error:  # the engine checked the call; this would be a bug
            return SkillUpdate(
                update.skill_id,
                update.action,
                update.args,
                SkillStatus.FAILED,
                f"its effects cannot be computed: {error}",
            )
        return SkillUpdate(
            update.skill_id, update.action, update.args, update.status, add=add, remove=remove
        )

    def _gripper_facts(self) -> tuple[frozenset[Fact], frozenset[Fact]]:
        """Facts (add, remove) that make the kb's state agree with what the gripper
        holds now; where a let-go object went is reported as for a disturbance."""
        robot = self.robot_name
        grip = self.sim.hand.grip
        held = grip.name if grip is not None else None
        add: set[Fact] = set()
        remove: set[Fact] = set()
        believed = [
            f.args[0] for f in self.state.facts_of(PLACE_FUNCTION) if f.args[1:] == (robot,)
        ]
        for obj in believed:
            if obj != held:
                base = self.sim.base_of(obj) if self.seen_by == "report" else ""
                add.add(Fact(PLACE_FUNCTION, (obj, base or NOWHERE)))
                add.add(Fact(ARM_EMPTY, (robot,)))
        if held is not None and held not in believed:
            add.add(Fact(PLACE_FUNCTION, (held, robot)))
            add.discard(Fact(ARM_EMPTY, (robot,)))
            remove.add(Fact(ARM_EMPTY, (robot,)))
        return frozenset(add), frozenset(remove)

    def _change_facts(self, change: PhysicalChange) -> WorldChange:
        obj, robot = change.object, self.robot_name
        was = self.state.value(PLACE_FUNCTION, (obj,))
        taken_from_gripper = was == robot and change.base != robot
        add: set[Fact] = set()
        if self.seen_by == "report":
            add.add(Fact(PLACE_FUNCTION, (obj, change.base or NOWHERE)))
        elif taken_from_gripper:
            add.add(Fact(PLACE_FUNCTION, (obj, NOWHERE)))  # where it went is the cameras' to say
        if taken_from_gripper:
            add.add(Fact(ARM_EMPTY, (robot,)))
        return WorldChange(change.disturbance_id, frozenset(add))
