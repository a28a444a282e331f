"""The scene file format: the fetch-cup scene loads, and each kind of mistake is an error
naming the file, the key and the value."""

from __future__ import annotations

from pathlib import Path

import pytest

from services.runtime.config import ConfigError
from services.world.region_map import RegionMap
from services.world.scene import load_scene, region_map_of

REPO = Path(__file__).resolve().parents[2]
FETCH_CUP = REPO / "domains/household/scenes/fetch-cup.toml"


def variant(tmp_path: Path, old: str, new: str) -> Path:
    """The fetch-cup scene with one text replaced, written beside its PDDL files' paths."""
    text = FETCH_CUP.read_text()
    assert old in text, old
    text = text.replace(old, new, 1)
    text = text.replace('"../', f'"{FETCH_CUP.parent.parent}/')
    path = tmp_path / "scene.toml"
    path.write_text(text)
    return path


def test_fetch_cup_loads_with_its_problem() -> None:
    scene = load_scene(FETCH_CUP)
    assert scene.problem.name == "fetch-cup"
    assert {f.name for f in scene.spec.furniture} == {"shelf-left", "shelf-right", "dining-table"}
    assert scene.object("cup1").on == "shelf-left"
    assert [c.name for c in scene.spec.cameras] == ["pantry", "kitchen"]


def test_the_region_map_is_generated_from_the_scene() -> None:
    scene = load_scene(FETCH_CUP)
    region_map = region_map_of(scene)
    assert isinstance(region_map, RegionMap)
    assert [r.base for r in region_map.regions] == ["shelf-left", "shelf-right", "dining-table"]
    left = region_map.region_of("shelf-left")
    assert left is not None and left.min_m == scene.region("shelf-left").min_m
    cup = scene.object("cup1")
    assert region_map.entered((*cup.at_m, 0.76)) == left  # the cup starts well inside


@pytest.mark.parametrize(
    ("old", "new", "expected"),
    [
        (
            "mass_kg = 0.25",
            "mass_kg = 0.25\nmas_kg = 1.0",
            "unknown field `mas_kg` - at `$.objects[0].mas_kg` (value: 1.0)",
        ),
        (
            'name = "cup1"',
            'name = "cup9"',
            "`$.objects[0].name` = 'cup9': the problem fetch-cup has no such object",
        ),
        (
            'on = "shelf-left"',
            'on = "shelf-right"',
            "`$.objects[0].on` = 'shelf-right': the problem puts cup1 on shelf-left",
        ),
        (
            "region = { min_m = [-3.3, 0.3, 0.7], max_m = [-2.9, 1.1, 1.0] }\n",
            "",
            "`$.furniture[1].region` = None: furniture shelf-right has no region",
        ),
        (
            "region = { min_m = [2.1, -0.6, 0.72]",
            "region = { min_m = [2.1, -0.6, 0.70]",
            "`$.furniture[2].region.min_m` = (2.1, -0.6, 0.7): its floor (z) must be a top",
        ),
        (
            "dock = { x_m = 1.7",
            "dock = { x_m = -1.7",
            "`$.furniture[2].dock` = (-1.7, 0.0): not inside dining-table's room kitchen",
        ),
        (
            "at_m = [-3.0, -0.7]",
            "at_m = [-3.0, 0.7]",
            "`$.objects[0].at_m` = (-3.0, 0.7): outside shelf-left's region",
        ),
        ("marker = { id = 1,", "marker = { id = 587,", "`$.objects[0].marker.id` = 587"),
        ('rooms = ["pantry", "kitchen"]', 'rooms = ["pantry", "garden"]', "= 'garden': no such"),
        ("cx_px = 320.0", "cx_px = 700.0", "`$.cameras[0].cx_px` = (700.0, 240.0): outside"),
        ('problem = "../problems/fetch-cup.pddl"', 'problem = "nope.pddl"', "nope.pddl"),
    ],
)
def test_mistakes_name_file_key_and_value(
    tmp_path: Path, old: str, new: str, expected: str
) -> None:
    path = variant(tmp_path, old, new)
    with pytest.raises(ConfigError) as error:
        load_scene(path)
    assert str(error.value).startswith(str(path)), error.value
    assert expected in str(error.value)


def test_a_marker_id_used_twice_is_an_error(tmp_path: Path) -> None:
    text = FETCH_CUP.read_text()
    start = text.index("[[objects]]")
    end = text.index("[[cameras]]")
    second = text[start:end].replace('name = "cup1"', 'name = "cup2"')
    path = variant(tmp_path, "[[cameras]]", second + "[[cameras]]")
    problem = tmp_path / "problem.pddl"
    problem.write_text(
        (FETCH_CUP.parent.parent / "problems/fetch-cup.pddl")
        .read_text()
        .replace("cup1 - cup)", "cup1 cup2 - cup)")
        .replace(
            "(= (colored cup1) red)", "(= (colored cup1) red)\n    (= (position cup2) shelf-left)"
        )
    )
    path.write_text(
        path.read_text().replace(
            f'"{FETCH_CUP.parent.parent}/problems/fetch-cup.pddl"', f'"{problem}"'
        )
    )
    with pytest.raises(
        ConfigError, match=r"`\$\.objects\[1\]\.marker\.id` = 1: marker id already used by cup1"
    ):
        load_scene(path)
