"""Sessions of clients that went away: closed when their owner token disappears."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from schemas.errors import ErrorCode
from schemas.goals import GOALS_SESSION_OWNER, MenuChoose, MenuClose, MenuOpen
from services.goals.sessions import SessionTable
from services.runtime.bus import RequestError
from tests.goals_service.test_service import Rig


@pytest.fixture
def rig(table: SessionTable) -> Iterator[Rig]:
    rig = Rig(table)
    yield rig
    rig.close()


def test_a_session_closes_when_its_owner_token_goes(rig: Rig) -> None:
    token = rig.client.declare_token(rig.client.key(GOALS_SESSION_OWNER, "cli-1"))
    opened = rig.request(MenuOpen(session_id="cli-1"))
    rig.request(MenuOpen(session_id="unowned"))
    rig.request(MenuChoose(session_id="cli-1", entry="grasp"))
    for _ in range(3):
        rig.next_push()
    token.undeclare()  # what Zenoh does when the client process dies
    key, closed = rig.next_push()
    assert key == "refplan/default/goals/menu/cli-1" and closed.closed
    assert closed.title.startswith("grasp") and closed.session_id == opened.session_id
    assert rig.service.table.session_ids == ("unowned",), "sessions without a token stay"
    with pytest.raises(RequestError) as error:
        rig.request(MenuChoose(session_id="cli-1", entry="0"))
    assert error.value.code == ErrorCode.NOT_FOUND


def test_an_open_after_its_owner_went_is_refused(rig: Rig) -> None:
    rig.client.declare_token(rig.client.key(GOALS_SESSION_OWNER, "late")).undeclare()
    with pytest.raises(RequestError) as error:
        rig.request(MenuOpen(session_id="late"))
    assert error.value.code == ErrorCode.INVALID
    assert "session 'late': its client is gone" in error.value.reply.detail
    assert rig.service.table.session_ids == ()
    # A token of that id again (the client is back) lets it open.
    rig.client.declare_token(rig.client.key(GOALS_SESSION_OWNER, "late"))
    assert rig.request(MenuOpen(session_id="late")).session_id == "late"


def test_a_token_going_after_its_session_closed_changes_nothing(rig: Rig) -> None:
    token = rig.client.declare_token(rig.client.key(GOALS_SESSION_OWNER, "tidy"))
    rig.request(MenuOpen(session_id="tidy"))
    rig.request(MenuClose(session_id="tidy"))
    token.undeclare()
    rig.request(MenuOpen(session_id="after"))  # handled after the token's change
    assert [rig.next_push()[1].session_id for _ in range(3)] == ["tidy", "tidy", "after"]
    assert rig.pushed.empty() and rig.service.table.session_ids == ("after",)
