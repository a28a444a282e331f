"""The shipped foundation stack, as a new user runs it: up, status, kill -9, stop, inspect."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import psutil
import pytest

from tests.support.up import Up
from tests.support.waiting import wait_for

pytestmark = pytest.mark.integration

REPO = Path(__file__).resolve().parents[2]
FOUNDATION = REPO / "deploy" / "stacks" / "foundation.toml"


def test_foundation_stack_recovers_from_kill_and_leaves_an_inspectable_recording(
    tmp_path: Path,
) -> None:
    up = Up(tmp_path, FOUNDATION, services=2)
    try:
        wait_for(up.all_ready, 60, "recorder and kb ready")
        kb = up.services()["kb"]
        os.kill(kb["pid"], signal.SIGKILL)
        wait_for(
            lambda: up.services().get("kb", {}).get("restarts") == 1 and up.all_ready(),
            5,
            "kb restarted and healthy within 5 s",
        )
        pids = [s["pid"] for s in up.services().values()]
        up.process.send_signal(signal.SIGTERM)
        try:
            assert up.process.wait(10) == 0
        except subprocess.TimeoutExpired:
            raise AssertionError(f"still running 10 s after SIGTERM:\n{up.output()}") from None
        wait_for(lambda: not any(psutil.pid_exists(p) for p in pids), 1, "every service gone")
    finally:
        up.close()

    (recording,) = up.recordings.glob("*_foundation.mcap")
    result = subprocess.run(
        [sys.executable, "-m", "services.cli.main", "inspect", str(recording), "--json"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert result.returncode == 0, result.stdout + result.stderr
    summary = json.loads(result.stdout)
    topics = {c["topic"] for c in summary["channels"]}
    assert "refplan/default/kb/state" in topics, "both kb processes published their state"
    assert "refplan/default/log/kb" in topics
    # The restarted kb resumed from its journal in the run's folder.
    assert (up.recordings / recording.stem / "kb" / "journal.jsonl").exists()
