"""`refplan disturb`: a person changes the world under the running robot.

    refplan disturb move cup1 shelf-right            # to a free spot on that furniture
    refplan disturb move cup1 --pose 2.5,0.2,0.78    # to a world pose (the simulation)
    refplan disturb remove cup1
    refplan disturb add cup1 dining-table            # put an object of the world back
    refplan disturb move cup1 shelf-right --on grasp:started
    refplan disturb remove cup1 --at-s 12.5

The disturbance goes to the robot on `sim/disturb` (the SAPIEN simulation or the symbolic
skill server, whichever the stack runs), which applies it at a step boundary: now (the
next step), at a sim time (`--at-s`), or when a skill of an action reaches a status
(`--on ACTION[:STATUS]`, status `started` by default). Its effect reaches the kb as the
facts the world then shows (`refplan watch --deltas` shows them).

Rules
    - Names are checked against the kb's world before anything is sent: the object must
      be a transportable of the world, the destination a furniture, the action one of
      the domain; a misspelt one is an error with the closest known names (exit 2).
    - `add` puts back an object of the world (one removed before): the kb's world and
      the scene hold a fixed set of objects, so a name they lack is refused, not made up.
    - `--at-s` must lie ahead of the robot's clock (read from `sim/clock`); a past time is
      an error naming both times.
    - A robot that cannot do it (the symbolic one moves objects to named places only)
      refuses, and the command says why (exit 2).
"""

from __future__ import annotations

import argparse
import math
import threading
import uuid

import msgspec

from schemas.camera import Pose
from schemas.clock import CLOCK, Clock
from schemas.disturb import (
    SIM_DISTURB,
    AddObject,
    AtStep,
    Change,
    Disturbance,
    MoveObject,
    OnSkill,
    RemoveObject,
    Trigger,
)
from schemas.skills import SkillStatus
from schemas.world import KB_QUERY, StateQuery, WorldState
from services.cli.client import (
    CommandError,
    add_connection_arguments,
    add_domain_argument,
    connect,
    fail,
    load_world_domain,
    request,
)
from services.cli.exits import EXIT_OK, EXIT_USAGE
from services.cli.names import unknown
from services.pddl import Domain
from services.runtime.bus import Bus

NAME = "disturb"
HELP = "a person moves, removes or adds an object: now, at a sim time or on a skill event"
ROBOT = "robot"
CHANGES = ("move", "remove", "add")
TRANSPORTABLE = "transportable"
FURNITURE = "furniture"
NS_PER_S = 1_000_000_000

EXAMPLES = """\
examples:
  refplan disturb move cup1 shelf-right
  refplan disturb move cup1 shelf-right --on grasp:started
  refplan disturb move cup1 --pose 2.5,0.2,0.78
  refplan disturb remove cup1 --at-s 12.5
  refplan disturb add cup1 dining-table

exit status: 0 the robot accepted it, 1 no system (or no answer), 2 bad arguments or a
disturbance the robot refused
"""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.epilog = EXAMPLES
    parser.formatter_class = argparse.RawDescriptionHelpFormatter
    parser.add_argument("change", choices=CHANGES, help="what the person does")
    parser.add_argument("object", help="the object (a transportable of the world)")
    parser.add_argument(
        "to", nargs="?", default="", help="move/add: the furniture it goes on (or give --pose)"
    )
    parser.add_argument(
        "--pose",
        default="",
        metavar="X,Y,Z",
        help="move/add: a world position in metres instead of a furniture (upright)",
    )
    when = parser.add_mutually_exclusive_group()
    when.add_argument(
        "--at-s", type=float, default=None, metavar="S", help="at sim time S (seconds)"
    )
    when.add_argument(
        "--on",
        default="",
        metavar="ACTION[:STATUS]",
        help="when a skill of ACTION reaches STATUS (started, succeeded, failed; default started)",
    )
    parser.add_argument("--id", default="", help="the disturbance's id (default: cli-<hex>)")
    add_domain_argument(parser)
    add_connection_arguments(parser)


def run(args: argparse.Namespace) -> int:
    try:
        change = change_from_args(args)  # before connecting: a usage error needs no system
        on = trigger_on(args.on) if args.on else None
        if args.at_s is not None and not (math.isfinite(args.at_s) and args.at_s >= 0):
            raise CommandError(f"--at-s must be a sim time in seconds >= 0, got {args.at_s}", 2)
        disturbance_id = args.id or f"cli-{uuid.uuid4().hex[:8]}"
        bus = connect(args, NAME)
        with bus:
            ticks = _clock_watch(bus) if args.at_s is not None else None
            world = request(bus, KB_QUERY, StateQuery(), "kb", args.timeout)
            domain = load_world_domain(world.domain, args.domain)
            change = check_names(change, on, world, domain)
            when: Trigger | None = on
            if ticks is not None:
                when = AtStep(step=_step_at(args.at_s, ticks, args.timeout))
            disturbance = Disturbance(disturbance_id=disturbance_id, change=change, when=when)
            request(bus, SIM_DISTURB, disturbance, ROBOT, args.timeout)
    except CommandError as error:
        return fail(NAME, error)
    print(f"{disturbance_id} accepted: {change_text(change)}, {when_text(when, args.at_s)}")
    return EXIT_OK


