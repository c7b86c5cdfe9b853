"""The layout of a vector signal: its named fields in order, each one element or a block.

The one convention for a port's vector whose entries mean different things: the module that
produces the signal defines its `SignalLayout` beside the math that fills it, and every reader
imports that layout. `layout["force_n"]` is a field's index, or its slice for a block, so that
`vector[layout["force_W"]]` reads it from one sample and `log[:, layout["force_W"]]` from a log;
`layout.size` is the port's size; `layout.pack(...)` writes a vector by names. Units go in the
field names, as everywhere.
"""

import collections.abc

import numpy as np


class SignalLayout(collections.abc.Mapping):
    """Named fields of a vector: each `name` (one element) or `(name, length)` (a block)."""

    def __init__(self, *fields):
        self._index = {}
        start = 0
        for field in fields:
            name, length = (field, 1) if isinstance(field, str) else field
            if name in self._index:
                raise ValueError(f"field {name!r} named twice")
            if length < 1:
                raise ValueError(f"field {name!r}: length {length} is not positive")
            self._index[name] = start if length == 1 else slice(start, start + length)
            start += length
        self.size = start

    def __getitem__(self, name):
        try:
            return self._index[name]
        except KeyError:
            raise KeyError(f"{name!r} is not a field; the fields are {', '.join(self._index)}") from None

    def __iter__(self):
        return iter(self._index)

    def __len__(self):
        return len(self._index)

    def pack(self, **values) -> np.ndarray:
        """The vector with each named field set (the others 0); KeyError for an unknown name."""
        vector = np.zeros(self.size)
        for name, value in values.items():
            vector[self[name]] = value
        return vector

    def __repr__(self):
        return f"SignalLayout({', '.join(self._index)}; size {self.size})"
