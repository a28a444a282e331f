"""`refplan tui` driven by Textual's headless pilot in an 80x24 terminal, against the real
closed-loop stack: arrows, numbers, Enter and the control keys formulate the fetch goal,
the plan follows the disturbed run to the end, kb changes show in words, and a world
change that makes the chosen entry impossible is said so."""

from __future__ import annotations

import asyncio
import io
import time
from collections.abc import Callable
from pathlib import Path

import pytest
from rich.console import Console

from schemas.world import KB_UPDATE, Fact, StateUpdate
from services.ui.live import LiveSession, world_words
from services.ui.model import LiveModel, submittable
from services.ui.tui import GoalApp
from tests.support.up import Up

pytestmark = pytest.mark.integration

SIZE = (80, 24)


def screen_text(app: GoalApp) -> str:
    """The terminal's characters as the user sees them (what export_screenshot draws)."""
    console = Console(
        width=SIZE[0], height=SIZE[1], file=io.StringIO(), record=True, force_terminal=True
    )
    console.print(app.screen._compositor.render_update(full=True))
    return console.export_text()


async def until(pilot: object, condition: Callable[[], object], what: str, timeout_s: float = 20):
    deadline = time.monotonic() + timeout_s
    while not condition():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out after {timeout_s:g} s waiting for {what}")
        await pilot.pause(0.02)  # type: ignore[attr-defined]


def live_app(up: Up) -> tuple[GoalApp, LiveModel, LiveSession, object]:
    bus = up.client()
    words, world = world_words(bus, 5)
    model = LiveModel(words)
    live = LiveSession(bus, model, 5, prefix="tui")
    live.start(world.revision)
    return GoalApp(model, live), model, live, bus


def test_keys_formulate_the_fetch_goal_and_the_run_is_followed_to_reached(
    fetch_stack: Up, artifacts: Path
) -> None:
    app, model, live, bus = live_app(fetch_stack)

    def title() -> str:
        return model.menu.title if model.menu else ""

    async def drive() -> None:
        async with app.run_test(size=SIZE) as pilot:
            await until(pilot, lambda: "what should the robot do?" in screen_text(app), "menu")
            labels = [e.label for e in model.menu.entries]
            for _ in range(labels.index("drop")):  # arrows to "drop", then Enter
                await pilot.press("down")
            await pilot.press("enter")
            await until(pilot, lambda: title() == "put the cup on a furniture", "drop")
            screen = screen_text(app)
            for entry in model.menu.entries:  # every entry fits on the screen, in words
                assert entry.label in screen, screen
            assert "put the cup on a furniture" in screen

            seq = model.menu_seq
            await pilot.press("a")  # any: every furniture will do
            await until(pilot, lambda: model.menu_seq > seq, "the menu after any")
            assert model.menu.complete, model.snapshot()
            await pilot.press("b")  # back to the furniture menu
            await until(pilot, lambda: title() == "put the cup on a furniture", "back")

            place = [e.label for e in model.menu.entries].index("the dining table")
            await pilot.press(str(place))  # a number takes the entry at once (< 10 entries)
            await until(pilot, lambda: model.menu.complete, "a complete goal")
            assert "put the cup on the dining table" in screen_text(app)
            # Submittable once the planner has checked it (the submit line is disabled
            # until then).
            await until(pilot, lambda: submittable(model.menu), "the planner's verdict")
            await pilot.press("enter")  # the highlighted line: submit
            await until(pilot, lambda: model.run is not None and model.run.finished, "the end", 40)
            await until(pilot, lambda: model.revision == 7, "the kb's last change")
            await pilot.pause()
            screen = screen_text(app)
            app.save_screenshot("tui-fetch-reached.svg", path=str(artifacts))
        assert model.run is not None and model.run.status == "reached", model.snapshot()
        assert f"{model.run.goal_id} reached" in screen, screen
        assert "replanned: step failed" in screen, screen
        assert "+  7. drop: the robot, the cup, the dining table" in screen, screen
        assert "the cup is now on the right shelf" in "\n".join(model.changes)
        assert "the cup is now on the dining table" in screen, screen
        assert title() == "what should the robot do?"  # a fresh menu for the next goal

    try:
        asyncio.run(drive())
    finally:
        live.close()
        bus.close()  # type: ignore[attr-defined]


def test_a_choice_the_world_made_impossible_is_said_so_not_dropped(fetch_stack: Up) -> None:
    app, model, live, bus = live_app(fetch_stack)

    async def drive() -> None:
        async with app.run_test(size=SIZE) as pilot:
            await until(pilot, lambda: model.menu is not None, "menu")
            labels = [e.label for e in model.menu.entries]
            await pilot.press(*str(labels.index("drop")))
            await until(pilot, lambda: model.menu.title.startswith("put "), "drop")
            seq = model.menu_seq
            # Someone takes the cup away (told as the robot would): nothing can be dropped.
            lost = Fact(predicate="position", args=("cup1", "nowhere"))
            with fetch_stack.client(user="skills") as robot:
                robot.request(KB_UPDATE, StateUpdate(add=(lost,), source="test"))
            await until(pilot, lambda: model.menu_seq > seq, "the rebased menu")
            await pilot.pause()
            screen = screen_text(app)
            assert "no longer possible: action drop" in screen, screen
            assert "what should the robot do?" in screen
            assert "the cup is no longer anywhere known" in screen, screen
            assert "drop" not in [e.label for e in model.menu.entries]

    try:
        asyncio.run(drive())
    finally:
        live.close()
        bus.close()  # type: ignore[attr-defined]
