"""The world the arm meets: the objects and their materials, the direct contact probe that
defines a material's stiffness, seed 002's wall, the objects' true outlines, and the ground
truth of the plant's contacts (`truth.py`, the only module that reads the plant's contact
results; it feeds loggers and scores, never perception or control).

It may import `base` only.
"""
