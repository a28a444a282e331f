"""Decision replay of recorded runs.

`run` reads a run's recording (its part files joined); `inputs` takes the files the run was
decided from out of its metadata; `registry` finds the services replay can rebuild (each
service's own `replay.py`); `traffic` sorts the recorded messages into what is fed to them
and what stands in for the services that are not rebuilt (`answers`); `gate` holds replies
between rebuilt services to their recorded place; `decisions` runs it all and compares the
plans.
"""
