"""`refplan ui` in a real headless browser (Debian's chromium, driven by Playwright)
against real stacks: the paper's fetch goal and the user-study goals S1-S5 formulated by
clicking, the executor asked exactly that goal, the fetch run (and S5's first goal, which
the second starts from) followed to `reached`, two browsers
seeing the same state, and bad input answered on the page. Screenshots go to the
artifacts folder (git-ignored)."""

from __future__ import annotations

import functools
import json
import re
import urllib.error
import urllib.request
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import pytest
from playwright.sync_api import Browser, Page, expect

from schemas.camera import CAMERA_IMAGE, CAMERA_INFO, CameraInfo, CompressedImage, Pose, Time
from schemas.perception import PERCEPTION_OBJECTS, ObjectObservation, ObjectObservations
from services.runtime.zenoh_bus import ZenohBus
from services.ui.camera_view import OUTLINE_M
from tests.cli.processes import Services
from tests.support.up import Up
from tests.support.waiting import wait_for
from tests.ui.browser import (
    ExecutorRequests,
    click_entries,
    entry,
    ui_server,
)
from tests.ui.conftest import REPO, scenario_stack

pytestmark = pytest.mark.integration

VIEWPORT = {"width": 1280, "height": 960}
SCENARIOS = REPO / "domains" / "household" / "scenarios"
SUBMITTED = re.compile(r"(ui-[0-9a-f]{8}) submitted")


def open_page(browser: Browser, url: str, menu: bool = True) -> Page:
    """A new browser (context) on the page, once it shows the first state pushed."""
    page = browser.new_context(viewport=VIEWPORT).new_page()  # type: ignore[arg-type]
    page.goto(url)
    if menu:
        page.wait_for_selector("#menu[data-seq]")
    else:
        expect(page.locator("#status")).to_contain_text("connected")
    return page


def submit(page: Page) -> str:
    """Click submit; the id of the goal the page then reports submitted."""
    notices = page.locator("#notices li", has_text=SUBMITTED)
    before = set(SUBMITTED.findall(" ".join(notices.all_inner_texts())))
    page.locator("#submit").click()
    expect(page.locator("#goal")).to_have_text("what should the robot do?")  # a fresh menu
    new = set(SUBMITTED.findall(" ".join(notices.all_inner_texts()))) - before
    assert len(new) == 1, notices.all_inner_texts()
    return new.pop()


def shown_menu(page: Page) -> dict[str, Any]:
    """The menu the page shows, as its requests name it."""
    shown: dict[str, Any] = page.evaluate("({seq: state.menu.seq, session: state.menu.session})")
    return shown


def ask_as_page(page: Page, action: str, body: dict[str, Any]) -> dict[str, Any]:
    """What refplan ui answers to a request the page's script could send."""
    reply = page.request.post(f"{page.url.rstrip('/')}/api/{action}", data=body)
    answer: dict[str, Any] = reply.json()
    return answer


def objects_of(goal: dict[str, Any]) -> tuple[str, list[list[str]]]:
    return goal["action"], [list(a["objects"]) for a in goal["arguments"]]


def reached(page: Page, goal_id: str, timeout_ms: float = 30_000) -> None:
    status = page.locator(".goal-status")
    expect(status).to_contain_text(f"{goal_id}: ", timeout=timeout_ms)
    expect(status).not_to_contain_text("running", timeout=timeout_ms)
    expect(status).to_have_text(f"{goal_id}: reached")


