"""Fast Downward's own relaxed exploration, as the reference for our reachability."""

from __future__ import annotations

import contextlib
import gc
import io
import tempfile
import warnings
from pathlib import Path

from fast_downward.translate import instantiate, normalize, options, pddl_parser

from services.pddl import TRUE, CompiledTask, Fact, Problem, compile_task, relaxed_reachability
from services.pddl.relaxation import changed_names


def check_against_translator(problem: Problem) -> None:
    """Our relaxed reachability has Fast Downward's atoms (of the names some effect
    changes) and, per action, its relaxed-applicable instances and candidates."""
    domain = problem.domain
    reach = relaxed_reachability(problem)
    theirs, instances = explore(compile_task(domain, problem, goal=TRUE))
    changing = changed_names(domain)
    ours = {f for f in reach.facts() if f.predicate in changing}
    assert ours == {f for f in theirs if f.predicate in changing}
    for name, action in domain.actions.items():
        expected = instances.get(name, set())
        free = [None] * len(action.params)
        assert reach.instance_count(name, free) == len(expected), name
        for index in range(len(action.params)):
            assert reach.candidates(name, index, free) == {a[index] for a in expected}, name


def explore(task: CompiledTask) -> tuple[set[Fact], dict[str, set[tuple[str, ...]]]]:
    """The relaxed-reachable facts and relaxed-applicable ground actions (name ->
    argument tuples) of a compiled task, from Fast Downward's ground actions."""
    with tempfile.TemporaryDirectory() as directory:
        domain_file = Path(directory) / "domain.pddl"
        problem_file = Path(directory) / "problem.pddl"
        domain_file.write_text(task.domain_text)
        problem_file.write_text(task.problem_text)
        options.set_options([str(domain_file), str(problem_file)])
        # The translator's parser leaves its files open; collect them here, where the
        # ResourceWarning is expected, instead of in some later test.
        with contextlib.redirect_stdout(io.StringIO()), warnings.catch_warnings():
            warnings.simplefilter("ignore", ResourceWarning)
            parsed = pddl_parser.open(str(domain_file), str(problem_file))
            gc.collect()
            normalize.normalize(parsed)
            _, _, actions, _, axioms, _ = instantiate.explore(parsed)
    initial = {Fact(a.predicate, tuple(a.args)) for a in parsed.init if hasattr(a, "predicate")}
    facts = _closure(initial, actions, axioms)
    instances: dict[str, set[tuple[str, ...]]] = {}
    for action in actions:
        if _fact_set(action.precondition) <= facts:
            name, *args = action.name.strip("()").split()
            instances.setdefault(name, set()).add(tuple(args))
    return facts, instances


def _fact_set(literals) -> set[Fact]:
    return {Fact(c.predicate, tuple(c.args)) for c in literals if not c.negated}


def _closure(initial: set[Fact], actions, axioms) -> set[Fact]:
    """The relaxed closure of ``initial`` under the ground actions and axioms: the
    translator's model over-approximates (it ignores inequalities), so its ground actions
    are re-chained from the initial state, ignoring negative conditions as we do."""
    facts = set(initial)
    while True:
        new = {
            Fact(atom.predicate, tuple(atom.args))
            for action in actions
            if _fact_set(action.precondition) <= facts
            for conditions, atom in action.add_effects
            if _fact_set(conditions) <= facts
        }
        new |= {
            Fact(axiom.effect.predicate, tuple(axiom.effect.args))
            for axiom in axioms
            if not axiom.effect.negated and _fact_set(axiom.condition) <= facts
        }
        if new <= facts:
            return facts
        facts |= new
