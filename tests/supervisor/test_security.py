"""The authenticated, authorised bus of `refplan up`, against intruders and rogue services.

The foundation stack (recorder, kb) runs under `refplan up`; clients log in with the
run's credentials or none. Rules under test (services/supervisor/access.py): nobody gets
in without credentials; only the kb publishes `kb/delta` and answers `kb/query`; only the
robot applies `kb/update`; the planner's key cannot be served by anyone else."""

from __future__ import annotations

import json
import stat
import threading
from collections.abc import Iterator
from pathlib import Path

import pytest
import zenoh

from schemas.errors import ErrorCode
from schemas.plans import PLANNER_PLAN
from schemas.rpc import RPC_EXCHANGE, Exchange
from schemas.world import (
    KB_DELTA,
    KB_QUERY,
    KB_UPDATE,
    DeltaCause,
    Fact,
    StateQuery,
    StateUpdate,
    WorldDelta,
    WorldState,
)
from services.runtime.bus import RequestError
from services.runtime.config import endpoint, zenoh_config_json
from tests.support.up import Up
from tests.support.waiting import wait_for

pytestmark = pytest.mark.integration

REPO = Path(__file__).resolve().parents[2]
FOUNDATION = REPO / "deploy" / "stacks" / "foundation.toml"
FORGED = WorldDelta(
    revision=99,
    added=(Fact(predicate="position", args=("cup1", "dining-table")),),
    cause=DeltaCause.UPDATE,
    source="skills",
)


@pytest.fixture(scope="module")
def up(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Up]:
    running = Up(tmp_path_factory.mktemp("secure"), FOUNDATION, services=2)
    try:
        wait_for(running.all_ready, 60, "recorder and kb ready")
    except AssertionError:
        running.close()
        raise AssertionError(running.output()) from None
    yield running
    running.close()


def open_session(port: int, mode: str, user: str | None = None, password: str = "") -> None:
    auth = {"auth": {"usrpwd": {"user": user, "password": password}}} if user else None
    config = zenoh_config_json(
        mode=mode, connect=[endpoint(port)], connect_timeout_ms=1500, auth=auth
    )
    if mode == "peer":  # a peer does not wait for its connections unless told to
        parsed = json.loads(config)
        parsed["connect"]["timeout_ms"] = 1500
        parsed["connect"]["exit_on_failure"] = True
        config = json.dumps(parsed)
    zenoh.open(zenoh.Config.from_json5(config)).close()  # type: ignore[no-untyped-call]


@pytest.mark.parametrize("mode", ["client", "peer"])
def test_a_session_without_the_runs_credentials_is_refused(up: Up, mode: str) -> None:
    for user, password in [(None, ""), ("cli", "not-the-password"), ("intruder", "x")]:
        with pytest.raises(zenoh.ZError):
            open_session(up.port, mode, user, password)
    cli = json.loads(Path(up.info().cli_credentials).read_text())
    open_session(up.port, "client", cli["user"], cli["password"])  # the control


def test_credentials_are_private_to_the_user_who_started_the_run(up: Up) -> None:
    run_dir = Path(up.info().run_dir)
    folder = run_dir / "credentials"
    assert stat.S_IMODE(run_dir.stat().st_mode) == 0o700
    assert stat.S_IMODE(folder.stat().st_mode) == 0o700
    names = sorted(p.name for p in folder.iterdir())
    assert names == ["cli.json", "kb.json", "recorder.json", "users.txt"]
    for path in folder.iterdir():
        assert stat.S_IMODE(path.stat().st_mode) == 0o600, path
    assert stat.S_IMODE(up.stack_info.stat().st_mode) == 0o600


def test_a_forged_kb_delta_reaches_nobody(up: Up) -> None:
    """The recorder's credentials publishing on kb/delta: dropped at the router. The same
    session's own `rpc/recorder` (its right) gets through, so the path itself works."""
    seen: list[str] = []
    got_control = threading.Event()

    def on_any(key: str, payload: bytes) -> None:
        seen.append(key)
        if key.endswith("rpc/recorder"):
            got_control.set()

    with up.client() as observer, up.client(user="recorder") as forger:
        observer.subscribe_raw(observer.key(KB_DELTA), on_any)
        observer.subscribe_raw(observer.key(RPC_EXCHANGE, "recorder"), on_any)
        control = Exchange(service="recorder", key="k", ok=True)

        def delivered() -> bool:
            forger.publish(KB_DELTA, FORGED)
            forger.publish(RPC_EXCHANGE, control, "recorder")
            return got_control.wait(0.2)

        wait_for(delivered, 10, "the forger's own rpc record to arrive")
        for _ in range(20):
            forger.publish(KB_DELTA, FORGED)
        # One more allowed message after the forgeries: once it arrived, so would they.
        got_control.clear()
        forger.publish(RPC_EXCHANGE, control, "recorder")
        assert got_control.wait(5)
    assert not [key for key in seen if key.endswith("kb/delta")], seen


def test_a_rogue_queryable_never_answers_and_updates_need_the_robots_rights(up: Up) -> None:
    """A service declaring kb/query or planner/plan is denied: every kb/query is answered by
    the kb, planner/plan by nobody. kb/update from the CLI or the recorder is never served."""
    with up.client(user="recorder") as rogue, up.client() as cli:
        rogue.serve_raw(rogue.key(KB_QUERY), lambda key, payload: (True, b'"rogue"'))
        rogue.serve_raw(rogue.key(PLANNER_PLAN), lambda key, payload: (True, b'"rogue"'))
        for _ in range(30):
            assert isinstance(cli.request(KB_QUERY, StateQuery(), timeout_s=5), WorldState)
        assert cli.request_raw(cli.key(PLANNER_PLAN), b"{}", 1.0) is None, "no rogue reply"
        before = cli.request(KB_QUERY, StateQuery(), timeout_s=5).revision
        move = StateUpdate(add=(Fact(predicate="position", args=("cup1", "dining-table")),))
        for writer in (cli, rogue):
            with pytest.raises(RequestError) as refused:
                writer.request(KB_UPDATE, move, timeout_s=1)
            assert refused.value.code in (ErrorCode.UNAVAILABLE, ErrorCode.TIMEOUT)
        assert cli.request(KB_QUERY, StateQuery(), timeout_s=5).revision == before


def test_the_cli_reads_what_a_user_needs(up: Up) -> None:
    """The command line may query the kb and the supervisor and watch the deltas."""
    result = up.cli("state", "--predicate", "position", "--json", "--timeout", "5")
    assert result.returncode == 0, result.stderr
    assert "cup1" in result.stdout
    status = up.cli("status", "--timeout", "5")
    assert status.returncode == 0 and up.info().run_id in status.stdout, status.stderr


def test_a_restarted_recorder_still_fetches_the_publishers_history(up: Up) -> None:
    """Publishers' caches live under `<key>/@adv/...`, which the rules name explicitly:
    a second recorder session (as after a restart) gets the kb's state from its cache."""
    from services.recorder.capture import capture

    got: list[tuple[str, object]] = []
    with up.client(user="recorder") as recorder:
        declared = capture(recorder, "refplan/default/**", lambda k, p, o: got.append((k, o)))
        try:
            wait_for(
                lambda: any(k.endswith("kb/state") and o is not None for k, o in got),
                10,
                "the kb's state from its publisher's cache",
            )
        finally:
            declared.undeclare()
