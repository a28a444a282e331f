"""`refplan bench`: benchmarks that print what they measured (progress on stderr)."""

from __future__ import annotations

import argparse
import json
import sys

from services.bench import goals_bench, steps_bench
from services.bench.errors import BenchError
from services.bench.fd_baseline import DEFAULT_MEMORY_CAP_MB, DEFAULT_TIME_CAP_S

NAME = "bench"
HELP = "Run a benchmark: goal-menu timings vs Fast Downward, or menu steps vs optimal."


def _sizes(text: str) -> list[int]:
    """Comma-separated whole numbers >= 0 (world sizes, seeds)."""
    try:
        numbers = [int(part) for part in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected comma-separated whole numbers such as 10,100,1000, got {text!r}"
        ) from None
    bad = [number for number in numbers if number < 0]
    if bad:
        raise argparse.ArgumentTypeError(f"numbers must be >= 0, got {bad[0]} in {text!r}")
    return numbers


def _positive(kind: type):
    def parse(text: str):
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
        if value <= 0:
            raise argparse.ArgumentTypeError(f"expected a number > 0, got {text!r}")
        return value

    return parse


def add_arguments(parser: argparse.ArgumentParser) -> None:
    sub = parser.add_subparsers(dest="benchmark", metavar="BENCHMARK", required=True)

    goals = sub.add_parser(
        "goals",
        help="goal-menu timings per world size, with Fast Downward's grounding as baseline",
        description=goals_bench.__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    goals.add_argument(
        "--objects",
        type=_sizes,
        default=[10, 100, 1000],
        metavar="N,N,...",
        help="world sizes to measure (default: 10,100,1000)",
    )
    goals.add_argument("--seed", type=int, default=0, help="world and walk seed (default: 0)")
    goals.add_argument(
        "--walks",
        type=_positive(int),
        default=goals_bench.DEFAULT_WALKS,
        help=f"random refinement walks per size (default: {goals_bench.DEFAULT_WALKS})",
    )
    goals.add_argument(
        "--fd-time-cap-s",
        type=_positive(float),
        default=DEFAULT_TIME_CAP_S,
        metavar="S",
        help="CPU-time cap of Fast Downward's exploration, in seconds "
        f"(default: {DEFAULT_TIME_CAP_S:g})",
    )
    goals.add_argument(
        "--fd-memory-cap-mb",
        type=_positive(int),
        default=DEFAULT_MEMORY_CAP_MB,
        metavar="MB",
        help=f"address-space cap of the exploration (default: {DEFAULT_MEMORY_CAP_MB})",
    )
    goals.add_argument("--json", action="store_true", help="print the rows as JSON")
    goals.set_defaults(_bench=_run_goals)

    steps = sub.add_parser(
        "steps",
        help="menu steps of a simulated user: greedy menus vs the exact optimum",
        description=steps_bench.__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    steps.add_argument(
        "--objects",
        type=_positive(int),
        default=steps_bench.DEFAULT_OBJECTS,
        metavar="N",
        help=f"world objects per generated world (default: {steps_bench.DEFAULT_OBJECTS})",
    )
    steps.add_argument(
        "--seeds",
        type=_sizes,
        default=list(steps_bench.DEFAULT_SEEDS),
        metavar="S,S,...",
        help="world seeds (default: " + ",".join(map(str, steps_bench.DEFAULT_SEEDS)) + ")",
    )
    steps.add_argument("--json", action="store_true", help="print the figures as JSON")
    steps.set_defaults(_bench=_run_steps)


def _progress(line: str) -> None:
    print(f"bench: {line}", file=sys.stderr, flush=True)


def _table(rows: list[dict[str, object]]) -> str:
    def cell(value: object) -> str:
        if isinstance(value, float):
            return f"{value:.4g}"
        return "-" if value is None else str(value)

    keys = list(rows[0]) if rows else []
    cells = [[cell(row[key]) for key in keys] for row in rows]
    widths = [max(len(k), *(len(c[i]) for c in cells)) for i, k in enumerate(keys)]
    lines = ["  ".join(k.rjust(w) for k, w in zip(keys, widths, strict=True))]
    lines += ["  ".join(c.rjust(w) for c, w in zip(r, widths, strict=True)) for r in cells]
    return "\n".join(lines)


def _run_goals(args: argparse.Namespace) -> object:
    return goals_bench.run(
        args.objects, args.seed, args.walks, args.fd_time_cap_s, args.fd_memory_cap_mb,
        progress=_progress,
    )  # fmt: skip


def _run_steps(args: argparse.Namespace) -> object:
    return steps_bench.run(args.objects, args.seeds, progress=_progress)


def run(args: argparse.Namespace) -> int:
    try:
        result = args._bench(args)
    except BenchError as error:
        print(f"refplan bench {args.benchmark}: {error}", file=sys.stderr)
        return 1
    if args.json:
        print(json.dumps(result, indent=2))
    elif isinstance(result, list):
        print(_table(result))
    else:
        for key, value in result.items():
            print(f"{key}: {json.dumps(value)}")
    return 0
