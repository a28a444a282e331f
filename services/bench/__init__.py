"""Benchmarks behind `refplan bench`: goal-menu timings against Fast Downward's grounding,
and menu steps of a simulated user against the exact optimum.

Every figure a benchmark reports is measured by the run that prints it; heavy work runs in
child processes (`python -m ...`, never fork) so that peak memory is per measurement and a
runaway baseline can be capped.
"""
