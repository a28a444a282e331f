"""The simulation's own record of a run: the inputs it took, with their steps, and the
ground truth of the world. Re-simulation (`refplan replay FILE --resim`) re-applies the
inputs at their steps to a world built from the same scene and compares the truth.

`sim/truth` is for tests, benchmarks and re-simulation: decision services never read it
(they know the world from the kb, later from the camera).
"""

from __future__ import annotations

import msgspec

from schemas.base import Message, Topic
from schemas.camera import Pose
from schemas.disturb import Disturbance
from schemas.skills import SkillCall


class ObjectPose(msgspec.Struct, frozen=True, kw_only=True):
    name: str
    pose: Pose


class SimTruth(Message, frozen=True, kw_only=True):
    """The world at `step` (after that physics step, before the inputs of its boundary):
    every object's pose (by name), the robot's base on the floor, its gripper (TCP) and
    all its joint positions (in the model's order), and the object it holds ("" none).
    Poses are float64 copies of the engine's values: equal runs give equal bits."""

    step: int
    objects: tuple[ObjectPose, ...] = ()
    base: Pose
    tcp: Pose
    joints: tuple[float, ...] = ()
    held: str = ""


class SimInput(Message, frozen=True, kw_only=True):
    """An input the simulation took: exactly one of a skill call, a cancel (the skill's
    id) or a disturbance (armed: it acts at its trigger). It took effect at the boundary
    after physics step `step`; `seq` numbers the run's inputs from 0, in the order taken."""

    step: int
    seq: int
    call: SkillCall | None = None
    cancel: str = ""
    disturbance: Disturbance | None = None


SIM_TRUTH: Topic[SimTruth, None] = Topic(
    "sim/truth", SimTruth, doc="ground truth per camera frame (never read by decisions)"
)
SIM_INPUT: Topic[SimInput, None] = Topic(
    "sim/input", SimInput, doc="every input the simulation took, with its step"
)
