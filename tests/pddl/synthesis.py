"""Generated look-alikes of the organic-synthesis benchmark: few atoms, huge arity.

A problem holds a few small molecules (heavy atoms with hydrogens, symmetric ``bond``
atoms, here and there a ``doublebond``): some 25 objects and 60 initial atoms. Each
reaction of the domain matches a pattern cut out of one or two molecules: a parameter
per pattern atom (typed by its element, or by a supertype), a ``bond`` precondition per
pattern edge, an inequality for each pair of parameters of one type, and effects that
turn bonds into double bonds. Joined over two molecules a reaction has 15 to 30
parameters, like the benchmark's; a third of the reactions ask for a pattern that no
molecule has, so they have no instance and the root menu has to find that out.
"""

from __future__ import annotations

import random
from dataclasses import dataclass, field

HEAVY = ("carbon", "oxygen", "nitrogen", "aluminium")
SUPERTYPE = {"carbon": "hc", "hydrogen": "hc", "oxygen": "hcno", "nitrogen": "hcno"}

TYPES = """(:types chemical_atom - object
         aluminium lithium hcno - chemical_atom
         hc oxygen nitrogen - hcno
         hydrogen carbon - hc)"""


@dataclass
class Molecule:
    atoms: list[tuple[str, str]] = field(default_factory=list)  # (name, element)
    bonds: list[tuple[int, int]] = field(default_factory=list)  # indexes into atoms
    double: list[tuple[int, int]] = field(default_factory=list)

    def neighbours(self, i: int) -> list[int]:
        return [b if a == i else a for a, b in self.bonds if i in (a, b)]


def _molecule(rng: random.Random, number: int, counter: dict[str, int]) -> Molecule:
    """A chain of two to four heavy atoms, each carrying hydrogens."""
    molecule = Molecule()

    def add(element: str) -> int:
        counter[element] = counter.get(element, 0) + 1
        molecule.atoms.append((f"{element[:2]}{counter[element]}", element))
        return len(molecule.atoms) - 1

    previous = None
    for position in range(rng.randint(2, 4)):
        heavy = add("carbon" if position == 0 else rng.choice(HEAVY))
        if previous is not None:
            (molecule.double if rng.random() < 0.2 else molecule.bonds).append((previous, heavy))
        for _ in range(rng.randint(1, 3)):
            molecule.bonds.append((heavy, add("hydrogen")))
        previous = heavy
    return molecule


def _pattern(rng: random.Random, molecule: Molecule) -> tuple[list[int], list[tuple[int, int]]]:
    """A connected piece of ``molecule``: a heavy atom, its neighbours and, with some
    luck, a neighbouring heavy atom's neighbours too."""
    heavy = [i for i, (_, e) in enumerate(molecule.atoms) if e != "hydrogen"]
    start = rng.choice(heavy)
    atoms = [start, *molecule.neighbours(start)]
    for other in list(atoms[1:]):
        if molecule.atoms[other][1] != "hydrogen" and rng.random() < 0.6:
            atoms += [n for n in molecule.neighbours(other) if n not in atoms]
    edges = [(a, b) for a, b in molecule.bonds if a in atoms and b in atoms]
    return atoms, edges


def synthesis(reactions: int, molecules: int, seed: int) -> tuple[str, str]:
    """The domain and problem texts (module docstring)."""
    rng = random.Random(seed)
    counter: dict[str, int] = {}
    world = [_molecule(rng, k, counter) for k in range(molecules)]
    actions = []
    for number in range(reactions):
        parts = rng.sample(world, min(len(world), rng.choice((1, 2, 2))))
        params: list[tuple[str, str]] = []
        bonds: list[tuple[str, str]] = []
        for molecule in parts:
            atoms, edges = _pattern(rng, molecule)
            names = {i: f"?a{len(params) + k}" for k, i in enumerate(atoms)}
            for i in atoms:
                element = molecule.atoms[i][1]
                if element in SUPERTYPE and rng.random() < 0.3:
                    element = SUPERTYPE[element]
                params.append((names[i], element))
            bonds += [(names[a], names[b]) for a, b in edges]
        if number % 3 == 2:  # no molecule has this: an extra bond closing a ring
            bonds.append((params[0][0], params[-1][0]))
        actions.append(_reaction(number, params, bonds, rng))
    domain = (
        "(define (domain synthesis)\n(:requirements :strips :typing :equality)\n"
        f"{TYPES}\n(:predicates (bond ?x ?y - chemical_atom) "
        "(doublebond ?x ?y - chemical_atom))\n" + "\n".join(actions) + ")\n"
    )
    objects = " ".join(f"{n} - {e}" for m in world for n, e in m.atoms)
    init = []
    for molecule in world:
        for relation, pairs in (("bond", molecule.bonds), ("doublebond", molecule.double)):
            for a, b in pairs:
                x, y = molecule.atoms[a][0], molecule.atoms[b][0]
                init += [f"({relation} {x} {y})", f"({relation} {y} {x})"]
    problem = (
        f"(define (problem synthesis-{seed}) (:domain synthesis)\n"
        f"(:objects {objects})\n(:init {' '.join(init)})\n(:goal (and)))\n"
    )
    return domain, problem


def _reaction(
    number: int,
    params: list[tuple[str, str]],
    bonds: list[tuple[str, str]],
    rng: random.Random,
) -> str:
    """One action: the pattern's bonds and inequalities; a hydrogen leaves and the
    pattern's bonds between heavy atoms become double bonds (a dozen effects, as in the
    benchmark, yet few atoms become reachable that were not there from the start)."""
    declared = " ".join(f"{name} - {element}" for name, element in params)
    distinct = [
        f"(not (= {a} {b}))"
        for k, (a, ea) in enumerate(params)
        for b, eb in params[k + 1 :]
        if ea == eb
    ]
    pre = [*distinct, *(f"(bond {a} {b})" for a, b in bonds)]
    types = dict(params)
    hydrogen = [(a, b) for a, b in bonds if types[b] == "hydrogen"]
    heavy = [(a, b) for a, b in bonds if "hydrogen" not in (types[a], types[b])]
    effects = [f"(doublebond {x} {y})" for a, b in heavy or bonds[:1] for x, y in ((a, b), (b, a))]
    if hydrogen:
        source, h = rng.choice(hydrogen)
        effects += [f"(not (bond {source} {h}))", f"(not (bond {h} {source}))"]
    return (
        f"(:action reaction{number}\n :parameters ({declared})\n"
        f" :precondition (and {' '.join(pre)})\n :effect (and {' '.join(effects)}))"
    )
