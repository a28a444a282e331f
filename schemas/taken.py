"""What a decision service took in that no other recorded message places.

A published input is recorded as it passes the recorder, a served request as the server's
exchange (`rpc/<service>`); but the answer to a request a service asked, a liveliness token
it watches, and what it resumed from its own files after a restart reach it where nothing
records them. A service publishes each such input on `inputs/<service>` as it takes it,
with `stamp_ns` (its sim time then: the latest stamp of the inputs it had taken) and
`revision` (the kb revision it had), so decision replay can give it the same input at the
same place: after everything it had seen, before anything stamped later.
"""

from __future__ import annotations

from typing import Any

import msgspec

from schemas.base import Message, Topic


class ReplyTaken(msgspec.Struct, frozen=True, kw_only=True, tag=True):
    """The answer to a request the service asked on `key` (`request` as sent, JSON)."""

    key: str
    request: Any = None
    ok: bool = True


class TokenSeen(msgspec.Struct, frozen=True, kw_only=True, tag=True):
    """A watched liveliness token (`key`) went away or came back."""

    key: str
    alive: bool


class Started(msgspec.Struct, frozen=True, kw_only=True, tag=True):
    """The service process started taking inputs; `resumed` is what it took up from its
    own files (as JSON; None: nothing), `attempt` how many processes of it ran before
    in this run as far as it knows."""

    resumed: Any = None
    attempt: int = 0


TakenChange = ReplyTaken | TokenSeen | Started


class TakenInput(Message, frozen=True, kw_only=True):
    service: str
    input: TakenChange
    revision: int = -1  # the kb revision the service had (-1: none)


TAKEN_INPUTS: Topic[TakenInput, None] = Topic(
    "inputs/*",
    TakenInput,
    doc="inputs a service took that no other recorded message places, one key per service",
)
