"""A cache entry holding a numpy array: one computation per tick that several outputs (or an
output and an update) of a LeafSystem share."""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem, ValueProducer


def declare_array_cache(system: LeafSystem, name: str, size: int, calc, prerequisites):
    """A cache entry holding a numpy array of `size`, computed by calc(context, abstract value)
    once per change of `prerequisites` (tickets)."""
    producer = ValueProducer(allocate=lambda: AbstractValue.Make(np.zeros(size)), calc=calc)
    return system.DeclareCacheEntry(name, producer, prerequisites_of_calc=set(prerequisites))
