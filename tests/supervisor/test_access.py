"""The access-control rules derived from the topic table (no processes)."""

from __future__ import annotations

from typing import Any

from schemas.catalogue import TOPICS
from services.supervisor.access import OWNERS, access_control

USERS = ["recorder", "kb", "goals", "planner", "skills", "executor", "cli"]


def allowed(acl: dict[str, Any], user: str, flow: str, message: str) -> set[str]:
    """The key expressions `user` may use with `message` in `flow`."""
    (policy,) = [p for p in acl["policies"] if p["subjects"] == [f"{user}-subject"]]
    rules = {r["id"]: r for r in acl["rules"]}
    return {
        key
        for rule_id in policy["rules"]
        for key in rules[rule_id]["key_exprs"]
        if flow in rules[rule_id]["flows"] and message in rules[rule_id]["messages"]
    }


def test_every_topic_of_the_catalogue_has_owners_and_no_entry_is_stale() -> None:
    paths = {t.path for t in TOPICS}
    assert sorted(paths - OWNERS.keys()) == [], "add them to services/supervisor/access.py"
    assert sorted(OWNERS.keys() - paths) == []


def test_only_the_kb_publishes_deltas_and_serves_queries_and_updates() -> None:
    acl = access_control("default", USERS)
    assert acl["default_permission"] == "deny"
    for user in USERS:
        publishes = allowed(acl, user, "ingress", "put")
        serves = allowed(acl, user, "ingress", "declare_queryable")
        assert ("refplan/default/kb/delta" in publishes) == (user == "kb"), user
        assert ("refplan/default/kb/query" in serves) == (user == "kb"), user
        assert ("refplan/default/planner/plan" in serves) == (user == "planner"), user
        assert ("refplan/default/sim/skill" in serves) == (user == "skills"), user
        # Each service writes its own rpc/log records and health token, nobody else's.
        tokens = allowed(acl, user, "ingress", "liveliness_token")
        if user != "cli":
            assert {f"refplan/default/{k}/{user}" for k in ("rpc", "log")} <= publishes
            assert f"refplan/default/health/{user}" in tokens
        assert not {k for k in publishes if k.endswith("/rpc/*") or k.endswith("/log/*")}
    assert allowed(acl, "skills", "ingress", "query") >= {"refplan/default/kb/update"}
    assert "refplan/default/kb/update" not in allowed(acl, "cli", "ingress", "query")
    assert allowed(acl, "cli", "ingress", "query") >= {
        "refplan/default/kb/query",
        "refplan/default/planner/plan",
        "refplan/default/executor/goal",
        "refplan/default/goals/session",
        "refplan/default/supervisor/status",
        "refplan/default/sim/disturb",  # refplan disturb
    }
    assert allowed(acl, "cli", "ingress", "put") == set()
    # Only the simulation draws the 3D scene for viewers.
    for user in [*USERS, "sim"]:
        publishes = allowed(access_control("default", [*USERS, "sim"]), user, "ingress", "put")
        for key in ("refplan/default/sim/tf", "refplan/default/sim/scene"):
            assert (key in publishes) == (user == "sim"), (user, key)


def test_rule_ids_are_unique_and_no_rule_is_empty() -> None:
    acl = access_control("lab-2", USERS)
    ids = [r["id"] for r in acl["rules"]]
    assert len(ids) == len(set(ids))
    assert all(r["key_exprs"] for r in acl["rules"])
    assert all(k.startswith("refplan/lab-2/") for r in acl["rules"] for k in r["key_exprs"])
