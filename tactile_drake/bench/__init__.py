"""`tactile-drake bench`: the observers compared, each task's cost beside its stock stand-in's,
the Python floor, and a sweep on one and two workers.

It may import `sweeps`, `runs` and every layer below them.
"""
