"""Who may say what on a stack's bus: Zenoh access-control rules from the topic table.

Rules:
- Every user (each service of the stack, and the command line `cli`) may subscribe to
  and receive anything under `refplan/<ns>/`, and watch and query liveliness tokens.
  Reading is not what needs guarding; writing is.
- Only a topic's owners may publish on it; only a queryable's owners may declare it,
  receive its queries and reply; only its callers may query it and receive the replies.
  `rpc/<service>`, `inputs/<service>`, `log/<service>` and `health/<service>` belong to that service alone
  (the command line has none: it serves nothing, publishes nothing).
- Publishers keep a cache of their last samples (Zenoh's advanced publishers, see
  `ZenohBus.put_raw`) under `<key>/@adv/...`, which `**` does not match (a chunk that
  starts with `@` matches only itself): a key's owners may serve that cache, and every
  user may fetch from it (a restarted recorder does) and watch it.
- Default is deny: a key no rule names cannot be written by anyone. `OWNERS` holds one
  entry per topic of `schemas.catalogue.TOPICS` (a test checks that it stays so).
- The supervisor hosts the router in its own process: its session is not subject to
  these rules (Zenoh filters what crosses a transport).
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import msgspec

from schemas.base import KEY_ROOT, Kind, Topic
from schemas.camera import CAMERA_IMAGE, CAMERA_INFO
from schemas.catalogue import TOPICS
from schemas.clock import CLOCK
from schemas.disturb import SIM_DISTURB
from schemas.execution import EXECUTOR_EVENTS, EXECUTOR_GOAL
from schemas.goals import GOALS_MENU, GOALS_SESSION, GOALS_SESSION_OWNER
from schemas.health import HEALTH
from schemas.log import LOG
from schemas.perception import PERCEPTION_OBJECTS, PERCEPTION_SCENE
from schemas.plans import PLANNER_PLAN
from schemas.plantree import PLANNER_TREE
from schemas.recorder import RECORDER_STATUS, RECORDER_STATUS_QUERY
from schemas.rpc import RPC_EXCHANGE
from schemas.scene3d import SIM_SCENE, SIM_TF
from schemas.sim import SIM_INPUT, SIM_TRUTH
from schemas.skills import SIM_SKILL, SIM_SKILL_CANCEL, SIM_SKILL_EVENTS
from schemas.supervisor import SUPERVISOR_STATUS
from schemas.taken import TAKEN_INPUTS
from schemas.world import KB_DELTA, KB_QUERY, KB_STATE, KB_UPDATE
from services.runtime.credentials import CLI_USER

SELF = "<self>"  # the key's `*` is the user's own name
EVERYONE = "<everyone>"
SUPERVISOR = "supervisor"  # the router's own session: not a user, listed for the reader
ROBOT = ("skills", "sim")  # today the symbolic skill server; the SAPIEN simulation next
PERCEPTION = "perception"
CACHE = "@adv"  # the chunk under which Zenoh's advanced publishers serve their caches


class Access(msgspec.Struct, frozen=True, kw_only=True):
    """Who publishes (or serves, for a queryable) a topic, and who may call it."""

    owners: tuple[str, ...]
    callers: tuple[str, ...] = ()


OWNERS: dict[str, Access] = {
    CLOCK.path: Access(owners=ROBOT),
    CAMERA_IMAGE.path: Access(owners=("sim",)),
    CAMERA_INFO.path: Access(owners=("sim",)),
    SIM_TRUTH.path: Access(owners=("sim",)),
    SIM_INPUT.path: Access(owners=("sim",)),
    SIM_TF.path: Access(owners=("sim",)),
    SIM_SCENE.path: Access(owners=("sim",)),
    SIM_SKILL.path: Access(owners=ROBOT, callers=("executor",)),
    SIM_SKILL_EVENTS.path: Access(owners=ROBOT),
    SIM_SKILL_CANCEL.path: Access(owners=ROBOT, callers=("executor",)),
    SIM_DISTURB.path: Access(owners=ROBOT, callers=(CLI_USER,)),  # a tester's disturbances
    PERCEPTION_OBJECTS.path: Access(owners=(PERCEPTION,)),
    PERCEPTION_SCENE.path: Access(owners=(PERCEPTION,)),
    KB_STATE.path: Access(owners=("kb",)),
    KB_DELTA.path: Access(owners=("kb",)),
    KB_QUERY.path: Access(owners=("kb",), callers=(EVERYONE,)),
    KB_UPDATE.path: Access(owners=("kb",), callers=(*ROBOT, PERCEPTION)),
    GOALS_SESSION.path: Access(owners=("goals",), callers=(CLI_USER,)),
    GOALS_MENU.path: Access(owners=("goals",)),
    GOALS_SESSION_OWNER.path: Access(owners=(CLI_USER,)),  # a session's client holds it
    PLANNER_PLAN.path: Access(owners=("planner",), callers=("executor", "goals", CLI_USER)),
    PLANNER_TREE.path: Access(owners=("planner",)),
    EXECUTOR_GOAL.path: Access(owners=("executor",), callers=(CLI_USER, "goals")),
    EXECUTOR_EVENTS.path: Access(owners=("executor",)),
    SUPERVISOR_STATUS.path: Access(owners=(SUPERVISOR,), callers=(CLI_USER,)),
    RECORDER_STATUS.path: Access(owners=("recorder",)),
    RECORDER_STATUS_QUERY.path: Access(owners=("recorder",), callers=(EVERYONE,)),
    RPC_EXCHANGE.path: Access(owners=(SELF,)),
    TAKEN_INPUTS.path: Access(owners=(SELF,)),
    HEALTH.path: Access(owners=(SELF,)),
    LOG.path: Access(owners=(SELF,)),
}


def access_control(namespace: str, users: Iterable[str]) -> dict[str, Any]:
    """The router's `access_control` config for `users` of a system in `namespace`."""
    users = list(users)
    root = f"{KEY_ROOT}/{namespace}"
    everything = [f"{root}/**", f"{root}/**/{CACHE}/**"]
    shared = [
        _rule("read", ["ingress"], ["declare_subscriber", "declare_liveliness_subscriber",
                                    "liveliness_query"], everything),
        _rule("receive", ["egress"], ["put", "declare_subscriber", "declare_queryable",
                                      "liveliness_token"], everything),
        # History queries: a recorder asks `<its pattern>/@adv/**`, wider than any one
        # cache, so every user may be asked; only owners may answer (`<user>-cache`),
        # with samples under the published key itself.
        _rule("fetch-history", ["ingress"], ["query"], [f"{root}/**/{CACHE}/**"]),
        _rule("history-asked", ["egress"], ["query"], [f"{root}/**/{CACHE}/**"]),
        _rule("history", ["egress"], ["reply"], everything),
    ]  # fmt: skip
    rules = list(shared)
    policies = []
    for user in users:
        own = [rule for rule in _rules_of(user, namespace) if rule["key_exprs"]]
        rules += own
        policies.append(
            {
                "id": f"{user}-policy",
                "rules": [r["id"] for r in shared + own],
                "subjects": [f"{user}-subject"],
            }
        )
    return {
        "enabled": True,
        "default_permission": "deny",
        "rules": rules,
        "subjects": [{"id": f"{user}-subject", "usernames": [user]} for user in users],
        "policies": policies,
    }