def test_fetch_goal_by_clicking_in_two_browsers_followed_to_reached(
    fetch_stack: Up, browser: Browser, artifacts: Path
) -> None:
    with fetch_stack.client() as bus, ui_server(fetch_stack.env) as url:
        executor = ExecutorRequests(bus)
        a, b = open_page(browser, url), open_page(browser, url)
        expect(a.locator("#goal")).to_have_text("what should the robot do?")
        expect(a.locator("#cameras")).to_contain_text("no camera on this system")

        click_entries(a, ["drop"])
        furniture = "put the cup on a furniture"
        expect(b.locator("#goal")).to_have_text(furniture)  # the other browser follows

        stale = shown_menu(a)
        entry(a, "the dining table").dblclick()  # a double click chooses once
        complete = "put the cup on the dining table"
        expect(a.locator("#goal")).to_have_text(complete)
        expect(b.locator("#goal")).to_have_text(complete)
        # a request for a menu that has moved on (a lagging page) does nothing, and says so
        assert not ask_as_page(a, "choose", {**stale, "key": "shelf-left"})["ok"]
        expect(a.locator("#notices")).to_contain_text("the menu changed before your")
        expect(a.locator("#goal")).to_have_text(complete)

        a.keyboard.press("b")  # keys: back, then the number of the dining table
        expect(a.locator("#goal")).to_have_text(furniture)
        place = a.locator("#menu button.entry .words").all_inner_texts().index("the dining table")
        a.keyboard.press(str(place))
        expect(a.locator("#goal")).to_have_text(complete)

        # Submittable once the planner has checked the goal (its verdict is a new menu).
        expect(a.locator("#submit")).to_be_enabled(timeout=60_000)
        expect(a.locator("#verdict")).to_have_text("checked: the planner found a plan")
        submitted_menu = shown_menu(a)
        a.locator("#submit").dblclick()  # a double click submits once
        expect(a.locator("#goal")).to_have_text("what should the robot do?")
        assert len(SUBMITTED.findall(a.locator("#notices").inner_text())) == 1
        late = ask_as_page(a, "submit", submitted_menu)  # nor does a late resubmission
        assert not late["ok"]
        assert "already submitted as ui-" in late["notice"], late
        goal_id = SUBMITTED.search(a.locator("#notices").inner_text())
        assert goal_id
        goal_id_text = goal_id.group(1)
        reached(a, goal_id_text)
        reached(b, goal_id_text)
        expect(a.locator(".replan")).to_contain_text("replanned: step failed")
        expect(a.locator(".plan.current .step.done")).to_have_count(5)
        expect(a.locator("#changes")).to_contain_text("the cup is now on the right shelf")
        expect(a.locator("#goal")).to_have_text("what should the robot do?")
        a.screenshot(path=str(artifacts / "web-fetch-reached.png"), full_page=True)

        wait_for(lambda: executor.submitted(goal_id_text), 5, "the executor's record")
        assert [objects_of(g) for g in executor.submitted(goal_id_text)] == [
            ("drop", [["omnirob"], ["cup1"], ["dining-table"]])
        ]


# Each scenario's goals, the entries a user clicks for each, and the goal the executor
# must then receive (action, objects per parameter). The objects are those of the
# scenario's target (scenarios.toml), settled to one where the menu did.
ANY_BASE = [
    "bathroom-shelf", "couch-table", "dining-table", "flowerbed", "friend", "me",
    "shelf-left", "shelf-right",
]  # fmt: skip
STUDY = {
    "s1-move-to-garden": [
        (["move", "the garden"], ("move", [["omnirob"], ["garden"], ["living-room"]])),
    ],
    "s2-drink-beer": [
        (
            ["drink", "me", "beer", "with beer", "glass"],
            ("drink", [["omnirob"], ["me"], ["beer"], ["glass3"]]),
        ),
    ],
    "s3-arrange-red-flower": [
        (
            ["arrange", "on the dining table", "on the bathroom shelf"],
            ("arrange", [["omnirob"], ["rose2"], ["vase3"], ANY_BASE]),
        ),
    ],
    "s4-red-rose-on-couch-table": [
        (
            ["drop", "on the green vase", "the couch table"],
            ("drop", [["omnirob"], ["rose1"], ["couch-table"]]),
        ),
    ],
    "s5-red-wine-for-friend": [
        (
            ["pour", "with nothing", "balloon", "red wine"],
            (
                "pour",
                [
                    ["omnirob"],
                    ["bottle1", "bottle2", "bottle3", "cup1", "cup2", "cup3"]
                    + [f"glass{i}" for i in range(1, 7)],
                    ["glass1"],
                    ["red-wine"],
                    ANY_BASE,
                ],
            ),
        ),
        (
            ["give", "on the dining table", "with red wine", "my friend"],
            ("give", [["omnirob"], ["glass1"], ["friend"]]),
        ),
    ],
}


