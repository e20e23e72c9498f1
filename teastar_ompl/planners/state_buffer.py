"""`StateBuffer`: states of a RealVectorStateSpace filled from a numpy array.

A path of n points needs n states. Setting them from Python costs a nanobind call and a
Python float per coordinate; OMPL's ``StateSpace.deserialize(state, address)`` copies a
state's values from memory in one call instead. The wheel takes that address as a capsule
named ``"nb_handle"`` (nanobind's spelling of ``void *``), which `ctypes` makes. A buffer
checks this once, when it is made, by a round trip; where the wheel behaves otherwise it
sets the coordinates one by one: the same states, only slower.
"""

from __future__ import annotations

import ctypes
from collections import deque
from typing import Any

import numpy as np
import ompl.base as ob

_new_capsule = ctypes.pythonapi.PyCapsule_New
_new_capsule.restype = ctypes.py_object
_new_capsule.argtypes = [ctypes.c_void_p, ctypes.c_char_p, ctypes.c_void_p]
_HANDLE = b"nb_handle"  # the capsule name nanobind reads a void * argument from


class StateBuffer:
    """States of ``si``'s RealVectorStateSpace, paired row by row with a float64 array.

    Write a path's points into `rows` (``rows[i]`` holds state i's values), then `states`
    fills the first n states from them. The states are the buffer's own and are reused:
    hand them to OMPL by copy (``og.PathGeometric(si, states)`` copies them).

    Args:
        si: the SpaceInformation of a ``RealVectorStateSpace``.
        capacity: states to allocate now (`reserve` adds more).
    """

    def __init__(self, si: ob.SpaceInformation, capacity: int) -> None:
        space = si.getStateSpace()
        if not isinstance(space, ob.RealVectorStateSpace):
            raise TypeError(f"a StateBuffer needs a RealVectorStateSpace, not {space.getName()}")
        self._si = si
        self.dims = space.getDimension()
        self._deserialize = space.deserialize
        self._states: list[ob.State] = []
        self._handles: list[Any] = []
        self.rows = np.zeros((0, self.dims))
        self.reserve(max(capacity, 1))
        self.direct = self._round_trip(space)

    def reserve(self, n: int) -> None:
        """Make room for at least ``n`` states (the values in `rows` are kept)."""
        if n <= len(self._states):
            return
        n = max(n, 2 * len(self._states))
        while len(self._states) < n:
            self._states.append(self._si.allocState())
        rows = np.zeros((n, self.dims))
        rows[: len(self.rows)] = self.rows
        self.rows = rows  # the handles point into this array; the buffer keeps it alive
        step, base = 8 * self.dims, rows.ctypes.data
        self._handles = [_new_capsule(base + i * step, _HANDLE, None) for i in range(n)]

    def states(self, n: int) -> list[ob.State]:
        """The first ``n`` states, holding the values of ``rows[:n]``."""
        states = self._states[:n]
        if self.direct:
            deque(map(self._deserialize, states, self._handles), maxlen=0)  # run, keep nothing
        else:
            for state, values in zip(states, self.rows[:n].tolist(), strict=False):
                for i, value in enumerate(values):
                    state[i] = value
        return states

    def _round_trip(self, space: ob.StateSpace) -> bool:
        """Whether ``deserialize`` takes our handles and puts row 0's values, in order, into
        state 0 (and ``serialize`` reads them back)."""
        probe = np.arange(1.0, self.dims + 1.0) / 8.0  # exact in binary
        state, handle = self._states[0], self._handles[0]
        try:
            if space.getSerializationLength() != 8 * self.dims:
                return False
            self.rows[0] = probe
            self._deserialize(state, handle)
            if [state[i] for i in range(self.dims)] != probe.tolist():
                return False
            self.rows[0] = 0.0
            space.serialize(handle, state)
            return bool(np.array_equal(self.rows[0], probe))
        except (TypeError, ValueError):  # the wheel takes no capsule for a void *
            return False
        finally:
            self.rows[0] = 0.0


__all__ = ["StateBuffer"]
