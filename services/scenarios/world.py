"""A generated world: typed objects and initial facts, written out as a PDDL problem.

A :class:`World` is the generators' output, kept apart from the planning model in
``services.pddl`` so a generator needs no parser. Object fluents are stored as values
(``(position cup1) = dining-table``) and written as ``(= (position cup1) dining-table)``.

Rules
    Object names are unique; declaring a name twice raises :class:`WorldError`, naming it.
    A fluent has at most one value; assigning it again replaces the value.
    The written problem lists objects grouped by type in declaration order, then atoms in
    insertion order, then fluent values in insertion order, so the text is a deterministic
    function of the calls made (generators stay reproducible byte for byte).
    Domain constants (``empty``, ``nowhere``) are referred to but never declared.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from services.scenarios.errors import WorldError


@dataclass
class World:
    """Objects, atoms and fluent values of one initial state, plus an optional goal text."""

    name: str
    domain: str
    objects: dict[str, str] = field(default_factory=dict)
    atoms: list[tuple[str, ...]] = field(default_factory=list)
    values: dict[tuple[str, ...], str] = field(default_factory=dict)
    goal: str | None = None

    def declare(self, name: str, type_name: str) -> str:
        """Add object ``name`` of ``type_name`` and return the name."""
        if name in self.objects:
            raise WorldError(
                f"object {name!r} declared twice (as {self.objects[name]!r} and {type_name!r})"
            )
        self.objects[name] = type_name
        return name

    def add(self, predicate: str, *args: str) -> None:
        """Make the atom ``(predicate *args)`` true."""
        atom = (predicate, *args)
        if atom not in self.atoms:
            self.atoms.append(atom)

    def assign(self, function: str, *args_and_value: str) -> None:
        """Set ``(function *args) = value``; the value is the last argument."""
        if len(args_and_value) < 1:
            raise WorldError(f"assignment to {function!r} has no value")
        *args, value = args_and_value
        self.values[(function, *args)] = value

    def value(self, function: str, *args: str) -> str | None:
        """The value of ``(function *args)``, None if it is undefined."""
        return self.values.get((function, *args))

    def objects_of(self, type_name: str) -> list[str]:
        """Objects declared with exactly ``type_name``, in declaration order."""
        return [name for name, declared in self.objects.items() if declared == type_name]

    def to_pddl(self) -> str:
        """The PDDL problem text (see the module docstring for the order)."""
        by_type: dict[str, list[str]] = {}
        for name, type_name in self.objects.items():
            by_type.setdefault(type_name, []).append(name)
        lines = [f"(define (problem {self.name})", f"  (:domain {self.domain})", "  (:objects"]
        lines += [f"    {' '.join(names)} - {type_name}" for type_name, names in by_type.items()]
        lines[-1] += ")"
        lines.append("  (:init")
        lines += [f"    ({' '.join(atom)})" for atom in self.atoms]
        lines += [f"    (= ({' '.join(key)}) {value})" for key, value in self.values.items()]
        lines[-1] += ")"
        if self.goal is not None:
            lines.append(f"  (:goal {self.goal})")
        lines[-1] += ")"
        return "\n".join(lines) + "\n"
