"""The typed PDDL model: domains, problems, conditions, effects and states.

All model objects are immutable and compare by value, so ``parse -> write -> parse``
round trips can be checked with ``==``.

Names
    Every name is lower case (PDDL is case-insensitive; the parser folds case).

Terms
    A term is a plain string: a variable if it starts with ``?`` (see :func:`is_variable`),
    otherwise the name of an object (a problem object or a domain constant). Object-valued
    function applications, ``(position ?x)``, are :class:`FluentTerm` and may only stand on
    a side of :class:`Equals` or as the target of :class:`Assign`.

Types
    ``object`` is the root type and always present in ``Domain.types``. A type may have
    several parents; ``Domain.ancestors(t)`` is the reflexive-transitive closure, so it
    holds ``t`` itself and ``object``.

    A union type ``(either a b)`` (of a parameter, a predicate's or function's argument,
    a function's value, a constant or an object) is a type name too, spelled as written:
    :func:`either_type` builds the canonical spelling (members sorted, no repeats) and
    :func:`type_members` takes it apart. A variable of that type ranges over the objects
    of ``a`` and those of ``b``; an *object* declared ``(either a b)`` is an object of
    both types (it has the ancestors of each).

Object fluents in states
    A :class:`State` is a set of ground :class:`Fact`. The value of an object fluent is a
    fact too, with the value appended as the last argument: ``(position cup1) = shelf1``
    is ``Fact("position", ("cup1", "shelf1"))``. The domain knows which names are
    functions (``Domain.functions``); a fluent with no such fact is undefined.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field, replace
from types import MappingProxyType
from typing import TypeVar

from services.pddl.errors import PddlSemanticError
from services.pddl.state import Fact as Fact  # re-exported: states are part of the model
from services.pddl.state import State as State

ROOT_TYPE = "object"

Term = str


def is_variable(term: Term) -> bool:
    """True for a variable (``?x``), False for an object name."""
    return term.startswith("?")


_EITHER = "(either "


def either_type(members: Iterable[str]) -> str:
    """The type name of the union of ``members``: ``(either a b)`` with the members
    sorted and repeats dropped; a single member is its own name, and a union with
    ``object`` is ``object``."""
    names = sorted(set(members))
    if not names:
        raise ValueError("an 'either' type needs at least one member")
    if ROOT_TYPE in names:
        return ROOT_TYPE
    return names[0] if len(names) == 1 else f"{_EITHER}{' '.join(names)})"


def type_members(type_name: str) -> tuple[str, ...]:
    """The declared types a type name stands for: the members of an ``either`` type,
    else the name itself."""
    if type_name.startswith(_EITHER) and type_name.endswith(")"):
        return tuple(type_name[len(_EITHER) : -1].split())
    return (type_name,)


_Value = TypeVar("_Value")


def _frozen(mapping: Mapping[str, _Value]) -> MappingProxyType[str, _Value]:
    return MappingProxyType(dict(mapping))


# --- declarations ---------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Parameter:
    """A typed variable of an action, predicate, function or quantifier (``?x - cup``)."""

    name: str
    type: str = ROOT_TYPE


@dataclass(frozen=True, slots=True)
class TypeDef:
    """A declared type and its direct parents (empty only for ``object``)."""

    name: str
    parents: tuple[str, ...]


@dataclass(frozen=True, slots=True)
class Predicate:
    name: str
    params: tuple[Parameter, ...]

    @property
    def arity(self) -> int:
        return len(self.params)


NUMBER = "number"
"""The value type of a numeric function (``:action-costs``: ``(road-length ?a ?b) - number``)."""

TOTAL_COST = "total-cost"
"""The one numeric fluent an effect may change (``(increase (total-cost) ...)``)."""


@dataclass(frozen=True, slots=True)
class Function:
    """An object-valued function, ``(position ?t - transportable) - base``, or, in
    ``Domain.numeric_functions``, a numeric one with value type :data:`NUMBER`."""

    name: str
    params: tuple[Parameter, ...]
    value_type: str

    @property
    def arity(self) -> int:
        return len(self.params)


# --- conditions -------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class FluentTerm:
    """An application of an object-valued function, ``(position ?x)``."""

    function: str
    args: tuple[Term, ...]


@dataclass(frozen=True, slots=True)
class Atom:
    predicate: str
    args: tuple[Term, ...]


@dataclass(frozen=True, slots=True)
class Equals:
    """``(= left right)``: object identity if both sides are terms; a fluent test
    ``(= (position ?x) ?y)`` if a side is a :class:`FluentTerm`."""

    left: Term | FluentTerm
    right: Term | FluentTerm


@dataclass(frozen=True, slots=True)
class Not:
    body: Condition


@dataclass(frozen=True, slots=True)
class And:
    """A conjunction; ``And(())`` is the condition that always holds."""

    parts: tuple[Condition, ...]


@dataclass(frozen=True, slots=True)
class Or:
    """A disjunction; ``Or(())`` never holds."""

    parts: tuple[Condition, ...]


@dataclass(frozen=True, slots=True)
class Imply:
    antecedent: Condition
    consequent: Condition


@dataclass(frozen=True, slots=True)
class Exists:
    params: tuple[Parameter, ...]
    body: Condition


@dataclass(frozen=True, slots=True)
class Forall:
    params: tuple[Parameter, ...]
    body: Condition


Condition = Atom | Equals | Not | And | Or | Imply | Exists | Forall

TRUE: Condition = And(())


# --- effects ----------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Add:
    atom: Atom


@dataclass(frozen=True, slots=True)
class Delete:
    atom: Atom


@dataclass(frozen=True, slots=True)
class Assign:
    """``(assign (position ?x) ?y)``: the fluent takes the new value, the old one is gone."""

    fluent: FluentTerm
    value: Term


@dataclass(frozen=True, slots=True)
class When:
    condition: Condition
    effects: tuple[Effect, ...]


@dataclass(frozen=True, slots=True)
class ForallEffect:
    params: tuple[Parameter, ...]
    effects: tuple[Effect, ...]


Effect = Add | Delete | Assign | When | ForallEffect


Cost = int | FluentTerm
"""What an action adds to ``total-cost``: a non-negative integer or a static numeric
fluent such as ``(road-length ?from ?to)``, whose values the problem gives."""


@dataclass(frozen=True, slots=True)
class Action:
    """An action schema. ``effects`` is the top-level conjunction, in source order;
    ``cost`` is the amount of its ``(increase (total-cost) ...)`` effect, None if it
    has none (then it costs 0 under a total-cost metric)."""

    name: str
    params: tuple[Parameter, ...]
    precondition: Condition
    effects: tuple[Effect, ...]
    cost: Cost | None = None


@dataclass(frozen=True, slots=True)
class Axiom:
    """``(:derived (predicate ?x - t ...) body)``: the derived atom holds in a state
    exactly when some axiom of its predicate has a true body (see
    :mod:`services.pddl.axioms`); no action changes it and no problem lists it."""

    predicate: str
    params: tuple[Parameter, ...]
    body: Condition


# --- domain and problem -----------------------------------------------------------------


def _ancestor_closure(types: Mapping[str, TypeDef]) -> dict[str, frozenset[str]]:
    """Every type's ancestors, itself and ``object`` included; rejects cycles."""
    closure: dict[str, frozenset[str]] = {}
    visiting: set[str] = set()

    def visit(name: str) -> frozenset[str]:
        if name in closure:
            return closure[name]
        if name in visiting:
            raise PddlSemanticError(f"type {name!r} is its own ancestor")
        if name not in types:
            raise PddlSemanticError(f"unknown type {name!r}")
        visiting.add(name)
        result = frozenset({name, ROOT_TYPE}).union(*(visit(p) for p in types[name].parents))
        visiting.discard(name)
        closure[name] = result
        return result

    for name in types:
        visit(name)
    return closure


