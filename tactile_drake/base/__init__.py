"""Small helpers that every layer may use: the layout of a vector signal's named fields
(`signal_layout.py`, the one convention for reading a port's entries), named discrete-state
blocks, abstract state that Drake copies cheaply, a numpy cache entry, atomic files, the
package's paths, progress bars, 3-vector arithmetic and matplotlib for files.

The ground floor: it imports nothing of tactile_drake.
"""
