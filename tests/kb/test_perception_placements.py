"""Perception into the kb, on real SAPIEN frames: the fetch-cup world rendered by its two
cameras, the perception service's observations, the kb service with the region map
generated from the scene file (what `--scene` does). The world is moved by hand between
frames, as a person would; the kb learns it only through the cameras."""

from __future__ import annotations

import logging
from collections.abc import Iterator

import numpy as np
import pytest
import sapien  # type: ignore[import-untyped]  # ships no type information

from schemas.camera import CAMERA_IMAGE, CAMERA_INFO, CompressedImage, Pose, Time
from schemas.perception import PERCEPTION_OBJECTS, ObjectObservation, ObjectObservations
from schemas.skills import SIM_SKILL_EVENTS, SkillEvent, SkillStatus
from schemas.world import KB_DELTA, KB_UPDATE, DeltaCause, Fact, StateUpdate, WorldDelta
from services.kb.knowledge import KnowledgeBase
from services.kb.service import KbService
from services.perception.catalogue import Catalogue
from services.perception.estimator import Estimator
from services.perception.service import PerceptionService
from services.runtime.memory_bus import MemoryBus, MemoryNetwork
from services.sim.camera import CameraRig
from services.sim.world import build_world
from services.world.scene import load_scene, region_map_of
from tests.sim.support import FETCH_CUP
from tests.support.waiting import wait_for

pytestmark = pytest.mark.integration

FRAME_STEPS = 50  # the scene's cameras: 2 Hz at dt 0.01 s
UNSEEN_AFTER_S = 1.0
CUP_Z = 0.76  # standing on a shelf or the table (surface 0.70 / 0.72 + half its height)


def position(obj: str, base: str) -> Fact:
    return Fact(predicate="position", args=(obj, base))


@pytest.fixture(scope="module")
def rig() -> CameraRig:
    rig = CameraRig(build_world(load_scene(FETCH_CUP)))
    rig.render_now()
    return rig


class Loop:
    """Camera frames -> perception -> kb, over the in-memory bus."""

    def __init__(self, rig: CameraRig) -> None:
        self.rig = rig
        world = rig.world
        scene = world.scene
        self.network = MemoryNetwork()
        self.buses = [
            MemoryBus(self.network, service=name) for name in ("sim", "perception", "kb", "client")
        ]
        self.sim, perception_bus, kb_bus, self.client = self.buses
        self.perception = PerceptionService(perception_bus, Estimator(Catalogue.of(scene)))
        self.perception.start()
        self.kb = KbService(
            kb_bus,
            KnowledgeBase(scene.problem.domain, scene.problem),
            region_map=region_map_of(scene),
            stamp_ns=world.stamp_ns,
            unseen_after_ns=round(UNSEEN_AFTER_S * 1e9),
        )
        self.kb.start()
        self.deltas: list[WorldDelta] = []
        self.observed: list[ObjectObservations] = []
        self.client.subscribe(KB_DELTA, lambda d, _k: self.deltas.append(d))
        kb_bus.subscribe(PERCEPTION_OBJECTS, lambda m, _k: self.observed.append(m))

    def show(self, frames: int = 1, cameras: tuple[str, ...] = ("pantry", "kitchen")) -> None:
        """`frames` frames of each camera, half a second of sim time apart; returns once
        the kb has taken each (the in-memory bus delivers in order)."""
        world = self.rig.world
        for _ in range(frames):
            for _ in range(FRAME_STEPS):
                world.advance()
            for frame in self.rig.render_now():
                if frame.camera not in cameras:
                    continue
                self.sim.publish(CAMERA_INFO, frame.info, frame.camera)
                image = CompressedImage(
                    stamp_ns=frame.stamp_ns,
                    timestamp=Time.from_ns(frame.stamp_ns),
                    frame_id=frame.info.frame_id,
                    data=frame.jpeg,
                    format="jpeg",
                    step=frame.step,
                )
                expected = len(self.observed) + 1
                self.sim.publish(CAMERA_IMAGE, image, frame.camera)
                wait_for(lambda n=expected: len(self.observed) >= n, 10, "the kb's observations")

    def update(self, *add: Fact, remove: tuple[Fact, ...] = (), **kw: object) -> WorldDelta:
        stamp = self.rig.world.stamp_ns
        delta = self.client.request(
            KB_UPDATE,
            StateUpdate(add=add, remove=remove, stamp_ns=stamp, **kw),  # type: ignore[arg-type]
        )
        assert isinstance(delta, WorldDelta)
        return delta

    def perceived(self) -> list[WorldDelta]:
        return [d for d in self.deltas if d.cause is DeltaCause.PERCEPTION]

    def close(self) -> None:
        for bus in self.buses:
            bus.close()


