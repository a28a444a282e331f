"""Fixtures: the closed-loop stack (the paper's fetch task, with its disturbance), and a
folder for the screenshots the interface tests leave for a person (git-ignored)."""

from __future__ import annotations

import os
from collections.abc import Iterator
from pathlib import Path

import pytest

from tests.support.closed_loop import closed_loop_stack
from tests.support.up import Up
from tests.support.waiting import wait_for

REPO = Path(__file__).resolve().parents[2]
DISTURBANCES = REPO / "domains" / "household" / "problems" / "fetch-cup.disturbances.toml"
ARTIFACTS_ENV = "REFPLAN_ARTIFACTS"


@pytest.fixture(scope="session")
def artifacts() -> Path:
    """Where screenshots go: $REFPLAN_ARTIFACTS, else artifacts/ui in the checkout."""
    folder = Path(os.environ.get(ARTIFACTS_ENV, REPO / "artifacts")) / "ui"
    folder.mkdir(parents=True, exist_ok=True)
    return folder


@pytest.fixture
def fetch_stack(tmp_path: Path) -> Iterator[Up]:
    """`refplan up` of the closed-loop stack with the shipped disturbance (the cup moves to
    the other shelf as the robot grasps it); ready on return."""
    up = Up(tmp_path, closed_loop_stack(tmp_path, DISTURBANCES.read_text()), services=6)
    try:
        wait_for(up.all_ready, 60, f"the closed-loop stack to be ready:\n{up.output()}", 0.2)
        yield up
    finally:
        up.close()


def scenario_stack(tmp_path: Path, problem: Path, step_period_s: float = 0.01) -> Path:
    """The shipped closed-loop stack on another problem of the household domain (every
    service's `fetch-cup.pddl` replaced), with no disturbances."""
    stack = closed_loop_stack(tmp_path, "", step_period_s)
    text = stack.read_text().replace(
        "{root}/domains/household/problems/fetch-cup.pddl", str(problem)
    )
    assert str(problem) in text, "the shipped stack no longer names fetch-cup.pddl"
    stack.write_text(text)
    return stack


@pytest.fixture(scope="session")
def browser() -> Iterator[object]:
    """Debian's chromium, headless, driven by Playwright (./bootstrap installs it)."""
    from playwright.sync_api import sync_playwright

    from tests.ui.browser import CHROMIUM, CHROMIUM_FLAGS

    if not CHROMIUM.exists():
        pytest.fail(f"no {CHROMIUM}: ./bootstrap installs Debian's chromium for these tests")
    with sync_playwright() as playwright:
        chromium = playwright.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_FLAGS)
        try:
            yield chromium
        finally:
            chromium.close()
