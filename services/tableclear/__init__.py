"""The HERB table-clearing task (seed 001): cups on a table cleared onto a tray.

`scene` holds the geometry and its TOML form, `world` the state and its geometric
predicates, `generator` scenes of N cups, `order` the seed's pick-order heuristics,
`simulation` the symbolic-geometric robot, `theory` the HPN operators and fluents,
`problem` the PDDL task for Fast Downward, `optimum` the exact optimum, `strategies`
the planners compared by `refplan bench hpn`.
"""
