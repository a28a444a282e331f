from __future__ import annotations

import pytest

from services.bench import hpn_bench
from services.tableclear.order import PickOrder
from services.tableclear.strategies import Strategy

PERTURBATIONS = {
    "cup_moved",
    "cup_removed",
    "cup_added",
    "cup_on_tray",
    "tray_moved",
    "grasp_fails",
}


def test_smoke_hpn_and_the_sweeps_on_small_tables():
    strategies = (Strategy.HPN, Strategy.GREEDY, Strategy.RANDOM)
    result = hpn_bench.run([3, 4], 0, PickOrder.MIN_EE_DISTANCE, strategies=strategies)
    rows = result["rows"]
    assert isinstance(rows, list) and len(rows) == 6
    for row in rows:
        assert set(row["success"]) == PERTURBATIONS
        assert row["optimum"] is not None and row["gap_to_optimum"] >= -1e-9  # nothing beats it
        assert row["execution_cost"]["total"] == pytest.approx(
            row["execution_cost"]["base"] + row["execution_cost"]["arm"], abs=2e-3
        )
    hpn = [row for row in rows if row["strategy"] == "hpn"]
    assert all(row["success_undisturbed"] and row["success_rate"] == 1.0 for row in hpn)
    assert all(row["time_to_first_action_s"] is not None for row in hpn)


def test_a_table_of_no_cups_is_refused():
    with pytest.raises(hpn_bench.BenchError, match="at least 1 cup"):
        hpn_bench.run([0], 0, PickOrder.MIN_EE_DISTANCE, strategies=(Strategy.HPN,))


def test_an_unknown_search_is_refused():
    with pytest.raises(hpn_bench.BenchError, match="unknown Fast Downward search 'gbfs'"):
        hpn_bench.run([3], 0, PickOrder.MIN_EE_DISTANCE, fd_search="gbfs")


@pytest.mark.integration
def test_the_optimal_search_plans_the_seed_table_at_its_optimum():
    rows = hpn_bench.run(
        [3],
        0,
        PickOrder.MIN_EE_DISTANCE,
        fd_time_cap_s=60,
        strategies=(Strategy.FD_EXECUTE,),
        fd_search="astar-lmcut",
    )["rows"]
    (blind,) = rows  # type: ignore[misc]
    assert blind["fd_search"] == "astar-lmcut"
    assert blind["success_undisturbed"] and abs(blind["gap_to_optimum"]) < 1e-3  # mm rounding


@pytest.mark.integration
def test_fast_downward_plans_ten_cups_and_fails_blind_when_disturbed():
    strategies = (Strategy.FD_EXECUTE, Strategy.FD_REPLAN)
    rows = hpn_bench.run(
        [10], 0, PickOrder.MIN_EE_DISTANCE, fd_time_cap_s=60, strategies=strategies
    )["rows"]
    blind, replanning = rows  # type: ignore[misc]
    assert blind["fd_search"] == "lama-first"
    assert blind["success_undisturbed"] and blind["gap_to_optimum"] >= -1e-9
    assert not blind["success"]["cup_on_tray"] and not blind["success"]["grasp_fails"]
    assert replanning["success"]["grasp_fails"] and replanning["success"]["cup_on_tray"]
