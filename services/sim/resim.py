"""Re-simulation: a recorded run's inputs re-applied at their steps to a world built from
the same scene, every recorded ground-truth frame compared bit for bit.

PhysX on the CPU is deterministic from step 0 (NOTES.md), so the rule is exact equality:
the re-simulated `SimTruth` at each recorded frame step must equal the recorded one in
every float's bits (compared as float64 values, which is what the wire carries: msgspec
writes the shortest text that reads back as the same float). The first difference is
reported with where it lies (which object, which field) and both values; nothing after
it is compared (a difference propagates).

The order is the live service's: after physics step `s` the truth of `s` is taken (if
`s` is a frame step), then the inputs recorded at step `s` are taken in their `seq`
order, then physics step `s + 1`. An input the re-simulated world refuses, a gap in the
inputs' numbering or an input out of step order is a difference too.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from schemas.camera import Pose
from schemas.sim import SimInput, SimTruth
from services.sim.engine import Simulation
from services.sim.truth import truth
from services.sim.world import build_world
from services.world.robot import SkillRefused
from services.world.scene import Scene


@dataclass(frozen=True)
class Difference:
    step: int
    what: str  # "cup1 position", "joints[4]", "input 3", ...
    recorded: str
    resimulated: str

    def __str__(self) -> str:
        return (
            f"step {self.step}: {self.what}: recorded {self.recorded}, "
            f"re-simulated {self.resimulated}"
        )


@dataclass(frozen=True)
class ResimResult:
    inputs: int  # inputs re-applied
    frames: int  # recorded truth frames compared equal before the first difference
    steps: int  # physics steps simulated
    difference: Difference | None

    @property
    def same(self) -> bool:
        return self.difference is None


def resimulate(
    scene: Scene, inputs: Iterable[SimInput], recorded: Iterable[SimTruth]
) -> ResimResult:
    """Re-simulate `scene` with `inputs` and compare with the `recorded` truth."""
    ordered = sorted(inputs, key=lambda i: i.seq)
    frames = {t.step: t for t in recorded}
    sim = Simulation(build_world(scene))
    start = sim.step
    last = max([*frames, *(i.step for i in ordered), sim.step])
    taken = compared = 0
    for expected_seq, item in enumerate(ordered):
        if item.seq != expected_seq:
            return _result(taken, compared, sim, start, _missing_input(item, expected_seq))
    pending = list(ordered)
    while True:
        step = sim.step
        if step in frames:
            difference = compare(frames[step], truth(sim.world, _held(sim)))
            if difference is not None:
                return _result(taken, compared, sim, start, difference)
            compared += 1
        while pending and pending[0].step <= step:
            item = pending.pop(0)
            if item.step < step:
                return _result(taken, compared, sim, start, _late_input(item, step))
            try:
                sim.take(item)
            except SkillRefused as refused:
                what = f"input {item.seq} ({_describe(item)})"
                difference = Difference(step, what, "taken", f"refused: {refused.detail}")
                return _result(taken, compared, sim, start, difference)
            taken += 1
        if step >= last:
            return _result(taken, compared, sim, start, None)
        sim.advance()


def compare(recorded: SimTruth, resimulated: SimTruth) -> Difference | None:
    """The first field in which two truths differ (objects by name, then the robot)."""
    step = recorded.step

    def differ(what: str, a: object, b: object) -> Difference | None:
        return None if a == b else Difference(step, what, _text(a), _text(b))

    names_a = [o.name for o in recorded.objects]
    names_b = [o.name for o in resimulated.objects]
    if names_a != names_b:
        return differ("objects", names_a, names_b)
    poses = [
        (a.name, a.pose, b.pose) for a, b in zip(recorded.objects, resimulated.objects, strict=True)
    ]
    poses += [
        ("robot base", recorded.base, resimulated.base),
        ("gripper", recorded.tcp, resimulated.tcp),
    ]
    for name, pose_a, pose_b in poses:
        found = _pose_difference(step, name, pose_a, pose_b)
        if found is not None:
            return found
    if len(recorded.joints) != len(resimulated.joints):
        return differ("joints", len(recorded.joints), len(resimulated.joints))
    for index, (qa, qb) in enumerate(zip(recorded.joints, resimulated.joints, strict=True)):
        found = differ(f"joints[{index}]", qa, qb)
        if found is not None:
            return found
    return differ("held", recorded.held, resimulated.held)


def _pose_difference(step: int, name: str, a: Pose, b: Pose) -> Difference | None:
    for field in ("position", "orientation"):
        va, vb = getattr(a, field), getattr(b, field)
        if va != vb:
            return Difference(step, f"{name} {field}", _text(va), _text(vb))
    return None


def _text(value: object) -> str:
    """Floats as Python writes them back (every bit shows), the rest as repr."""
    if isinstance(value, Sequence) and not isinstance(value, str):
        return "(" + ", ".join(_text(v) for v in value) + ")"
    return repr(value)


def _held(sim: Simulation) -> str:
    grip = sim.hand.grip
    return "" if grip is None else grip.name


def _describe(item: SimInput) -> str:
    if item.call is not None:
        return f"call {item.call.skill_id} ({' '.join((item.call.action, *item.call.args))})"
    if item.disturbance is not None:
        return f"disturbance {item.disturbance.disturbance_id}"
    return f"cancel {item.cancel}"


def _missing_input(item: SimInput, expected: int) -> Difference:
    return Difference(item.step, f"input {expected}", "recorded", f"missing (next is {item.seq})")


def _late_input(item: SimInput, step: int) -> Difference:
    return Difference(
        step, f"input {item.seq} ({_describe(item)})", f"at step {item.step}", "out of step order"
    )


def _result(
    taken: int, compared: int, sim: Simulation, start: int, difference: Difference | None
) -> ResimResult:
    return ResimResult(inputs=taken, frames=compared, steps=sim.step - start, difference=difference)
