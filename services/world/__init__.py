"""The world model as the services share it: the one layer between the wire and the model.

Services import this layer, never each other's internals:
    ``facts``           wire facts <-> model facts; a wire state as a model state
    ``mirror``          ``WorldMirror``: the kb's state kept in step by its deltas
    ``goal_condition``  an action goal as a PDDL condition with its binding left open
    ``goal_effects``    the effects an action goal asks for; why an action has none
    ``resolve``         a wire ``Goal`` resolved to that condition; descriptions re-evaluated
"""
