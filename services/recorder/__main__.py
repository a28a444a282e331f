"""`python -m services.recorder`: record a running system to one MCAP file.

python -m services.recorder --dir recordings --name foundation --run-id RUN
python -m services.recorder --out /tmp/run.mcap
"""

from __future__ import annotations

import argparse
import datetime
import os
import sys
from pathlib import Path

from services.recorder.errors import RecorderError
from services.recorder.parts import next_part
from services.recorder.provenance import metadata_records, portable_path
from services.recorder.service import (
    DEFAULT_FLUSH_PERIOD_S,
    SERVICE_NAME,
    RecorderConfig,
    record,
)
from services.recorder.writer import DEFAULT_CHUNK_SIZE_BYTES
from services.runtime.config import ROUTER_ENV, namespace
from services.runtime.lifecycle import run_service

RECORDING_SUFFIX = ".mcap"
DEFAULT_DIR = Path("recordings")


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value <= 0:
        raise argparse.ArgumentTypeError(f"expected a number > 0, got {value}")
    return value


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not value > 0:
        raise argparse.ArgumentTypeError(f"expected a number > 0, got {text}")
    return value


def _key_value(text: str) -> tuple[str, str]:
    key, sep, value = text.partition("=")
    if not sep or not key:
        raise argparse.ArgumentTypeError(f"expected KEY=VALUE, got {text!r}")
    return key, value


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m services.recorder",
        description=(
            "Record every message under refplan/<namespace>/ (namespace from "
            "$REFPLAN_NAMESPACE) to one MCAP file, stamped with sim time. Connects to the "
            "router in $REFPLAN_ROUTER. SIGTERM or SIGINT finishes the file (summary and "
            "index); after SIGKILL the file is still readable up to its last complete chunk."
        ),
    )
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--out", type=Path, metavar="FILE", help="write exactly this file")
    where.add_argument(
        "--dir",
        type=Path,
        default=DEFAULT_DIR,
        metavar="DIR",
        help=f"write DIR/<run id>{RECORDING_SUFFIX} (default: {DEFAULT_DIR}/)",
    )
    parser.add_argument(
        "--name", default="", metavar="STACK", help="stack name (with --dir: required)"
    )
    parser.add_argument(
        "--run-id",
        default="",
        metavar="ID",
        help="run id (default: <UTC time YYYYmmddTHHMMSSZ>_<STACK>, or the --out file's stem)",
    )
    parser.add_argument(
        "--chunk-kib",
        type=_positive_int,
        default=DEFAULT_CHUNK_SIZE_BYTES // 1024,
        metavar="N",
        help="chunk size in KiB; a crash loses at most the open chunk (default: %(default)s)",
    )
    parser.add_argument(
        "--flush-period-s",
        type=_positive_float,
        default=DEFAULT_FLUSH_PERIOD_S,
        metavar="S",
        help="close the open chunk at least this often, wall time (default: %(default)s)",
    )
    parser.add_argument(
        "--meta",
        type=_key_value,
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="extra configuration to record in the file's metadata (repeatable)",
    )
    parser.add_argument(
        "--input",
        type=_key_value,
        action="append",
        default=[],
        metavar="NAME=FILE",
        help="a file the run is decided from (domain, problem, vocabulary, stack, ...), "
        "recorded in the metadata so that the run can be replayed (repeatable)",
    )
    return parser


def config_from_args(args: argparse.Namespace, started_at: datetime.datetime) -> RecorderConfig:
    """The recorder's configuration; the start time only names the file and the run."""
    if args.out is not None:
        path = args.out
        run_id = args.run_id or path.stem
    else:
        run_id = args.run_id or f"{started_at:%Y%m%dT%H%M%SZ}_{args.name}"
        path = args.dir / f"{run_id}{RECORDING_SUFFIX}"
        if path.exists():  # a recorder restarted within its run continues in a new part
            path = next_part(path)
    config = {
        "path": portable_path(path),
        "chunk_kib": str(args.chunk_kib),
        "flush_period_s": f"{args.flush_period_s:g}",
        "router": os.environ.get(ROUTER_ENV, ""),
        **dict(args.meta),
    }
    metadata = metadata_records(
        run_id=run_id,
        stack=args.name,
        namespace=namespace(),
        started_at=started_at,
        config=config,
        inputs={name: Path(file) for name, file in args.input},
    )
    return RecorderConfig(
        path=path,
        metadata=metadata,
        chunk_size_bytes=args.chunk_kib * 1024,
        flush_period_s=args.flush_period_s,
    )


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.out is None and not args.name:
        parser.error("--name STACK is required unless --out FILE is given")
    # Provenance (git) is gathered here, before the bus opens: no fork after zenoh.open().
    try:
        config = config_from_args(args, datetime.datetime.now(datetime.UTC))
    except RecorderError as error:
        print(f"recorder: {error}", file=sys.stderr)
        return 2
    if config.path.exists():
        print(f"recorder: {config.path}: a recording of that name exists already", file=sys.stderr)
        return 2
    return run_service(SERVICE_NAME, lambda ctx: record(ctx, config))


if __name__ == "__main__":
    sys.exit(main())