def put_cup(rig: CameraRig, x: float, y: float, z: float = CUP_Z, yaw: float = 0.0) -> None:
    rig.world.place_object("cup1", sapien.Pose([x, y, z], [np.cos(yaw / 2), 0, 0, np.sin(yaw / 2)]))


@pytest.fixture
def loop(rig: CameraRig) -> Iterator[Loop]:
    put_cup(rig, -3.0, -0.7)  # where the problem has it: shelf-left
    loop = Loop(rig)
    yield loop
    loop.close()


def test_a_cup_moved_by_hand_is_placed_after_three_frames_as_unexpected(loop: Loop) -> None:
    loop.show(2)
    assert loop.perceived() == [], "where the kb has it: nothing changes"
    put_cup(loop.rig, -3.0, 0.7, yaw=0.3)  # a person puts it on the right shelf
    loop.show(2)
    assert loop.perceived() == [], "two frames are not yet a move"
    loop.show(1)
    (delta,) = loop.perceived()
    assert delta.added == (position("cup1", "shelf-right"),)
    assert delta.removed == (position("cup1", "shelf-left"),)
    assert not delta.expected and delta.source == "perception"
    assert delta.stamp_ns == loop.rig.world.stamp_ns  # the frame's sim time


def test_a_cup_gone_from_a_watched_shelf_becomes_nowhere_and_is_found_again(loop: Loop) -> None:
    loop.show(1)  # seen where the kb has it
    put_cup(loop.rig, -1.0, 1.8, z=0.06)  # on the floor behind the pantry camera
    loop.show(2)
    assert loop.perceived() == [], "not yet missed for a second"
    loop.show(2)
    (lost,) = loop.perceived()
    assert lost.added == (position("cup1", "nowhere"),)
    assert "cup1 not seen on shelf-left for 1 s of sim time" in lost.source
    put_cup(loop.rig, -3.0, 0.7)
    loop.show(3)
    found = loop.perceived()[-1]
    assert found.added == (position("cup1", "shelf-right"),)
    assert found.removed == (position("cup1", "nowhere"),)


def test_a_held_cup_is_never_placed_nor_lost_by_perception(loop: Loop) -> None:
    loop.update(
        position("cup1", "omnirob"), remove=(Fact(predicate="arm-empty", args=("omnirob",)),)
    )
    put_cup(loop.rig, -3.0, 0.7)  # the camera shows it on a shelf: the kb says held
    loop.show(4)
    put_cup(loop.rig, -1.0, 1.8, z=0.06)
    loop.show(4)
    assert loop.perceived() == []


def test_what_the_cameras_cannot_see_keeps_its_facts(loop: Loop) -> None:
    """Out of view (only the pantry camera renders, the cup is on the table), hidden by
    the robot standing at the shelf, or never seen where the kb put it (its tag facing
    away): none of them is a loss."""
    loop.update(position("cup1", "dining-table"))
    put_cup(loop.rig, -1.0, 1.8, z=0.06)
    loop.show(4, cameras=("pantry",))
    loop.update(position("cup1", "shelf-left"))
    put_cup(loop.rig, -3.0, -0.7)
    loop.show(1)  # seen there
    loop.update(Fact(predicate="at", args=("omnirob", "shelf-left")))
    put_cup(loop.rig, -1.0, 1.8, z=0.06)
    loop.show(4)
    loop.update(position("cup1", "shelf-right"), Fact(predicate="at", args=("omnirob", "nowhere")))
    put_cup(loop.rig, -3.0, 0.7, yaw=np.pi)  # its tag faces the wall
    loop.show(4)
    assert loop.perceived() == []