@pytest.mark.parametrize("scenario", list(STUDY))
def test_user_study_goal_formulated_by_clicking_reaches_the_executor_exactly(
    scenario: str, tmp_path: Path, browser: Browser, artifacts: Path
) -> None:
    up = Up(tmp_path, scenario_stack(tmp_path, SCENARIOS / f"{scenario}.pddl"), services=6)
    try:
        wait_for(up.all_ready, 60, f"the {scenario} stack:\n{up.output()}", 0.2)
        with up.client() as bus, ui_server(up.env) as url:
            executor = ExecutorRequests(bus)
            page = open_page(browser, url)
            for number, (clicks, intended) in enumerate(STUDY[scenario], 1):
                click_entries(page, clicks)
                # Enabled once the planner has checked the goal: that takes as long as
                # planning it, several seconds for some of these problems.
                expect(page.locator("#submit")).to_be_enabled(timeout=60_000)
                goal_id = submit(page)
                page.screenshot(path=str(artifacts / f"web-{scenario}-{number}.png"))
                if number < len(STUDY[scenario]):  # the next goal starts where this one ends
                    reached(page, goal_id)
                recorded = functools.partial(executor.submitted, goal_id)
                wait_for(recorded, 5, "the executor's record")
                assert [objects_of(g) for g in recorded()] == [intended]
    finally:
        up.close()


def post(url: str, body: bytes) -> tuple[int, dict[str, Any]]:
    request = urllib.request.Request(url, data=body, headers={"Content-Type": "application/json"})
    try:
        with urllib.request.urlopen(request, timeout=5) as reply:
            return reply.status, json.loads(reply.read())
    except urllib.error.HTTPError as error:
        return error.code, json.loads(error.read())


def test_bad_input_is_answered_on_the_page(
    tmp_path: Path, browser: Browser, artifacts: Path
) -> None:
    """A stale session, malformed requests and the system stopped mid-run: each a clear
    message on the page, and the page goes on working."""
    problem = REPO / "domains" / "household" / "problems" / "fetch-cup.pddl"
    slow = scenario_stack(tmp_path, problem, step_period_s=0.2)  # a run of several seconds
    up = Up(tmp_path, slow, services=6)
    try:
        wait_for(up.all_ready, 60, f"the stack:\n{up.output()}", 0.2)
        with ui_server(up.env) as url:
            page, stale = open_page(browser, url), open_page(browser, url)
            stale.evaluate("events.close()")  # this page hears no more (a laptop asleep)

            goals = next(p for p in up.children() if "services.goals" in " ".join(p.cmdline()))
            goals.kill()  # the supervisor restarts it; its sessions are gone
            expect(page.locator("#notices")).to_contain_text("the goals service went away")
            expect(page.locator("#notices")).to_contain_text(
                "the goals service restarted: a new menu was opened", timeout=20_000
            )
            entry(stale, "drop").click()  # on the menu of the session that died
            expect(stale.locator("#answer")).to_contain_text("which has ended")

            for body, complaint in [
                (b"{not json", "is not JSON"),
                (b'{"key": 3, "seq": 1, "session": "x"}', "field 'key' must be a str"),
                (b"[]", "is not an object"),
            ]:
                status, reply = post(url + "api/choose", body)
                assert status == 400 and complaint in reply["notice"], reply
            assert post(url + "api/nothing", b"{}")[0] == 404

            click_entries(page, ["drop", "the dining table"])  # the page still works
            cancelled = submit(page)
            expect(page.locator(".step.running")).to_have_count(1, timeout=20_000)
            page.locator("#cancel").click()
            expect(page.locator(".goal-status")).to_have_text(f"{cancelled}: cancelled")
            expect(page.locator("#cancel")).to_be_disabled()

            click_entries(page, ["drop", "the dining table"])
            goal_id = submit(page)
            expect(page.locator(".step.running")).to_have_count(1, timeout=20_000)
            up.process.terminate()  # the whole system stops mid-run
            expect(page.locator("#notices")).to_contain_text(
                f"the executor went away while running {goal_id}", timeout=20_000
            )
            up.process.wait(30)
            wait_for(lambda: not [p for p in up.children() if p.is_running()], 20, "the end")
            entry(page, "drop").click()
            expect(page.locator("#notices")).to_contain_text("no goals service answered")
            expect(page.locator("#status")).to_contain_text("not answering: executor, goals")
            expect(page.locator("body")).not_to_contain_text("Traceback")
            page.screenshot(path=str(artifacts / "web-system-stopped.png"), full_page=True)
    finally:
        up.close()


