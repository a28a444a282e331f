"""The leader of one Fast Downward process group: caps, then the driver, in this process.

    python fast_downward_leader.py --parent-pid P --cpu-s S --memory-mb M -- DRIVER ARGS...

It is started by :mod:`services.pddl.fast_downward` as a new session (so its pid is the
group id of everything Fast Downward starts: the driver runs here, the translator and
the search are its children) and, before it runs the driver, it

* clears its signal mask: the parent may have spawned it from a thread that blocks
  SIGTERM and SIGINT (service threads do), and a mask survives ``fork`` and ``exec``;
* turns SIGTERM, SIGINT and SIGHUP into SIGKILL of its whole group, so stopping the
  leader stops the search, which is not its direct child;
* asks the kernel for SIGTERM when its parent dies (``PR_SET_PDEATHSIG``), and exits
  at once if the parent already died before that, so a parent killed with SIGKILL
  leaves no search behind;
* caps each process of the group at ``M`` MiB of address space (``RLIMIT_AS``) and
  ``S`` CPU seconds (``RLIMIT_CPU``), inherited by the translator and the search. The
  driver's own per-component limits stay within these, so these only act if the
  driver's do not;
* runs the driver with a fix for the one bug of the wheel's driver that hides an
  outcome (a translator out of memory), and reports a crash of the driver as Fast
  Downward's DRIVER_CRITICAL_ERROR, never as Python's exit code 1.

Only the standard library is imported, so the leader starts fast and needs no package
on the path.
"""

from __future__ import annotations

import argparse
import ctypes
import os
import resource
import runpy
import signal
import sys
import traceback
from collections.abc import Sequence
from pathlib import Path

STOP_SIGNALS = (signal.SIGTERM, signal.SIGINT, signal.SIGHUP)
_PR_SET_PDEATHSIG = 1
EXIT_DRIVER_CRASHED = 35  # Fast Downward's DRIVER_CRITICAL_ERROR
EXIT_PARENT_GONE = EXIT_DRIVER_CRASHED


def end_group(_signum: int = 0, _frame: object = None) -> None:
    """SIGKILL every process of this group, this one included."""
    os.killpg(os.getpgrp(), signal.SIGKILL)


def die_with_parent(parent_pid: int) -> None:
    if sys.platform.startswith("linux"):
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(_PR_SET_PDEATHSIG, signal.SIGTERM, 0, 0, 0)
    if os.getppid() != parent_pid:  # died before the request took effect
        os._exit(EXIT_PARENT_GONE)


def cap(cpu_s: int, memory_mb: int) -> None:
    memory = memory_mb * 1024 * 1024
    resource.setrlimit(resource.RLIMIT_AS, (memory, memory))
    resource.setrlimit(resource.RLIMIT_CPU, (cpu_s, cpu_s))


def main(argv: Sequence[str] | None = None) -> int:
    signal.pthread_sigmask(signal.SIG_SETMASK, ())
    for signum in STOP_SIGNALS:
        signal.signal(signum, end_group)
    argv = list(sys.argv[1:] if argv is None else argv)
    split = argv.index("--") if "--" in argv else len(argv)
    parser = argparse.ArgumentParser(prog="fast_downward_leader.py")
    parser.add_argument("--parent-pid", type=int, required=True)
    parser.add_argument("--cpu-s", type=int, required=True)
    parser.add_argument("--memory-mb", type=int, required=True)
    args = parser.parse_args(argv[:split])
    command = argv[split + 1 :]
    if not command:
        parser.error("no driver after --")
    die_with_parent(args.parent_pid)
    cap(args.cpu_s, args.memory_mb)
    driver = Path(command[0])
    sys.argv = command
    sys.path[0] = str(driver.parent)  # the driver imports its own package
    patch_translator_stderr()
    try:
        runpy.run_path(str(driver), run_name="__main__")
    except SystemExit as done:
        code = done.code
        return code if isinstance(code, int) else (0 if code is None else EXIT_DRIVER_CRASHED)
    except BaseException:
        # Python's own exit code for an uncaught exception, 1, means "plan found, out of
        # memory" to Fast Downward's callers.
        traceback.print_exc()
        return EXIT_DRIVER_CRASHED
    return 0


def patch_translator_stderr() -> None:
    """The wheel's driver reads the translator's stderr as bytes but searches it for a
    ``str`` when the translator ran out of memory, so that outcome (exit code 20) turns
    into a TypeError. Hand it text."""
    from driver import call  # type: ignore[import-not-found]

    original = call.get_error_output_and_returncode

    def decoded(*args: object, **kwargs: object) -> tuple[str | None, int]:
        stderr, returncode = original(*args, **kwargs)
        if isinstance(stderr, bytes):
            stderr = stderr.decode("utf-8", "replace")
        return stderr, returncode

    call.get_error_output_and_returncode = decoded


if __name__ == "__main__":
    sys.exit(main())
