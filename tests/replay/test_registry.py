"""Services register what replay feeds them; a new service plugs in with its own
`replay.py`, and replay's choice of what to feed and what to answer from the recording
follows."""

from __future__ import annotations

import sys
import textwrap
from collections.abc import Iterator
from pathlib import Path

import pytest

import services
from schemas.catalogue import topic_for_key
from services.replay.decisions import replay_decisions
from services.replay.errors import ReplayError
from services.replay.inputs import run_files
from services.replay.registry import (
    answered_topics,
    discover,
    fed_topics,
    registration_of,
    reported_topics,
)
from services.replay.run import read_run
from services.runtime.memory_bus import MemoryBus, MemoryNetwork

REPO = Path(__file__).resolve().parents[2]
FIXTURE = REPO / "recordings" / "fixtures" / "fetch-cup-disturbed.mcap"

FAKE_SIM = """
from schemas.clock import CLOCK
from schemas.skills import SIM_SKILL, SIM_SKILL_CANCEL, SIM_SKILL_EVENTS
from schemas.world import KB_UPDATE

SERVICE = "sim"
CONSUMES = (SIM_SKILL, SIM_SKILL_CANCEL)
PRODUCES = (SIM_SKILL_EVENTS, KB_UPDATE, CLOCK)
NEEDS = ("domain", "scene")
AFTER = ("kb",)


def build(bus, files):
    raise AssertionError("not built in this test")
"""


@pytest.fixture
def plugged(tmp_path: Path) -> Iterator[str]:
    """A package `services.fakesim` with a replay registration, found where services are."""
    package = tmp_path / "fakesim"
    package.mkdir()
    (package / "__init__.py").write_text("")
    (package / "replay.py").write_text(textwrap.dedent(FAKE_SIM))
    services.__path__.append(str(tmp_path))
    try:
        yield "services.fakesim"
    finally:
        services.__path__.remove(str(tmp_path))
        for name in [n for n in sys.modules if n.startswith("services.fakesim")]:
            del sys.modules[name]


def test_the_decision_services_register_themselves_in_build_order() -> None:
    registrations = discover()
    assert [r.service for r in registrations] == ["kb", "planner", "executor", "goals"]
    assert sorted(fed_topics(registrations)) == [
        "executor/goal",
        "goals/session",
        "kb/update",
        "perception/objects",
        "sim/clock",
        "sim/skill/events",
    ]
    assert sorted(answered_topics(registrations)) == ["sim/skill", "sim/skill/cancel"]
    # The kb's queries come from the rebuilt planner and executor: not fed twice.
    assert "kb/query" not in fed_topics(registrations)
    # Plans are asked again by the rebuilt goals service and executor, which say each
    # reply they took: a recorded exchange none of them took came from the command line,
    # and is fed.
    assert reported_topics(registrations) == {"planner/plan"}


def test_a_plugged_in_simulation_is_fed_instead_of_answered_from_the_recording(
    plugged: str,
) -> None:
    registrations = discover()
    assert [r.service for r in registrations] == ["kb", "planner", "executor", "goals", "sim"]
    fed = fed_topics(registrations)
    # What the simulation now produces again is no longer fed from the recording, and its
    # queryables are served by it, not by recorded replies.
    assert "sim/skill/events" not in fed and "kb/update" not in fed
    assert "sim/skill" not in fed  # the executor asks it again
    assert answered_topics(registrations) == {}


def test_replay_names_the_input_a_plugged_in_service_needs(plugged: str) -> None:
    with pytest.raises(ReplayError, match=r"which scene the run used .* the sim needs"):
        replay_decisions(FIXTURE)


def test_a_malformed_registration_is_named(tmp_path: Path, plugged: str) -> None:
    import importlib

    module = importlib.import_module(f"{plugged}.replay")
    module.CONSUMES = ["sim/skill"]
    with pytest.raises(ReplayError, match=r"services.fakesim.replay: CONSUMES must be a tuple"):
        registration_of(module)


def test_each_registration_declares_everything_its_service_takes_in() -> None:
    """Built on an in-memory network, each registered service subscribes to and serves only
    topics its registration CONSUMES: a service that starts listening to something new
    without saying so would silently go unfed in replay."""
    files = run_files(read_run(FIXTURE).metadata, FIXTURE)
    network = MemoryNetwork()
    buses = []
    try:
        for registration in discover():
            bus = MemoryBus(network, service=registration.service)
            buses.append(bus)
            registration.build(bus, files)
            network.settle()
            with network.lock:
                keys = [k for k, b, _ in network.subscribers + network.queryables if b is bus]
            taken = {topic.path for key in keys if (topic := topic_for_key(key)) is not None}
            declared = {t.path for t in registration.consumes}
            assert taken and taken <= declared, (registration.service, taken - declared)
    finally:
        for bus in reversed(buses):
            bus.close()
