"""Stack files: validation errors name the file and the value; start order is stable."""

from __future__ import annotations

from pathlib import Path

import pytest

from services.runtime.config import ConfigError
from services.supervisor.stack import expand, load_stack, start_order

REPO = Path(__file__).resolve().parents[2]


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "stack.toml"
    path.write_text(text)
    return path


def test_start_order_follows_dependencies_and_keeps_file_order_otherwise(tmp_path: Path) -> None:
    stack = load_stack(
        write(
            tmp_path,
            """
name = "s"
[[services]]
name = "executor"
command = ["x"]
after = ["planner", "kb"]
[[services]]
name = "kb"
command = ["x"]
after = ["recorder"]
[[services]]
name = "recorder"
command = ["x"]
[[services]]
name = "planner"
command = ["x"]
""",
        )
    )
    assert [s.name for s in start_order(stack)] == ["recorder", "kb", "planner", "executor"]


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (
            'name = "s"\n[[services]]\nname = "a"\ncommand = ["x"]\nafter = ["b"]\n',
            "runs after unknown service 'b'",
        ),
        (
            'name = "s"\n[[services]]\nname = "a"\ncommand = ["x"]\nafter = ["b"]\n'
            '[[services]]\nname = "b"\ncommand = ["x"]\nafter = ["a"]\n',
            "dependency cycle a -> b -> a",
        ),
        (
            'name = "s"\n[[services]]\nname = "a"\ncommand = ["x"]\n[[services]]\nname = "a"\ncommand = ["y"]\n',
            "service 'a' is defined 2 times",
        ),
        (
            'name = "s"\n[[services]]\nname = "a"\ncommand = ["x"]\nrestart_policy = "always"\n',
            "unknown field `restart_policy`",
        ),
        ('name = "s"\n[[services]]\nname = "a"\ncommand = []\n', "empty command"),
        ('name = "s"\n[[services]\n', "stack.toml"),
    ],
)
def test_invalid_stacks_are_rejected_with_file_and_value(
    tmp_path: Path, text: str, message: str
) -> None:
    with pytest.raises(ConfigError) as error:
        load_stack(write(tmp_path, text))
    assert message in str(error.value)
    assert str(tmp_path / "stack.toml") in str(error.value)


def test_unknown_placeholder_is_named() -> None:
    assert expand(["{python}", "-m", "x"], {"python": "py"}) == ["py", "-m", "x"]
    with pytest.raises(ConfigError, match=r"unknown placeholder \{pyhton\}"):
        expand(["{pyhton}"], {"python": "py"})


@pytest.mark.parametrize(
    "path", sorted((REPO / "deploy" / "stacks").glob("*.toml")), ids=lambda p: p.name
)
def test_shipped_stacks_are_valid(path: Path) -> None:
    load_stack(path)


def test_a_dumped_stack_reads_back_as_the_same_stack(tmp_path: Path) -> None:
    from services.supervisor.stack import dump_stack, with_arguments

    shipped = load_stack(REPO / "deploy" / "stacks" / "closed-loop.toml")
    derived = with_arguments(shipped, {"skills": ["--step-period-s", "0.01"]})
    path = tmp_path / "derived.toml"
    path.write_text(dump_stack(derived))
    assert load_stack(path) == derived
    assert derived.services[-2].command[-2:] == ["--step-period-s", "0.01"]
    with pytest.raises(ConfigError, match="no service sim"):
        with_arguments(shipped, {"sim": []})
