"""Headless Debian chromium driven by Playwright (its own browser download is not used),
`refplan ui` as a process, and what the executor was asked (`rpc/executor`)."""

from __future__ import annotations

import contextlib
import re
import subprocess
import sys
import threading
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from playwright.sync_api import Locator, Page

from schemas.rpc import RPC_EXCHANGE, Exchange
from services.runtime.bus import Bus

CHROMIUM = Path("/usr/bin/chromium")
# As root, without a sandbox; no background networking (the machine's network is closed,
# and chromium would keep trying).
CHROMIUM_FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
REPO = Path(__file__).resolve().parents[2]
SERVING = re.compile(r"serving (http://127\.0\.0\.1:\d+/)")


@contextlib.contextmanager
def ui_server(env: dict[str, str], *extra: str) -> Iterator[str]:
    """`refplan ui --http-port 0` on the stack `env` names; its address once it listens."""
    process = subprocess.Popen(
        [sys.executable, "-m", "services.cli.main", "ui", "--http-port", "0", *extra],
        env=env,
        cwd=REPO,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert process.stderr is not None
        lines = []
        for line in process.stderr:
            lines.append(line)
            if match := SERVING.search(line):
                break
        else:
            raise AssertionError(f"refplan ui ended: {''.join(lines)}")
        drain = threading.Thread(target=process.stderr.read, daemon=True)  # keep it drained
        drain.start()
        yield match.group(1)
    finally:
        process.terminate()
        try:
            process.wait(10)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()
        if process.stderr is not None:
            process.stderr.close()


class ExecutorRequests:
    """Every request the executor answered, as it recorded it on `rpc/executor`."""

    def __init__(self, bus: Bus) -> None:
        self.exchanges: list[Exchange] = []
        self._lock = threading.Lock()
        bus.subscribe(RPC_EXCHANGE, self._on_exchange, "executor")

    def _on_exchange(self, exchange: Exchange, _key: str) -> None:
        with self._lock:
            self.exchanges.append(exchange)

    def submitted(self, goal_id: str) -> list[dict[str, Any]]:
        """The goals submitted under `goal_id` (accepted or not)."""
        with self._lock:
            return [
                e.request["goal"]
                for e in self.exchanges
                if isinstance(e.request, dict)
                and e.request.get("goal_id") == goal_id
                and "goal" in e.request
            ]


def entry(page: Page, label: str) -> Locator:
    """The menu's button whose words are exactly `label`."""
    words = page.locator(".words", has_text=re.compile(f"^{re.escape(label)}$"))
    return page.locator("#menu button.entry", has=words)


def menu_seq(page: Page) -> str:
    return str(page.locator("#menu").get_attribute("data-seq"))


def wait_menu_after(page: Page, seq: str, timeout_ms: float = 10_000) -> None:
    page.wait_for_function(
        "seq => document.getElementById('menu').dataset.seq !== seq", arg=seq, timeout=timeout_ms
    )


def click_entries(page: Page, labels: list[str]) -> None:
    """Click each entry in turn, each once the menu it is on is shown."""
    for label in labels:
        seq = menu_seq(page)
        entry(page, label).click()
        wait_menu_after(page, seq)
