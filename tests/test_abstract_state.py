"""Cheap abstract state: AppendOnlyRows copies in O(1) and never sees another copy's rows;
ReplacedEntries copies its dict, not its values."""

import copy

import numpy as np
import pytest

from tactile_drake.base.abstract_state import AppendOnlyRows, ReplacedEntries


def test_append_returns_a_new_value_and_keeps_the_old():
    a = AppendOnlyRows(4, 2)
    b = a.append([1.0, 2.0])
    c = b.append([3.0, 4.0])
    assert len(a) == 0 and len(b) == 1 and len(c) == 2
    np.testing.assert_array_equal(c.rows(), [[1.0, 2.0], [3.0, 4.0]])
    np.testing.assert_array_equal(b.rows(), [[1.0, 2.0]])


def test_copies_that_diverge_keep_their_own_rows():
    base = AppendOnlyRows(4, 1).append([1.0])
    first = copy.deepcopy(base).append([2.0])
    second = copy.deepcopy(base).append([9.0])  # behind the frontier: copies out first
    np.testing.assert_array_equal(first.rows(), [[1.0], [2.0]])
    np.testing.assert_array_equal(second.rows(), [[1.0], [9.0]])
    np.testing.assert_array_equal(base.rows(), [[1.0]])


def test_a_copy_shares_the_storage():
    big = AppendOnlyRows(20000, 4).append([1.0, 2.0, 3.0, 4.0])
    assert copy.deepcopy({"samples": big})["samples"]._storage is big._storage


def test_rows_are_read_only_and_capacity_is_bounded():
    full = AppendOnlyRows(1, 1).append([1.0])
    with pytest.raises(ValueError):
        full.rows()[0, 0] = 5.0
    assert full.full
    with pytest.raises(ValueError, match="all 1 rows"):
        full.append([2.0])


def test_replaced_entries_copy_the_dict_and_share_the_values():
    values = np.zeros(3)
    memory = ReplacedEntries(estimate=values, count=2)
    copied = copy.deepcopy(memory)
    assert isinstance(copied, ReplacedEntries) and copied == memory and copied is not memory
    assert copied["estimate"] is values  # shared: an update replaces it, never writes into it
    copied["count"] = 3
    assert memory["count"] == 2
