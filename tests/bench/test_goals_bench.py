"""`bench goals` end to end on tiny worlds, and its argument checks."""

from __future__ import annotations

import argparse
import json
import re

import pytest

from services.bench import goals_bench, heartbeat
from services.cli import bench


@pytest.mark.integration
def test_rows_have_every_field_from_real_measurements():
    rows = goals_bench.run([3, 12], seed=1, walks=4)
    assert [row["objects"] for row in rows] == [3, 12]
    for row in rows:
        assert tuple(row) == goals_bench.FIELDS
        assert row["reachability_s"] > 0 and row["root_menu_s"] > 0
        assert row["reachability_cpu_s"] > 0 and row["root_menu_cpu_s"] > 0
        assert row["peak_rss_mb"] > 1
        assert row["fd_explore_status"] == "ok" and row["fd_explore_cap"] is None
        assert row["fd_explore_s"] > 0 and row["fd_explore_cpu_s"] > 0
        assert row["fd_ground_actions"] > 0
        if row["refinements"]:
            assert 0 < row["refine_p50_s"] <= row["refine_p95_s"]
    assert rows[1]["fd_ground_actions"] > rows[0]["fd_ground_actions"]


@pytest.mark.integration
def test_a_capped_baseline_is_reported_not_raised():
    # 40 objects take Fast Downward several CPU seconds; a heavily loaded machine may hit
    # the wall-clock stop (3x the cap) first.
    (row,) = goals_bench.run([40], seed=0, walks=1, time_cap_s=1)
    assert row["fd_explore_status"] == "over_cap" and row["fd_explore_cap"] in ("time", "wall")
    assert row["fd_explore_s"] is None and row["fd_ground_actions"] is None
    assert row["fd_explore_cpu_s"] is None


@pytest.mark.integration
def test_cli_prints_json_rows_on_stdout_and_progress_on_stderr(capsys):
    parser = argparse.ArgumentParser(prog="refplan bench")
    bench.add_arguments(parser)
    args = parser.parse_args(["goals", "--objects", "2", "--walks", "1", "--json"])
    assert bench.run(args) == 0
    out, err = capsys.readouterr()
    assert json.loads(out)[0]["objects"] == 2
    assert "2 objects" in err


@pytest.mark.parametrize(
    ("argv", "complaint"),
    [
        (["goals", "--objects", "10,ten"], "'10,ten'"),
        (["goals", "--objects", "10,-5"], "-5"),
        (["steps", "--seeds", "1,a"], "'1,a'"),
        (["steps", "--objects", "0"], "'0'"),
        (["goals", "--walks", "0"], "'0'"),
        (["goals", "--fd-time-cap-s", "soon"], "'soon'"),
    ],
)
def test_bad_arguments_are_quoted(capsys, argv, complaint):
    parser = argparse.ArgumentParser(prog="refplan bench")
    bench.add_arguments(parser)
    with pytest.raises(SystemExit):
        parser.parse_args(argv)
    assert complaint in capsys.readouterr().err


@pytest.mark.integration
def test_progress_says_how_long_each_child_has_run(capsys, monkeypatch):
    """While a child measures (Fast Downward grounds for minutes on large worlds), the
    elapsed time is printed on stderr every few seconds."""
    monkeypatch.setattr(heartbeat, "HEARTBEAT_S", 0.05)
    parser = argparse.ArgumentParser(prog="refplan bench")
    bench.add_arguments(parser)
    assert bench.run(parser.parse_args(["goals", "--objects", "2", "--walks", "1"])) == 0
    err = capsys.readouterr().err
    assert re.search(r"bench: 2 objects: Fast Downward grounding: \d+\.\d s elapsed", err), err
    assert re.search(r"bench: 2 objects: goal menus: \d+\.\d s elapsed", err), err


@pytest.mark.parametrize("benchmark", ["goals", "steps"])
def test_help_is_plain_text(capsys, benchmark):
    parser = argparse.ArgumentParser(prog="refplan bench")
    bench.add_arguments(parser)
    with pytest.raises(SystemExit):
        parser.parse_args([benchmark, "--help"])
    text = capsys.readouterr().out
    assert f"refplan bench {benchmark} --" in text, "an example"
    for markup in ("``", ":mod:", ":func:", ":data:", ":class:", "`"):
        assert markup not in text, f"{markup!r} in the help of {benchmark}"
