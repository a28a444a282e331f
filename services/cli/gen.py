"""`refplan gen`: write a randomly generated problem of a domain as PDDL."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path

from services.cli.exits import EXIT_USAGE
from services.scenarios import household
from services.scenarios.errors import ScenarioError
from services.scenarios.world import World

NAME = "gen"
HELP = "Generate a random problem (initial state, no goal) of a domain as PDDL."

GENERATORS: dict[str, Callable[[int, int], World]] = {"household": household.generate}


def _non_negative_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected a number >= 0, got {value}")
    return value


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.formatter_class = argparse.RawDescriptionHelpFormatter
    parser.epilog = (
        "household: the paper's five-room household (domains/household/domain.pddl).\n"
        "  N world objects split 15% cups, 30% glasses, 20% bottles, 15% vases, 20% flowers,\n"
        "  placed on the furniture (flowers also in vases), with random contents, colours\n"
        "  and glass shapes. The same --objects and --seed always give the same file.\n"
        "\nexample: refplan gen household --objects 100 --seed 7 --out /tmp/h100.pddl"
    )
    parser.add_argument("domain", choices=sorted(GENERATORS), help="which generator to run")
    parser.add_argument(
        "--objects",
        type=_non_negative_int,
        required=True,
        metavar="N",
        help="number of world objects (transportables) to generate",
    )
    parser.add_argument("--seed", type=int, default=0, metavar="S", help="random seed (default: 0)")
    parser.add_argument(
        "--out",
        type=Path,
        metavar="FILE",
        help="write the problem to FILE instead of standard output",
    )


def run(args: argparse.Namespace) -> int:
    try:
        text = GENERATORS[args.domain](args.objects, args.seed).to_pddl()
    except ScenarioError as error:
        print(f"refplan gen {args.domain}: {error}", file=sys.stderr)
        return EXIT_USAGE
    if args.out is None:
        sys.stdout.write(text)
        return 0
    try:
        args.out.write_text(text, encoding="utf-8")
    except OSError as error:
        print(
            f"refplan gen: cannot write --out {str(args.out)!r}: {error.strerror}", file=sys.stderr
        )
        return EXIT_USAGE  # a file we cannot write is a bad argument (README: exit 2)
    print(f"wrote {args.out} ({args.objects} objects, seed {args.seed})", file=sys.stderr)
    return 0