def change_from_args(args: argparse.Namespace) -> Change:
    """The change the arguments ask for; CommandError (EXIT_USAGE) if they do not fit."""
    pose = _pose(args.pose) if args.pose else None
    if args.change == "remove":
        if args.to or pose is not None:
            raise CommandError("remove takes no destination (no furniture, no --pose)", 2)
        return RemoveObject(object=args.object)
    if args.to and pose is not None:
        raise CommandError(f"{args.change}: give a furniture or --pose, not both", EXIT_USAGE)
    if not args.to and pose is None:
        raise CommandError(f"{args.change}: say where to: a furniture or --pose X,Y,Z", 2)
    if args.change == "move":
        return MoveObject(object=args.object, to=args.to, pose=pose)
    # The type is the world's, filled in by `check_names` once the world is known.
    return AddObject(object=args.object, object_type="", to=args.to, pose=pose)


def trigger_on(text: str) -> OnSkill:
    """`grasp` or `grasp:started` -> OnSkill; CommandError (EXIT_USAGE) if malformed."""
    action, _, status = text.partition(":")
    statuses = {s.value: s for s in SkillStatus}
    if not action:
        raise CommandError(f"--on {text!r}: expected ACTION[:STATUS], e.g. grasp:started", 2)
    if status and status not in statuses:
        raise CommandError(
            f"--on {text!r}: {unknown('skill status', status, statuses)}", EXIT_USAGE
        )
    return OnSkill(action=action, status=statuses[status] if status else SkillStatus.STARTED)


def check_names(change: Change, on: OnSkill | None, world: WorldState, domain: Domain) -> Change:
    """`change` if every name of the disturbance is one of the world's, of the right kind
    (module rules), an added object's type filled in; CommandError (EXIT_USAGE) otherwise."""
    kinds = world.objects

    def of_kind(kind: str) -> list[str]:
        return [n for n, t in kinds.items() if domain.is_subtype(t, kind)]

    movable = of_kind(TRANSPORTABLE)
    if change.object not in movable:
        raise CommandError(unknown("object", change.object, movable), EXIT_USAGE)
    to = change.to if isinstance(change, (MoveObject, AddObject)) else ""
    furniture = of_kind(FURNITURE)
    if to and to not in furniture:
        raise CommandError(unknown("furniture", to, furniture), EXIT_USAGE)
    if on is not None and on.action not in domain.actions:
        raise CommandError(f"--on: {unknown('action', on.action, domain.actions)}", EXIT_USAGE)
    if isinstance(change, AddObject):
        return msgspec.structs.replace(change, object_type=kinds[change.object])
    return change


def _pose(text: str) -> Pose:
    parts = text.split(",")
    try:
        x, y, z = (float(p) for p in parts)
    except ValueError:
        raise CommandError(
            f"--pose {text!r}: expected X,Y,Z in metres, e.g. 2.5,0.2,0.78", EXIT_USAGE
        ) from None
    if not all(math.isfinite(v) for v in (x, y, z)):
        raise CommandError(f"--pose {text!r}: coordinates must be finite", EXIT_USAGE)
    return Pose(position=(x, y, z))


class _Ticks:
    """The robot's latest clock tick, as it arrives."""

    def __init__(self) -> None:
        self.latest: Clock | None = None
        self.arrived = threading.Event()

    def on_tick(self, tick: Clock, _key: str) -> None:
        self.latest = tick
        self.arrived.set()


def _clock_watch(bus: Bus) -> _Ticks:
    ticks = _Ticks()
    bus.subscribe(CLOCK, ticks.on_tick)
    return ticks


def _step_at(at_s: float, ticks: _Ticks, timeout_s: float) -> int:
    """The first step at or after sim time `at_s`, which must lie ahead of the clock."""
    if not ticks.arrived.wait(timeout_s):
        raise CommandError(
            f"no robot clock on sim/clock within {timeout_s:g} s: is a robot running?"
        )
    tick = ticks.latest
    assert tick is not None
    step = math.ceil(round(at_s * NS_PER_S) / tick.dt_ns)
    if step <= tick.step:
        raise CommandError(
            f"--at-s {at_s:g}: sim time is already {tick.stamp_ns / NS_PER_S:g} s "
            f"(step {tick.step}); give a later time, or none for now",
            EXIT_USAGE,
        )
    return step


def change_text(change: Change) -> str:
    match change:
        case RemoveObject(object=obj):
            return f"remove {obj}"
        case MoveObject(object=obj, to=to, pose=pose) | AddObject(object=obj, to=to, pose=pose):
            verb = "move" if isinstance(change, MoveObject) else "add"
            where = to or ("(" + ", ".join(f"{v:g}" for v in pose.position) + ")" if pose else "")
            return f"{verb} {obj} to {where}"
    raise AssertionError(change)


def when_text(when: Trigger | None, at_s: float | None) -> str:
    match when:
        case None:
            return "now"
        case AtStep(step=step):
            return f"at {at_s:g} s (step {step})"
        case OnSkill(action=action, status=status):
            return f"when a {action} skill is {status.value}"
    raise AssertionError(when)
