"""`refplan bench corpus`: pairs found in the IPC layouts, located parse faults, stage
budgets, and the whole benchmark on the project's own look-alike corpus."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from services.bench import corpus_bench
from services.bench.corpus_bench import Pair, Settings, discover
from services.bench.corpus_child import OverBudget, budget, measure
from services.scenarios import household

CORPUS = Path(__file__).parent / "corpus"
HOUSEHOLD = Path(__file__).parents[2] / "domains" / "household" / "domain.pddl"
STACKING = (CORPUS / "stacking" / "domain.pddl").read_text(encoding="utf-8")


def _names(pairs: list[Pair], root: Path) -> dict[str, str | None]:
    return {p.name: None if p.domain is None else str(p.domain.relative_to(root)) for p in pairs}


def test_pairs_are_found_in_every_ipc_layout(tmp_path: Path) -> None:
    files = [
        "shared/domain.pddl", "shared/p01.pddl", "shared/p02.pddl",
        "under/domain_p01.pddl", "under/p01.pddl",
        "dash/domain-p03.pddl", "dash/p03.pddl",
        "prefix/p04-domain.pddl", "prefix/p04-airport1-p1.pddl",
        "lonely/p05.pddl",
    ]  # fmt: skip
    for name in files:
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_text("", encoding="utf-8")
    assert _names(discover(tmp_path), tmp_path) == {
        "dash/p03.pddl": "dash/domain-p03.pddl",
        "lonely/p05.pddl": None,
        "prefix/p04-airport1-p1.pddl": "prefix/p04-domain.pddl",
        "shared/p01.pddl": "shared/domain.pddl",
        "shared/p02.pddl": "shared/domain.pddl",
        "under/p01.pddl": "under/domain_p01.pddl",
    }


def test_a_missing_folder_is_a_bench_error(tmp_path: Path) -> None:
    with pytest.raises(corpus_bench.BenchError, match="does not exist"):
        discover(tmp_path / "nothing")


def _child(domain: Path, problem: Path) -> dict[str, object]:
    return measure(
        str(domain), str(problem), seed=0, walks=1, fd_time_cap_s=1.0,
        parse_budget_s=30.0, menus_budget_s=30.0, reachability="mutex",
    )  # fmt: skip


def test_an_unsupported_feature_is_named_with_its_place(tmp_path: Path) -> None:
    domain = tmp_path / "domain.pddl"
    domain.write_text(
        STACKING.replace("(:requirements :strips :typing)", "(:requirements :durative-actions)"),
        encoding="utf-8",
    )
    row = _child(domain, CORPUS / "stacking" / "p01.pddl")
    assert row["status"] == "unsupported" and row["stage"] == "parse"
    assert str(row["error"]).startswith(f"{domain}:"), row["error"]
    assert "durative-actions" in str(row["error"])


def test_a_parse_error_is_located(tmp_path: Path) -> None:
    problem = tmp_path / "p01.pddl"
    problem.write_text("(define (problem broken)\n  (:domain stacking)\n  (:init (on", "utf-8")
    row = _child(CORPUS / "stacking" / "domain.pddl", problem)
    assert row["status"] == "error" and str(row["error"]).startswith(f"{problem}:")


def test_a_stage_past_its_budget_is_cut() -> None:
    spins = 0
    with pytest.raises(OverBudget), budget(0.05):
        while True:  # a stage that would never end by itself
            spins += 1
    assert spins > 0


def _look_alike_corpus(root: Path, only: tuple[str, ...] = ()) -> Path:
    for folder in sorted(CORPUS.iterdir()):
        if not only or folder.name in only:
            shutil.copytree(folder, root / folder.name)
    if not only or "household" in only:
        (root / "household").mkdir()
        shutil.copy(HOUSEHOLD, root / "household" / "domain.pddl")
        world = household.generate(12, 4)
        (root / "household" / "p01.pddl").write_text(world.to_pddl(), encoding="utf-8")
    return root


def _quiet(line: str) -> None:
    pass


@pytest.mark.integration
@pytest.mark.slow
def test_the_menus_offer_no_unsolvable_goal_on_the_look_alikes(tmp_path: Path) -> None:
    root = _look_alike_corpus(tmp_path)
    result = corpus_bench.run(root, Settings(walks=4, fd_time_cap_s=5.0), _quiet)
    totals = result["totals"]
    assert isinstance(totals, dict)
    assert totals["pairs"] == totals["ok"] == 6, result["pairs"]
    assert totals["problems_with_goals"] == 6
    assert totals["goals"] > 0 and totals["unknown"] == 0
    assert totals["unsolvable"] == 0 and totals["unsolvable_offered_rate"] == 0.0


@pytest.mark.integration
@pytest.mark.slow
def test_the_relaxation_alone_offers_unsolvable_goals_the_bench_catches(tmp_path: Path) -> None:
    root = _look_alike_corpus(tmp_path, only=("towers",))
    settings = Settings(walks=5, fd_time_cap_s=5.0, reachability="relaxed")
    result = corpus_bench.run(root, settings, _quiet)
    totals = result["totals"]
    assert isinstance(totals, dict) and isinstance(totals["unsolvable"], int)
    assert totals["unsolvable"] > 0
    pairs = result["pairs"]
    assert isinstance(pairs, list)
    offered = [g for row in pairs for g in row["unsolvable_goals"]]
    # shift r from a post onto that same post: relaxed-reachable, physically impossible
    assert all(g.split()[2] == g.split()[3] for g in offered), offered
