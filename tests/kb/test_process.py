"""The kb as a real process over real Zenoh: 10,000 garbage payloads on its keys."""

from __future__ import annotations

import signal
import subprocess
import sys

import pytest

from schemas.perception import PERCEPTION_OBJECTS
from schemas.skills import SIM_SKILL_EVENTS
from schemas.world import KB_QUERY, KB_UPDATE, Fact, StateQuery, StateUpdate
from services.runtime.zenoh_bus import ZenohBus
from tests.kb.conftest import DOMAIN, PROBLEM, REGIONS
from tests.support.garbage import garbage_payloads
from tests.support.net import client_bus
from tests.support.waiting import wait_for

pytestmark = pytest.mark.integration


def test_ten_thousand_garbage_payloads_change_nothing(
    router: ZenohBus, service_env: dict[str, str]
) -> None:
    kb = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "services.kb",
            "--domain",
            str(DOMAIN),
            "--problem",
            str(PROBLEM),
            "--regions",
            str(REGIONS),
        ],
        env=service_env,
        stderr=subprocess.PIPE,
    )
    try:
        wait_for(lambda: router.alive_tokens("refplan/default/health/kb"), 30, "kb ready")
        with client_bus(router.endpoint) as client:
            requests = [client.key(KB_UPDATE), client.key(KB_QUERY)]
            inputs = [client.key(PERCEPTION_OBJECTS), client.key(SIM_SKILL_EVENTS)]
            answered = 0
            for i, payload in enumerate(garbage_payloads(10_000, seed=11)):
                if i % 2:
                    answer = client.request_raw(requests[i // 2 % 2], payload, 5.0)
                    answered += answer is not None
                else:
                    client.put_raw(inputs[i // 2 % 2], payload)
            assert answered == 5_000, "every request got a reply"
            state = client.request(KB_QUERY, StateQuery())
            assert state.revision == 0
            moved = client.request(
                KB_UPDATE,
                StateUpdate(add=(Fact(predicate="position", args=("cup1", "shelf-right")),)),
            )
            assert moved.revision == 1, "still serving"
    finally:
        kb.send_signal(signal.SIGTERM)
        assert kb.wait(10) == 0
        assert kb.stderr is not None
        log = kb.stderr.read().decode()
        kb.stderr.close()
    assert "malformed payload #1000 on refplan/default/perception/objects" in log
    assert "malformed payload #1000 on refplan/default/kb/update" in log
