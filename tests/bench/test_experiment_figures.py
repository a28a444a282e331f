"""When the simulation applied each disturbance, as the experiment figures reconstruct it
from its record (services/bench/experiment_figures.py): the same trigger rule the
simulation applies, each disturbance once, never before it was armed."""

from __future__ import annotations

from schemas.disturb import AtStep, Disturbance, MoveObject, OnSkill
from schemas.sim import SimInput
from schemas.skills import SkillEvent, SkillStatus
from services.bench.experiment_figures import Timeline, applied_disturbances

DT_NS = 10_000_000  # 0.01 s
ARGS = ("omnirob", "cup1", "shelf-left")


def armed(seq: int, step: int, name: str, when: AtStep | OnSkill | None) -> SimInput:
    change = MoveObject(object="cup1", to="shelf-right")
    return SimInput(
        stamp_ns=step * DT_NS,
        step=step,
        seq=seq,
        disturbance=Disturbance(disturbance_id=name, change=change, when=when),
    )


def skill(step: int, action: str, args: tuple[str, ...], status: SkillStatus) -> SkillEvent:
    return SkillEvent(
        stamp_ns=step * DT_NS, skill_id=f"s{step}", status=status, step=step, action=action,
        args=args,
    )  # fmt: skip


def test_each_trigger_kind_fires_when_the_simulation_applies_it() -> None:
    line = Timeline(
        armed=[
            armed(0, 0, "on-grasp", OnSkill(action="grasp", args=ARGS)),
            armed(1, 0, "at-step", AtStep(step=700)),
            armed(2, 120, "now", None),
            armed(3, 0, "on-any-drop", OnSkill(action="drop", status=SkillStatus.SUCCEEDED)),
        ],
        skill_events=[
            skill(300, "grasp", ("omnirob", "cup1", "shelf-right"), SkillStatus.STARTED),
            skill(350, "grasp", ARGS, SkillStatus.SUCCEEDED),  # not the status it waits for
            skill(400, "grasp", ARGS, SkillStatus.STARTED),
            skill(900, "grasp", ARGS, SkillStatus.STARTED),  # fired once only
            skill(950, "drop", ("omnirob", "cup1", "dining-table"), SkillStatus.SUCCEEDED),
        ],
        dt_ns=DT_NS,
    )
    assert applied_disturbances(line) == [
        ("now", 120 * DT_NS),
        ("on-grasp", 400 * DT_NS),
        ("at-step", 700 * DT_NS),
        ("on-any-drop", 950 * DT_NS),
    ]


def test_a_skill_event_before_the_disturbance_was_armed_does_not_fire_it() -> None:
    line = Timeline(
        armed=[armed(0, 500, "late", OnSkill(action="grasp", args=ARGS))],
        skill_events=[
            skill(400, "grasp", ARGS, SkillStatus.STARTED),
            skill(800, "grasp", ARGS, SkillStatus.STARTED),
        ],
        dt_ns=DT_NS,
    )
    assert applied_disturbances(line) == [("late", 800 * DT_NS)]


def test_a_disturbance_whose_trigger_never_came_was_not_applied() -> None:
    line = Timeline(
        armed=[armed(0, 0, "never", OnSkill(action="pour"))],
        skill_events=[skill(10, "grasp", ARGS, SkillStatus.STARTED)],
        dt_ns=DT_NS,
    )
    assert applied_disturbances(line) == []