@dataclass(frozen=True, slots=True)
class Domain:
    """A planning domain. Mappings are keyed by name and read-only.

    ``types`` always holds ``object``; every other type has at least one parent.
    ``functions`` are the object-valued functions, ``numeric_functions`` the numeric
    ones (``total-cost`` and the static fluents that action costs read). ``axioms``
    define the derived predicates (declared in ``predicates`` like the others).
    """

    name: str
    requirements: tuple[str, ...]
    types: Mapping[str, TypeDef]
    constants: Mapping[str, str]
    predicates: Mapping[str, Predicate]
    functions: Mapping[str, Function]
    actions: Mapping[str, Action]
    numeric_functions: Mapping[str, Function] = field(default_factory=dict)
    axioms: tuple[Axiom, ...] = ()
    _ancestors: Mapping[str, frozenset[str]] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        types = dict(self.types)
        types.setdefault(ROOT_TYPE, TypeDef(ROOT_TYPE, ()))
        for attribute in ("constants", "predicates", "functions", "actions", "numeric_functions"):
            object.__setattr__(self, attribute, _frozen(getattr(self, attribute)))
        object.__setattr__(self, "types", _frozen(types))
        object.__setattr__(self, "_ancestors", _frozen(_ancestor_closure(types)))

    def ancestors(self, type_name: str) -> frozenset[str]:
        """The type itself, all its transitive parents, and ``object``; of an ``either``
        type (the type of an object of every member type), the members' ancestors."""
        try:
            return self._ancestors[type_name]
        except KeyError:
            members = type_members(type_name)
            if len(members) > 1:
                return frozenset().union(*(self.ancestors(m) for m in members))
            raise PddlSemanticError(f"unknown type {type_name!r}") from None

    def is_subtype(self, type_name: str, parent: str) -> bool:
        """True if ``type_name`` is ``parent`` or descends from it (reflexive); for an
        ``either`` parent, from one of its members."""
        ancestors = self.ancestors(type_name)
        return any(member in ancestors for member in type_members(parent))

    def is_function(self, name: str) -> bool:
        return name in self.functions

    def derived_predicates(self) -> frozenset[str]:
        """The predicates that axioms define."""
        return frozenset(axiom.predicate for axiom in self.axioms)

    def has_costs(self) -> bool:
        """Whether some action has a cost effect."""
        return any(action.cost is not None for action in self.actions.values())


