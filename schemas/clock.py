"""Simulation time: `sim` owns the clock; everyone else reads it from here."""

from __future__ import annotations

from schemas.base import Message, Topic


class Clock(Message, frozen=True, kw_only=True):
    """Published by `sim` after each published step; `stamp_ns == step * dt_ns`."""

    step: int
    dt_ns: int


CLOCK: Topic[Clock, None] = Topic("sim/clock", Clock, doc="step counter and sim time")
