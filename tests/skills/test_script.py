"""The disturbance script is a config: unknown keys and bad alternatives are refused at
load, naming the file, the key and the value; the wire's skill status is an enum."""

from __future__ import annotations

from pathlib import Path

import msgspec
import pytest

from schemas.disturb import Disturbance, MoveObject, OnSkill
from schemas.skills import SkillStatus
from services.runtime.codec import DecodeError, decode
from services.runtime.config import ConfigError
from services.world.disturbance_script import load_script

REPO = Path(__file__).resolve().parents[2]
SHIPPED = REPO / "domains" / "household" / "problems" / "fetch-cup.disturbances.toml"
GOLDEN = REPO / "tests" / "schemas" / "golden"

ENTRY = """
[[disturbances]]
disturbance_id = "d"
change = {{ type = "MoveObject", object = "cup1", to = "shelf-right" }}
{when}
"""


def script(tmp_path: Path, when: str) -> Path:
    path = tmp_path / "disturbances.toml"
    path.write_text(ENTRY.format(when=when))
    return path


def test_the_shipped_script_loads_as_the_papers_disturbance() -> None:
    (disturbance,) = load_script(SHIPPED)
    assert disturbance == Disturbance(
        disturbance_id="person-moves-cup",
        change=MoveObject(object="cup1", to="shelf-right"),
        when=OnSkill(
            action="grasp", args=("omnirob", "cup1", "shelf-left"), status=SkillStatus.STARTED
        ),
    )


@pytest.mark.parametrize(
    ("when", "key", "value"),
    [
        ('whne = { type = "OnSkill", action = "grasp" }', "`whne`", "(value: {'type': 'OnSkill'"),
        (
            'when = { type = "OnSkill", action = "grasp", status = "strated" }',
            "when.status",
            "'strated'",
        ),
        ('when = { type = "OnSkil", action = "grasp" }', "$.disturbances[0].when", "'OnSkil'"),
        ('when = { type = "OnSkill", action = "grasp", arg = ["cup1"] }', "when.arg", "['cup1']"),
        ('when = { type = "AtStep", step = "soon" }', "when.step", "'soon'"),
    ],
)
def test_a_misspelled_key_or_value_is_refused_naming_file_key_and_value(
    tmp_path: Path, when: str, key: str, value: str
) -> None:
    path = script(tmp_path, when)
    with pytest.raises(ConfigError) as caught:
        load_script(path)
    message = str(caught.value)
    assert message.startswith(f"{path}: ")
    assert key in message and value in message, message


def test_an_unknown_key_inside_a_change_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "d.toml"
    path.write_text(
        '[[disturbances]]\ndisturbance_id = "d"\n'
        'change = { type = "MoveObject", object = "cup1", too = "shelf-right" }\n'
    )
    with pytest.raises(ConfigError, match="unknown field `too`"):
        load_script(path)


def test_a_skill_status_on_the_wire_is_an_enum_and_the_first_form_still_decodes() -> None:
    first = decode((GOLDEN / "disturb.Disturbance.json").read_bytes(), Disturbance)
    assert first.when is not None
    later = decode((GOLDEN / "disturb.Disturbance~2.json").read_bytes(), Disturbance)
    assert isinstance(later.when, OnSkill) and later.when.status is SkillStatus.SUCCEEDED
    legacy = b'{"disturbance_id": "d", "change": {"type": "MoveObject", "object": "cup1"},'
    ok = decode(legacy + b' "when": {"type": "OnSkill", "action": "grasp"}}', Disturbance)
    assert isinstance(ok.when, OnSkill) and ok.when.status is SkillStatus.STARTED
    with pytest.raises(DecodeError, match="strated"):
        decode(
            legacy + b' "when": {"type": "OnSkill", "action": "grasp", "status": "strated"}}',
            Disturbance,
        )
    assert msgspec.json.decode(b'"started"', type=SkillStatus) is SkillStatus.STARTED
