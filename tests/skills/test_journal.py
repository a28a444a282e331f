"""The robot's journal: a restarted robot's clock starts at or after every step its
predecessor published, and what it fired stays consumed."""

from __future__ import annotations

from pathlib import Path

from schemas.disturb import AtStep, Disturbance, MoveObject, OnSkill
from services.skills.symbolic import SymbolicRobot
from services.world.robot_journal import (
    DisturbanceArmed,
    DisturbanceFired,
    RobotJournal,
    RobotMemory,
    SkillCalled,
)
from tests.executor.loop import FETCH

SCRIPTED = Disturbance(
    disturbance_id="scripted",
    change=MoveObject(object="cup1", to="shelf-right"),
    when=OnSkill(action="grasp"),
)
ARMED = Disturbance(
    disturbance_id="armed", change=MoveObject(object="cup1", to="pantry"), when=AtStep(step=900)
)


def memory_of(folder: Path, lease_steps: int = 10) -> RobotMemory:
    journal = RobotJournal(folder, lease_steps)
    try:
        return journal.load()
    finally:
        journal.close()


def test_a_restarted_robot_resumes_after_every_published_step(tmp_path: Path) -> None:
    journal = RobotJournal(tmp_path, lease_steps=10)
    for step in range(1, 26):  # the robot published steps 1..25, leasing as it went
        journal.lease(step)
    journal.close()
    robot = SymbolicRobot(FETCH, {"*": 2})
    robot.resume(memory_of(tmp_path))
    assert 25 <= robot.step <= 25 + 10


def test_fired_disturbances_stay_consumed_and_armed_ones_are_rearmed(tmp_path: Path) -> None:
    journal = RobotJournal(tmp_path)
    journal.append(DisturbanceArmed(disturbance=ARMED))
    journal.append(SkillCalled(skill_id="g/1", action="grasp", step=3))
    journal.append(DisturbanceFired(disturbance_id="scripted", step=3))
    journal.close()
    robot = SymbolicRobot(FETCH, {"*": 2}, failures={"grasp": {2}})
    robot.disturb(SCRIPTED)  # the script is read again at start-up
    robot.resume(memory_of(tmp_path))
    assert [d.disturbance_id for d in robot.pending] == ["armed"]
    assert robot.calls == {"grasp": 1}, "the next grasp is the second (injected failure)"


def test_a_line_cut_short_by_a_crash_is_dropped(tmp_path: Path) -> None:
    journal = RobotJournal(tmp_path)
    journal.lease(1)
    journal.close()
    with (tmp_path / "journal.jsonl").open("ab") as file:
        file.write(b'{"type": "DisturbanceFired", "disturb')
    reopened = RobotJournal(tmp_path)
    memory = reopened.load()
    assert memory.fired == set() and memory.step > 1
    reopened.append(DisturbanceFired(disturbance_id="x", step=2))
    reopened.close()
    assert memory_of(tmp_path).fired == {"x"}
