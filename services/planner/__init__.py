"""The planner service: Fast Downward on the kb's state at a revision, with typed outcomes."""
