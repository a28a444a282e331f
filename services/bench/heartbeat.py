"""Child processes of the benchmarks, with a heartbeat on the progress line.

A benchmark child can run for minutes (Fast Downward grounding a large world) with
nothing to say; :func:`run_child` reports the elapsed wall-clock time every
``every_s`` seconds while it waits, so the user sees it is working and for how long.
"""

from __future__ import annotations

import subprocess
import time
from collections.abc import Callable, Sequence

Progress = Callable[[str], None]
HEARTBEAT_S = 10.0


def run_child(
    command: Sequence[str],
    what: str,
    progress: Progress,
    timeout_s: float | None = None,
    every_s: float | None = None,
) -> subprocess.CompletedProcess[str]:
    """Run ``command`` to its end, capturing its text output; call ``progress`` with
    ``"<what>: <n> s elapsed"`` every ``every_s`` seconds (default ``HEARTBEAT_S``)
    meanwhile. Past ``timeout_s`` the child is killed and ``subprocess.TimeoutExpired``
    raised."""
    every_s = HEARTBEAT_S if every_s is None else every_s
    started = time.monotonic()
    with subprocess.Popen(
        command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    ) as child:
        while True:
            elapsed = time.monotonic() - started
            wait_s = every_s
            if timeout_s is not None:
                if elapsed >= timeout_s:
                    child.kill()
                    child.communicate()
                    raise subprocess.TimeoutExpired(list(command), timeout_s)
                wait_s = min(every_s, timeout_s - elapsed)
            try:
                out, err = child.communicate(timeout=wait_s)
            except subprocess.TimeoutExpired:
                # communicate() keeps what it read so far for the next call.
                progress(f"{what}: {time.monotonic() - started:.1f} s elapsed")
                continue
            return subprocess.CompletedProcess(list(command), child.returncode, out, err)
