"""`tactile-drake bench`: the observers compared, each task's cost beside its stock stand-in's,
the Python floor, a sweep on one and two workers, and the arm model's evaluations through
pinocchio and through Drake.

It may import `sweeps`, `runs` and every layer below them.
"""