def test_camera_frames_show_with_the_detected_markers_outlined(
    router: ZenohBus, tmp_path: Path, browser: Browser, artifacts: Path
) -> None:
    """The test stands in for the simulation's camera and for perception (a test double
    publishing their messages); the kb is the real one."""
    services = Services(router, tmp_path)
    try:
        services.start("kb")
        with ui_server(services.env) as url:
            page = open_page(browser, url, menu=False)  # no goals service here
            expect(page.locator("#goal")).to_have_text("no menu: is the goals service running?")
            info = CameraInfo(
                frame_id="front", width=640, height=480,
                k=(500.0, 0.0, 320.0, 0.0, 500.0, 240.0, 0.0, 0.0, 1.0),
                world_from_camera=Pose(position=(0.0, 0.0, 0.0)),
            )  # fmt: skip
            picture = np.full((480, 640, 3), (40, 90, 160), np.uint8)
            ok, jpeg = cv2.imencode(".jpg", picture)
            assert ok
            router.publish(CAMERA_INFO, info, "front")
            image = CompressedImage(
                timestamp=Time(sec=1, nsec=0), frame_id="front", data=jpeg.tobytes(),
                format="jpeg", step=7,
            )  # fmt: skip
            router.publish(CAMERA_IMAGE, image, "front")
            img = page.locator("figure[data-camera=front] img")
            expect(img).to_have_attribute("src", "/camera/front.jpg?step=7")
            page.wait_for_function(
                "i => i.complete && i.naturalWidth === 640", arg=img.element_handle()
            )
            expect(page.locator("figure[data-camera=front] rect")).to_have_count(0)  # none yet

            cup = ObjectObservation(
                object="cup1", marker_id=1, pose=Pose(position=(0.5, 0.25, 2.0)),
                position_sigma_m=0.01,
            )  # fmt: skip
            seen = ObjectObservations(camera="front", step=7, objects=(cup,))
            router.publish(PERCEPTION_OBJECTS, seen)
            rect = page.locator("figure[data-camera=front] rect.marker")
            expect(rect).to_have_count(1)
            half = round(500 * OUTLINE_M / 2 / 2.0, 1)  # the pinhole model at 2 m
            expected = [f"{445 - half:g}", f"{302.5 - half:g}", f"{2 * half:g}"]
            assert [rect.get_attribute(a) for a in ("x", "y", "width")] == expected
            expect(page.locator("figure[data-camera=front] figcaption")).to_have_text(
                "front, step 7 — markers: cup1"
            )
            page.locator("#camera-section").screenshot(path=str(artifacts / "web-camera.png"))
    finally:
        services.stop()
