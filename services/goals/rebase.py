"""Moving a session's choices onto a new state.

Choices are kept by what they mean, the objects chosen: each parameter the user refined
keeps the objects it had that are still candidates given the kept earlier choices; its
reference is regenerated in the new world (:meth:`Describer.common_reference`). A
parameter left with no object is reported :class:`ChoiceImpossible` and refined afresh,
as are the ones after it; an action without reachable instances sends the session back
to the action menu (:class:`ActionImpossible`). Parameters the system settled (``open``,
``auto``) are recomputed, not kept; a kept choice the new world leaves with one object
reads ``unique``.

The new stack is the action menu, then for every kept choice the menu it was made in,
then the menu after the last kept choice, so ``back`` walks it as usual.
"""

from __future__ import annotations

from dataclasses import replace

from services.goals.frames import ROOT, Argument, Frame, Settled
from services.goals.outcomes import (
    ActionImpossible,
    ChoiceImpossible,
    ChoiceKept,
    ChoiceNarrowed,
    RebaseOutcome,
    RebaseReport,
)
from services.goals.refiner import Refiner


def rebase_stack(old: Frame, refiner: Refiner) -> tuple[list[Frame], RebaseReport]:
    """The stack that carries ``old``'s choices into the refiner's state, and what
    became of each choice (module docstring)."""
    if old.action is None:
        return [ROOT], RebaseReport(())
    action = old.action
    if action not in refiner.actions():
        return [ROOT], RebaseReport((ActionImpossible(action),))
    world = refiner.index.world
    describer = refiner.index.describer
    params = refiner.problem.domain.actions[action].params
    previous = {a.index: a for a in old.arguments if a.refined}
    stack = [ROOT]
    outcomes: list[RebaseOutcome] = []
    arguments: list[Argument] = []
    for index, param in enumerate(params):
        fresh = refiner.candidates(action, index, arguments)
        argument = refiner.argument(action, index, fresh)
        before = previous.get(index)
        if before is not None:
            wanted = before.candidates.names()
            keep = fresh & world.objects(wanted)
            lost = tuple(n for n in wanted if n not in keep)
            if not keep:
                outcomes.append(ChoiceImpossible(param.name, lost))
            else:
                outcomes.append(
                    ChoiceNarrowed(param.name, keep.names(), lost)
                    if lost
                    else ChoiceKept(param.name, keep.names())
                )
                if argument.settled is None:
                    stack.append(Frame(action, (*arguments, argument)))
                argument = refiner.argument(
                    action, index, keep, describer.common_reference(keep.mask)
                )
                settled = before.settled if before.settled is not None else argument.settled
                if settled is Settled.AUTO:
                    settled = Settled.UNIQUE  # the user's choice, now down to one object
                argument = replace(argument, settled=settled, refined=True)
        arguments.append(argument)
        if argument.settled is None:
            break
    stack.append(Frame(action, tuple(arguments)))
    return stack, RebaseReport(tuple(outcomes))
