"""The life of a service process: open the bus, declare readiness, stop cleanly.

    def main(ctx: ServiceContext) -> None:
        ctx.bus.serve(KB_QUERY, handler)
        ctx.ready()           # liveliness token refplan/<ns>/health/<name>
        ctx.stop.wait()       # or a loop that checks ctx.stop

    sys.exit(run_service("kb", main))

Rules:
- SIGTERM and SIGINT set `ctx.stop`; `main` returns; the bus closes (undeclaring every
  callback first, which a Zenoh session needs to exit). This holds whichever thread the
  kernel delivers the signal to: Python runs signal handlers on the main thread only, and
  a main thread asleep in an untimed wait would never run it if the signal landed on
  another thread (Zenoh's runtime threads among them). So every stop signal is also
  written to a wakeup pipe, and a thread of its own turns it into `ctx.stop`. No thread
  blocks stop signals (blocked masks are inherited by threads Zenoh creates later and by
  child processes, which then ignore them).
- A process never hangs at exit: if it is still alive `EXIT_GRACE_S` after a stop signal
  (or after `main` returned), the kernel ends it (SIGALRM, default action).
- A service dies with its supervisor: on Linux the kernel sends SIGTERM when the parent
  dies (PR_SET_PDEATHSIG); a parent that died before that was set is caught by comparing
  the parent pid with $REFPLAN_SUPERVISOR_PID.
"""

from __future__ import annotations

import contextlib
import ctypes
import logging
import os
import signal
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field

from schemas.health import HEALTH
from schemas.log import LOG, LogLevel, LogRecord
from services.runtime.bus import Bus, Declaration
from services.runtime.config import client_config_json, namespace

EXIT_GRACE_S = 3.0
PARENT_POLL_S = 0.5
STOP_SIGNALS = frozenset({signal.SIGTERM, signal.SIGINT})
SUPERVISOR_PID_ENV = "REFPLAN_SUPERVISOR_PID"
_PR_SET_PDEATHSIG = 1

log = logging.getLogger("refplan.lifecycle")


@dataclass
class ServiceContext:
    name: str
    bus: Bus
    stop: threading.Event = field(default_factory=threading.Event)
    _token: Declaration | None = None
    _at_close: list[Callable[[], None]] = field(default_factory=list)

    def at_close(self, release: Callable[[], None]) -> None:
        """Run `release` after the bus has closed, when no handler can run any more."""
        self._at_close.append(release)

    def ready(self) -> None:
        """Declare the liveliness token: the supervisor starts dependants once it sees it."""
        if self._token is None:
            self._token = self.bus.declare_token(self.bus.key(HEALTH, self.name))
            log.info("%s ready", self.name)


class BusLogHandler(logging.Handler):
    """Publishes log records on `log/<service>` so they are recorded with the run."""

    def __init__(self, bus: Bus, service: str) -> None:
        super().__init__(logging.INFO)
        self._bus, self._service = bus, service

    def emit(self, record: logging.LogRecord) -> None:
        level = LogLevel(min(max(record.levelno // 10, 1), 5))
        message = LogRecord(
            stamp_ns=self._bus.handling_stamp_ns,
            service=self._service,
            level=level,
            message=self.format(record),
            logger=record.name,
        )
        # The bus may already be closing; the record went to stderr all the same.
        with contextlib.suppress(Exception):
            self._bus.publish(LOG, message, self._service)


def die_with_parent() -> None:
    """Ask the kernel for SIGTERM when the supervisor dies; exit if it already has.
    A watchdog thread checks the parent pid too: the kernel's signal follows the parent
    *thread* that started us, which need not live as long as the parent process."""
    expected = os.environ.get(SUPERVISOR_PID_ENV)
    if not expected:
        return  # not started by a supervisor
    if sys.platform.startswith("linux"):
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(_PR_SET_PDEATHSIG, signal.SIGTERM, 0, 0, 0)
    if os.getppid() != int(expected):
        os._exit(1)

    def watch() -> None:
        while os.getppid() == int(expected):
            time.sleep(PARENT_POLL_S)
        # Arm the exit deadline here, not only in the stop handler: the kernel ends the
        # process when it runs out, whether or not the stop signal was handled.
        _arm_exit_deadline()
        os.kill(os.getpid(), signal.SIGTERM)

    threading.Thread(target=watch, name="parent-watchdog", daemon=True).start()


def _arm_exit_deadline() -> None:
    """End the process `EXIT_GRACE_S` from now whatever it is doing. SIGALRM's default
    action is done by the kernel: it works even while a native call holds the GIL (as
    closing a Zenoh session whose router is gone can). Re-arming keeps the first alarm."""
    if signal.getitimer(signal.ITIMER_REAL)[0] == 0:
        signal.setitimer(signal.ITIMER_REAL, EXIT_GRACE_S)


def configure_logging(service: str) -> None:
    logging.basicConfig(
        level=os.environ.get("REFPLAN_LOG_LEVEL", "INFO"),
        format=f"%(levelname).1s {service}: %(message)s",
        stream=sys.stderr,
    )


def stop_on_signals(stop: threading.Event) -> None:
    """SIGTERM and SIGINT set `stop` and arm the exit deadline, whichever thread of the
    process receives them. Call from the main thread, before any other thread starts."""

    def on_stop() -> None:
        stop.set()
        _arm_exit_deadline()

    def on_signal(signum: int, _frame: object) -> None:
        on_stop()

    for signum in STOP_SIGNALS:
        signal.signal(signum, on_signal)
    # CPython's C-level handler writes each signal's number to the wakeup fd at once, in
    # whatever thread the kernel chose; the Python-level handler may wait for a main thread
    # that never wakes.
    wakeup_read, wakeup_write = os.pipe()
    os.set_blocking(wakeup_write, False)
    signal.set_wakeup_fd(wakeup_write, warn_on_full_buffer=False)

    def watch_wakeups() -> None:
        while received := os.read(wakeup_read, 64):
            if any(signum in STOP_SIGNALS for signum in received):
                on_stop()

    threading.Thread(target=watch_wakeups, name="stop-signals", daemon=True).start()


def run_service(
    name: str,
    main: Callable[[ServiceContext], None],
    *,
    bus_factory: Callable[[], Bus] | None = None,
) -> int:
    """Run `main` as service `name` until a stop signal; return the process exit code."""
    from services.runtime.zenoh_bus import ZenohBus  # keeps zenoh out of pure-logic imports

    configure_logging(name)
    stop = threading.Event()
    stop_on_signals(stop)
    die_with_parent()
    make_bus = bus_factory or (
        lambda: ZenohBus(client_config_json(), namespace=namespace(), service=name)
    )
    code = 0
    with make_bus() as bus:
        handler = BusLogHandler(bus, name)
        logging.getLogger().addHandler(handler)
        context = ServiceContext(name=name, bus=bus, stop=stop)
        try:
            main(context)
        except Exception:
            log.exception("%s failed", name)
            code = 1
        finally:
            logging.getLogger().removeHandler(handler)
            _arm_exit_deadline()
    for release in reversed(context._at_close):
        release()
    return code
