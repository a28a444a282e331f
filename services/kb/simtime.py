"""The sim time the kb knows, and how far an input may claim to be ahead of it.

The robot owns time: its clock ticks and its skill events (`sim/**`, which only the robot
may publish) move the kb's time forward, never back. Every other input (updates,
observations) carries a stamp too, but a single one of them must not set the kb's time for
the rest of the run: an input stamped more than `max_lead_ns` ahead of the time the kb
knows is refused (`FutureStamp`); an accepted one moves time forward to its stamp. The
lead allows for an update sent at a step whose clock tick has not reached the kb yet, and
for a replay that feeds skill events but no clock.
"""

from __future__ import annotations

from dataclasses import dataclass

from services.kb.errors import FutureStamp

NS_PER_S = 1_000_000_000
DEFAULT_MAX_LEAD_NS = 60 * NS_PER_S


@dataclass
class SimTime:
    stamp_ns: int = 0  # the latest sim time the kb accepted
    max_lead_ns: int = DEFAULT_MAX_LEAD_NS

    def follow(self, stamp_ns: int) -> None:
        """Take the time of the robot (clock, skill events): forward only."""
        self.stamp_ns = max(self.stamp_ns, stamp_ns)

    def check(self, stamp_ns: int, what: str) -> int:
        """The time after accepting an input stamped `stamp_ns`; raises FutureStamp if the
        stamp lies too far ahead. Changes nothing (see `follow`)."""
        if stamp_ns > self.stamp_ns + self.max_lead_ns:
            raise FutureStamp(
                f"{what}: stamp_ns {stamp_ns} lies {stamp_ns - self.stamp_ns} ns ahead of the "
                f"sim time the kb knows ({self.stamp_ns} ns); at most {self.max_lead_ns} ns "
                "are allowed"
            )
        return max(self.stamp_ns, stamp_ns)
