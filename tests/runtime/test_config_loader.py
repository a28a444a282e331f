"""Every TOML the project reads goes through `load_toml`: unknown keys are refused at
every level, and errors name the file, the key and the bad value."""

from __future__ import annotations

from pathlib import Path

import msgspec
import pytest

from services.runtime.config import ConfigError, load_toml


class Inner(msgspec.Struct, forbid_unknown_fields=True):
    at_s: float = 0.0


class Outer(msgspec.Struct, forbid_unknown_fields=True):
    name: str
    events: list[Inner] = []


class Open(msgspec.Struct):
    name: str


class HalfOpen(msgspec.Struct, forbid_unknown_fields=True):
    inner: Open


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "c.toml"
    path.write_text(text, encoding="utf-8")
    return path


def test_a_misspelled_inner_key_is_refused_with_file_key_and_path(tmp_path: Path) -> None:
    path = write(tmp_path, 'name = "x"\n[[events]]\nwhne = 3\n')
    with pytest.raises(
        ConfigError, match=r"unknown field `whne` - at `\$\.events\[0\]\.whne` \(value: 3\)"
    ) as info:
        load_toml(path, Outer)
    assert str(path) in str(info.value)


def test_a_bad_value_is_quoted(tmp_path: Path) -> None:
    path = write(tmp_path, 'name = "x"\n[[events]]\nat_s = "soon"\n')
    with pytest.raises(ConfigError, match=r"at `\$\.events\[0\]\.at_s` \(value: 'soon'\)"):
        load_toml(path, Outer)


def test_named_tables_are_named_in_errors(tmp_path: Path) -> None:
    path = write(tmp_path, '[first]\nname = "x"\n[second]\nnmae = "y"\n')
    with pytest.raises(ConfigError, match=r"at `\$\.second\.nmae`"):
        load_toml(path, dict[str, Outer])


@pytest.mark.parametrize("config_type", [Open, HalfOpen, dict[str, Open]])
def test_a_config_type_that_accepts_unknown_keys_is_a_bug(
    tmp_path: Path, config_type: type
) -> None:
    with pytest.raises(TypeError, match="Open must forbid unknown fields"):
        load_toml(write(tmp_path, 'name = "x"\n'), config_type)


def test_unreadable_and_invalid_files_say_so(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="no such file"):
        load_toml(tmp_path / "missing.toml", Outer)
    with pytest.raises(ConfigError, match=r"c\.toml: .*line 1"):
        load_toml(write(tmp_path, "name = \n"), Outer)


class Tables(msgspec.Struct, forbid_unknown_fields=True):
    things: dict[str, Inner] = {}


def test_keys_of_tables_inside_a_config_are_named(tmp_path: Path) -> None:
    path = write(tmp_path, '[things.good]\nat_s = 1\n[things.bad]\nat_s = "x"\n')
    with pytest.raises(ConfigError, match=r"at `\$\.things\.bad\.at_s` \(value: 'x'\)") as info:
        load_toml(path, Tables)
    assert info.value.key == "$.things.bad.at_s" and info.value.file == str(path)
