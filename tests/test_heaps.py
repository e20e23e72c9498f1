"""The kernels' open lists (search/heaps.py): both 4-ary heaps pop in key order, decrease-key
keeps the slots right, and compacting a lazy heap keeps exactly its live entries."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from teastar_ompl.search._kernel_cache import njit
from teastar_ompl.search.heaps import lazy_compact, lazy_pop, lazy_push, pop, sift_up

keys = st.lists(st.floats(0, 1e6, allow_nan=False), min_size=1, max_size=200)


@njit(cache=False)
def _drain_lazy(values):
    n = values.size
    heap_node = np.empty(n, dtype=np.int32)
    heap_key = np.empty(n, dtype=np.float64)
    for i in range(n):
        lazy_push(heap_node, heap_key, i, i, values[i])
    out = np.empty(n, dtype=np.float64)
    for size in range(n, 0, -1):
        out[n - size] = values[lazy_pop(heap_node, heap_key, size)]
    return out


@njit(cache=False)
def _drain_decrease_key(values, lowered):
    # push every node, then lower the key of some (decrease-key), then pop them all
    n = values.size
    heap_node = np.empty(n, dtype=np.int32)
    heap_key = np.empty(n, dtype=np.float64)
    slot = np.empty(n, dtype=np.int32)
    final = values.copy()
    for i in range(n):
        sift_up(heap_node, heap_key, slot, i, i, values[i])
    for i in range(n):
        if lowered[i] < final[i]:
            final[i] = lowered[i]
            sift_up(heap_node, heap_key, slot, slot[i], i, lowered[i])
    for i in range(n):  # every slot names its node's entry
        if heap_node[slot[i]] != i:
            return np.empty(0), final
    out = np.empty(n, dtype=np.float64)
    for size in range(n, 0, -1):
        out[n - size] = final[pop(heap_node, heap_key, slot, size)]
    return out, final


@settings(max_examples=60, deadline=None)
@given(keys)
def test_lazy_heap_pops_in_key_order(values) -> None:
    out = _drain_lazy(np.array(values))
    assert list(out) == sorted(values)


@settings(max_examples=60, deadline=None)
@given(keys, st.data())
def test_decrease_key_heap_pops_in_key_order(values, data) -> None:
    lowered = data.draw(st.lists(st.floats(0, 1e6), min_size=len(values), max_size=len(values)))
    out, final = _drain_decrease_key(np.array(values), np.array(lowered))
    assert out.size == len(values), "a slot lost its node"
    assert list(out) == sorted(final)


def test_compacting_the_heap_keeps_exactly_the_live_entries() -> None:
    stride, goal, cur = 10, 55, np.uint32(7)
    g = np.arange(100, dtype=np.float64) / 4
    stamp = np.full(100, cur, dtype=np.uint32)
    state = np.zeros(100, dtype=np.uint8)
    stamp[30] = 6  # from an earlier search
    state[40] = 0x10  # closed

    def key(v: int) -> float:
        dx, dy = abs(v % stride - 5), abs(v // stride - 5)
        # as the kernel sums it: (1 - TIE) g + (long side + (sqrt 2 - 1) short side)
        return (1 - 1e-10) * g[v] + (max(dx, dy) + (math.sqrt(2) - 1) * min(dx, dy))

    live = [12, 13, 57, 81, 99]
    entries = [(v, key(v)) for v in live] + [(30, key(30)), (40, key(40)), (12, key(12) + 1)]
    heap_node = np.array([v for v, _ in entries], dtype=np.int32)
    heap_key = np.array([k for _, k in entries])
    size = lazy_compact(
        g, stamp, state, heap_node, heap_key, len(entries), cur, goal, stride, 1.0, False
    )
    assert size == len(live)
    assert sorted(heap_node[:size]) == live
    for i in range(1, size):  # a 4-ary min-heap
        assert heap_key[(i - 1) // 4] <= heap_key[i]
