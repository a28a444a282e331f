"""Fast Downward's processes: capped, in a group of their own, ended with their run.

The long task (tests/planner/long_search.py) searches for minutes unless stopped."""

from __future__ import annotations

import math
import re
import signal
import threading
from collections.abc import Iterator

import psutil
import pytest

from services.pddl import Atom, PlanOutcome, compile_task, fast_downward, load_domain, parse_problem
from services.pddl.fast_downward import (
    MAX_TIME_LIMIT_S,
    FastDownward,
    LimitError,
    PlanResult,
    check_limits,
)
from services.scenarios import household
from tests.planner import long_search
from tests.support.waiting import wait_for

pytestmark = pytest.mark.integration

STOPPED_WITHIN_S = 5.0


class Background:
    """A run of the long task in a thread, optionally with stop signals blocked (as the
    threads of a service have them)."""

    def __init__(self, runner: FastDownward, *, block_stop_signals: bool = False) -> None:
        self.runner = runner
        self.result: PlanResult | None = None
        self._block = block_stop_signals
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        if self._block:
            signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGTERM, signal.SIGINT})
        self.result = self.runner.run(long_search.task(), time_limit_s=600)

    def group_when_searching(self) -> int:
        group: int = wait_for(lambda: self.runner.running, 60, "a Fast Downward run")[0]
        wait_for(lambda: long_search.searching(group), 120, "the search to start")
        return group

    def join(self, timeout_s: float) -> PlanResult:
        self._thread.join(timeout_s)
        assert self.result is not None, f"the run did not end within {timeout_s:g} s"
        return self.result


@pytest.fixture
def runner() -> Iterator[FastDownward]:
    running = FastDownward()
    yield running
    running.stop()  # a failed test leaves no search behind


def assert_gone(members: list[psutil.Process]) -> None:
    assert members, "the group had processes"
    _gone, alive = psutil.wait_procs(members, timeout=STOPPED_WITHIN_S)
    assert not long_search.alive(alive), f"still running: {alive}"


@pytest.mark.slow
def test_stop_ends_the_whole_group_mid_search(runner: FastDownward) -> None:
    run = Background(runner)
    group = run.group_when_searching()
    members = long_search.group_members(group)
    runner.stop()
    result = run.join(STOPPED_WITHIN_S)
    assert result.outcome is PlanOutcome.ERROR and "stopped" in result.reason
    assert_gone(members)
    assert runner.run(long_search.task()).outcome is PlanOutcome.ERROR, "refused after stop"


@pytest.mark.slow
def test_sigterm_ends_the_group_though_the_caller_blocks_it(runner: FastDownward) -> None:
    """Spawned from a thread that blocks SIGTERM, as service threads do: the block must
    not reach Fast Downward, and the leader passes the signal to the whole group."""
    run = Background(runner, block_stop_signals=True)
    group = run.group_when_searching()
    members = long_search.group_members(group)
    psutil.Process(group).send_signal(signal.SIGTERM)
    result = run.join(STOPPED_WITHIN_S)
    assert result.outcome is PlanOutcome.ERROR and "SIGKILL" in result.reason
    assert_gone(members)


@pytest.mark.slow
def test_a_run_past_its_wall_deadline_is_a_timeout(
    runner: FastDownward, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(fast_downward, "wall_deadline_s", lambda _limit: 3.0)
    seen: list[psutil.Process] = []

    def watch() -> None:
        group: int = wait_for(lambda: runner.running, 30, "a Fast Downward run")[0]
        seen.extend(wait_for(lambda: long_search.group_members(group), 30, "its processes"))

    watcher = threading.Thread(target=watch, daemon=True)
    watcher.start()
    result = runner.run(long_search.task(), time_limit_s=600)
    watcher.join(30)
    assert result.outcome is PlanOutcome.TIMEOUT and "wall-clock" in result.reason
    assert_gone(seen)


@pytest.mark.slow
def test_the_memory_cap_holds(runner: FastDownward) -> None:
    """60 objects need more than 256 MiB to ground; the translator runs out."""
    domain = load_domain(long_search.DOMAIN)
    world = parse_problem(household.generate(60, 0).to_pddl(), domain, "<60 objects>")
    task = compile_task(domain, world, goal=Atom("arm-empty", (household.ROBOT,)))
    result = runner.run(task, time_limit_s=120, memory_limit_mb=256)
    assert (result.outcome, result.exit_code) == (PlanOutcome.OUT_OF_MEMORY, 20), result
    assert "out of memory" in result.reason


@pytest.mark.parametrize("time_limit_s", [1e300, -1.0, 0.0, math.nan, math.inf])
def test_time_limits_out_of_range_are_refused(time_limit_s: float) -> None:
    expected = f"time limit {time_limit_s!r} s is out of range: allowed 0 < s <= "
    with pytest.raises(LimitError, match=re.escape(f"{expected}{MAX_TIME_LIMIT_S:g}")):
        check_limits(time_limit_s, 1024)


@pytest.mark.parametrize("memory_limit_mb", [0, -1, 10**12])
def test_memory_limits_out_of_range_are_refused(memory_limit_mb: int) -> None:
    with pytest.raises(LimitError, match=f"memory limit {memory_limit_mb} MiB .* 256 to"):
        check_limits(30.0, memory_limit_mb)
