"""Goal formulation by referring expressions: the library behind the ``goals`` service.

Sessions (``services.goals.menu``)
    ``GoalMenu(problem, state=None, vocabulary=None, reachability=None, indexes=None)``: a
    session over ``problem`` in ``state`` (default: the problem's initial state).
    ``reachability`` defaults to services.pddl's lifted relaxed reachability of the
    state; a ``TypedReachability(problem)`` ignores preconditions; a callable
    ``(problem, state) -> Reachability`` is called again on every rebase. ``indexes``: an
    ``IndexCache(problem, vocabulary)`` the caller shares between its sessions (each
    state's world index, partitions and descriptions are then built once); default: the
    session's own.

    - ``menu.menu -> Menu``: ``title`` (the goal so far in words, a sentence where the
      vocabulary has the action's template), ``formula`` (the same
      as ``action(ref1, ref2, ...)``), ``entries``, ``complete``. Each ``Entry`` has
      ``index``, ``kind`` (``EntryKind.ACTION | REFINE | OTHER | ANY | BACK``, the wire's
      enum), ``label``, ``key`` (what chooses exactly this entry: ``:back``, ``:any``,
      ``:other`` for the controls, else the label or the index), ``formula`` (the
      reference it leads to, e.g. ``cup(x) ∧ contains(x, water)``), ``words`` ("a cup
      with water") and ``objects`` (sorted names it denotes).
    - ``menu.choose(entry)``: by index, key, label (objects before controls: ``back``
      chooses an object labelled ``back``; ``b``/``a`` for back/any) or ``Entry``;
      raises ``ChoiceError`` (``.choice``, ``.valid``) for anything else.
    - ``menu.back()``, ``menu.any()``, ``menu.is_complete``, ``menu.depth``,
      ``menu.action``, ``menu.arguments`` (``Argument``: ``parameter``, ``reference``,
      ``candidates`` (an ``ObjectSet``; ``.names()``), ``settled``).
    - ``menu.goal() -> ActionGoal``: ``action``, ``arguments`` (``GoalArgument``:
      ``parameter``, ``objects``, ``formula``, ``words``, ``open``), ``pddl`` (the goal
      text), ``compiled`` (``condition``, ``predicates`` and ``facts`` to add to the
      domain and initial state), ``binding_count`` and ``bindings`` (argument tuples,
      or None when more than ``binding_limit``). ``SessionError`` before completion.
    - ``menu.rebase(state) -> RebaseReport``: ``outcomes`` of ``ChoiceKept``,
      ``ChoiceNarrowed``, ``ChoiceImpossible``, ``ActionImpossible``; ``.impossible``.

Verification before submission (``services.goals.verified``, ``services.goals.verification``)
    ``VerifiedSessions(SessionTable(...))``: the service's sessions; a goal that becomes
    complete is a ``Check`` to send the planner, its answer ``on_verdict(check, outcome,
    reason, revision)``; views carry ``verdict`` (``GoalVerdict``) and entries marked
    ``impossible``. Verdicts and marks hold per world (the facts of a kb revision).

Step counts (``services.goals.optimal``; a step is one selection: action, entry, other,
any or back)
    ``greedy_steps(menu, target) -> StepCount`` and ``optimal_steps(menu, target)``:
    ``target`` has ``action`` and ``arguments`` (parameter name without ``?`` -> accepted
    objects, or None), like ``services.scenarios.catalogue.TargetGoal``. ``StepCount``
    has ``steps`` (None if unreachable), ``per_parameter`` and ``reason``. Greedy walks
    the menu as built; optimal lets every step use the best offerable partition for this
    target (so optimal <= greedy per goal). ``tree_steps(menu.partitioner, mask, greedy)
    -> TreeSteps(mean, depths)`` is the decision-tree view over one argument's
    candidates: the greedy tree, or the one tree minimising the mean over all targets.
    ``tree_goal_steps(menu, target, greedy=False) -> StepCount`` counts a target goal in
    those trees (one per argument); compare greedy_steps with it for the expected-steps
    gap (the optimal tree is the best any target-blind menu can do on average), and with
    optimal_steps for the gap to an oracle that knows the target.

Building blocks
    ``references`` (atoms, ``Reference``, denotation, formulas), ``world`` (the state
    index, ``ObjectSet``), ``partitions`` (partitions and their entropy score),
    ``vocabulary`` (``Vocabulary.load(path, domain)``, ``Vocabulary.default()``),
    ``words`` (``Describer``), ``sentences`` (action templates: the menu's title as an
    instruction), ``goal`` (``compile_goal``, ``formulate``), ``indexes``
    (``StateIndex``, ``IndexCache``), ``trees`` (whole menu trees). Errors derive from
    ``GoalsError``: ``VocabularyError`` (``.file``, ``.key``), ``ChoiceError``,
    ``SessionError``.
"""

from services.goals.errors import ChoiceError, GoalsError, SessionError, VocabularyError
from services.goals.goal import ActionGoal, CompiledGoal, GoalArgument, compile_goal
from services.goals.indexes import IndexCache
from services.goals.menu import (
    ActionImpossible,
    Argument,
    ChoiceImpossible,
    ChoiceKept,
    ChoiceNarrowed,
    Entry,
    EntryKind,
    GoalMenu,
    Menu,
    RebaseReport,
    Settled,
)
from services.goals.optimal import (
    StepCount,
    Target,
    TreeSteps,
    greedy_steps,
    optimal_steps,
    tree_goal_steps,
    tree_steps,
)
from services.goals.reachability import Reachability, TypedReachability
from services.goals.references import Reference
from services.goals.vocabulary import Vocabulary

__all__ = [
    "ActionGoal",
    "ActionImpossible",
    "Argument",
    "ChoiceError",
    "ChoiceImpossible",
    "ChoiceKept",
    "ChoiceNarrowed",
    "CompiledGoal",
    "Entry",
    "EntryKind",
    "GoalArgument",
    "GoalMenu",
    "GoalsError",
    "IndexCache",
    "Menu",
    "Reachability",
    "RebaseReport",
    "Reference",
    "SessionError",
    "Settled",
    "StepCount",
    "Target",
    "TreeSteps",
    "TypedReachability",
    "Vocabulary",
    "VocabularyError",
    "compile_goal",
    "greedy_steps",
    "optimal_steps",
    "tree_goal_steps",
    "tree_steps",
]