@dataclass(frozen=True, slots=True)
class Problem:
    """A planning problem over ``domain``. ``objects`` maps the problem's own objects to
    their types; domain constants are not repeated there (see :meth:`all_objects`).
    ``goal`` is None for a problem file without ``:goal`` (a world description).
    ``numbers`` holds the initial values of numeric fluents (``(= (road-length a b) 5)``
    is ``Fact("road-length", ("a", "b")) -> 5``); they never change, but ``total-cost``.
    ``metric`` is the fluent to minimise (only ``(total-cost)``), None without
    ``:metric``: then every action costs 1, as in Fast Downward."""

    name: str
    domain: Domain
    objects: Mapping[str, str]
    init: State
    goal: Condition | None
    numbers: Mapping[Fact, int] = field(default_factory=dict)
    metric: FluentTerm | None = None
    _all_objects: Mapping[str, str] = field(init=False, repr=False, compare=False)
    _by_type: Mapping[str, frozenset[str]] = field(init=False, repr=False, compare=False)
    _by_union: dict[str, frozenset[str]] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "_by_union", {})
        object.__setattr__(self, "objects", _frozen(self.objects))
        object.__setattr__(self, "numbers", MappingProxyType(dict(self.numbers)))
        everything = {**self.domain.constants, **self.objects}
        object.__setattr__(self, "_all_objects", _frozen(everything))
        by_type: dict[str, set[str]] = {name: set() for name in self.domain.types}
        for obj, type_name in everything.items():
            for ancestor in self.domain.ancestors(type_name):
                by_type[ancestor].add(obj)
        object.__setattr__(
            self, "_by_type", _frozen({t: frozenset(objs) for t, objs in by_type.items()})
        )

    def all_objects(self) -> Mapping[str, str]:
        """Problem objects and domain constants, name -> declared type."""
        return self._all_objects

    def objects_of_type(self, type_name: str) -> frozenset[str]:
        """Objects (constants included) whose type is ``type_name`` or any subtype of it;
        for an ``either`` type, of any of its members."""
        try:
            return self._by_type[type_name]
        except KeyError:
            members = type_members(type_name)
            if len(members) == 1:
                raise PddlSemanticError(f"unknown type {type_name!r}") from None
        union = self._by_union.get(type_name)
        if union is None:
            union = frozenset().union(*(self.objects_of_type(m) for m in members))
            self._by_union[type_name] = union
        return union

    def type_of(self, obj: str) -> str:
        try:
            return self._all_objects[obj]
        except KeyError:
            raise PddlSemanticError(f"unknown object {obj!r}") from None

    def with_init(self, init: State) -> Problem:
        """The same problem from another initial state (e.g. the latest world model)."""
        return replace(self, init=init)

    def with_goal(self, goal: Condition | None) -> Problem:
        return replace(self, goal=goal)
