"""The world for Foxglove's 3D panel (services/sim/scene3d.py) on the real fetch-cup world:
transforms of every robot link, object and camera, valid per Foxglove's schema, whose
chains give the engine's poses; the scene's furniture and objects with their colours, sent
again only when objects come or go."""

from __future__ import annotations

import json

import fastjsonschema
import msgspec
import numpy as np
import pytest

from schemas.scene3d import WORLD_FRAME, DeletionType
from services.recorder.wellknown import FOXGLOVE_FRAME_TRANSFORMS, FOXGLOVE_SCENE_UPDATE
from services.sim.engine import Simulation
from services.sim.scene3d import SceneKeeper, object_frame, robot_frame, transforms
from tests.sim.support import fetch_cup
from tests.support.foxglove import validator, world_pose

pytestmark = pytest.mark.integration


@pytest.fixture(scope="module")
def sim() -> Simulation:
    return fetch_cup()


def test_the_transforms_are_valid_per_foxglove_and_name_every_frame(sim: Simulation) -> None:
    tf = transforms(sim.world)
    validator(FOXGLOVE_FRAME_TRANSFORMS)(json.loads(msgspec.json.encode(tf)))
    children = [t.child_frame_id for t in tf.transforms]
    assert len(children) == len(set(children))
    links = [link.name for link in sim.world.robot.articulation.get_links()]
    assert set(children) == {
        *(robot_frame(name) for name in links),
        object_frame("cup1"),
        "camera/pantry",
        "camera/kitchen",
    }
    assert tf.step == sim.world.step and tf.stamp_ns == sim.world.stamp_ns


def test_each_frame_chains_to_the_engines_world_pose(sim: Simulation) -> None:
    tf = transforms(sim.world)
    for link in sim.world.robot.articulation.get_links():
        composed = world_pose(tf, robot_frame(link.name))
        assert np.allclose(composed.p, link.entity_pose.p, atol=1e-5), link.name
    cup = world_pose(tf, object_frame("cup1"))
    assert np.allclose(cup.p, sim.world.objects["cup1"].pose.p, atol=1e-7)


def test_a_bad_transform_is_refused_by_the_schema(sim: Simulation) -> None:
    payload = json.loads(msgspec.json.encode(transforms(sim.world)))
    del payload["transforms"][0]["rotation"]["w"]
    with pytest.raises(fastjsonschema.JsonSchemaException, match="w"):
        validator(FOXGLOVE_FRAME_TRANSFORMS)(payload)


def test_the_scene_draws_furniture_and_objects_in_their_colours() -> None:
    sim = fetch_cup()
    keeper = SceneKeeper()
    update = keeper.update(sim.world)
    assert update is not None
    validator(FOXGLOVE_SCENE_UPDATE)(json.loads(msgspec.json.encode(update)))
    by_id = {e.id: e for e in update.entities}
    scene = sim.world.scene.spec
    for furniture in scene.furniture:
        entity = by_id[f"furniture/{furniture.name}"]
        assert entity.frame_id == WORLD_FRAME and len(entity.cubes) == len(furniture.parts)
        color = entity.cubes[0].color
        assert (color.r, color.g, color.b) == furniture.color_rgb
    assert "walls" in by_id
    (cup,) = by_id[object_frame("cup1")].cylinders  # the cup is a cylinder in the scene
    assert by_id[object_frame("cup1")].frame_id == object_frame("cup1")  # it moves with tf
    assert (cup.size.x, cup.size.z) == pytest.approx((0.08, 0.12))
    assert keeper.update(sim.world) is None  # nothing changed: nothing to send


def test_objects_that_go_are_deleted_and_ones_that_come_are_drawn() -> None:
    sim = fetch_cup()
    keeper = SceneKeeper()
    keeper.update(sim.world)
    cup = sim.world.scene.object("cup1")
    pose = sim.world.objects["cup1"].pose
    sim.world.remove_object("cup1")
    gone = keeper.update(sim.world)
    assert gone is not None and gone.entities == ()
    assert [(d.type, d.id) for d in gone.deletions] == [(DeletionType.MATCHING_ID, "object/cup1")]
    validator(FOXGLOVE_SCENE_UPDATE)(json.loads(msgspec.json.encode(gone)))
    sim.world.add_object(cup, pose)
    back = keeper.update(sim.world)
    assert back is not None and [e.id for e in back.entities] == ["object/cup1"]
