"""For the kb's clients: a mirror of its world state, kept in step by the deltas.

Rule: deltas apply in revision order. A delta already applied (because the client's own
update reply carried it, or it is older) is skipped; a gap (a delta was missed) makes
the mirror fetch the whole state from the kb.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

from schemas.world import KB_QUERY, StateQuery, WorldDelta
from services.pddl import Fact, State
from services.runtime.bus import Bus, RequestError
from services.world.facts import state_of

log = logging.getLogger("refplan.world.mirror")


@dataclass
class WorldMirror:
    bus: Bus
    state: State
    revision: int = -1  # nothing known from the kb yet

    def fetch(self, timeout_s: float = 2.0) -> bool:
        """Take the kb's whole state; False (and unchanged) if the kb did not answer."""
        try:
            world = self.bus.request(KB_QUERY, StateQuery(), timeout_s=timeout_s)
        except RequestError as error:
            log.info("kb not reachable: %s", error.reply.detail)
            return False
        self.state, self.revision = state_of(world), world.revision
        return True

    def apply(self, delta: WorldDelta) -> bool:
        """Bring the mirror up to `delta`; True if the state moved."""
        if delta.revision <= self.revision:
            return False
        if delta.revision == self.revision + 1:
            self.state = self.state.apply(
                [Fact(f.predicate, tuple(f.args)) for f in delta.added],
                [Fact(f.predicate, tuple(f.args)) for f in delta.removed],
            )
            self.revision = delta.revision
            return True
        return self.fetch()
