"""The robot's memory in the run's folder, so a restarted robot resumes the run.

`<run dir>/<robot>/journal.jsonl` holds one record per line, appended and flushed to disk:
- `ClockLease(step)`: the clock may run up to `step`; a restarted robot starts there, so
  sim time never goes backwards in the recording (it jumps ahead by less than one lease);
- `DisturbanceArmed`: a disturbance received on `sim/disturb` (the script's own are read
  again from the script);
- `DisturbanceFired(disturbance_id)`: the kb took its change; never fired again (one
  fired just before a crash may fire twice, never not at all);
- `SkillCalled(action)`: a call accepted, so the N-th call of an action stays the N-th
  (injected failures are numbered so);
- `InputTaken(input)`: an input the simulation took, with its step (it re-simulates
  them after a restart; the symbolic robot writes none).
The running skill is not resumed: a restarted robot knows no skill of its predecessor
(the executor learns of the restart from the health token). A last line cut short by a
crash is dropped (what it recorded was never published).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from pathlib import Path

import msgspec

from schemas.disturb import Disturbance
from schemas.sim import SimInput
from services.runtime.durable import append_line, drop_torn_tail

log = logging.getLogger("refplan.skills.journal")

LEASE_STEPS = 200


class ClockLease(msgspec.Struct, frozen=True, kw_only=True, tag=True):
    step: int


class DisturbanceArmed(msgspec.Struct, frozen=True, kw_only=True, tag=True):
    disturbance: Disturbance


class DisturbanceFired(msgspec.Struct, frozen=True, kw_only=True, tag=True):
    disturbance_id: str
    step: int


class SkillCalled(msgspec.Struct, frozen=True, kw_only=True, tag=True):
    skill_id: str
    action: str
    step: int


class InputTaken(msgspec.Struct, frozen=True, kw_only=True, tag=True):
    input: SimInput


Record = ClockLease | DisturbanceArmed | DisturbanceFired | SkillCalled | InputTaken

_decoder = msgspec.json.Decoder(Record)
_encoder = msgspec.json.Encoder()


@dataclass
class RobotMemory:
    """What a restarted robot takes up: where its clock may start, what it armed and
    fired, how often each action was called."""

    step: int = 0
    armed: list[Disturbance] = field(default_factory=list)
    fired: set[str] = field(default_factory=set)
    calls: dict[str, int] = field(default_factory=dict)
    inputs: list[SimInput] = field(default_factory=list)


class RobotJournal:
    def __init__(self, folder: Path, lease_steps: int = LEASE_STEPS) -> None:
        self.lease_steps = lease_steps
        folder.mkdir(parents=True, exist_ok=True)
        self.path = folder / "journal.jsonl"
        drop_torn_tail(self.path)
        self.leased_until = -1
        self._file = self.path.open("ab")

    def load(self) -> RobotMemory:
        memory = RobotMemory()
        if not self.path.exists():
            return memory
        for number, line in enumerate(self.path.read_bytes().splitlines(), 1):
            try:
                record = _decoder.decode(line)
            except msgspec.DecodeError:
                log.warning("%s:%d: skipping an undecodable line", self.path, number)
                continue
            match record:
                case ClockLease(step=step):
                    memory.step = max(memory.step, step)
                case DisturbanceArmed(disturbance=disturbance):
                    memory.armed.append(disturbance)
                case DisturbanceFired(disturbance_id=name):
                    memory.fired.add(name)
                case SkillCalled(action=action):
                    memory.calls[action] = memory.calls.get(action, 0) + 1
                case InputTaken(input=taken):
                    memory.inputs.append(taken)
        self.leased_until = memory.step
        return memory

    def lease(self, step: int) -> None:
        """Make sure the clock may publish `step`: extend the lease first if needed."""
        if step > self.leased_until:
            self.leased_until = step + self.lease_steps
            self.append(ClockLease(step=self.leased_until))

    def append(self, record: Record) -> None:
        append_line(self._file, _encoder.encode(record))

    def close(self) -> None:
        self._file.close()
