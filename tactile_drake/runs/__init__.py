"""Running scenarios through the task registry: one run (`runner.py`), every shipped task's
diagram (`diagrams.py`) and seed 001's study, a set of runs (`minimum_impedance_study.py`).

It stands on `tasks` (it looks each scenario's task up there) and may import every layer below;
`sweeps`, `bench` and the command line stand on it.
"""
