"""Compiled kernels as functions that skip numba's per-call type dispatch.

A numba dispatcher finds the machine code for each call by typing every argument; for a short
kernel called from OMPL on every check or solve that is a large part of the call. A caller
that always passes the same argument types can take the compiled function's entry point once
and call it directly.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numba


def compiled_entry(dispatcher: Any, *args: Any) -> Callable[..., Any]:
    """``dispatcher`` compiled for the types of ``args``, as a function that skips numba's
    per-call type dispatch (about 40 % of a motion check from OMPL); the dispatcher itself
    should numba's internals change. Call it only with arguments of those same types (an
    array of another dtype, dimension or layout would be read as if it had these)."""
    dispatcher(*args)  # compile, or load from the cache, for these types
    try:
        signature = tuple(numba.typeof(a) for a in args)
        return dispatcher.overloads[signature].entry_point
    except (AttributeError, KeyError, TypeError):
        return dispatcher


__all__ = ["compiled_entry"]
