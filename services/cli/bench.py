"""`refplan bench`: benchmarks that print what they measured (progress on stderr)."""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import TypeVar

from services.bench import (
    bus_bench,
    corpus_bench,
    faults_bench,
    goals_bench,
    hpn_bench,
    loop_bench,
    perception_bench,
    sim_bench,
    steps_bench,
)
from services.bench.errors import BenchError
from services.bench.fd_baseline import DEFAULT_MEMORY_CAP_MB, DEFAULT_TIME_CAP_S
from services.cli.run import rate
from services.runtime.config import ConfigError
from services.supervisor.launch import REPO_ROOT
from services.tableclear.config import DEFAULT_CONFIG, load_config
from services.tableclear.optimum import DEFAULT_MAX_CUPS
from services.tableclear.order import PickOrder
from services.tableclear.problem import DEFAULT_FD_SEARCH, FD_SEARCHES
from services.tableclear.strategies import Strategy

Number = TypeVar("Number", int, float)

NAME = "bench"
HELP = (
    "Run a benchmark: goal menus, menu steps, a PDDL corpus, the simulation, perception, "
    "the bus, the fault campaign, table clearing (HPN), the experiment loop."
)

GOALS_DESCRIPTION = """\
Goal-menu timings per world size, against Fast Downward's grounding.

For each size N, on the generated household world of N objects (--seed), each in a
fresh child process:
  1. the goal menus: lifted relaxed reachability, the root menu (and the first argument
     menu of every action), then random refinement walks (--walks), timed one by one;
  2. the baseline: Fast Downward's translator grounds the same world, capped at
     --fd-time-cap-s CPU seconds (and 3 times that of wall-clock time) and
     --fd-memory-cap-mb of memory.

Progress, with the elapsed time every few seconds, goes to stderr; the rows to stdout.
Columns: objects, reachability_s, reachability_cpu_s, root_menu_s, root_menu_cpu_s,
refine_p50_s, refine_p95_s, refinements, peak_rss_mb, fd_explore_s, fd_explore_cpu_s,
fd_explore_status (ok or over_cap), fd_explore_cap (time, wall or memory when a cap
stopped it), fd_ground_actions. Names ending in _s are wall-clock seconds, _cpu_s CPU
seconds of the measuring process.

example:
  refplan bench goals --objects 10,100 --walks 20 --json
"""

STEPS_DESCRIPTION = """\
Menu steps of a simulated user: the greedy menus as shown against the optimal menus.

On generated household worlds (--objects, one per seed in --seeds), the user wants in
turn every goal an action can reach; a step is one selection (the action, an entry,
any or back). Reported: goals, greedy_mean_steps, optimal_mean_steps (the best menu
tree that does not know the target), worst_ratio and worst_world, and for reference
oracle_mean_steps (the best menus for each target alone, a lower bound) and
worst_goal. Then, for each user-study scenario of the household domain, the greedy and
optimal steps of its goals (a later goal starts from the state an optimal plan of the
earlier ones reaches).

example:
  refplan bench steps --objects 10 --seeds 0,1,2
"""


CORPUS_DESCRIPTION = """\
Goal menus on a folder of planning domains and problems (IPC layout).

Every *.pddl under DIR without 'domain' in its name is a problem; its domain is
domain_<stem>.pddl, domain-<stem>.pddl, <prefix>-domain.pddl or domain.pddl beside it.
Each pair, in a child process: parse status (ok, unsupported or error with the
file:line of the fault), the root menu's seconds, --walks seeded random walks through
the menus, and Fast Downward's verdict on every distinct goal they reached (solved,
unsolvable, or unknown within --fd-time-cap-s). Stages past their budget are cut and
named (over_budget). Totals with unsolvable_offered_rate, the share of offered goals
Fast Downward proved unsolvable. Progress on stderr.

--reachability relaxed measures the delete relaxation alone, for comparison.

example:
  refplan bench corpus tests/bench/corpus --walks 5 --json
"""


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


