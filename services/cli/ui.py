"""`refplan ui`: the web GUI on the running system, served on 127.0.0.1.

    refplan ui                      # http://127.0.0.1:8765/, on the stack this checkout started
    refplan ui --http-port 9000     # another port (0: a free one)
    refplan ui --port 7447          # another stack's router

Open the address in a browser on the same machine: the goal menus as large buttons, the
goal so far on top, the plan with per-step status, the live camera images of the
simulation with detected markers outlined, the kb's changes in words, and a cancel
button; every key has a shortcut. Every browser open on it sees the same state (one
goals session). "serving <url>" goes to stderr once it listens. Ctrl-C stops it.
Exit status: 0 stopped, 1 no system, 2 bad arguments (or the HTTP port is taken).
"""

from __future__ import annotations

import argparse
import errno
import sys
from pathlib import Path

from services.cli.client import (
    CommandError,
    add_connection_arguments,
    add_domain_argument,
    connect,
    fail,
)
from services.cli.exits import EXIT_OK, EXIT_USAGE

NAME = "ui"
HELP = "the web GUI on 127.0.0.1 (--http-port): menus as buttons, plan, camera, cancel"
HOST = "127.0.0.1"
DEFAULT_HTTP_PORT = 8765


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--http-port",
        type=int,
        default=DEFAULT_HTTP_PORT,
        metavar="N",
        help="the web page's port on 127.0.0.1 (default: %(default)s; 0: a free one)",
    )
    parser.add_argument(
        "--vocabulary",
        type=Path,
        default=None,
        help="the world's vocabulary (default: domains/<kb's domain>/vocabulary.toml)",
    )
    add_domain_argument(parser)
    add_connection_arguments(parser)


def run(args: argparse.Namespace) -> int:
    if not 0 <= args.http_port <= 65535:
        return fail(NAME, CommandError(f"--http-port must be 0..65535, got {args.http_port}", 2))
    from services.ui.live import LiveSession, world_words
    from services.ui.model import LiveModel
    from services.ui.web import WebServer

    try:
        bus = connect(args, NAME)
        with bus:
            words, world = world_words(bus, args.timeout, args.domain, args.vocabulary)
            model = LiveModel(words)
            live = LiveSession(bus, model, args.timeout, prefix="ui")
            try:
                server = WebServer(model, live, HOST, args.http_port)
            except OSError as error:
                taken = error.errno == errno.EADDRINUSE
                why = "is taken (another refplan ui?)" if taken else f"cannot be used: {error}"
                raise CommandError(f"--http-port {args.http_port} {why}", EXIT_USAGE) from None
            live.start(world.revision)
            print(f"refplan ui: serving {server.url} (Ctrl-C stops)", file=sys.stderr, flush=True)
            try:
                server.serve_forever()
            except KeyboardInterrupt:
                pass
            finally:
                server.closed()
                live.close()
    except CommandError as error:
        return fail(NAME, error)
    return EXIT_OK
