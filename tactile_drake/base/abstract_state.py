"""Values that a system holds as abstract state and that Drake copies cheaply.

Drake copies a Python value held as abstract state (`copy.deepcopy`) at every unrestricted update
(RobotLocomotion/drake issues #18740 and #10149). The contact estimator's 20000-sample buffer and
the line locator's points and lines, deep-copied at 1 kHz, were about 15 % of a run's wall time;
as discrete state they would be copied too, twice a tick.

- `ReplacedEntries`: a dict whose entries an update replaces and never changes in place; its
  copy is a copy of the dict alone, its values shared (safe, since nothing writes into them).
- `AppendOnlyRows`: a buffer of rows as a value whose copies share the storage. Each copy keeps
  its own row count, and rows below any copy's count are never written again; appending to a
  copy behind the storage's frontier (another copy appended past it) first copies its own rows
  out, so every copy keeps the value it had (copy-on-write).
"""

import numpy as np


class ReplacedEntries(dict):
    """A system's state as a dict of values that its updates replace (`memory[key] = new`), never
    change in place; copying it copies the dict, not its values."""

    def __deepcopy__(self, memo) -> "ReplacedEntries":
        return ReplacedEntries(self)


class _Storage:
    __slots__ = ("rows", "filled")

    def __init__(self, rows: np.ndarray, filled: int):
        self.rows = rows
        self.filled = filled  # rows written by any copy


class AppendOnlyRows:
    """At most `capacity` rows of `width` numbers, appended one at a time; a value (see the module
    docstring). `append` returns the new value; the old one is unchanged."""

    __slots__ = ("_storage", "_count")

    def __init__(self, capacity: int, width: int):
        self._storage = _Storage(np.zeros((capacity, width)), 0)
        self._count = 0

    @classmethod
    def _view(cls, storage: _Storage, count: int) -> "AppendOnlyRows":
        value = cls.__new__(cls)
        value._storage, value._count = storage, count
        return value

    def __deepcopy__(self, memo) -> "AppendOnlyRows":
        return AppendOnlyRows._view(self._storage, self._count)

    __copy__ = lambda self: self.__deepcopy__(None)  # noqa: E731

    def __len__(self) -> int:
        return self._count

    @property
    def capacity(self) -> int:
        return len(self._storage.rows)

    @property
    def full(self) -> bool:
        return self._count >= self.capacity

    def rows(self) -> np.ndarray:
        """The rows appended so far, (count x width), read-only."""
        view = self._storage.rows[: self._count]
        view.flags.writeable = False
        return view

    def append(self, row) -> "AppendOnlyRows":
        """This value with `row` appended; ValueError when full."""
        if self.full:
            raise ValueError(f"AppendOnlyRows: all {self.capacity} rows are used")
        storage = self._storage
        if storage.filled != self._count:  # another copy has appended past us: copy our rows out
            rows = np.zeros_like(storage.rows)
            rows[: self._count] = storage.rows[: self._count]
            storage = _Storage(rows, self._count)
        storage.rows[self._count] = row
        storage.filled = self._count + 1
        return AppendOnlyRows._view(storage, self._count + 1)