def _rules_of(user: str, namespace: str) -> list[dict[str, Any]]:
    publishes, serves, calls, tokens = [], [], [], []
    for topic in TOPICS:
        access = OWNERS[topic.path]
        own_key = SELF in access.owners and user != CLI_USER  # the CLI serves nothing
        owned = user in access.owners or own_key
        key = _key(topic, namespace, user if own_key else None)
        match topic.kind:
            case Kind.PUB if owned:
                publishes.append(key)
            case Kind.QUERYABLE:
                if owned:
                    serves.append(key)
                if user in access.callers or EVERYONE in access.callers:
                    calls.append(key)
            case Kind.LIVELINESS if owned:
                tokens.append(key)
    caches = [f"{key}/{CACHE}/**" for key in publishes]
    return [
        _rule(f"{user}-publish", ["ingress"], ["put"], publishes),
        _rule(
            f"{user}-cache",
            ["ingress"],
            ["declare_queryable", "reply", "put", "liveliness_token"],
            caches,
        ),
        _rule(f"{user}-history", ["ingress"], ["reply"], publishes),
        _rule(f"{user}-serve", ["ingress"], ["declare_queryable", "reply"], serves),
        _rule(f"{user}-served", ["egress"], ["query"], serves),
        _rule(f"{user}-call", ["ingress"], ["query"], calls),
        _rule(f"{user}-answered", ["egress"], ["reply"], calls),
        _rule(f"{user}-token", ["ingress"], ["liveliness_token"], tokens),
    ]


def _key(topic: Topic[Any, Any], namespace: str, own_name: str | None) -> str:
    return topic.key(namespace, own_name) if own_name is not None else topic.pattern(namespace)


def _rule(id_: str, flows: list[str], messages: list[str], keys: list[str]) -> dict[str, Any]:
    return {
        "id": id_,
        "permission": "allow",
        "flows": flows,
        "messages": messages,
        "key_exprs": keys,
    }
