"""Organic-synthesis look-alikes (tests/pddl/synthesis.py): reachability as Fast
Downward's translator finds it, and a root menu that takes seconds, not tens of them."""

import time

import pytest

from services.goals import EntryKind, GoalMenu
from services.pddl import parse_domain, parse_problem, relaxed_reachability
from tests.pddl.synthesis import synthesis
from tests.pddl.translator import check_against_translator

ROOT_MENU_CPU_S = 4.0
"""Measured on 52 reactions (seed 3, the size of organic-synthesis p03): 1.1 CPU s for
the reachability, the root menu and every first argument menu; 6.4 CPU s before rules
shared one join per condition and rule splitting scored only the best-sharing pairs.
Fast Downward's exploration of the same task took over 120 CPU s."""


def _problem(reactions: int, molecules: int, seed: int):
    domain_text, problem_text = synthesis(reactions, molecules, seed)
    return parse_problem(problem_text, parse_domain(domain_text))


@pytest.mark.parametrize("seed", [1, 2])
def test_synthesis_matches_fast_downward(seed):
    check_against_translator(_problem(6, 2, seed))


def test_synthesis_root_menu_takes_seconds():
    problem = _problem(52, 4, 3)
    started = time.process_time()
    menu = GoalMenu(problem, reachability=relaxed_reachability(problem))
    actions = [e.label for e in menu.menu.entries if e.kind is EntryKind.ACTION]
    for action in actions:
        menu.choose(action)
        menu.menu  # noqa: B018 - the first argument menu is part of the root menu
        menu.back()
    assert actions
    assert time.process_time() - started < ROOT_MENU_CPU_S