def start_skill(loop: Loop, skill_id: str, action: str, *args: str) -> None:
    loop.client.publish(
        SIM_SKILL_EVENTS,
        SkillEvent(
            stamp_ns=loop.rig.world.stamp_ns,
            skill_id=skill_id,
            status=SkillStatus.STARTED,
            step=loop.rig.world.step,
            action=action,
            args=args,
        ),
    )
    wait_for(lambda: loop.kb.kb.running is not None, 5, "the kb to see the skill start")


def put_down(loop: Loop) -> None:
    """The kb's state for a drop at the table: held, the robot there; the drop runs and
    its effects arrive (from the robot, cause skill), then it ends."""
    loop.update(
        position("cup1", "omnirob"),
        Fact(predicate="at", args=("omnirob", "dining-table")),
        Fact(predicate="in", args=("omnirob", "kitchen")),
        remove=(Fact(predicate="arm-empty", args=("omnirob",)),),
    )
    start_skill(loop, "drop-1", "drop", "omnirob", "cup1", "dining-table")
    effects = loop.update(
        position("cup1", "dining-table"),
        Fact(predicate="arm-empty", args=("omnirob",)),
        cause=DeltaCause.SKILL,
        skill_id="drop-1",
    )
    assert effects.expected
    loop.kb.kb.skill_ended("drop-1")
    loop.update(Fact(predicate="at", args=("omnirob", "nowhere")))  # it drives away


def test_a_drop_perception_confirms(loop: Loop, caplog: pytest.LogCaptureFixture) -> None:
    put_cup(loop.rig, 2.5, 0.0, z=0.78, yaw=np.pi + 0.3)
    with caplog.at_level(logging.INFO, logger="refplan.kb"):
        put_down(loop)
        loop.show(3)
    assert loop.perceived() == []
    assert any(
        "perception confirms skill drop-1's (position cup1 dining-table)" in r.getMessage()
        for r in caplog.records
    )


def test_a_drop_perception_contradicts_is_corrected_naming_the_skill(loop: Loop) -> None:
    put_cup(loop.rig, -3.0, 0.7)  # the cup did not end up on the table
    put_down(loop)
    loop.show(3)
    (delta,) = loop.perceived()
    assert delta.added == (position("cup1", "shelf-right"),) and not delta.expected
    assert delta.source == "perception: contradicts skill drop-1's (position cup1 dining-table)"


def test_a_drop_the_camera_sees_on_no_furniture_ends_nowhere_naming_the_skill(loop: Loop) -> None:
    """The drop's effect says the table; three frames in a row show the cup beside it, on
    the floor (observations as perception publishes them): the camera's placement wins."""
    put_down(loop)
    beside = ObjectObservation(
        object="cup1", marker_id=1, pose=Pose(position=(2.0, 0.9, 0.06)), position_sigma_m=0.003
    )
    for frames in (1, 2, 3):
        world = loop.rig.world
        frame = ObjectObservations(
            stamp_ns=world.stamp_ns,
            camera="kitchen",
            step=world.step,
            objects=(beside,),
            in_view=("dining-table",),
        )
        loop.client.publish(PERCEPTION_OBJECTS, frame)
        wait_for(lambda n=frames: len(loop.observed) >= n, 5, "the kb's observations")
        assert len(loop.perceived()) == (1 if frames == 3 else 0)
    (delta,) = loop.perceived()
    assert delta.added == (position("cup1", "nowhere"),) and not delta.expected
    assert delta.removed == (position("cup1", "dining-table"),)
    assert delta.source == (
        "perception: cup1 seen on no furniture (2.00, 0.90, 0.06) by camera 'kitchen' in 3 "
        "frames; contradicts skill drop-1's (position cup1 dining-table)"
    )
