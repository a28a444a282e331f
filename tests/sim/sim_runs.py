"""Runs of the SAPIEN stack for re-simulation tests, and the one that makes the committed
fixture (`python -m tests.sim.sim_runs` rewrites
recordings/fixtures/fetch-cup-sim-disturbed.mcap with the code of this checkout)."""

from __future__ import annotations

import shutil
import signal
import subprocess
import sys
import tempfile
from pathlib import Path

from services.supervisor.stack import load_stack
from tests.support.sim_stack import sim_stack
from tests.support.up import Up
from tests.support.waiting import wait_for

REPO = Path(__file__).resolve().parents[2]
FIXTURE = REPO / "recordings" / "fixtures" / "fetch-cup-sim-disturbed.mcap"
GOAL = "(= (position cup1) dining-table)"


def run_goal(
    tmp_path: Path, cameras: str, script: str = ""
) -> tuple[subprocess.CompletedProcess[str], Path, Up]:
    """The shipped SAPIEN stack at --rate max rendering `cameras` (disturbed by `script`
    instead of its own, if given), the README's goal command, the stack stopped: the
    command's outcome and the run's recording."""
    stack = sim_stack(tmp_path, cameras=cameras, script=script)
    up = Up(tmp_path, stack, services=len(load_stack(stack).services))
    try:
        wait_for(up.all_ready, 120, "the stack's services ready")
        goal = subprocess.run(
            [sys.executable, "-m", "services.cli.main", "goal", "--port", str(up.port), GOAL],
            capture_output=True,
            text=True,
            timeout=240,
        )
        up.process.send_signal(signal.SIGTERM)
        up.process.wait(30)
    except BaseException:
        print(up.output(), file=sys.stderr)
        raise
    finally:
        up.close()
    (recording,) = up.recordings.glob("*.mcap")
    return goal, recording, up


def record_fixture(out: Path = FIXTURE) -> None:
    """The paper's disturbed fetch-cup goal on the SAPIEN stack, with the pantry camera
    rendering: the kb learns where the person put the cup only from its frames (through
    perception), so the recording holds the observations decision replay feeds the kb.
    The kitchen camera stays off (it only confirms the drop), so the file stays small
    enough to commit."""
    with tempfile.TemporaryDirectory(dir=REPO / "recordings", prefix=".fixture-") as tmp:
        goal, recording, _ = run_goal(Path(tmp), cameras="pantry")
        assert goal.returncode == 0, goal.stdout + goal.stderr
        shutil.copyfile(recording, out)
    print(f"wrote {out} ({out.stat().st_size} bytes)", file=sys.stderr)


if __name__ == "__main__":
    record_fixture(Path(sys.argv[1]) if len(sys.argv) > 1 else FIXTURE)