def _positive(kind: Callable[[str], Number]) -> Callable[[str], Number]:
    def parse(text: str) -> Number:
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
        description=GOALS_DESCRIPTION,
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

    corpus = sub.add_parser(
        "corpus",
        help="goal menus on a folder of PDDL domains/problems: parse, root menu, FD verdicts",
        description=CORPUS_DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    corpus.add_argument("dir", type=Path, metavar="DIR", help="the corpus folder")
    corpus.add_argument("--seed", type=int, default=0, help="walk seed (default: 0)")
    corpus.add_argument(
        "--walks",
        type=_positive(int),
        default=corpus_bench.DEFAULT_WALKS,
        help=f"random walks per problem (default: {corpus_bench.DEFAULT_WALKS})",
    )
    corpus.add_argument(
        "--fd-time-cap-s",
        type=_positive(float),
        default=corpus_bench.DEFAULT_FD_TIME_CAP_S,
        metavar="S",
        help="CPU seconds of Fast Downward per goal "
        f"(default: {corpus_bench.DEFAULT_FD_TIME_CAP_S:g})",
    )
    corpus.add_argument(
        "--parse-budget-s",
        type=_positive(float),
        default=corpus_bench.DEFAULT_PARSE_BUDGET_S,
        metavar="S",
        help=f"wall seconds to parse a pair (default: {corpus_bench.DEFAULT_PARSE_BUDGET_S:g})",
    )
    corpus.add_argument(
        "--menus-budget-s",
        type=_positive(float),
        default=corpus_bench.DEFAULT_MENUS_BUDGET_S,
        metavar="S",
        help="wall seconds for the root menu and the walks "
        f"(default: {corpus_bench.DEFAULT_MENUS_BUDGET_S:g})",
    )
    corpus.add_argument(
        "--reachability",
        choices=("mutex", "relaxed"),
        default="mutex",
        help="the menus' pruning: mutexes on top of the relaxation, or the relaxation alone",
    )
    corpus.add_argument("--json", action="store_true", help="print the figures as JSON")
    corpus.set_defaults(_bench=_run_corpus)

    steps = sub.add_parser(
        "steps",
        help="menu steps of a simulated user: greedy menus vs the exact optimum",
        description=STEPS_DESCRIPTION,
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

    sim = sub.add_parser(
        "sim",
        help="SAPIEN simulation speed: physics step, render, real-time factor, fetch run",
        description=sim_bench.__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    sim.add_argument("--camera", default="pantry", help="the one camera (default: pantry)")
    sim.add_argument("--rate", choices=["max"], default="max", help="only max for now")
    sim.add_argument("--json", action="store_true", help="print the figures as JSON")
    sim.set_defaults(_bench=lambda args: sim_bench.run(args.camera, progress=_progress))

    perception = sub.add_parser(
        "perception",
        help="camera perception against the ground truth over the fetch run: error, time",
        description=perception_bench.__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    perception.add_argument("--json", action="store_true", help="print the figures as JSON")
    perception.set_defaults(_bench=lambda args: perception_bench.run(progress=_progress))

    bus = sub.add_parser(
        "bus",
        help="request/reply latency and publish throughput, open router vs authenticated+ACL",
        description=bus_bench.__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    bus.add_argument("--round-trips", type=_positive(int), default=bus_bench.DEFAULT_ROUND_TRIPS)
    bus.add_argument("--messages", type=_positive(int), default=bus_bench.DEFAULT_MESSAGES)
    bus.add_argument("--rounds", type=_positive(int), default=bus_bench.DEFAULT_ROUNDS)
    bus.add_argument("--json", action="store_true", help="print the figures as JSON")
    bus.set_defaults(
        _bench=lambda args: bus_bench.run(
            args.round_trips, args.messages, args.rounds, progress=_progress
        )
    )

    faults = sub.add_parser(
        "faults",
        help="kill each service of the closed-loop stack at three moments of the fetch goal",
        description=faults_bench.__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    faults.add_argument(
        "--services",
        type=_names(faults_bench.SERVICES),
        default=list(faults_bench.SERVICES),
        help="comma-separated victims (default: " + ",".join(faults_bench.SERVICES) + ")",
    )
    faults.add_argument(
        "--moments",
        type=_names(tuple(m.value for m in faults_bench.Moment)),
        default=[m.value for m in faults_bench.Moment],
        help="comma-separated moments (default: approach,grasp,carry)",
    )
    faults.add_argument(
        "--step-period-s",
        type=_positive(float),
        default=faults_bench.DEFAULT_STEP_PERIOD_S,
        help="wall seconds per robot step (default: %(default)s; real time is 0.05)",
    )
    faults.add_argument(
        "--dir", type=Path, default=None, help="keep each run's stack, log and recording here"
    )
    faults.add_argument("--json", action="store_true", help="print the rows as JSON")
    faults.set_defaults(_bench=_run_faults)

    hpn = sub.add_parser(
        "hpn",
        help="table clearing: HPN vs Fast Downward planning everything, greedy and random",
        description=hpn_bench.__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    hpn.add_argument(
        "--cups",
        type=_sizes,
        default=list(hpn_bench.DEFAULT_CUPS),
        metavar="N,N,...",
        help="table sizes (default: "
        + ",".join(map(str, hpn_bench.DEFAULT_CUPS))
        + "; 3 is the seed's scene)",
    )
    hpn.add_argument("--seed", type=int, default=0, help="scene and random-order seed (default: 0)")
    hpn.add_argument(
        "--config",
        type=Path,
        default=DEFAULT_CONFIG,
        metavar="FILE",
        help="the strategies' TOML configuration (default: domains/tableclear/tableclear.toml)",
    )
    hpn.add_argument(
        "--pick-order",
        choices=[order.value for order in PickOrder],
        default=None,
        help="the seed's pick-order heuristic for HPN's ties and the greedy sweep "
        "(default: the configuration's pick_order)",
    )
    hpn.add_argument(
        "--fd-time-cap-s",
        type=_positive(float),
        default=hpn_bench.DEFAULT_FD_TIME_CAP_S,
        metavar="S",
        help="CPU seconds of each Fast Downward plan (default: %(default)s)",
    )
    hpn.add_argument(
        "--fd-search",
        choices=list(FD_SEARCHES),
        default=DEFAULT_FD_SEARCH,
        help="Fast Downward's search for fd_execute and fd_replan (default: %(default)s, "
        "satisficing; astar-lmcut is cost-optimal)",
    )
    hpn.add_argument(
        "--dp-max-cups",
        type=_positive(int),
        default=DEFAULT_MAX_CUPS,
        metavar="N",
        help="largest size whose exact optimum is computed (default: %(default)s)",
    )
    hpn.add_argument(
        "--strategies",
        type=_names(tuple(strategy.value for strategy in Strategy)),
        default=[strategy.value for strategy in Strategy],
        help="comma-separated strategies (default: " + ",".join(s.value for s in Strategy) + ")",
    )
    hpn.add_argument("--json", action="store_true", help="print the figures as JSON")
    hpn.set_defaults(_bench=_run_hpn)

    loop = sub.add_parser(
        "loop",
        help="the paper's experiment run after run, disturbed at four moments, varied placements",
        description=loop_bench.__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    loop.add_argument("--runs", type=_positive(int), default=10, help="runs (default: 10)")
    loop.add_argument("--seed", type=int, default=0, help="draws the cups' spots (default: 0)")
    loop.add_argument(
        "--rate",
        type=rate,
        default="max",
        help="the simulation's real-time factor (default: %(default)s)",
    )
    loop.add_argument(
        "--dir",
        type=Path,
        default=REPO_ROOT / "recordings" / "loop",
        help="the runs' scenes, recordings and logs (default: %(default)s)",
    )
    loop.add_argument("--json", action="store_true", help="print the figures as JSON")
    loop.set_defaults(
        _bench=lambda args: loop_bench.run(
            args.runs, args.seed, args.dir, args.rate, progress=_progress
        )
    )


def _names(known: tuple[str, ...]) -> Callable[[str], list[str]]:
    def parse(text: str) -> list[str]:
        names = [n.strip() for n in text.split(",") if n.strip()]
        unknown = [n for n in names if n not in known]
        if unknown or not names:
            raise argparse.ArgumentTypeError(
                f"unknown {', '.join(map(repr, unknown)) or 'empty list'} (known: {', '.join(known)})"
            )
        return names

    return parse


def _run_faults(args: argparse.Namespace) -> object:
    moments = [faults_bench.Moment(m) for m in args.moments]
    if args.dir is not None:
        return faults_bench.run(
            args.services, moments, args.dir, args.step_period_s, progress=_progress
        )
    with tempfile.TemporaryDirectory(prefix="refplan-faults-") as folder:
        return faults_bench.run(
            args.services, moments, Path(folder), args.step_period_s, progress=_progress
        )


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


def _run_hpn(args: argparse.Namespace) -> object:
    try:
        config = load_config(args.config)
    except ConfigError as error:
        raise BenchError(str(error)) from None
    order = PickOrder(args.pick_order) if args.pick_order else config.pick_order
    strategies = tuple(Strategy(name) for name in args.strategies)
    return hpn_bench.run(
        args.cups,
        args.seed,
        order,
        args.fd_time_cap_s,
        args.dp_max_cups,
        strategies,
        args.fd_search,
        _progress,
    )


def _run_corpus(args: argparse.Namespace) -> object:
    settings = corpus_bench.Settings(
        seed=args.seed,
        walks=args.walks,
        fd_time_cap_s=args.fd_time_cap_s,
        parse_budget_s=args.parse_budget_s,
        menus_budget_s=args.menus_budget_s,
        reachability=args.reachability,
    )
    return corpus_bench.run(args.dir, settings, progress=_progress)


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
