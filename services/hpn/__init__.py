"""Hierarchical planning in the now (Kaelbling and Lozano-Pérez, 2011): pure logic.

Operators carry abstraction levels on their preconditions (`operators`), each level is
planned by goal regression with A* (`regression`), the plan tree is refined depth-first
and monitored layer by layer (`agent`), and the tree is a msgspec structure (`tree`).
The domain (which fluents exist, how they are computed from the world, which operators
achieve them) is a `Theory`, supplied by the caller (e.g. `services.tableclear`).
"""
