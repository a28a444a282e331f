"""The services decision replay rebuilds, found where each service registers itself.

A service takes part in replay by having a module `services/<package>/replay.py` with:

    SERVICE: str                   # its name on the bus
    CONSUMES: tuple[Topic, ...]    # what it takes in: topics it subscribes, queryables it serves
    PRODUCES: tuple[Topic, ...]    # what it puts out: topics it publishes, queryables it asks
    NEEDS: tuple[str, ...]         # the run inputs it is built from (domain, problem, ...)
    AFTER: tuple[str, ...]         # services to build before it (if they are replayed)
    REPORTS: tuple[Topic, ...]     # optional: queryables it asks whose every reply it says
                                   # it took (`schemas.taken.ReplyTaken` on inputs/<service>)
    def build(bus: Bus, files: Mapping[str, str]) -> None
                                   # start it on `bus` (a MemoryBus) from the run's files
    def rebuild(bus: Bus, files: Mapping[str, str], resumed: object) -> None
                                   # optional: start it as a process that restarted in the
                                   # run, taking up `resumed` (its `Started` record)

A recorded exchange on a queryable that a rebuilt service serves is an input of that service
only if no rebuilt service asks the queryable; otherwise its rebuilt asker asks it again. When
every rebuilt asker REPORTS the queryable, an exchange that none of them says it took was
asked by a client outside the replay (the command line), and is fed as an input too.

A `replay.py` that declares no `SERVICE` (the command line's `replay` subcommand) is not a
registration. Replay feeds each rebuilt service the recorded messages of what it consumes unless another
rebuilt service produces them, and answers the queryables they ask that no rebuilt service
serves from the recorded replies. So the simulation and perception join replay by adding
their own `replay.py`; nothing here changes.

A service that restarts within a run says so on `inputs/<service>` (`schemas.taken.Started`);
replay then ends the replayed process where the recorded one last spoke and starts a new one
with `rebuild` where the recorded one started. A service without `rebuild` is replayed as one
process through the whole run (the kb resumes from its journal exactly; the planner keeps no
state).
"""

from __future__ import annotations

import importlib
import importlib.util
import pkgutil
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from types import ModuleType
from typing import Any

import services
from schemas.base import Kind, Topic
from services.replay.errors import ReplayError
from services.runtime.bus import Bus

MODULE = "replay"
Build = Callable[[Bus, Mapping[str, str]], None]
Rebuild = Callable[[Bus, Mapping[str, str], object], None]


@dataclass(frozen=True)
class Registration:
    service: str
    consumes: tuple[Topic[Any, Any], ...]
    produces: tuple[Topic[Any, Any], ...]
    needs: tuple[str, ...]
    after: tuple[str, ...]
    build: Build
    module: str
    rebuild: Rebuild | None = None
    reports: tuple[Topic[Any, Any], ...] = ()


def discover() -> tuple[Registration, ...]:
    """Every registered service, in build order: each after those in its AFTER, otherwise
    by name."""
    found = []
    for package in sorted(m.name for m in pkgutil.iter_modules(services.__path__) if m.ispkg):
        name = f"services.{package}.{MODULE}"
        if package != MODULE and importlib.util.find_spec(name) is not None:
            module = importlib.import_module(name)
            if hasattr(module, "SERVICE"):
                found.append(registration_of(module))
    return build_order(found)


def registration_of(module: ModuleType) -> Registration:
    """The registration a service's replay module declares; ReplayError naming the module
    and the attribute if one is missing or of the wrong kind."""

    def attribute(name: str, check: Callable[[object], bool], kind: str) -> object:
        value = getattr(module, name, None)
        if value is None or not check(value):
            raise ReplayError(f"{module.__name__}: {name} must be {kind}, got {value!r}")
        return value

    def topics(name: str) -> tuple[Topic[Any, Any], ...]:
        value = attribute(name, _tuple_of(Topic), "a tuple of schemas Topics")
        return value  # type: ignore[return-value]

    def names(name: str) -> tuple[str, ...]:
        value = attribute(name, _tuple_of(str), "a tuple of names")
        return value  # type: ignore[return-value]

    service = attribute("SERVICE", lambda v: isinstance(v, str) and v != "", "a service name")
    build = attribute("build", callable, "a function build(bus, files)")
    return Registration(
        service=str(service),
        consumes=topics("CONSUMES"),
        produces=topics("PRODUCES"),
        needs=names("NEEDS"),
        after=names("AFTER"),
        build=build,  # type: ignore[arg-type]
        module=module.__name__,
        rebuild=_optional_callable(module, "rebuild"),
        reports=topics("REPORTS") if hasattr(module, "REPORTS") else (),
    )


def _optional_callable(module: ModuleType, name: str) -> Any:
    value = getattr(module, name, None)
    if value is not None and not callable(value):
        raise ReplayError(f"{module.__name__}: {name} must be a function, got {value!r}")
    return value


def _tuple_of(kind: type) -> Callable[[object], bool]:
    return lambda value: isinstance(value, tuple) and all(isinstance(v, kind) for v in value)


def build_order(registrations: list[Registration]) -> tuple[Registration, ...]:
    """Repeatedly the first (by name) whose replayed AFTER services are all placed."""
    names = {r.service for r in registrations}
    pending = sorted(registrations, key=lambda r: r.service)
    placed: list[Registration] = []
    while pending:
        done = {r.service for r in placed}
        ready = next(
            (r for r in pending if all(a in done or a not in names for a in r.after)), None
        )
        if ready is None:
            cycle = ", ".join(r.service for r in pending)
            raise ReplayError(f"replay registrations wait on each other: {cycle}")
        pending.remove(ready)
        placed.append(ready)
    return tuple(placed)


def fed_topics(registrations: tuple[Registration, ...]) -> dict[str, Topic[Any, Any]]:
    """Topics (by path) whose recorded messages replay feeds: consumed by a rebuilt service,
    produced by none; not liveliness tokens (no message records them: where a service saw
    one change, its `inputs/<service>` record says)."""
    produced = {t.path for r in registrations for t in r.produces}
    return {
        t.path: t
        for r in registrations
        for t in r.consumes
        if t.path not in produced and t.kind is not Kind.LIVELINESS
    }


def answered_topics(registrations: tuple[Registration, ...]) -> dict[str, Topic[Any, Any]]:
    """Queryables (by path) a rebuilt service asks and none serves: replay answers them with
    the recorded replies."""
    served = {t.path for r in registrations for t in r.consumes}
    return {
        t.path: t
        for r in registrations
        for t in r.produces
        if t.kind is Kind.QUERYABLE and t.path not in served
    }


def reported_topics(registrations: tuple[Registration, ...]) -> frozenset[str]:
    """Gated queryables (by path) whose every rebuilt asker reports the replies it took:
    their exchanges that no asker took came from clients outside the replay."""
    gated = gated_topics(registrations)
    return frozenset(
        path
        for path in gated
        if all(
            path in {t.path for t in r.reports}
            for r in registrations
            if path in {t.path for t in r.produces}
        )
    )


def gated_topics(registrations: tuple[Registration, ...]) -> dict[str, Topic[Any, Any]]:
    """Queryables (by path) a rebuilt service asks and another serves: their replies are
    held to their recorded place (`gate`)."""
    served = {t.path for r in registrations for t in r.consumes}
    return {
        t.path: t
        for r in registrations
        for t in r.produces
        if t.kind is Kind.QUERYABLE and t.path in served
    }
