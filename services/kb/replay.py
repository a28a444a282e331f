"""What decision replay feeds the kb, and how it builds one in-process
(the convention is in `services.replay.registry`)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from schemas.base import Topic
from schemas.clock import CLOCK
from schemas.perception import PERCEPTION_OBJECTS
from schemas.skills import SIM_SKILL_EVENTS
from schemas.world import KB_DELTA, KB_QUERY, KB_STATE, KB_UPDATE
from services.kb.knowledge import KnowledgeBase
from services.kb.service import KbService
from services.pddl import parse_domain, parse_problem
from services.runtime.bus import Bus
from services.world.scene import parse_scene, region_map_of

SERVICE = "kb"
CONSUMES: tuple[Topic[Any, Any], ...] = (
    KB_UPDATE,
    KB_QUERY,
    SIM_SKILL_EVENTS,
    CLOCK,
    PERCEPTION_OBJECTS,
)
PRODUCES: tuple[Topic[Any, Any], ...] = (KB_DELTA, KB_STATE)
NEEDS = ("domain", "problem")
AFTER: tuple[str, ...] = ()


def build(bus: Bus, files: Mapping[str, str]) -> None:
    """A kb of the run's initial problem, without journal (replay starts from revision 0).
    A run that carries its scene (the SAPIEN stacks, whose kb runs with `--scene`) gets the
    scene's region map, so the recorded `perception/objects` place objects again as they
    did in the run; without a scene, observations are ignored, as by a kb without one."""
    domain = parse_domain(files["domain"], "<recorded domain>")
    problem = parse_problem(files["problem"], domain, "<recorded problem>")
    scene = files.get("scene")
    region_map = (
        None if scene is None else region_map_of(parse_scene(scene, "<recorded scene>", problem))
    )
    KbService(bus, KnowledgeBase(domain, problem), region_map=region_map).start()
