"""Problems to plan in: generated worlds and the fixed user-study scenarios.

Worlds (``services.scenarios.world``)
    ``World(name, domain)`` with ``declare(name, type)``, ``add(predicate, *args)``,
    ``assign(function, *args, value)``, ``value(...)``, ``objects_of(type)`` and
    ``to_pddl()`` (deterministic problem text; object fluents as ``(= (f a) v)``).

Household (``services.scenarios.household``)
    ``generate(n, seed) -> World``: the paper's generator (15 % cups, 30 % glasses, 20 %
    bottles, 15 % vases, 20 % flowers on the fixed five-room context);
    ``object_counts(n)``; ``context(name, robot_room)``: the fixed context alone; the
    context's names (``ROOMS``, ``FURNITURE``, ``HUMANS``, ``DRINKS``, ``SHAPES``,
    ``COLORS``, ``FLOWER_COLORS``, ``FLOWER_KINDS``, ``ROBOT``, ``NOWHERE``, ``EMPTY``).

User study (``services.scenarios.user_study``, ``services.scenarios.catalogue``)
    ``user_study.build(name)`` / ``write_problems(folder)``: the worlds of S1-S5;
    ``load_catalogue(path) -> {name: Scenario}`` reads ``scenarios.toml``
    (``Scenario(name, title, problem, goals, optimal_steps)``,
    ``TargetGoal(action, arguments).accepts(action, binding)``).

Errors derive from ``ScenarioError``: ``WorldError``, ``GeneratorError``,
``CatalogueError``.
"""
