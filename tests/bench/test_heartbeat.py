"""Benchmark children report their elapsed time while they run."""

from __future__ import annotations

import re
import subprocess
import sys

import pytest

from services.bench.heartbeat import run_child

pytestmark = pytest.mark.integration

# Prints, then works for about a second (CPU, not sleep), then prints again.
CHILD = (
    "import time, sys; print('begin', flush=True); print('err', file=sys.stderr);"
    "end = time.process_time() + 1.0\nwhile time.process_time() < end: pass\nprint('end')"
)


def test_elapsed_time_is_reported_and_no_output_is_lost() -> None:
    lines: list[str] = []
    done = run_child([sys.executable, "-c", CHILD], "busy child", lines.append, every_s=0.2)
    assert done.returncode == 0
    assert done.stdout == "begin\nend\n" and done.stderr == "err\n"
    assert len(lines) >= 2, lines
    assert all(re.fullmatch(r"busy child: \d+\.\d s elapsed", line) for line in lines), lines
    elapsed = [float(line.split()[2]) for line in lines]
    assert elapsed == sorted(elapsed)


def test_a_child_past_its_timeout_is_killed() -> None:
    with pytest.raises(subprocess.TimeoutExpired):
        run_child([sys.executable, "-c", CHILD], "busy child", lambda _line: None, 0.3, 0.1)
