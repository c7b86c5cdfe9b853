"""Seed 001's identification of the WAM: the excitation, the least-squares regression of the base
parameters and the Coulomb friction from torque ramps (`regression.py`), the ramp's system
(`coulomb_ramp.py`) and the experiments that record them (`wam_experiments.py`).

It may import every layer below `tasks`: `base`, `world`, `arms`, `hardware`, `perception`,
`control` and `core`.
"""
