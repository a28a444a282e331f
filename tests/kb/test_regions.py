"""Placements from observed poses: one noisy frame never flips a fact."""

from __future__ import annotations

from pathlib import Path

import pytest

from services.kb.regions import PlacementTracker, load_region_map
from services.runtime.config import ConfigError
from tests.kb.conftest import REGIONS

ON_LEFT = (0.3, 0.2, 0.6)
ON_RIGHT = (1.3, 0.2, 0.6)
LEFT_EDGE_OUTSIDE = (0.61, 0.2, 0.6)  # just outside the box, inside the margin
BETWEEN = (0.8, 0.2, 0.6)


@pytest.fixture
def tracker() -> PlacementTracker:
    tracker = PlacementTracker(load_region_map(REGIONS))
    tracker.believe("cup1", "shelf-left")
    return tracker


def test_a_move_is_confirmed_after_consecutive_frames(tracker: PlacementTracker) -> None:
    assert [tracker.observe("cup1", ON_RIGHT) for _ in range(3)] == [None, None, "shelf-right"]
    assert tracker.observe("cup1", ON_RIGHT) is None, "reported once"


def test_one_noisy_frame_does_not_flip(tracker: PlacementTracker) -> None:
    frames = [ON_RIGHT, ON_RIGHT, ON_LEFT, ON_RIGHT, ON_RIGHT]
    assert [tracker.observe("cup1", p) for p in frames] == [None] * 5


def test_jitter_at_the_border_stays_put(tracker: PlacementTracker) -> None:
    assert [tracker.observe("cup1", LEFT_EDGE_OUTSIDE) for _ in range(10)] == [None] * 10


def test_in_between_changes_nothing(tracker: PlacementTracker) -> None:
    assert [tracker.observe("cup1", BETWEEN) for _ in range(10)] == [None] * 10


def test_a_pending_move_survives_a_belief_that_did_not_change(tracker: PlacementTracker) -> None:
    tracker.observe("cup1", ON_RIGHT)
    tracker.observe("cup1", ON_RIGHT)
    tracker.believe("cup1", "shelf-left")
    assert tracker.observe("cup1", ON_RIGHT) == "shelf-right"


def test_region_map_errors_name_file_and_value(tmp_path: Path) -> None:
    path = tmp_path / "bad.toml"
    path.write_text(
        'confirm_frames = 0\n[[regions]]\nbase = "a"\nmin_m = [0,0,0]\nmax_m = [1,1,1]\n'
    )
    with pytest.raises(ConfigError, match="confirm_frames must be >= 1, got 0"):
        load_region_map(path)
    path.write_text('[[regions]]\nbase = "a"\nmin = [0,0,0]\n')
    with pytest.raises(ConfigError, match=r"bad\.toml"):
        load_region_map(path)


@pytest.mark.parametrize(
    ("text", "where"),
    [
        ('margn_m = 0.1\n[[regions]]\nbase = "a"\nmin_m = [0,0,0]\nmax_m = [1,1,1]\n', "`margn_m`"),
        (
            '[[regions]]\nbase = "a"\nmin_m = [0,0,0]\nmax_m = [1,1,1]\ncolour = "red"\n',
            "`$.regions[0].colour`",
        ),
    ],
)
def test_unknown_keys_are_refused_at_every_level(tmp_path: Path, text: str, where: str) -> None:
    path = tmp_path / "typo.toml"
    path.write_text(text)
    with pytest.raises(ConfigError, match="unknown field") as error:
        load_region_map(path)
    assert str(path) in str(error.value) and where in str(error.value)
